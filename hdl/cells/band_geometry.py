"""Band-buffer addressing shared by the ``refine2d`` components.

Row ``y`` of the band being processed sits in physical row ``y mod R`` of the band
buffer (``R = s_y + 1`` rows, or ``H`` when smaller): a band spans at most ``R``
consecutive rows, so its rows are distinct, and the band after it reuses only the
rows already written out, except the row the two share. A pixel's address is
``{prow, x}`` (``x`` in the low ``XW`` bits).
"""

from amaranth import Cat, Mux, Signal

from ..params import bits_for

__all__ = ["BandGeometry"]


class BandGeometry:
    """Widths and address arithmetic of the band buffer.

    Parameters
    ----------
    params : UnitParams
        The unit (``step_y > 0``).
    rows : int
        Physical rows ``R``.
    """

    def __init__(self, params, rows):
        self.p, self.rows = params, rows
        self.xw = params.xw
        self.dyw = bits_for(params.step_y)          # a row within the band, 0..s_y
        self.prw = bits_for(rows - 1)               # a physical row, 0..R-1

    @property
    def depth(self):
        """Words of a band-buffer memory."""
        return self.rows << self.xw

    def prow(self, m, ptop, dy, name="prow"):
        """Physical row of band row ``dy`` (``ptop`` the band top's), ``(ptop + dy) mod R``."""
        r = Signal(self.prw, name=name)
        s = Signal(self.prw + 1, name=name + "_sum")
        m.d.comb += [s.eq(ptop + dy), r.eq(Mux(s >= self.rows, s - self.rows, s))]
        return r

    def addr(self, x, prow):
        """Address ``{prow, x}``."""
        return Cat(x[:self.xw], prow)
