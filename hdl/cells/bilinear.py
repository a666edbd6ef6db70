"""The fill colour of a pixel inside an OK cell, from its four corners.

Exact to ``golden.refine2d.cell_fill``, per channel, for a cell of ``nx x ny``
pixels and the pixel at ``(i, j)`` from its corner ``A``:

- ``linear``: ``(a*(nx-i)*(ny-j) + b*i*(ny-j) + c*(nx-i)*j + d*i*j + nx*ny//2) // (nx*ny)``,
  with the four weights, ``nx*ny//2`` and the reciprocal of ``nx*ny`` given (one
  multiply per weight and channel and one by the reciprocal,
  :meth:`hdl.cells.geometry.CellGeometry.area_reciprocals`);
- ``average``: ``(a + b + c + d) >> 2``.

With ``latency=3`` (``linear``) the products are summed in pairs, ``a*wa + b*wb`` and
``c*wc + d*wd``, into registers (a multiplier and one adder: on the ECP5 a MULT18X18D's
3.9 ns and a carry chain), then ``num`` (the pairs and ``half``) is registered, then its
product with the reciprocal; the registers advance while ``en`` is high, so ``out``
belongs to the inputs presented three enabled cycles before. ``average`` registers its
result three times in the same way. ``latency=0``: combinational.
"""

from amaranth import Module, Signal, Cat
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from ..params import FILLS

__all__ = ["Bilinear"]


class Bilinear(wiring.Component):
    """2D fill of one pixel.

    Parameters
    ----------
    fill : str
        ``"average"`` or ``"linear"``.
    weight_width, recip_width, shift : int
        Bits of a weight (holds ``nx * ny``) and of the reciprocal, and its shift
        (``linear`` only).
    latency : int
        0 or 3 (see the module docstring).

    Attributes
    ----------
    a, b, c, d : Signal(24), in
        Corners at ``(x0, y0)``, ``(x1, y0)``, ``(x0, y1)``, ``(x1, y1)``.
    wa, wb, wc, wd, half, recip : in
        ``linear`` only: the weights, ``nx*ny // 2`` and the reciprocal of ``nx*ny``.
    en : Signal(1), in
        Advance the pipeline (``latency=3`` only).
    out : Signal(24), out
    """

    def __init__(self, fill, weight_width=1, recip_width=1, shift=0, latency=0):
        if fill not in FILLS:
            raise ValueError(f"fill = {fill!r} is not allowed; allowed: {', '.join(FILLS)}")
        if latency not in (0, 3):
            raise ValueError(f"latency = {latency!r} is not allowed; allowed 0 or 3")
        self._fill, self._shift, self.latency = fill, shift, latency
        sig = {"a": In(24), "b": In(24), "c": In(24), "d": In(24), "out": Out(24)}
        if latency:
            sig["en"] = In(1)
        if fill == "linear":
            sig.update({n: In(weight_width) for n in ("wa", "wb", "wc", "wd", "half")})
            sig["recip"] = In(recip_width)
        super().__init__(sig)

    def _stage(self, m, value, name):
        """``value`` itself (latency 0) or a register of it advancing with ``en``."""
        if not self.latency:
            return value
        reg = Signal(len(value), name=name)
        with m.If(self.en):
            m.d.sync += reg.eq(value)
        return reg

    def elaborate(self, platform):
        m = Module()
        chans = []
        if self._fill == "linear":
            half = self._stage(m, self.half, "half_r")
            recip = self._stage(m, self._stage(m, self.recip, "recip_r1"), "recip_r2")
        for k in range(3):
            a, b, c, d = (v[8 * k:8 * k + 8] for v in (self.a, self.b, self.c, self.d))
            q = Signal(8, name=f"q{k}")
            if self._fill == "average":
                m.d.comb += q.eq((a + b + c + d) >> 2)
                q = self._stage(m, self._stage(m, q, f"q{k}_r1"), f"q{k}_r2")
            else:
                pw = 8 + len(self.wa) + 1
                top, bottom = Signal(pw, name=f"top{k}"), Signal(pw, name=f"bottom{k}")
                m.d.comb += [top.eq(a * self.wa + b * self.wb),
                             bottom.eq(c * self.wc + d * self.wd)]
                top, bottom = self._stage(m, top, f"top{k}_r"), self._stage(m, bottom, f"bottom{k}_r")
                num = Signal(8 + len(self.wa) + 2, name=f"num{k}")
                m.d.comb += num.eq(top + bottom + half)
                num = self._stage(m, num, f"num{k}_r")
                m.d.comb += q.eq((num * recip) >> self._shift)
            chans.append(self._stage(m, q, f"q{k}_r"))
        m.d.comb += self.out.eq(Cat(*chans))
        return m
