"""Tracing wall time: measured on a subset of points, modelled for the rest.

Measuring means running the golden model with the real tracer answering on
demand (``golden.run(tracer.trace, params)``), the way an interpolating
renderer would run, several times, and taking the median of

* the time spent inside ``tracer.trace`` (Embree plus shading), and
* the rest of the run (the golden model's own overhead).

The full reference is measured as ``tracer.render()``. A tracer call costs
a fixed overhead plus a cost per pixel, and pixels off the step's column
grid ``0, s, 2s, ..., W-1`` are where the tests failed -- edges, where the
shading is dearer (mirror bounces, shadow boundaries) -- so per scene the
tracing time is fitted as ``t = a * rays + c * off_grid + b * calls``
(non-negative least squares, weighted to relative error) over the measured
runs; :meth:`TraceTimeModel.predict` gives the modelled time of any other
point. The fit's largest relative error on the measured points is reported
with it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from contract import check_int

__all__ = ["TimedTrace", "Measurement", "TraceTimeModel", "measure_point", "measure_full",
           "default_timing_points", "off_grid_rays"]


def off_grid_rays(traced: np.ndarray, step: int) -> int:
    """Traced pixels not on the columns ``0, s, 2s, ..., W-1`` (0 for ``s = 1``).

    Parameters
    ----------
    traced : numpy.ndarray of bool, shape (H, W)
    step : int
        ``s >= 1``.
    """
    t = np.asarray(traced, dtype=bool)
    if t.ndim != 2:
        raise ValueError(f"traced must be an (H, W) mask, got shape {t.shape}")
    if isinstance(step, bool) or not isinstance(step, (int, np.integer)) or step < 1:
        raise ValueError(f"step must be an integer >= 1, got {step!r}")
    grid = np.zeros(t.shape[1], dtype=bool)
    grid[::step] = True
    grid[-1] = True
    return int(t[:, ~grid].sum())


class TimedTrace:
    """Wrap a trace callback, adding up calls, pixels and wall time inside it."""

    def __init__(self, trace) -> None:
        self._trace = trace
        self.seconds = 0.0
        self.calls = 0
        self.pixels = 0

    def __call__(self, xs, ys):
        """Forward to the wrapped callback, timing it."""
        t0 = time.perf_counter()
        try:
            return self._trace(xs, ys)
        finally:
            self.seconds += time.perf_counter() - t0
            self.calls += 1
            self.pixels += int(np.size(xs))


@dataclass
class Measurement:
    """Median wall times of one point traced on demand.

    Attributes
    ----------
    key : str
        The point's key.
    rays, calls : int
        Rays traced and tracer calls of one run.
    off_grid : int
        Of the rays, those off the step's column grid (:func:`off_grid_rays`).
    trace_seconds : float
        Median time inside the tracer.
    model_seconds : float
        Median time of the rest of the run (0 for the full render).
    repeats : int
        Runs the medians are over.
    runs : list of float
        Tracing time of every run.
    """

    key: str
    rays: int
    calls: int
    trace_seconds: float
    model_seconds: float
    repeats: int
    runs: list = field(default_factory=list)
    off_grid: int = 0

    def as_dict(self) -> dict:
        """JSON-able fields."""
        return {"key": self.key, "rays": self.rays, "calls": self.calls, "off_grid": self.off_grid,
                "trace_seconds": self.trace_seconds, "model_seconds": self.model_seconds,
                "repeats": self.repeats, "runs": list(self.runs)}


def measure_full(tracer, key: str, repeats: int = 3) -> Measurement:
    """Median wall time of ``tracer.render()`` (the full reference).

    Parameters
    ----------
    tracer : tracer.Tracer
    key : str
        Key of the ``full`` point.
    repeats : int
        Runs, 1..50.
    """
    repeats = check_int("repeats", repeats, 1, 50)
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        tracer.render()
        runs.append(time.perf_counter() - t0)
    n = tracer.width * tracer.height
    return Measurement(key, n, 1, float(np.median(runs)), 0.0, repeats, runs)


def measure_point(tracer, key: str, params, repeats: int = 3) -> Measurement:
    """Median wall times of ``golden.run(tracer.trace, params)``.

    Parameters
    ----------
    tracer : tracer.Tracer
        Sized like ``params``.
    key : str
        The point's key.
    params : golden.Params
    repeats : int
        Runs, 1..50.
    """
    import golden

    repeats = check_int("repeats", repeats, 1, 50)
    traces, models = [], []
    rays = calls = off = 0
    for _ in range(repeats):
        timed = TimedTrace(tracer.trace)
        t0 = time.perf_counter()
        res = golden.run(timed, params)
        total = time.perf_counter() - t0
        traces.append(timed.seconds)
        models.append(total - timed.seconds)
        rays, calls = res.accounting.rays, timed.calls
        off = off_grid_rays(res.traced, params.step)
    return Measurement(key, rays, calls, float(np.median(traces)), float(np.median(models)),
                       repeats, traces, off)


def default_timing_points(scene: str) -> list:
    """The documented subset whose tracing time is measured on every scene.

    ``refine linear`` at ``s = 2, 5, 8`` with ``eps = 8`` and at ``s = 5`` with
    ``eps = 64``, ``fixed linear`` at ``s = 5, eps = 8`` and ``naive`` at ``s = 5`` (plus
    the full render, measured by :func:`measure_full`): rays, off-grid rays and calls
    spread enough to fit the three coefficients. ``variable`` is not measured:
    ``golden.run`` walks its rows one segment test at a time, one tracer call each.
    """
    from .study_points import SweepPoint

    pts = [SweepPoint(scene, "refine", "linear", s, 8) for s in (2, 5, 8)]
    pts.append(SweepPoint(scene, "refine", "linear", 5, 64))
    pts.append(SweepPoint(scene, "fixed", "linear", 5, 8))
    pts.append(SweepPoint(scene, "naive", "linear", 5, None))
    return pts


class TraceTimeModel:
    """Per-scene fit ``t = a * rays + c * off_grid + b * calls`` of measured tracing times.

    Parameters
    ----------
    measurements : list of Measurement
        At least one (with fewer than three independent ones some
        coefficients stay 0).

    Attributes
    ----------
    seconds_per_ray, seconds_per_off_grid_ray, seconds_per_call : float
        ``a``, ``c`` and ``b``, all ``>= 0``.
    max_rel_error : float
        Largest ``|fit - measured| / measured`` over the measurements.
    """

    def __init__(self, measurements: list) -> None:
        from scipy.optimize import nnls

        if not measurements:
            raise ValueError("measurements must hold at least one Measurement, got none")
        X = np.array([[m.rays, m.off_grid, m.calls] for m in measurements], dtype=np.float64)
        t = np.array([m.trace_seconds for m in measurements], dtype=np.float64)
        if np.any(t <= 0) or np.any(X[:, 0] <= 0):
            raise ValueError("every measurement must have rays > 0 and trace_seconds > 0")
        w = 1.0 / t  # every run counts by its relative error
        scale = X.max(axis=0)
        scale[scale == 0] = 1.0
        coef, _ = nnls((X / scale) * w[:, None], t * w)
        a, c, b = (coef / scale).tolist()
        self.seconds_per_ray = float(a)
        self.seconds_per_off_grid_ray = float(c)
        self.seconds_per_call = float(b)
        fit = X @ np.array([a, c, b])
        self.max_rel_error = float(np.max(np.abs(fit - t) / t))

    def predict(self, rays: int, calls: int, off_grid: int = 0) -> float:
        """Modelled tracing time of a run: ``rays`` rays (``off_grid`` of them off
        the column grid) in ``calls`` tracer calls."""
        return (self.seconds_per_ray * float(rays) + self.seconds_per_off_grid_ray * float(off_grid)
                + self.seconds_per_call * float(calls))

    def as_dict(self) -> dict:
        """JSON-able coefficients and fit quality."""
        return {"seconds_per_ray": self.seconds_per_ray,
                "seconds_per_off_grid_ray": self.seconds_per_off_grid_ray,
                "seconds_per_call": self.seconds_per_call, "max_rel_error": self.max_rel_error}
