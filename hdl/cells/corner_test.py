"""The corner test of a cell: four pixels in, one after another -> OK.

A cell is OK when the six pairs of its four corners all pass the paper's test
(CONTRACT section 3: every channel differs by less than ``eps``), which is the same
as: for every channel the largest minus the smallest of the four is below ``eps``
(``golden.refine2d``). With ``id_bits = m`` the corners' ``m`` ID bits must also be
equal. The component keeps a running minimum and maximum per channel and the first
corner's ID bits.
"""

from amaranth import Module, Signal, Cat, C, Mux
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["CornerTest"]


class CornerTest(wiring.Component):
    """Running corner test.

    Parameters
    ----------
    eps : int or None
        Fixed tolerance 0..256, or ``None`` for the ``eps`` input.
    id_bits : int
        ID bits above each colour.

    Attributes
    ----------
    pix : Signal(24 + id_bits), in
        A corner (``0xRRGGBB``, the ID bits above).
    en : Signal(1), in
        Take ``pix`` this cycle.
    first : Signal(1), in
        ``pix`` is the cell's first corner (restarts the test).
    eps : Signal(9), in
        Tolerance (only when ``eps`` is ``None``).
    ok : Signal(1), out
        The corners taken since the last ``first`` (that one included) pass.
    """

    def __init__(self, eps=None, id_bits=0):
        self._eps, self._id_bits = eps, id_bits
        sig = {"pix": In(24 + id_bits), "en": In(1), "first": In(1), "ok": Out(1)}
        if eps is None:
            sig["eps"] = In(9)
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        oks = []
        for k in range(3):
            ch = self.pix[8 * k:8 * k + 8]
            lo, hi = Signal(8, name=f"lo{k}"), Signal(8, name=f"hi{k}")
            with m.If(self.en):
                m.d.sync += [lo.eq(Mux(self.first | (ch < lo), ch, lo)),
                             hi.eq(Mux(self.first | (ch > hi), ch, hi))]
            if self._eps == 0:
                oks.append(C(0, 1))
            elif self._eps is not None and self._eps >= 256:
                oks.append(C(1, 1))
            else:
                e = self.eps if self._eps is None else C(self._eps, 9)
                spread = Signal(8, name=f"spread{k}")
                m.d.comb += spread.eq(hi - lo)
                oks.append(spread < e)
        if self._id_bits:
            id0, same = Signal(self._id_bits), Signal()
            ids = self.pix[24:]
            with m.If(self.en):
                m.d.sync += [id0.eq(Mux(self.first, ids, id0)),
                             same.eq(self.first | (same & (ids == id0)))]
            oks.append(same)
        m.d.comb += self.ok.eq(Cat(*oks).all())
        return m
