"""Interpolation datapath: end colours, segment length and position -> fill colour.

Exact to SPEC section 3, per channel:

- ``average``: ``(a + b) >> 1``;
- ``linear``: ``(a*(n-i) + b*i + n//2) // n``.

``linear`` is computed as ``lo + (d * j + n//2) // n`` with ``lo = min(a, b)``,
``d = |a - b|`` and ``j = i`` when ``b >= a`` else ``n - i`` (the formula is
symmetric under swapping the ends and ``i -> n - i``); the division by the
variable ``n`` is a multiply by a reciprocal from a small constant table,
checked exhaustively at elaboration for every ``n`` in 2..max_n and every
reachable numerator. ``average`` has no multiplier and no ``n``/``i`` ports.
"""

from amaranth import Module, Signal, Mux, Cat, Array, C
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from .params import FILLS, bits_for

__all__ = ["InterpDatapath", "linear_reciprocals"]


def linear_reciprocals(max_n):
    """Reciprocal table ``R[n]`` and shift ``K`` so that ``(t * R[n]) >> K == t // n``.

    Exact for every ``1 <= n <= max_n`` and every ``0 <= t <= 255*(n-1) + n//2``
    (the numerators the datapath forms); verified here exhaustively.

    Returns
    -------
    tuple
        ``(table, K)`` with ``table[0] = 0``.
    """
    import numpy as np
    for k in range(8, 40):
        table = [0]
        good = True
        for n in range(1, max_n + 1):
            r = -(-(1 << k) // n)
            t = np.arange(255 * (n - 1) + n // 2 + 1, dtype=np.int64)
            if not np.array_equal((t * r) >> k, t // n):
                good = False
                break
            table.append(r)
        if good:
            return table, k
    raise ValueError(f"no reciprocal table for max_n = {max_n}")  # pragma: no cover


class InterpDatapath(wiring.Component):
    """Combinational fill colour of one interior pixel.

    Parameters
    ----------
    fill : str
        ``"average"`` or ``"linear"``.
    max_n : int
        Largest segment length (the step ``s``), 1..64.

    Attributes
    ----------
    a, b : Signal(24), in
        End colours of the segment (``a`` at ``x0``, ``b`` at ``x1``).
    n, i : Signal(range(max_n + 1)), in
        Segment length ``x1 - x0`` and position ``x - x0`` (``linear`` only).
    c : Signal(24), out
        Fill colour.
    """

    def __init__(self, fill, max_n):
        if fill not in FILLS:
            raise ValueError(f"fill = {fill!r} is not allowed; allowed: {', '.join(FILLS)}")
        if isinstance(max_n, bool) or not isinstance(max_n, int) or not 1 <= max_n <= 64:
            raise ValueError(f"max_n = {max_n!r} is out of range; allowed 1..64")
        self._fill = fill
        self._max_n = max_n
        sig = {"a": In(24), "b": In(24), "c": Out(24)}
        if fill == "linear":
            sig["n"] = In(bits_for(max_n))
            sig["i"] = In(bits_for(max_n))
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        chans = []
        if self._fill == "average":
            for k in range(3):
                ca = self.a[8 * k:8 * k + 8]
                cb = self.b[8 * k:8 * k + 8]
                chans.append((ca + cb)[1:9])
            m.d.comb += self.c.eq(Cat(*chans))
            return m
        table, shift = linear_reciprocals(self._max_n)
        rw = max(r.bit_length() for r in table)
        table = table + [0] * ((1 << len(self.n)) - len(table))   # cover every n code
        recip = Signal(rw)
        m.d.comb += recip.eq(Array(C(r, rw) for r in table)[self.n])
        half = self.n >> 1
        for k in range(3):
            ca = self.a[8 * k:8 * k + 8]
            cb = self.b[8 * k:8 * k + 8]
            up = cb >= ca
            lo = Signal(8, name=f"lo{k}")
            d = Signal(8, name=f"d{k}")
            j = Signal(len(self.n), name=f"j{k}")
            t = Signal(8 + len(self.n) + 1, name=f"t{k}")
            q = Signal(8, name=f"q{k}")
            m.d.comb += [
                lo.eq(Mux(up, ca, cb)),
                d.eq(Mux(up, cb - ca, ca - cb)),
                j.eq(Mux(up, self.i, self.n - self.i)),
                t.eq(d * j + half),
                q.eq((t * recip) >> shift),
            ]
            chans.append((lo + q)[:8])
        m.d.comb += self.c.eq(Cat(*chans))
        return m
