"""Evaluate sweep points on a frame traced in advance, through the golden model.

A pixel's colour depends only on the scene and the pixel (CONTRACT 5), so the
rays, frame and error of every point follow from one cached reference
frame: the golden model asks a :class:`CountingSource` (answers from the
reference, counts calls and pixels) instead of the tracer.

How each method is computed (all rays and fills come from :mod:`golden`):

* ``refine`` -- :func:`golden.run`, once per fill.
* ``fixed`` -- the body of :func:`golden.fixed.run_fixed`: one
  :func:`golden.fixed.walk_rows` per ``(s, eps)`` (the walk does not depend
  on the fill), then :func:`golden.assemble.assemble_result` per fill.
* ``variable`` -- :func:`golden.run_variable` walks row after row with a
  Python loop per segment test (seconds per 512x512 frame). Its rows are
  fixed-step walks whose step depends only on the previous row's OK count,
  so here the steps are chained with :func:`golden.next_step` from
  ``walk_rows`` OK counts per row computed for every step the chain reaches
  (cached per tolerance), then all rows are walked at once with their steps
  by ``walk_rows`` and assembled with ``steps_per_row``, exactly as
  ``run_variable`` assembles. :meth:`SceneEvaluator.check_against_golden`
  compares this with :func:`golden.run` bit for bit (the report runs it on
  one point per mode and scene and stops if anything differs).
* ``refine2d``, any other mode, and every point with options beyond the paper --
  :func:`golden.interpolate` on
  the reference (and its ID words when ``id_bits > 0``); the golden model's
  own fast path for frames known in advance (``docs/METHODS.md`` section 6).
* ``full`` -- :func:`golden.run` with ``s = 1`` (every pixel traced; its
  accounting gives the paper's statistic over all neighbouring pixels).
* ``naive`` and ``fig1_literal`` -- :mod:`gen.report.baselines`.

``model_seconds`` is the wall time of the golden code for that point with
the answering source's time taken out (for ``fixed`` and ``fig1_literal``
the shared walk plus the point's own assembly; for ``variable`` the
all-rows walk plus assembly, not the shared per-step OK counts).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from .baselines import fig1_literal_frame, naive_params
from .study_points import SweepPoint

__all__ = ["CountingSource", "PointOutcome", "SceneEvaluator", "GoldenMismatchError"]


class GoldenMismatchError(RuntimeError):
    """A shortcut evaluation differs from :func:`golden.run` for the same point."""


class CountingSource:
    """Trace callback answering from a frame traced in advance, with counters.

    Unlike :class:`golden.FrameSource` it does not validate the request
    (the golden model's own ray cache already refuses to trace a pixel
    twice), so it costs one fancy index per call.

    Parameters
    ----------
    reference : numpy.ndarray of uint32, shape (H, W)
        The fully traced frame.

    Attributes
    ----------
    calls, pixels : int
        Calls made and pixels asked for since construction.
    seconds : float
        Wall time spent answering.
    """

    def __init__(self, reference: np.ndarray) -> None:
        ref = np.asarray(reference)
        if ref.ndim != 2 or ref.dtype != np.uint32:
            raise ValueError(f"reference must be an (H, W) uint32 frame, got {ref.shape} {ref.dtype}")
        self._flat = np.ascontiguousarray(ref).reshape(-1)
        self.width = ref.shape[1]
        self.calls = 0
        self.pixels = 0
        self.seconds = 0.0

    def __call__(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Colours of the pixels ``(xs[k], ys[k])``."""
        t0 = time.perf_counter()
        self.calls += 1
        self.pixels += int(np.size(xs))
        out = self._flat[np.asarray(ys, dtype=np.int64) * self.width + np.asarray(xs, dtype=np.int64)]
        self.seconds += time.perf_counter() - t0
        return out


@dataclass(eq=False)
class PointOutcome:
    """What one point produced.

    Attributes
    ----------
    point : SweepPoint
    frame : numpy.ndarray of uint32, shape (H, W)
        The frame the method writes.
    traced : numpy.ndarray of bool, shape (H, W)
        Its ray set.
    accounting : dict
        :meth:`golden.Accounting.as_dict` of the golden run behind the point.
    model_seconds : float
        Wall time of the golden code (see the module docstring).
    trace_calls : int
        Trace-callback calls the golden code made for the point.
    """

    point: SweepPoint
    frame: np.ndarray
    traced: np.ndarray
    accounting: dict
    model_seconds: float
    trace_calls: int

    @property
    def rays(self) -> int:
        """Rays traced (distinct pixels)."""
        return int(self.accounting["rays"])

    @property
    def ray_fraction(self) -> float:
        """Rays as a fraction of ``W * H``."""
        return float(self.accounting["ray_fraction"])


