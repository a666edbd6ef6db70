"""The tracer timing model, in plain Python: latency, reordering and ray rate.

One model answers the unit's ray requests in every simulation of the project:
:mod:`sim.amaranth_frame` (Amaranth simulator) and :mod:`tb.tracer_model`
(cocotb) are thin adapters that move its requests and returns on and off the
ports. It knows nothing about ports or simulators, only cycles:

- :class:`TracerTiming`: how the tracer answers (validated configuration);
- :class:`ReturnQueue`: requests in flight with the cycle each becomes due,
  returned either one at a time (the oldest or a random due one) or all due
  ones at once (shuffled or in due order);
- :func:`rate_pattern`, :func:`pause_pattern`: ray-acceptance and idle
  patterns (1 = pause), as cocotbext-axi pause generators take them.

Latency is counted in cycles from the request's acceptance; what "due at
cycle t" means on the ports is the adapter's business (see each adapter).
"""

from __future__ import annotations

import heapq
import itertools
import random
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator

__all__ = ["RATES", "TracerTiming", "ReturnQueue", "rate_of", "rate_arg", "rate_pattern",
           "pause_pattern"]

RATES = {"1": Fraction(1), "1/2": Fraction(1, 2), "1/8": Fraction(1, 8)}
"""Tracer acceptance rates (rays per clock) the regression uses."""

MAX_LATENCY = 4096

#: The slowest fixed rate, ``1/MAX_RATE_DIVISOR`` rays per clock.
MAX_RATE_DIVISOR = 1024

_RATE_HELP = f"'1', '1/N' with N in 2..{MAX_RATE_DIVISOR}, or 'random'"


def rate_of(rate: str) -> Fraction:
    """The rays per clock of a fixed rate ``"1"`` or ``"1/N"`` (``N`` in 2..1024).

    Raises
    ------
    ValueError
        ``rate`` is neither (``"random"`` included: it has no fixed value).
    """
    if rate == "1":
        return Fraction(1)
    head, _, divisor = str(rate).partition("/")
    if head == "1" and divisor.isdigit() and 2 <= int(divisor) <= MAX_RATE_DIVISOR:
        return Fraction(1, int(divisor))
    raise ValueError(f"rate = {rate!r} is not {_RATE_HELP}")


def rate_arg(text: str) -> str:
    """An ``argparse`` type: a fixed tracer rate as ``1``, ``1/N`` or the decimal of one
    (``0.05`` is ``1/20``), N in 2..1024; returns the rate string (``"1/20"``)."""
    import argparse
    try:
        value = float(Fraction(text.strip()))
        divisor = round(1 / value) if value > 0 else 0
        if 1 <= divisor <= MAX_RATE_DIVISOR and abs(value * divisor - 1) < 1e-9:
            return "1" if divisor == 1 else f"1/{divisor}"
    except (ValueError, ZeroDivisionError):
        pass
    raise argparse.ArgumentTypeError(
        f"--rate must be 1 or 1/N rays per clock with N in 2..{MAX_RATE_DIVISOR}, as 1/N or "
        f"its decimal (0.05 = 1/20) (got {text!r})")


def _check_latency(value):
    if isinstance(value, tuple):
        ok = (len(value) == 2 and all(isinstance(v, int) and not isinstance(v, bool)
                                      for v in value)
              and 0 <= value[0] <= value[1] <= MAX_LATENCY)
    else:
        ok = value == "random" or (isinstance(value, int) and not isinstance(value, bool)
                                   and 0 <= value <= MAX_LATENCY)
    if not ok:
        raise ValueError(f"latency = {value!r} must be 'random', an int in 0..{MAX_LATENCY} "
                         f"or a range (lo, hi) with 0 <= lo <= hi <= {MAX_LATENCY}")


