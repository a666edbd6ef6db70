"""Checks of what the unit did against the golden model (pure Python, no simulator).

Every check returns a list of error strings (empty when all is well), so a
test can report every discrepancy of a frame at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "FbBeat",
    "golden_result",
    "check_frame_buffer",
    "check_rays",
    "check_returns",
    "check_stats",
    "ZERO_STATS",
    "grid_of_row",
    "segment_outcomes",
    "cell_outcomes",
]


@dataclass(frozen=True)
class FbBeat:
    """One frame-buffer write as seen on ``m_fb``."""

    data: int
    addr: int
    sof: int
    eol: int


def golden_result(frame: np.ndarray, unit, eps: int):
    """The golden model's result for ``frame`` run with the algorithm the unit runs.

    The model's parameters are ``unit.golden_kwargs(eps)``: ``refine`` with the unit's
    ``stagger``, or ``refine2d`` with its ``step_y``; the unit's ``id_bits`` in either.
    ``frame`` holds colours, or pixel words ``colour | id << 24``
    (:func:`tb.frames.pixel_words`); with ``id_bits > 0`` the model runs the
    geometry-aware test on those IDs (``golden.interpolate(..., ids=...)``).

    Parameters
    ----------
    frame : numpy.ndarray
        (H, W) colours or pixel words, the unit's frame size.
    unit : hdl.params.UnitParams
        The unit's generation parameters (:func:`tb.generator_adapter.unit_params`).
    eps : int
        The tolerance driven on the ``eps`` port (a fixed-eps unit uses its own).

    Returns
    -------
    golden.Result
        With ``.frame`` (H, W) uint32, ``.traced`` (H, W) bool and ``.accounting``.

    Raises
    ------
    ValueError
        ``frame`` is not ``unit``'s size, or the unit has an ``eps`` port and ``eps`` is None.
    """
    import golden
    from tb.frames import split_pixel_words
    if frame.shape != (unit.height, unit.width):
        raise ValueError(f"frame is {frame.shape[1]}x{frame.shape[0]}, the unit "
                         f"{unit.width}x{unit.height}")
    colours, ids = split_pixel_words(frame)
    params = golden.Params(**unit.golden_kwargs(eps))
    return golden.interpolate(colours, params, ids=ids if unit.id_bits else None)


def check_frame_buffer(beats: list[FbBeat], expected: np.ndarray, base: int,
                       limit: int = 10) -> list[str]:
    """Frame-buffer writes: every pixel once, raster order, bit-exact, framing right.

    Parameters
    ----------
    beats : list of FbBeat
        The writes in the order they transferred.
    expected : numpy.ndarray
        (H, W) expected colours (the golden model's frame).
    base : int
        The base address.
    limit : int
        At most this many per-pixel errors are listed (the total is counted).

    Returns
    -------
    list of str
    """
    height, width = expected.shape
    errors = []
    if len(beats) != width * height:
        errors.append(f"{len(beats)} frame-buffer writes, expected W*H = {width * height}")
    bad = 0
    for i, beat in enumerate(beats[: width * height]):
        y, x = divmod(i, width)
        want = (int(expected[y, x]), base + i, int(i == 0), int(x == width - 1))
        got = (beat.data, beat.addr, beat.sof, beat.eol)
        if got != want:
            bad += 1
            if bad <= limit:
                errors.append(
                    f"write {i} (x={x}, y={y}): got data={got[0]:#08x} addr={got[1]} tuser={got[2]} "
                    f"tlast={got[3]}, expected data={want[0]:#08x} addr={want[1]} tuser={want[2]} "
                    f"tlast={want[3]}")
    if bad > limit:
        errors.append(f"... {bad} wrong writes in all")
    return errors


def check_rays(requests: list[tuple[int, int]], traced: np.ndarray) -> list[str]:
    """The set of ray requests equals the model's traced pixels, each once.

    Parameters
    ----------
    requests : list of (int, int)
        ``(x, y)`` of every request, in the order made.
    traced : numpy.ndarray
        (H, W) bool, the golden model's traced mask.
    """
    errors = []
    seen = set()
    dup = [r for r in requests if r in seen or seen.add(r)]
    if dup:
        errors.append(f"{len(dup)} pixels requested more than once, e.g. {dup[:5]}")
    want = {(int(x), int(y)) for y, x in zip(*np.nonzero(traced))}
    missing = sorted(want - seen, key=lambda p: (p[1], p[0]))
    extra = sorted(seen - want, key=lambda p: (p[1], p[0]))
    if missing:
        errors.append(f"{len(missing)} pixels the model traces were not requested, e.g. {missing[:8]}")
    if extra:
        errors.append(f"{len(extra)} pixels requested that the model does not trace, e.g. {extra[:8]}")
    return errors


def check_returns(returned: list[tuple[int, int, int]], requests: list[tuple[int, int]]) -> list[str]:
    """The unit accepted every returned colour exactly once (and nothing else)."""
    errors = []
    got = [(x, y) for x, y, _ in returned]
    if sorted(got) != sorted(requests):
        errors.append(f"the unit accepted {len(got)} colours for {len(requests)} requests "
                      f"(missing {sorted(set(requests) - set(got))[:5]}, "
                      f"unrequested {sorted(set(got) - set(requests))[:5]})")
    return errors


ZERO_STATS = ("stat_errors",)
"""Statistics ports that must read 0 after a correct frame (``stat_errors``: dropped returns)."""


def check_stats(stats: dict[str, int], accounting, measured_cycles: int | None = None,
                cycle_slack: int = 1) -> tuple[list[str], list[str]]:
    """Statistics ports against the model's counters.

    Parameters
    ----------
    stats : dict
        Port name (``stat_rays``, ...) to value.
    accounting : mapping or object
        The model's counters; ``stat_<name>`` is compared with ``<name>``.
    measured_cycles : int or None
        Cycles from the accepted ``start`` to ``done`` as the testbench counted
        them; ``stat_cycles`` must be within ``cycle_slack`` of it.
        Ports in :data:`ZERO_STATS` must be 0.

    Returns
    -------
    (list of str, list of str)
        Errors, and the names of statistics ports that had nothing to compare with.
    """
    errors, unchecked = [], []
    for port, value in sorted(stats.items()):
        name = port[len("stat_"):]
        if port in ZERO_STATS:
            if value != 0:
                errors.append(f"{port} = {value}, expected 0")
            continue
        if name == "cycles":
            if measured_cycles is None:
                unchecked.append(port)
            elif abs(value - measured_cycles) > cycle_slack:
                errors.append(f"{port} = {value}, the testbench counted {measured_cycles} cycles")
            continue
        if isinstance(accounting, dict):
            want = accounting.get(name)
        else:
            want = getattr(accounting, name, None)
        if want is None:
            unchecked.append(port)
            continue
        if int(value) != int(want):
            errors.append(f"{port} = {value}, the model counts {name} = {int(want)}")
    return errors, unchecked


def grid_of_row(width: int, step: int) -> list[int]:
    """The grid pixels of a row (CONTRACT.md section 3, refine): ``0, s, 2s, ...`` plus ``W-1``."""
    grid = list(range(0, width, step))
    if grid[-1] != width - 1:
        grid.append(width - 1)
    return grid


def segment_outcomes(traced_row: np.ndarray, step: int,
                     grid: list[int] | None = None) -> list[tuple[int, int, str, int]]:
    """Classify each grid segment of a row by what was traced inside it.

    The outcome follows from the traced pixels alone: the refine recursion
    traces the centre of a segment exactly when its end pixels are not OK.

    Parameters
    ----------
    traced_row : numpy.ndarray
        (W,) bool, the pixels traced in the row.
    step : int
        The grid step.
    grid : list of int, optional
        The row's grid (default :func:`grid_of_row`; a staggered row passes its own).

    Returns
    -------
    list of (x0, x1, outcome, depth)
        ``outcome`` is ``"no_interior"`` (``x1 - x0 <= 1``), ``"ok_first"`` (OK
        at the first test), ``"refined"`` (refined, the deepest split at
        ``depth``), or ``"traced_fully"`` (every interior pixel traced).
    """
    width = len(traced_row)
    grid = grid_of_row(width, step) if grid is None else list(grid)
    out = []

    def depth_of(x0: int, x1: int) -> int:
        if x1 - x0 <= 1:
            return 0
        m = (x0 + x1) // 2
        if not traced_row[m]:
            return 0
        return 1 + max(depth_of(x0, m), depth_of(m, x1))

    for x0, x1 in zip(grid[:-1], grid[1:]):
        if x1 - x0 <= 1:
            out.append((x0, x1, "no_interior", 0))
        elif bool(np.all(traced_row[x0 + 1:x1])):
            out.append((x0, x1, "traced_fully", depth_of(x0, x1)))
        elif not traced_row[(x0 + x1) // 2]:
            out.append((x0, x1, "ok_first", 0))
        else:
            out.append((x0, x1, "refined", depth_of(x0, x1)))
    return out


def cell_outcomes(frame: np.ndarray, unit, eps: int,
                  requested: np.ndarray) -> list[tuple[int, int, int, int, str, int]]:
    """Classify each grid cell of a ``refine2d`` frame by what was traced inside it.

    A cell's quadtree depends only on its own pixels, so the golden model run on the
    cell alone (a frame of the cell's size whose grid is its four corners) gives its
    walk; the unit's requests must agree with it: on the cell's interior the pixels
    requested are exactly the ones that walk traces, and on its edges (which the
    neighbours share) they include them.

    Parameters
    ----------
    frame : numpy.ndarray
        (H, W) colours or pixel words the tracer answers from.
    unit : hdl.params.UnitParams
        A unit with ``step_y > 0``.
    eps : int
        The tolerance of the frame.
    requested : numpy.ndarray
        (H, W) bool, the pixels the unit requested on ``m_ray``.

    Returns
    -------
    list of (x0, x1, y0, y1, outcome, depth)
        ``outcome`` as :func:`segment_outcomes`: ``"no_interior"`` (no pixel but the
        corners), ``"ok_first"`` (OK at the first test), ``"refined"`` (refined, some
        pixels filled; ``depth`` levels of cuts), ``"traced_fully"`` (refined down to
        cells of one pixel: every pixel of the cell traced).

    Raises
    ------
    AssertionError
        The requests inside a cell differ from the golden walk of that cell.
    """
    import golden
    from golden.refine import grid_positions
    from tb.frames import split_pixel_words
    colours, ids = split_pixel_words(frame)
    kw = unit.golden_kwargs(eps)
    gx = grid_positions(unit.width, unit.step).tolist()
    gy = grid_positions(unit.height, unit.step_y).tolist()
    out = []
    for y0, y1 in zip(gy[:-1], gy[1:]) if len(gy) > 1 else [(0, 0)]:
        for x0, x1 in zip(gx[:-1], gx[1:]) if len(gx) > 1 else [(0, 0)]:
            if x1 - x0 <= 1 and y1 - y0 <= 1:
                out.append((x0, x1, y0, y1, "no_interior", 0))
                continue
            cell = (slice(y0, y1 + 1), slice(x0, x1 + 1))
            params = golden.Params(**{**kw, "width": x1 - x0 + 1, "height": y1 - y0 + 1,
                                      "step": max(x1 - x0, 1), "step_y": max(y1 - y0, 1)})
            walk = golden.interpolate(colours[cell], params,
                                      ids=ids[cell] if unit.id_bits else None)
            got = requested[cell]
            inner = (slice(1, -1), slice(1, -1))
            edges_ok = bool(np.all(got[walk.traced]))
            if not edges_ok or not np.array_equal(got[inner], walk.traced[inner]):
                raise AssertionError(f"cell x {x0}..{x1}, y {y0}..{y1}: the requests differ "
                                     "from the golden walk of the cell")
            depth = sum(1 for n in walk.accounting.failed_depth_histogram if n)
            if walk.traced.all():
                out.append((x0, x1, y0, y1, "traced_fully", depth))
            elif depth == 0:
                out.append((x0, x1, y0, y1, "ok_first", 0))
            else:
                out.append((x0, x1, y0, y1, "refined", depth))
    return out
