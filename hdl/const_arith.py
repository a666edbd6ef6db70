"""Arithmetic by generation constants without multiplier or divider cells.

``const_mul`` builds ``x * c`` as a sum of shifted copies of ``x`` (adders only),
``GridMap`` classifies a pixel x as a grid pixel and gives its grid index
``k`` with a multiply-by-reciprocal that is verified exact for every ``x < W``
at elaboration time.
"""

from amaranth import Module, Signal, C, Mux
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from .widths import grid_points

__all__ = ["const_mul", "divisibility_reciprocal", "GridMap"]


def const_mul(x, c, first_level=None):
    """``x * c`` for a non-negative integer constant ``c``, as shifts and adds.

    Parameters
    ----------
    x : Value
        Unsigned operand.
    c : int
        Non-negative constant.
    first_level : callable, optional
        Applied to each sum of the adder tree's first level (for example to
        register it); the rest of the tree adds what it returns.

    Returns
    -------
    Value
    """
    if c < 0:
        raise ValueError(f"c = {c} must be non-negative")
    terms = [x << i for i in range(c.bit_length()) if (c >> i) & 1]
    if not terms:
        return C(0, 1)
    # balanced adder tree: depth ceil(log2(terms)) instead of terms - 1
    level = 0
    while len(terms) > 1 or (level == 0 and first_level is not None):
        terms = [terms[i] + terms[i + 1] if i + 1 < len(terms) else terms[i]
                 for i in range(0, len(terms), 2)]
        if level == 0 and first_level is not None:
            terms = [first_level(j, t) for j, t in enumerate(terms)]
        level += 1
    return terms[0]


def divisibility_reciprocal(divisor, limit):
    """``(mult, shift)`` giving quotient and divisibility from one multiply.

    For every ``0 <= x < limit``: ``(x * mult) >> shift == x // divisor`` and
    ``(x * mult) mod 2**shift < mult`` exactly when ``divisor`` divides ``x``
    (the fractional part of ``x / divisor`` is then near zero). Checked
    exhaustively; the smallest such ``shift`` is returned.
    """
    if divisor < 1:
        raise ValueError(f"divisor = {divisor} must be at least 1")
    for shift in range(0, 64):
        mult = -(-(1 << shift) // divisor)
        mask = (1 << shift) - 1
        if all((x * mult) >> shift == x // divisor
               and (((x * mult) & mask) < mult) == (x % divisor == 0) for x in range(limit)):
            return mult, shift
    raise ValueError(f"no reciprocal for divisor {divisor} below 2**64")  # pragma: no cover


class GridMap(wiring.Component):
    """Classify a pixel column as grid / non-grid and give its grid index.

    Parameters
    ----------
    width : int
        Frame width ``W``.
    step : int
        Grid step ``s``.
    xw, kw : int
        Bits of ``x`` and of ``k``.

    Attributes
    ----------
    x : Signal(xw), in
    in_range : Signal(1), out
        ``x < W``.
    is_grid : Signal(1), out
        ``x`` is a grid pixel (``x % s == 0`` or ``x == W-1``) and ``x < W``.
    k : Signal(kw), out
        Index of ``x`` in the grid (valid when ``is_grid``).

    With ``stages=1`` the outputs belong to the ``x`` of the cycle before (the
    first level of the multiply's adder tree is registered).
    """

    def __init__(self, width, step, xw, kw, stages=0):
        if stages not in (0, 1):
            raise ValueError(f"stages = {stages!r} is not allowed; allowed 0 or 1")
        self._w, self._s = width, step
        self._mult, self._shift = divisibility_reciprocal(step, width)
        self._grid = grid_points(width, step)
        self.stages = stages
        super().__init__({"x": In(xw), "in_range": Out(1), "is_grid": Out(1), "k": Out(kw)})

    def elaborate(self, platform):
        m = Module()
        w, s = self._w, self._s
        x = self.x
        if self.stages:
            # the first level of the multiply's adder tree is registered with x, so
            # the input feeds one adder before its register
            x_r = Signal.like(self.x, name="x_r")
            m.d.sync += x_r.eq(self.x)
        else:
            x_r = self.x
        q = Signal(range(w + 1))
        rem_zero = Signal()
        if s == 1:
            m.d.comb += [q.eq(x_r), rem_zero.eq(1)]
        else:
            # one constant multiply gives both the quotient and the divisibility
            def register(j, v):
                r = Signal(len(v), name=f"pp{j}")
                m.d.sync += r.eq(v)
                return r
            product = const_mul(x, self._mult, register if self.stages else None)
            prod = Signal(len(self.x) + self._mult.bit_length())
            m.d.comb += prod.eq(product)
            m.d.comb += [q.eq(prod >> self._shift),
                         rem_zero.eq(prod[:self._shift] < self._mult)]
        last = x_r == (w - 1)
        m.d.comb += [
            self.in_range.eq(x_r < w),
            self.is_grid.eq(self.in_range & (rem_zero | last)),
            self.k.eq(Mux(last, len(self._grid) - 1, q)),
        ]
        return m
