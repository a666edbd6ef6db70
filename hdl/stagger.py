"""The staggered grid (generation option ``stagger = 1``, docs/METHODS.md section 3).

Row ``y``'s grid is shifted by ``o_y = ((s // 2 + 1) * y) mod s``::

    G_y = {0} | {o_y + j*s <= W-1} | {W-1}

(``o_y = 0`` is the contract's grid); rows stay independent, everything else is
the contract's ``refine``. In the hardware a grid pixel of row ``y`` has the
index ``k = 0`` for ``x = 0``, ``k = j + [o_y > 0]`` for ``x = o_y + j*s`` and
``k = NG(o_y) - 1`` for ``x = W-1``, so the indices of a row are ``0..NG(o_y)-1``
in increasing ``x`` (the grid colour store keeps its ``{slot, k}`` address).

This module holds the plain-Python geometry (offsets, grids, grid sizes), the
incremental offset update ``o_{y+1} = (o_y + s//2 + 1) mod s`` (a constant
compare and two constant adds of ``bits(s-1)`` bits, no multiplier, no divider)
and :class:`StaggerGridMap`, the return router's grid classification with a
per-row offset: from one multiply by a reciprocal it gives the quotient
``x // s`` and, from the fraction, whether ``x mod s`` equals and reaches ``o``
(thresholds verified for every ``x < W`` at elaboration).
"""

from amaranth import Module, Signal, C, Mux, Array
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from .const_arith import const_mul

__all__ = ["row_offset", "offset_increment", "row_offsets", "stagger_grid_points",
           "offset_width", "grid_sizes", "next_offset", "constant_table",
           "residue_reciprocal", "StaggerGridMap"]


def offset_increment(step):
    """``(s // 2 + 1) mod s``: what the offset grows by from one row to the next."""
    return (step // 2 + 1) % step


def row_offset(step, y):
    """Grid offset of row ``y``: ``((s // 2 + 1) * y) mod s``."""
    return ((step // 2 + 1) * y) % step


def row_offsets(step, height):
    """The distinct offsets of rows ``0..H-1``, increasing."""
    return sorted({row_offset(step, y) for y in range(min(height, step))})


def stagger_grid_points(width, step, offset):
    """Grid of a row with offset ``o``: ``{0} | {o + j*s <= W-1} | {W-1}``, increasing.

    Parameters
    ----------
    width, step : int
        ``W`` and ``s``.
    offset : int
        ``o`` in ``0..s-1``.

    Returns
    -------
    list of int
    """
    pts = sorted({0, width - 1} | set(range(offset, width, step)))
    return pts


def offset_width(step):
    """Bits of an offset ``0..s-1`` (at least 1)."""
    return max(1, (step - 1).bit_length())


def grid_sizes(width, step):
    """``NG(o)``, the grid pixels of a row with offset ``o``, for ``o = 0..s-1``."""
    return [len(stagger_grid_points(width, step, o)) for o in range(step)]


def next_offset(o, delta, step):
    """``(o + delta) mod s`` for ``0 <= o, delta < s``: a constant compare picks one of two constant adds."""
    if delta == 0:
        return o
    return Mux(o >= step - delta, o - (step - delta), o + delta)[:len(o)]


def constant_table(values, index, width):
    """``values[index]`` as a small ROM of ``width``-bit constants (index out of range: 0).

    The table is padded with zeros to ``2**len(index)`` entries, so the emitted case
    statement covers every index (Verilator ``-Wall``: no CASEINCOMPLETE).
    """
    values = list(values) + [0] * ((1 << len(index)) - len(values))
    return Array(C(v, width) for v in values)[index]


def residue_reciprocal(divisor, limit):
    """``(mult, shift, thresholds)``: quotient and residue of ``x`` from one multiply.

    For every ``0 <= x < limit``, with ``p = x * mult``: ``p >> shift == x // divisor``
    and ``thresholds[r] <= p mod 2**shift < thresholds[r + 1]`` exactly for
    ``r = x mod divisor`` (``thresholds[r] = ceil(r * 2**shift / divisor)``, ``s + 1``
    of them). Checked exhaustively; the smallest such ``shift`` is returned.
    """
    if divisor < 1:
        raise ValueError(f"divisor = {divisor} must be at least 1")
    for shift in range(0, 64):
        full = 1 << shift
        mult = -(-full // divisor)
        thr = [-(-(r * full) // divisor) for r in range(divisor + 1)]
        if all((x * mult) >> shift == x // divisor
               and thr[x % divisor] <= (x * mult) % full < thr[x % divisor + 1]
               for x in range(limit)):
            return mult, shift, thr
    raise ValueError(f"no reciprocal for divisor {divisor} below 2**64")  # pragma: no cover


class StaggerGridMap(wiring.Component):
    """Classify a column of a row with grid offset ``o`` and give its grid index.

    Like :class:`~hdl.const_arith.GridMap` with ``stages=1``: ``x`` is the input of
    the cycle before (the first level of the multiply's adder tree is registered
    with it); ``o`` belongs to the output cycle.

    Parameters
    ----------
    width, step : int
        ``W`` and ``s``.
    xw, kw : int
        Bits of ``x`` and of ``k``.

    Attributes
    ----------
    x : Signal(xw), in
    o : Signal(offset_width(s)), in
        Grid offset of the row.
    in_range : out
        ``x < W``.
    is_grid : out
        ``x`` is in the row's grid (``0``, ``W-1``, or ``x mod s == o``) and ``x < W``.
    k, k_inc : out
        Grid index ``k + k_inc`` (when ``is_grid``): ``k`` is ``x // s`` (``NG(o) - 1``
        for ``W-1``), ``k_inc`` is 1 when ``o > 0`` and ``x mod s >= o`` (the caller
        adds it after its own register, so the add is off this cycle's path).
    """

    def __init__(self, width, step, xw, kw):
        if step < 2:
            raise ValueError(f"step = {step} must be at least 2 for a staggered grid")
        self._w, self._s = width, step
        self._mult, self._shift, self._thr = residue_reciprocal(step, width)
        self._last_k = [n - 1 for n in grid_sizes(width, step)]
        self.kw = kw
        super().__init__({"x": In(xw), "o": In(offset_width(step)), "in_range": Out(1),
                          "is_grid": Out(1), "k": Out(kw), "k_inc": Out(1)})

    def elaborate(self, platform):
        m = Module()
        w, s, sh = self._w, self._s, self._shift
        x_r = Signal.like(self.x, name="x_r")
        m.d.sync += x_r.eq(self.x)

        def register(j, v):
            r = Signal(len(v), name=f"pp{j}")
            m.d.sync += r.eq(v)
            return r
        prod = Signal(len(self.x) + self._mult.bit_length())
        m.d.comb += prod.eq(const_mul(self.x, self._mult, register))
        frac = prod[:sh]
        tw = sh + 1
        t_lo = constant_table(self._thr[:s], self.o, tw)        # T_o
        t_hi = constant_table(self._thr[1:], self.o, tw)        # T_{o+1}
        last_k = constant_table(self._last_k, self.o, self.kw)
        last = x_r == (w - 1)
        reach = frac >= t_lo                                    # x mod s >= o
        m.d.comb += [
            self.in_range.eq(x_r < w),
            self.is_grid.eq(self.in_range & ((x_r == 0) | last | (reach & (frac < t_hi)))),
            self.k.eq(Mux(last, last_k, prod >> sh)),
            self.k_inc.eq(~last & (self.o != 0) & reach),
        ]
        return m
