"""The tracer model: answers ray requests on ``m_ray_*`` with colours on ``s_pix_*``.

Requests are taken by a cocotbext-axi :class:`~cocotbext.axi.AxiStreamSink`
(whose ``tready`` pattern sets the tracer's rate: 1, 1/2 or 1/8 rays per
clock, or random), and colours are returned by a cocotbext-axi
:class:`~cocotbext.axi.AxiStreamSource` (whose pause pattern inserts idle
cycles on the unit's input). Between the two a coroutine holds every request
for its latency (fixed, or random in ``0..max_latency`` cycles) and may
return colours out of order. The colours come from a frame traced in advance
(CONTRACT 5). For a unit with ``id_bits = m`` the frame holds pixel words
``colour | id << 24`` (:func:`tb.frames.pixel_words`): ``tdata`` gets the colour
and ``tuser`` the ``m`` low ID bits above the byte-padded ``{y, x}``
(:func:`encode_return_user`, docs/CONTRACT.md "Generation options"), sampled
with the colour on the same handshake. The timing itself (:class:`~sim.tracer_timing.TracerTiming`, the
queue of requests in flight, the rate and idle patterns) is
:mod:`sim.tracer_timing`, shared with the Amaranth harness; this module is its
cocotb adapter and re-exports those names.

For a unit with ``tid_bits`` (request IDs) the sink also samples ``m_ray_tid``
(cocotbext-axi's ``tid``) and the source echoes it on ``s_pix_tid`` with the
colour; the IDs are the unit's choice, so the model checks them as they come
(:meth:`TracerModel._check_tid`): a grid pixel's request carries the grid ID
``2**T - 1``, any other an entry number ``0..pending-1`` not in flight.

Latency is counted in clock edges: a request accepted at edge ``t`` is handed
to the source at edge ``t + latency``; the colour is on ``s_pix`` in the
cycle after that, so latency 0 is the fastest a registered tracer can answer.
"""

from __future__ import annotations

import random

from sim.tracer_timing import RATES, ReturnQueue, TracerTiming, pause_pattern, rate_pattern

__all__ = [
    "RATES",
    "TracerTiming",
    "rate_pattern",
    "pause_pattern",
    "decode_coord",
    "encode_coord",
    "encode_return_user",
    "decode_return_user",
    "TracerModel",
]


