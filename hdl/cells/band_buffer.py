"""The band buffer of ``refine2d``: the band's pixels, in banks with registered outputs.

One memory of ``R x 2**XW`` words is more block RAMs deep than one (at ``W = 1024``,
``N = 8``: 9,216 words), and the synthesis tools join their outputs with a multiplexer
in the cycle of the block RAM's clock-to-out (5.83 ns of the 11.1 ns cycle on the ECP5),
which was the critical path (11.63 ns at ``N = 8``, 10.95 at ``N = 4``). So the rows
are split into banks of at most 2,048 words (``2048 >> XW`` rows, at least one: a
2,048 x 24 bank is three 2,048 x 9 block RAMs side by side, no multiplexer inside), every
bank's read data is registered, and the bank of the read is selected from those
registers in the next cycle.

The read port is a pipeline of two stages that advance while ``r_en`` is high: the
block RAM's output and the bank registers. ``r_data`` is the word at the address
presented two enabled cycles before (it stays while ``r_en`` is low); a write lands at
the clock edge, and a read of the word written in the same cycle sees the old word
(as ``amaranth.lib.memory.Memory`` without transparency).
"""

from amaranth import Array, Module, Signal, unsigned
from amaranth.lib import wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from ..params import bits_for

__all__ = ["BandBuffer"]

#: Most words in one bank (a bank of 2,048 x 24 bits is three 2,048 x 9 block RAMs on the
#: ECP5 and on the Virtex-II: no multiplexer between block RAMs inside a bank).
BANK_WORDS = 2048


class BandBuffer(wiring.Component):
    """Band buffer (see the module docstring).

    Parameters
    ----------
    geo : BandGeometry

    Attributes
    ----------
    w_en, w_addr, w_data : in
        Write port (``{prow, x}`` addresses).
    r_addr, r_en : in; r_data : out
        Read port: ``r_data`` is the word at the address presented two cycles with
        ``r_en`` high before (``r_en`` is high unless driven low).
    """

    def __init__(self, geo):
        self.geo = geo
        aw = bits_for(geo.depth - 1)
        width = geo.p.pixel_width
        super().__init__({
            "w_en": In(1), "w_addr": In(aw), "w_data": In(width),
            "r_addr": In(aw), "r_en": In(1, init=1), "r_data": Out(width),
        })

    @property
    def bank_rows(self):
        """Physical rows per bank (a power of two)."""
        return max(1, BANK_WORDS >> self.geo.xw)

    @property
    def banks(self):
        """Number of banks."""
        return -(-self.geo.rows // self.bank_rows)

    def elaborate(self, platform):
        m = Module()
        geo, xw = self.geo, self.geo.xw
        rows, per = geo.rows, self.bank_rows
        lw = bits_for(per - 1) if per > 1 else 0      # row-within-bank bits

        def split(addr):
            """``(bank, address within the bank)`` of a band address ``{prow, x}``."""
            prow = addr[xw:]
            return prow[lw:], addr[:xw + lw]

        w_bank, w_low = split(self.w_addr)
        r_bank, r_low = split(self.r_addr)
        outs = []
        for b in range(self.banks):
            depth = min(per, rows - b * per) << xw
            mem = Memory(shape=unsigned(len(self.w_data)), depth=depth, init=[])
            m.submodules[f"bank{b}"] = mem
            wp, rp = mem.write_port(), mem.read_port()
            out = Signal.like(self.r_data, name=f"bank{b}_data")
            m.d.comb += [wp.en.eq(self.w_en & (w_bank == b)), wp.addr.eq(w_low),
                         wp.data.eq(self.w_data), rp.addr.eq(r_low), rp.en.eq(self.r_en)]
            with m.If(self.r_en):
                m.d.sync += out.eq(rp.data)
            outs.append(out)
        # the bank of the read in the block RAM's stage, then in the registers' stage
        sel1 = Signal(range(max(2, self.banks)), name="bank_sel1")
        sel2 = Signal.like(sel1, name="bank_sel2")
        with m.If(self.r_en):
            m.d.sync += [sel1.eq(r_bank), sel2.eq(sel1)]
        # every code of the select covered (Verilator: no CASEINCOMPLETE)
        pad = (1 << len(sel2)) - len(outs)
        m.d.comb += self.r_data.eq(Array(outs + [outs[-1]] * pad)[sel2])
        return m
