"""Testbench pieces shared by the tests of the parts of :mod:`hdl.cells` on their own.

:class:`SyncMemory` models a block RAM the way the band control instantiates its
memories (``amaranth.lib.memory.Memory`` read ports without transparency): the data
of the address presented in a cycle is visible in the next cycle (and stays while the
read enable is low), and a write lands at the clock edge (a read of the address written
in the same cycle sees the old word). With ``stages=2`` it models the band buffer
(:class:`hdl.cells.band_buffer.BandBuffer`): the data two enabled cycles later.
"""

from amaranth.sim import Simulator

from hdl.cells.band_geometry import BandGeometry
from hdl.cells.geometry import CellGeometry
from hdl.params import UnitParams

__all__ = ["SyncMemory", "build", "phys_addr", "run_bench", "StableCheck"]


class SyncMemory:
    """A synchronous-read memory of the testbench.

    Parameters
    ----------
    words : list of int
        Initial contents (copied).
    junk : int or None
        What a read of an address past the end returns (the contents of a block RAM
        there are undefined); ``None``: such a read fails the test.
    stages : int
        Enabled cycles from an address to its data (1: a block RAM).
    """

    def __init__(self, words, junk=None, stages=1):
        self.words, self.junk = list(words), junk
        self._pipe = [0] * stages       # the read data of each stage, the last visible

    @property
    def out(self):
        """The read data visible in this cycle."""
        return self._pipe[-1]

    def edge(self, addr, writes=(), en=True):
        """Clock edge: latch the word at ``addr`` (before the writes) when ``en`` (the
        read port's enable; without it the data stays), then write.

        ``writes`` is a list of ``(addr, data)``.
        """
        if not en:
            pass
        elif addr >= len(self.words):
            assert self.junk is not None, f"read of address {addr} past the end"
            self._pipe = [self.junk] + self._pipe[:-1]
        else:
            self._pipe = [self.words[addr]] + self._pipe[:-1]
        for a, d in writes:
            self.words[a] = d


def build(width, height, step, step_y, **kw):
    """``(params, cells, geo)`` of a unit, as :class:`hdl.cells.band_control.BandControl`
    builds them."""
    p = UnitParams(width, height, step, step_y=step_y, **kw)
    cells = CellGeometry(p.width, p.height, p.step, p.step_y)
    return p, cells, BandGeometry(p, cells.rows)


def phys_addr(geo, x, dy, ptop):
    """Band-buffer address of band row ``dy``, column ``x``: ``{(ptop + dy) mod R, x}``
    (``hdl.cells.band_geometry``)."""
    return (((ptop + dy) % geo.rows) << geo.xw) | x


def run_bench(dut, bench):
    sim = Simulator(dut)
    sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()


class StableCheck:
    """The AXI4-Stream rule on a stream: once ``valid`` is high and ``ready`` low, the
    next cycle still has ``valid`` high and the same payload."""

    def __init__(self, name):
        self.name, self.held = name, None

    def cycle(self, n, valid, ready, payload):
        if self.held is not None:
            assert valid, f"{self.name}: valid dropped before ready (cycle {n})"
            assert payload == self.held, f"{self.name}: payload changed while held (cycle {n})"
        self.held = payload if valid and not ready else None