def decode_coord(value: int, xw: int, yw: int) -> tuple[int, int]:
    """``(x, y)`` from a packed ``{y, x}`` (x in the low ``xw`` bits, CONTRACT 4).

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


def encode_return_user(x: int, y: int, id_word: int, xw: int, id_bits: int, id_shift: int) -> int:
    """``s_pix_tuser`` of a return: ``{y, x}`` in the low bits, the ``id_bits`` low bits of
    the ID word from bit ``id_shift`` (the byte-padded coordinate width) up."""
    return encode_coord(x, y, xw) | ((id_word & ((1 << id_bits) - 1)) << id_shift)


def decode_return_user(value: int, xw: int, yw: int, id_shift: int) -> tuple[int, int, int]:
    """``(x, y, id bits)`` of an ``s_pix_tuser`` value (see :func:`encode_return_user`)."""
    x, y = decode_coord(value & ((1 << id_shift) - 1), xw, yw)
    return x, y, value >> id_shift


class TracerModel:
    """Answers the unit's ray requests from a frame traced in advance.

    Parameters
    ----------
    dut : cocotb handle
        The unit (ports ``m_ray_*``, ``s_pix_*``, ``clk``, ``rst``).
    frame : numpy.ndarray
        (H, W) colours ``0xRRGGBB``.
    xw, yw : int
        Coordinate field widths (CONTRACT 4).
    timing : TracerTiming
        Latency, rate and reordering.
    idle : str
        Idle-cycle pattern on ``s_pix`` (``none``, ``cycle``, ``random``).
    rng : random.Random
        Source of randomness (seeded by the test).
    period_ns : float
        Clock period, to turn simulation time into cycles.
    id_bits : int
        ID bits of the unit's ``s_pix_tuser`` (0: none; the frame holds colours).
    id_shift : int
        Bit of ``s_pix_tuser`` where the ID bits start (the byte-padded ``{y, x}`` width).
    params : UnitParams or None
        The unit's parameters; with ``tid_bits`` the request IDs are echoed and checked
        (its ``grid_tid``, ``pending`` and grid).

    Attributes
    ----------
    requests : list of (int, int, int)
        ``(cycle, x, y)`` of every accepted request since the last :meth:`clear`.
    errors : list of str
        Protocol errors seen (bad coordinates, padding bits set).
    """

    def __init__(self, dut, frame, xw: int, yw: int, timing: TracerTiming,
                 idle: str = "none", rng: random.Random | None = None, period_ns: float = 10.0,
                 id_bits: int = 0, id_shift: int = 0, params=None):
        from cocotbext.axi import AxiStreamBus, AxiStreamMonitor, AxiStreamSink, AxiStreamSource

        self.dut = dut
        self.frame = frame
        self.height, self.width = frame.shape
        self.xw, self.yw = xw, yw
        self.id_bits = id_bits
        self.id_shift = id_shift if id_bits else xw + yw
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
        self._pending = ReturnQueue(self.rng)      # items (x, y, request ID)
        self._task = None
        self.tid_bits = params.tid_bits if params is not None else 0
        if self.tid_bits:
            from hdl.stagger import row_offset, stagger_grid_points
            self._params = params
            self._grids = [set(stagger_grid_points(params.width, params.step,
                                                   row_offset(params.step, y))
                               if params.staggered else params.grid)
                           for y in range(params.height)]
        self.tids_in_flight: set[int] = set()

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
        self._pending.clear()
        self.tids_in_flight.clear()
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
        """``(x, y, colour)`` of every colour the unit accepted on ``s_pix`` so far (drains the
        monitor); with ``id_bits`` the colour is the pixel word ``colour | id bits << 24``."""
        out = []
        while not self.pix_monitor.empty():
            beat = self.pix_monitor.recv_nowait(compact=False)
            for data, user in zip(beat.tdata, beat.tuser):
                if self.id_bits:
                    x, y, ident = decode_return_user(int(user), self.xw, self.yw, self.id_shift)
                    out.append((x, y, int(data) | ident << 24))
                else:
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
                tids = beat.tid if self.tid_bits else [0] * len(beat.tdata)
                for word, tid in zip(beat.tdata, tids):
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
                    self._check_tid(accepted, x, y, int(tid))
                    due = accepted + self.timing.draw_latency(self.rng)
                    if self.timing.reorder:
                        due += self.rng.randint(0, self.timing.reorder_window)
                    self._pending.push(due, (x, y, int(tid)))
            for x, y, tid in self._pending.pop_due(self.cycle, self.timing.reorder):
                word = int(self.frame[y, x])
                user = (encode_return_user(x, y, word >> 24, self.xw, self.id_bits, self.id_shift)
                        if self.id_bits else encode_coord(x, y, self.xw))
                extra = {"tid": tid} if self.tid_bits else {}
                self.tids_in_flight.discard(tid)
                self.pix_source.send_nowait(AxiStreamFrame([word & 0xFFFFFF], tuser=user, **extra))

    def _check_tid(self, cycle: int, x: int, y: int, tid: int) -> None:
        """With ``tid_bits``: the request ID of pixel ``(x, y)`` is the grid ID on a grid
        pixel, else an entry number ``0..pending-1`` not in flight (else a protocol error)."""
        if not self.tid_bits:
            return
        p = self._params
        if x in self._grids[y]:
            if tid != p.grid_tid:
                self.errors.append(f"cycle {cycle}: grid ray ({x}, {y}) with ID {tid}, not the "
                                   f"grid ID {p.grid_tid}")
        elif not 0 <= tid < p.pending or tid in self.tids_in_flight:
            self.errors.append(f"cycle {cycle}: centre ray ({x}, {y}) with ID {tid}, not a free "
                               f"entry number 0..{p.pending - 1}")
        else:
            self.tids_in_flight.add(tid)
