"""Functional coverage of the regression (cocotb-coverage), its export and merge.

Cover points (all under ``interpix``):

- ``segment.outcome``: each grid segment of every checked frame, by what the
  unit traced inside it: ``no_interior`` (``x1 - x0 <= 1``), ``ok_first``
  (OK at the first test), ``refined_1``, ``refined_2``, ``refined_3plus``
  (refined, the deepest split at that depth, some interior pixels filled),
  ``traced_fully`` (every interior pixel traced);
- ``backpressure.fb``, ``backpressure.ray``, ``backpressure.pix``: the
  handshake state of each stream, sampled every cycle while busy:
  ``transfer``, ``stall`` (valid, not ready), ``idle_ready``, ``idle``
  (on ``s_pix`` only ``transfer`` and ``idle_ready``: the unit never refuses
  a colour, see :data:`STREAM_BINS`);
- ``row.last_segment``: per frame, whether the last grid segment of a row is
  ``full`` (``(W-1) % s == 0``) or ``short``; ``s >= W`` is ``short`` too
  unless ``W - 1`` equals ``s``.

The ``refine2d`` unit (``step_y > 0``), from what it did on its ports
(:class:`tb.band_monitor.BandMonitor`, :func:`tb.scoreboard.cell_outcomes`):

- ``cells.outcome``: each grid cell of every checked frame, the bins of
  ``segment.outcome`` (``ok_first``: the cell passes the corner test;
  ``traced_fully``: refined down to cells of one pixel);
- ``cells.band``: each band the unit wrote out: ``first``, ``middle``,
  ``last_full``, ``last_partial`` (the last band shorter than ``s_y``);
- ``cells.last_column``: with each band written, its last cell column ``full``
  or ``partial`` (narrower than ``s``);
- ``cells.band_switch``: per frame, a frame-buffer stall (``fb_stall``) and a
  ray the tracer refused (``ray_stall``) inside a band switch;
- ``cells.reset``: a reset while busy ``before_rays`` (no ray requested yet:
  the flag clear) or ``mid_band`` (the band being requested not yet written).

Each cocotb run exports its hits with :func:`export` (JSON); the pytest side
merges the files with :func:`merge`, prints :func:`report` and fails when a
bin was never hit (:func:`missing_bins`).
"""

from __future__ import annotations

import json
from pathlib import Path

from cocotb_coverage.coverage import CoverPoint, coverage_db

__all__ = [
    "OUTCOME_BINS",
    "HANDSHAKE_BINS",
    "STREAM_BINS",
    "LAST_SEGMENT_BINS",
    "CELL_POINTS",
    "outcome_bin",
    "handshake_bin",
    "sample_segment",
    "sample_handshake",
    "sample_last_segment",
    "sample_cells",
    "export",
    "merge",
    "missing_bins",
    "report",
]

OUTCOME_BINS = ["no_interior", "ok_first", "refined_1", "refined_2", "refined_3plus", "traced_fully"]
HANDSHAKE_BINS = ["transfer", "stall", "idle_ready", "idle"]
LAST_SEGMENT_BINS = ["full", "short"]
STREAMS = ("fb", "ray", "pix")
STREAM_BINS = {"fb": HANDSHAKE_BINS, "ray": HANDSHAKE_BINS, "pix": ["transfer", "idle_ready"]}
"""Bins per stream. The unit never refuses a return (``s_pix_tready`` is always
high by design, see ``gen.verilog`` info notes), so on ``s_pix`` only the
tracer's side varies: a colour transfers, or the tracer has none to offer."""

CELL_POINTS = {
    "interpix.cells.outcome": OUTCOME_BINS,
    "interpix.cells.band": ["first", "middle", "last_full", "last_partial"],
    "interpix.cells.last_column": ["full", "partial"],
    "interpix.cells.band_switch": ["fb_stall", "ray_stall"],
    "interpix.cells.reset": ["before_rays", "mid_band"],
}
"""The cover points of the ``refine2d`` unit and their bins."""


def outcome_bin(outcome: str, depth: int) -> str:
    """The bin of a segment outcome from :func:`tb.scoreboard.segment_outcomes`."""
    if outcome == "refined":
        return "refined_3plus" if depth >= 3 else f"refined_{depth}"
    return outcome


def handshake_bin(valid: int, ready: int) -> str:
    """The bin of a stream's handshake state in one cycle."""
    if valid:
        return "transfer" if ready else "stall"
    return "idle_ready" if ready else "idle"


