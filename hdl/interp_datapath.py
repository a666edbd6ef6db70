"""Interpolation datapath: end colours, segment length and position -> fill colour.

Exact to CONTRACT section 3, per channel:

- ``average``: ``(a + b) >> 1``;
- ``linear``: ``(a*(n-i) + b*i + n//2) // n``.

``linear`` is computed as ``lo + (d * j + n//2) // n`` with ``lo = min(a, b)``,
``d = |a - b|`` and ``j = i`` when ``b >= a`` else ``n - i`` (the formula is
symmetric under swapping the ends and ``i -> n - i``); the division by the
variable ``n`` is a multiply by a reciprocal from a small constant table,
checked exhaustively at elaboration for every ``n`` in 2..max_n and every
reachable numerator. ``average`` has no multiplier and no ``n``/``i`` ports.

With ``latency=2`` the datapath is pipelined for the clock: the ends' order,
``lo``, ``d`` and ``j`` are registered, then ``t = d*j + n//2`` (one multiply),
and the output ``c`` is the combinational second multiply and add on those
registers; every register advances only while ``en`` is high, so ``c``
belongs to the inputs presented two enabled cycles before.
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
    latency : int
        0: combinational; 2: two register stages (see the module docstring).

    Attributes
    ----------
    a, b : Signal(24), in
        End colours of the segment (``a`` at ``x0``, ``b`` at ``x1``).
    n, i : Signal(range(max_n + 1)), in
        Segment length ``x1 - x0`` and position ``x - x0`` (``linear`` only).
    en : Signal(1), in
        Advance the pipeline (``latency=2`` only).
    c : Signal(24), out
        Fill colour.
    """

    def __init__(self, fill, max_n, latency=0):
        if fill not in FILLS:
            raise ValueError(f"fill = {fill!r} is not allowed; allowed: {', '.join(FILLS)}")
        if isinstance(max_n, bool) or not isinstance(max_n, int) or not 1 <= max_n <= 64:
            raise ValueError(f"max_n = {max_n!r} is out of range; allowed 1..64")
        if latency not in (0, 2):
            raise ValueError(f"latency = {latency!r} is not allowed; allowed 0 or 2")
        self._fill = fill
        self._max_n = max_n
        self.latency = latency
        sig = {"a": In(24), "b": In(24), "c": Out(24)}
        if latency:
            sig["en"] = In(1)
        if fill == "linear":
            sig["n"] = In(bits_for(max_n))
            sig["i"] = In(bits_for(max_n))
        super().__init__(sig)

    def _stage(self, m, value, name):
        """``value`` itself (latency 0) or a register of it advancing with ``en``."""
        if not self.latency:
            return value
        reg = Signal.like(value, name=name) if isinstance(value, Signal) else Signal(len(value), name=name)
        with m.If(self.en):
            m.d.sync += reg.eq(value)
        return reg

    def elaborate(self, platform):
        m = Module()
        chans = []
        if self._fill == "average":
            a = self._stage(m, self.a, "a_r")
            b = self._stage(m, self.b, "b_r")
            for k in range(3):
                ca = a[8 * k:8 * k + 8]
                cb = b[8 * k:8 * k + 8]
                chans.append((ca + cb)[1:9])
            c = Signal(24)
            m.d.comb += c.eq(Cat(*chans))
            m.d.comb += self.c.eq(self._stage(m, c, "c_r"))
            return m
        table, shift = linear_reciprocals(self._max_n)
        rw = max(r.bit_length() for r in table)
        table = table + [0] * ((1 << len(self.n)) - len(table))   # cover every n code
        recip = Signal(rw)
        m.d.comb += recip.eq(Array(C(r, rw) for r in table)[self.n])
        half = Signal(len(self.n))
        m.d.comb += half.eq(self.n >> 1)
        # stage 1 registers: n's reciprocal and half; stage 2: the same, one later
        recip1, half1 = self._stage(m, recip, "recip1"), self._stage(m, half, "half1")
        recip2 = self._stage(m, recip1, "recip2")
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
            ]
            lo1, d1, j1 = (self._stage(m, v, f"{v.name}_r1") for v in (lo, d, j))
            m.d.comb += t.eq(d1 * j1 + half1)
            t2, lo2 = self._stage(m, t, f"t{k}_r2"), self._stage(m, lo1, f"lo{k}_r2")
            m.d.comb += q.eq((t2 * recip2) >> shift)
            chans.append((lo2 + q)[:8])
        m.d.comb += self.c.eq(Cat(*chans))
        return m