class SceneEvaluator:
    """Evaluate points of one scene from its reference frame.

    Parameters
    ----------
    reference : numpy.ndarray of uint32, shape (H, W)
        The fully traced frame.
    ids : numpy.ndarray of uint16, shape (H, W), optional
        Its per-pixel ID words (needed by points with ``id_bits > 0``).
    """

    def __init__(self, reference: np.ndarray, ids: np.ndarray | None = None) -> None:
        ref = np.asarray(reference)
        if ref.ndim != 2:
            raise ValueError(f"reference must be a 2-D (H, W) frame, got shape {ref.shape}")
        if ids is not None and np.shape(ids) != ref.shape:
            raise ValueError(f"ids must have the frame's shape {ref.shape}, got {np.shape(ids)}")
        self.ids = ids
        self.reference = np.ascontiguousarray(ref, dtype=np.uint32)
        self.height, self.width = self.reference.shape
        self._ok_counts: dict[tuple[int, int], np.ndarray] = {}

    # ------------------------------------------------------------ helpers
    def _params(self, point: SweepPoint, fill: str | None = None, mode: str | None = None):
        import golden

        return golden.Params(width=self.width, height=self.height, step=point.step,
                             eps=point.eps, fill=fill or point.fill, mode=mode or point.method)

    def _golden_run(self, point: SweepPoint, params) -> PointOutcome:
        import golden

        src = CountingSource(self.reference)
        t0 = time.perf_counter()
        res = golden.run(src, params)
        t = time.perf_counter() - t0 - src.seconds
        return PointOutcome(point, res.frame, res.traced, res.accounting.as_dict(), t, src.calls)

    def _interpolate(self, point: SweepPoint) -> PointOutcome:
        """A point beyond the paper, through :func:`golden.interpolate`."""
        import golden

        params = point.params(self.width, self.height)
        if params.id_bits and self.ids is None:
            raise ValueError(f"{point.key}: id_bits = {params.id_bits} needs the scene's ID words")
        t0 = time.perf_counter()
        res = golden.interpolate(self.reference, params, ids=self.ids if params.id_bits else None)
        t = time.perf_counter() - t0
        return PointOutcome(point, res.frame, res.traced, res.accounting.as_dict(), t, 1)

    def _walk(self, steps: np.ndarray, eps: int):
        """Walk every row with its step; returns (state, walk, seconds, calls)."""
        from golden.fixed import walk_rows
        from golden.trace_state import TraceState

        src = CountingSource(self.reference)
        t0 = time.perf_counter()
        state = TraceState(src, self.width, self.height)
        walk = walk_rows(state, np.arange(self.height, dtype=np.int64), steps, eps)
        return state, walk, time.perf_counter() - t0 - src.seconds, src.calls

    def _assemble(self, point: SweepPoint, fill: str, state, walk, steps_per_row=None):
        from golden.assemble import assemble_result

        t0 = time.perf_counter()
        mode = "fixed" if point.method == "fig1_literal" else None  # the literal fill walks as fixed
        res = assemble_result(self._params(point, fill=fill, mode=mode), state, walk.ok_row_offset,
                              walk.ok_x0, walk.ok_x1, ok_segments=int(walk.ok_per_row.sum()),
                              failed_tests=int(walk.failed_per_row.sum()),
                              steps_per_row=steps_per_row)
        return res, time.perf_counter() - t0

    def _ok_per_row(self, step: int, eps: int) -> np.ndarray:
        """OK segments of every row walked with ``step`` (cached)."""
        key = (step, eps)
        if key not in self._ok_counts:
            _, walk, _, _ = self._walk(np.full(self.height, step, dtype=np.int64), eps)
            self._ok_counts[key] = walk.ok_per_row
        return self._ok_counts[key]

    def variable_steps(self, params) -> np.ndarray:
        """The step of every row in ``variable`` mode (chained with :func:`golden.next_step`).

        Parameters
        ----------
        params : golden.Params
            ``variable``-mode parameters for this frame.

        Returns
        -------
        numpy.ndarray of int64, shape (H,)
        """
        from golden import next_step

        steps = np.empty(self.height, dtype=np.int64)
        s = params.step
        for y in range(self.height):
            steps[y] = s
            s = next_step(s, int(self._ok_per_row(s, params.eps)[y]), params)
        return steps

    # ------------------------------------------------------------ methods
    def _fixed_family(self, s: int, eps: int, points: list[SweepPoint]) -> Iterator[PointOutcome]:
        state, walk, t_walk, calls = self._walk(np.full(self.height, s, dtype=np.int64), eps)
        average = None
        for p in sorted(points, key=lambda p: p.method != "fixed"):
            if p.method == "fixed":
                res, t = self._assemble(p, p.fill, state, walk)
                if p.fill == "average":
                    average = res
                yield PointOutcome(p, res.frame, res.traced, res.accounting.as_dict(), t_walk + t, calls)
            else:  # fig1_literal
                t0 = time.perf_counter()
                if average is None:
                    average, _ = self._assemble(p, "average", state, walk)
                frame = fig1_literal_frame(average.frame, state.colours, walk.ok_row_offset,
                                           walk.ok_x0, walk.ok_x1)
                t = time.perf_counter() - t0
                yield PointOutcome(p, frame, average.traced, average.accounting.as_dict(),
                                   t_walk + t, calls)

    def _variable_family(self, s: int, eps: int, points: list[SweepPoint]) -> Iterator[PointOutcome]:
        params = self._params(points[0], mode="variable")
        steps = self.variable_steps(params)
        state, walk, t_walk, calls = self._walk(steps, eps)
        for p in points:
            res, t = self._assemble(p, p.fill, state, walk, steps_per_row=tuple(int(v) for v in steps))
            yield PointOutcome(p, res.frame, res.traced, res.accounting.as_dict(), t_walk + t, calls)

    def evaluate(self, points: Iterable[SweepPoint]) -> Iterator[PointOutcome]:
        """Evaluate ``points``; outcomes come grouped by shared work, not in input order.

        Parameters
        ----------
        points : iterable of SweepPoint
            Points of this scene (any order; each evaluated once).

        Yields
        ------
        PointOutcome
        """
        fixed: dict[tuple[int, int], list[SweepPoint]] = {}
        variable: dict[tuple[int, int], list[SweepPoint]] = {}
        for p in points:
            if p.method == "refine2d" or p.options:
                yield self._interpolate(p)
            elif p.method in ("fixed", "fig1_literal"):
                fixed.setdefault((p.step, p.eps), []).append(p)
            elif p.method == "variable":
                variable.setdefault((p.eps, p.step), []).append(p)
            elif p.method == "refine":
                yield self._golden_run(p, self._params(p))
            elif p.method == "naive":
                yield self._golden_run(p, naive_params(self.width, self.height, p.step))
            elif p.method == "full":
                import golden

                yield self._golden_run(p, golden.Params(width=self.width, height=self.height,
                                                        step=1, eps=0, fill="average",
                                                        mode="refine"))
            else:  # any other mode of the golden model
                yield self._interpolate(p)
        for (s, e), group in fixed.items():
            yield from self._fixed_family(s, e, group)
        for (e, s), group in sorted(variable.items()):
            yield from self._variable_family(s, e, group)

    def check_against_golden(self, outcome: PointOutcome) -> tuple[float, int]:
        """Compare an outcome of a ``fixed`` or ``variable`` point with :func:`golden.run`.

        Parameters
        ----------
        outcome : PointOutcome
            From :meth:`evaluate`.

        Returns
        -------
        seconds : float
            Wall time of :func:`golden.run` for the point (source time taken out).
        calls : int
            Trace-callback calls :func:`golden.run` made.

        Raises
        ------
        GoldenMismatchError
            If the frame, the ray set or the accounting differ.
        ValueError
            If the point is not a ``fixed`` or ``variable`` point.
        """
        p = outcome.point
        if p.method not in ("fixed", "variable"):
            raise ValueError(f"only fixed and variable points are checked, got method {p.method!r}")
        ref = self._golden_run(p, self._params(p))
        if not np.array_equal(ref.frame, outcome.frame):
            raise GoldenMismatchError(f"{p.key}: frame differs from golden.run")
        if not np.array_equal(ref.traced, outcome.traced):
            raise GoldenMismatchError(f"{p.key}: ray set differs from golden.run")
        if ref.accounting != outcome.accounting:
            raise GoldenMismatchError(
                f"{p.key}: accounting differs from golden.run: {ref.accounting} != {outcome.accounting}"
            )
        return ref.model_seconds, ref.trace_calls