@CoverPoint("interpix.segment.outcome", xf=lambda outcome, depth: outcome_bin(outcome, depth),
            bins=OUTCOME_BINS)
def _segment(outcome, depth):
    pass


def _make_point(name: str, bins: list[str]):
    """A cover point whose sample is its bin's name."""
    @CoverPoint(name, xf=lambda value: value, bins=bins)
    def _sample(value):
        pass
    return _sample


_HANDSHAKE = {stream: _make_point(f"interpix.backpressure.{stream}", STREAM_BINS[stream])
              for stream in STREAMS}


@CoverPoint("interpix.row.last_segment", xf=lambda width, step: _last_segment(width, step),
            bins=LAST_SEGMENT_BINS)
def _last(width, step):
    pass


def _last_segment(width: int, step: int) -> str:
    if width == 1:
        return "full"
    return "full" if (width - 1) % step == 0 else "short"


_CELLS = {name: _make_point(name, bins) for name, bins in CELL_POINTS.items()}


def sample_cells(point: str, value: str) -> None:
    """Sample ``value`` (a bin name) of the ``refine2d`` point ``interpix.cells.<point>``.

    Raises
    ------
    ValueError
        An unknown point or bin.
    """
    name = f"interpix.cells.{point}"
    if name not in _CELLS or value not in CELL_POINTS[name]:
        raise ValueError(f"{name}:{value} is not a bin of {sorted(CELL_POINTS)}")
    _CELLS[name](value)


def sample_segment(outcome: str, depth: int) -> None:
    """Sample one segment outcome."""
    _segment(outcome, depth)


def sample_handshake(stream: str, state: str, count: int = 1) -> None:
    """Sample ``count`` cycles of ``stream`` (``fb``, ``ray`` or ``pix``) in ``state``."""
    if stream not in _HANDSHAKE:
        raise ValueError(f"stream = {stream!r} is not one of {STREAMS}")
    for _ in range(count):
        _HANDSHAKE[stream](state)


def sample_last_segment(width: int, step: int) -> None:
    """Sample the kind of the last grid segment of a row of this frame."""
    _last(width, step)


def _hits() -> dict[str, dict[str, int]]:
    out = {}
    for name in sorted(coverage_db):
        item = coverage_db[name]
        if isinstance(item, CoverPoint):
            out[name] = {str(k): int(v) for k, v in item.detailed_coverage.items()}
    return out


def export(path: str | Path) -> dict[str, dict[str, int]]:
    """Write the hits of this process's coverage database to ``path`` (JSON) and return them."""
    hits = _hits()
    Path(path).write_text(json.dumps(hits, indent=1, sort_keys=True))
    return hits


def merge(paths) -> dict[str, dict[str, int]]:
    """Sum the hits of several exported files bin by bin."""
    merged: dict[str, dict[str, int]] = {}
    for path in paths:
        for point, bins in json.loads(Path(path).read_text()).items():
            into = merged.setdefault(point, {})
            for name, hits in bins.items():
                into[name] = into.get(name, 0) + int(hits)
    return merged


def missing_bins(hits: dict[str, dict[str, int]]) -> list[str]:
    """``point:bin`` of every bin with no hit (a point that never ran counts all its bins)."""
    expected = {"interpix.segment.outcome": OUTCOME_BINS,
                "interpix.row.last_segment": LAST_SEGMENT_BINS, **CELL_POINTS}
    for stream in STREAMS:
        expected[f"interpix.backpressure.{stream}"] = STREAM_BINS[stream]
    missing = []
    for point, bins in expected.items():
        for name in bins:
            if hits.get(point, {}).get(name, 0) <= 0:
                missing.append(f"{point}:{name}")
    return missing


def report(hits: dict[str, dict[str, int]]) -> str:
    """A text report: every point, its bins and hits, and the coverage in percent."""
    lines = ["functional coverage"]
    for point in sorted(hits):
        bins = hits[point]
        covered = sum(1 for v in bins.values() if v > 0)
        lines.append(f"  {point}: {covered}/{len(bins)} bins ({100.0 * covered / max(len(bins), 1):.0f}%)")
        for name, value in bins.items():
            lines.append(f"    {'   ' if value else 'MISS'} {name:<14} {value}")
    return "\n".join(lines)
