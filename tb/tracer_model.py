"""The tracer model: answers ray requests on ``m_ray_*`` with colours on ``s_pix_*``.

Requests are taken by a cocotbext-axi :class:`~cocotbext.axi.AxiStreamSink`
(whose ``tready`` pattern sets the tracer's rate: 1, 1/2 or 1/8 rays per
clock, or random), and colours are returned by a cocotbext-axi
:class:`~cocotbext.axi.AxiStreamSource` (whose pause pattern inserts idle
cycles on the unit's input). Between the two a coroutine holds every request
for its latency (fixed, or random in ``0..max_latency`` cycles) and may
return colours out of order. The colours come from a frame traced in advance
(SPEC 5).

Latency is counted in clock edges: a request accepted at edge ``t`` is handed
to the source at edge ``t + latency``; the colour is on ``s_pix`` in the
cycle after that, so latency 0 is the fastest a registered tracer can answer.
"""

from __future__ import annotations

import heapq
import itertools
import random
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator

__all__ = [
    "RATES",
    "TracerTiming",
    "rate_pattern",
    "pause_pattern",
    "decode_coord",
    "encode_coord",
    "TracerModel",
]

RATES = {"1": Fraction(1), "1/2": Fraction(1, 2), "1/8": Fraction(1, 8)}
"""Tracer acceptance rates (rays per clock) the regression uses."""


@dataclass(frozen=True)
class TracerTiming:
    """How the tracer model answers.

    Parameters
    ----------
    latency : int or str
        Fixed latency in cycles (0..4096), or ``"random"`` for a uniformly
        random latency in ``0..max_latency`` per request.
    rate : str
        Rays accepted per clock: ``"1"``, ``"1/2"``, ``"1/8"`` or ``"random"``
        (each cycle ready with probability 1/2).
    reorder : bool
        Return colours due in the same cycle, and colours held back up to
        ``reorder_window`` cycles, in random order (fixed latency alone keeps
        request order).
    max_latency : int
        Upper bound of the random latency (default 256).
    reorder_window : int
        How many cycles a due colour may be held back to shuffle it (0..64).

    Raises
    ------
    ValueError
        A parameter is out of range.
    """

    latency: int | str = 0
    rate: str = "1"
    reorder: bool = False
    max_latency: int = 256
    reorder_window: int = 8

    def __post_init__(self):
        if self.latency != "random":
            if not isinstance(self.latency, int) or not 0 <= self.latency <= 4096:
                raise ValueError(f"latency = {self.latency!r} must be 'random' or an int in 0..4096")
        if self.rate not in RATES and self.rate != "random":
            raise ValueError(f"rate = {self.rate!r} is not one of {sorted(RATES)} or 'random'")
        if not isinstance(self.max_latency, int) or not 0 <= self.max_latency <= 4096:
            raise ValueError(f"max_latency = {self.max_latency!r} is out of range 0..4096")
        if not isinstance(self.reorder_window, int) or not 0 <= self.reorder_window <= 64:
            raise ValueError(f"reorder_window = {self.reorder_window!r} is out of range 0..64")

    @classmethod
    def from_dict(cls, d: dict | None) -> "TracerTiming":
        """Build from a JSON dictionary (missing keys take the defaults)."""
        return cls(**(d or {}))

    @property
    def rate_value(self) -> Fraction:
        """The mean rate in rays per clock."""
        return RATES.get(self.rate, Fraction(1, 2))

    def draw_latency(self, rng: random.Random) -> int:
        """The latency of one request."""
        if self.latency == "random":
            return rng.randint(0, self.max_latency)
        return int(self.latency)


def rate_pattern(rate: str, rng: random.Random) -> Iterator[int] | None:
    """A pause pattern for the ray sink (1 = not ready) giving ``rate`` rays per clock.

    Returns ``None`` (always ready) for rate 1.
    """
    if rate == "1":
        return None
    if rate == "1/2":
        return itertools.cycle([0, 1])
    if rate == "1/8":
        return itertools.cycle([0, 1, 1, 1, 1, 1, 1, 1])
    if rate == "random":
        return (rng.getrandbits(1) for _ in itertools.count())
    raise ValueError(f"rate = {rate!r} is not one of {sorted(RATES)} or 'random'")


def pause_pattern(kind: str, rng: random.Random) -> Iterator[int] | None:
    """An idle/back-pressure pattern as in verilog-axis: ``none``, ``cycle`` (1,1,1,0) or ``random``.

    In the cocotbext-axi convention a 1 pauses the stream for that cycle.
    """
    if kind == "none":
        return None
    if kind == "cycle":
        return itertools.cycle([1, 1, 1, 0])
    if kind == "random":
        return (int(rng.random() < 0.5) for _ in itertools.count())
    raise ValueError(f"pause pattern {kind!r} is not one of ('none', 'cycle', 'random')")


def decode_coord(value: int, xw: int, yw: int) -> tuple[int, int]:
    """``(x, y)`` from a packed ``{y, x}`` (x in the low ``xw`` bits, SPEC 4).

    Raises
    ------
    ValueError
        Bits above ``xw + yw`` are set (the padding must be zero).
    """
    if value >> (xw + yw):
        raise ValueError(f"coordinate word {value:#x} has bits set above XW+YW = {xw + yw}")
    return value & ((1 << xw) - 1), (value >> xw) & ((1 << yw) - 1)


def encode_coord(x: int, y: int, xw: int) -> int:
    """The packed ``{y, x}`` of a pixel."""
    return (y << xw) | x