@dataclass(frozen=True)
class TracerTiming:
    """How the tracer model answers.

    Parameters
    ----------
    latency : int, (int, int) or str
        Fixed latency in cycles (0..4096), a ``(lo, hi)`` range of uniformly
        random latencies, or ``"random"`` for ``0..max_latency``.
    rate : str
        Rays accepted per clock: ``"1"``, ``"1/N"`` (N in 2..1024; the regression uses
        :data:`RATES`) or ``"random"`` (each cycle ready with probability 1/2).
    reorder : bool
        Return colours out of order (how depends on the adapter's use of
        :class:`ReturnQueue`: a random due one, or the due ones shuffled and
        each held back up to ``reorder_window`` cycles).
    max_latency : int
        Upper bound of the ``"random"`` latency (default 256).
    reorder_window : int
        How many cycles a due colour may be held back to shuffle it (0..64).

    Raises
    ------
    ValueError
        A parameter is out of range.
    """

    latency: int | tuple | str = 0
    rate: str = "1"
    reorder: bool = False
    max_latency: int = 256
    reorder_window: int = 8

    def __post_init__(self):
        _check_latency(self.latency)
        if self.rate != "random":
            rate_of(self.rate)
        if not isinstance(self.max_latency, int) or not 0 <= self.max_latency <= MAX_LATENCY:
            raise ValueError(f"max_latency = {self.max_latency!r} is out of range 0..{MAX_LATENCY}")
        if not isinstance(self.reorder_window, int) or not 0 <= self.reorder_window <= 64:
            raise ValueError(f"reorder_window = {self.reorder_window!r} is out of range 0..64")

    @classmethod
    def from_dict(cls, d: dict | None) -> "TracerTiming":
        """Build from a JSON dictionary (missing keys take the defaults)."""
        d = dict(d or {})
        if isinstance(d.get("latency"), list):
            d["latency"] = tuple(d["latency"])
        return cls(**d)

    @property
    def rate_value(self) -> Fraction:
        """The mean rate in rays per clock."""
        return Fraction(1, 2) if self.rate == "random" else rate_of(self.rate)

    def draw_latency(self, rng: random.Random) -> int:
        """The latency of one request (a fixed one draws nothing from ``rng``)."""
        if self.latency == "random":
            return rng.randint(0, self.max_latency)
        if isinstance(self.latency, tuple):
            return rng.randint(*self.latency)
        return int(self.latency)


class ReturnQueue:
    """Requests in flight, each with the cycle its colour becomes due.

    Parameters
    ----------
    rng : random.Random
        Source of the random choices (reordering).
    """

    def __init__(self, rng: random.Random):
        self.rng = rng
        self._heap: list = []      # (due, seq, item)
        self._seq = 0

    def __len__(self) -> int:
        return len(self._heap)

    def clear(self) -> None:
        """Drop everything in flight."""
        self._heap = []

    def push(self, due: int, item) -> None:
        """``item`` (e.g. ``(y, x)``) becomes due at cycle ``due``."""
        heapq.heappush(self._heap, (due, self._seq, item))
        self._seq += 1

    def pop_one(self, cycle: int, reorder: bool):
        """One due item, or ``None``: the first pushed of the due ones, or (``reorder``)
        a random one of them, chosen uniformly in push order."""
        ready = sorted((e for e in self._heap if e[0] <= cycle), key=lambda e: e[1])
        if not ready:
            return None
        pick = self.rng.choice(ready) if reorder else ready[0]
        self._heap.remove(pick)
        heapq.heapify(self._heap)
        return pick[2]

    def pop_due(self, cycle: int, shuffle: bool) -> list:
        """Every item due by ``cycle``, in due order or (``shuffle``) shuffled."""
        ready = []
        while self._heap and self._heap[0][0] <= cycle:
            ready.append(heapq.heappop(self._heap))
        if shuffle:
            self.rng.shuffle(ready)
        return [e[2] for e in ready]


def rate_pattern(rate: str, rng: random.Random) -> Iterator[int] | None:
    """A pause pattern for the ray sink (1 = not ready) giving ``rate`` rays per clock.

    ``"1/N"`` is ready one cycle in ``N`` (``0, 1, ..., 1``); ``"random"`` ready with
    probability 1/2 each cycle. Returns ``None`` (always ready) for rate 1.
    """
    if rate == "random":
        return (rng.getrandbits(1) for _ in itertools.count())
    divisor = rate_of(rate).denominator
    if divisor == 1:
        return None
    return itertools.cycle([0] + [1] * (divisor - 1))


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
