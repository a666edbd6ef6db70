"""Colour comparator: two RGB888 colours -> InterpolOK (Fig. 3's CMP block).

``ok`` is high when every channel of ``a`` and ``b`` differs by strictly less
than ``eps`` (CONTRACT section 3). The tolerance is either fixed at generation
(no ``eps`` port; a constant compare) or a 9-bit ``eps`` input.

With ``id_bits = m > 0`` (the geometry-aware test, ``docs/METHODS.md`` section 4)
the inputs are pixels of ``24 + m`` bits, the ID bits above the colour, and
``ok`` also needs the ``m`` ID bits equal: an ``m``-bit equality beside the
channel compares, ANDed into their result. With ``m = 0`` there is none.
"""

from amaranth import Module, Signal, Cat, C
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from contract import check_int
from contract.limits import MAX_ID_BITS

__all__ = ["ColourCompare"]


class ColourCompare(wiring.Component):
    """Combinational RGB888 tolerance test.

    Parameters
    ----------
    eps : int or None
        Fixed tolerance 0..256, or ``None`` for an ``eps`` input port.
    id_bits : int
        ID bits above each colour, 0..16 (0: a colour compare only).

    Attributes
    ----------
    a, b : Signal(24 + id_bits), in
        Colours packed ``0xRRGGBB``, the ID bits in bits 24 and up.
    eps : Signal(9), in
        Tolerance (only when ``eps`` is ``None``).
    ok : Signal(1), out
        InterpolOK: ``|a_k - b_k| < eps`` for every channel ``k`` (and, with
        ``id_bits``, equal ID bits).
    """

    def __init__(self, eps=None, id_bits=0):
        if eps is not None:
            if isinstance(eps, bool) or not isinstance(eps, int):
                raise TypeError(f"eps must be an int 0..256 or None, not {eps!r}")
            if not 0 <= eps <= 256:
                raise ValueError(f"eps = {eps} is out of range; allowed 0..256")
        check_int("id_bits", id_bits, 0, MAX_ID_BITS)
        self._eps = eps
        self._id_bits = id_bits
        sig = {"a": In(24 + id_bits), "b": In(24 + id_bits), "ok": Out(1)}
        if eps is None:
            sig["eps"] = In(9)
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        oks = []
        for k in range(3):
            ca = self.a[8 * k:8 * k + 8]
            cb = self.b[8 * k:8 * k + 8]
            okk = Signal(name=f"ok{k}")
            if self._eps == 0:
                m.d.comb += okk.eq(0)
            elif self._eps is not None and self._eps >= 256:
                m.d.comb += okk.eq(1)
            else:
                # |a - b| < eps as a < b + eps and b < a + eps: two adds and two
                # compares side by side, with no select between them
                e = self.eps if self._eps is None else C(self._eps, 9)
                m.d.comb += okk.eq((ca < cb + e) & (cb < ca + e))
            oks.append(okk)
        if self._id_bits:
            same_id = Signal(name="same_id")
            m.d.comb += same_id.eq(self.a[24:] == self.b[24:])
            oks.append(same_id)
        m.d.comb += self.ok.eq(Cat(*oks).all())
        return m