class TracerModel:
    """Answers the unit's ray requests from a frame traced in advance.

    Parameters
    ----------
    dut : cocotb handle
        The unit (ports ``m_ray_*``, ``s_pix_*``, ``clk``, ``rst``).
    frame : numpy.ndarray
        (H, W) colours ``0xRRGGBB``.
    xw, yw : int
        Coordinate field widths (SPEC 4).
    timing : TracerTiming
        Latency, rate and reordering.
    idle : str
        Idle-cycle pattern on ``s_pix`` (``none``, ``cycle``, ``random``).
    rng : random.Random
        Source of randomness (seeded by the test).
    period_ns : float
        Clock period, to turn simulation time into cycles.

    Attributes
    ----------
    requests : list of (int, int, int)
        ``(cycle, x, y)`` of every accepted request since the last :meth:`clear`.
    errors : list of str
        Protocol errors seen (bad coordinates, padding bits set).
    """

    def __init__(self, dut, frame, xw: int, yw: int, timing: TracerTiming,
                 idle: str = "none", rng: random.Random | None = None, period_ns: float = 10.0):
        from cocotbext.axi import AxiStreamBus, AxiStreamMonitor, AxiStreamSink, AxiStreamSource

        self.dut = dut
        self.frame = frame
        self.height, self.width = frame.shape
        self.xw, self.yw = xw, yw
        self.timing = timing
        self.rng = rng or random.Random(1)
        self.period_ns = period_ns
        self.ray_sink = AxiStreamSink(AxiStreamBus.from_prefix(dut, "m_ray"), dut.clk, dut.rst,
                                      byte_lanes=1)
        self.pix_source = AxiStreamSource(AxiStreamBus.from_prefix(dut, "s_pix"), dut.clk, dut.rst,
                                          byte_lanes=1)
        self.pix_monitor = AxiStreamMonitor(AxiStreamBus.from_prefix(dut, "s_pix"), dut.clk, dut.rst,
                                            byte_lanes=1)
        self.ray_sink.set_pause_generator(rate_pattern(timing.rate, self.rng))
        self.pix_source.set_pause_generator(pause_pattern(idle, self.rng))
        self.requests: list[tuple[int, int, int]] = []
        self.errors: list[str] = []
        self.cycle = 0
        self._pending: list[tuple[int, int, int, int]] = []  # (due, seq, x, y)
        self._seq = 0
        self._task = None

    def set_frame(self, frame) -> None:
        """Answer later requests from another frame of the same size."""
        if frame.shape != (self.height, self.width):
            raise ValueError(f"frame shape {frame.shape} differs from {(self.height, self.width)}")
        self.frame = frame

    def set_timing(self, timing: TracerTiming, idle: str | None = None) -> None:
        """Change the latency, rate and (optionally) the idle pattern."""
        self.timing = timing
        self.ray_sink.set_pause_generator(rate_pattern(timing.rate, self.rng))
        if idle is not None:
            self.pix_source.set_pause_generator(pause_pattern(idle, self.rng))

    def start(self) -> None:
        """Start the answering coroutine."""
        import cocotb
        if self._task is None:
            self._task = cocotb.start_soon(self._run())

    def clear(self) -> None:
        """Forget requests and drop every colour not yet returned (used at reset)."""
        self.requests = []
        self._pending = []
        self.pix_source.clear()
        while not self.ray_sink.empty():
            self.ray_sink.recv_nowait()
        while not self.pix_monitor.empty():
            self.pix_monitor.recv_nowait()

    @property
    def outstanding(self) -> int:
        """Colours requested but not yet handed to the source."""
        return len(self._pending)

    def returned(self) -> list[tuple[int, int, int]]:
        """``(x, y, colour)`` of every colour the unit accepted on ``s_pix`` so far (drains the monitor)."""
        out = []
        while not self.pix_monitor.empty():
            beat = self.pix_monitor.recv_nowait(compact=False)
            for data, user in zip(beat.tdata, beat.tuser):
                x, y = decode_coord(int(user), self.xw, self.yw)
                out.append((x, y, int(data)))
        return out

    async def _run(self):
        from cocotb.triggers import RisingEdge
        from cocotb.simtime import convert, get_sim_time
        from cocotbext.axi import AxiStreamFrame

        clk = RisingEdge(self.dut.clk)
        period = self.period_ns
        while True:
            await clk
            self.cycle = int(round(get_sim_time("ns") / period))
            while not self.ray_sink.empty():
                beat = self.ray_sink.recv_nowait(compact=False)
                start = convert(beat.sim_time_start or 0, "step", to="ns")
                accepted = int(round(start / period))
                for word in beat.tdata:
                    try:
                        x, y = decode_coord(int(word), self.xw, self.yw)
                    except ValueError as exc:
                        self.errors.append(f"cycle {accepted}: {exc}")
                        continue
                    if not (0 <= x < self.width and 0 <= y < self.height):
                        self.errors.append(f"cycle {accepted}: request for pixel ({x}, {y}) "
                                           f"outside the {self.width}x{self.height} frame")
                        continue
                    self.requests.append((accepted, x, y))
                    due = accepted + self.timing.draw_latency(self.rng)
                    if self.timing.reorder:
                        due += self.rng.randint(0, self.timing.reorder_window)
                    heapq.heappush(self._pending, (due, self._seq, x, y))
                    self._seq += 1
            if not self._pending or self._pending[0][0] > self.cycle:
                continue
            ready = []
            while self._pending and self._pending[0][0] <= self.cycle:
                ready.append(heapq.heappop(self._pending))
            if self.timing.reorder:
                self.rng.shuffle(ready)
            for _, _, x, y in ready:
                colour = int(self.frame[y, x])
                self.pix_source.send_nowait(
                    AxiStreamFrame([colour], tuser=encode_coord(x, y, self.xw)))
