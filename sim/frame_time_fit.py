"""Fit the constants of the frame-time model (:mod:`sim.frame_time`) to Amaranth co-simulation.

Run ``python -m sim.frame_time_fit [--unit row|cells|both] [--out build/frame_time]``: simulates
whole frames of both units (:func:`sim.cycle_bench.measure`, bit-exact against the golden
model) over a grid of frame sizes, tracer rates and latencies, keeps every run in
``<out>/runs.jsonl`` (a run already there is not simulated again), fits the constants of each
unit by least squares and prints them, then prints every run beside the model's prediction
with the constants in :mod:`sim.frame_time` and with the fitted ones. Not a test: the numbers
are measurements; copy the fitted constants into :data:`sim.frame_time.ROW_UNIT` /
:data:`sim.frame_time.CELLS_UNIT` when the hardware's cycles change.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

__all__ = ["GRID", "collect", "main"]

#: The default grid: ``(unit, scene, W, H, rate, latency)``. ``row`` is the paper's unit at
#: s = 5; ``cells`` the 2D unit at s = 8, step_y = 8 (both eps 8, linear fill).
GRID = tuple(
    (unit, scene, w, h, rate, lat)
    for unit in ("row", "cells")
    for scene, w, h in (("cornell", 64, 17), ("cornell", 128, 17), ("cornell", 64, 33),
                        ("spheres", 128, 17))
    for rate in ("1", "1/5", "1/20")
    for lat in (0, 128))

#: Unit options of the grid's units (``sim.cycle_bench.measure`` keywords).
UNITS = {"row": {"step": 5}, "cells": {"step": 8, "step_y": 8}}


def _key(point):
    unit, scene, w, h, rate, lat = point
    return f"{unit}/{scene}/{w}x{h}/r{rate}/lat{lat}"


def collect(points, path: Path, log=print, only_done=False) -> list:
    """Simulate every point not yet in ``path`` (JSON lines), append it, and return all runs
    of ``points`` (``only_done``: simulate nothing, return those in ``path``)."""
    from .cycle_bench import measure, scene_frame
    from cmdline import CommandError

    have = {}
    if path.exists():
        for number, line in enumerate(path.read_text().splitlines(), 1):
            try:
                run = json.loads(line)
                have[run["key"]] = run
            except (ValueError, TypeError, KeyError):
                raise CommandError(f"{path} line {number} is not a run of this command "
                                   f"(valid JSON with a 'key'); remove the line or the file"
                                   ) from None
    frames = {}
    for n, point in enumerate(points, 1):
        key = _key(point)
        if key in have or only_done:
            continue
        unit, scene, w, h, rate, lat = point
        if (scene, w, h) not in frames:
            frames[scene, w, h] = scene_frame(scene, w, h)
        t0 = time.perf_counter()
        r = measure(w, h, lat, scene=scene, frame=frames[scene, w, h], rate=rate, **UNITS[unit])
        run = {"key": key, "unit": unit, "scene": scene, "width": w, "height": h, "rate": rate,
               "latency": lat, "cycles": r["cycles"], "rays": r["rays"], "exact": r["exact"],
               **UNITS[unit], "seconds": round(time.perf_counter() - t0, 1)}
        have[key] = run
        path.parent.mkdir(parents=True, exist_ok=True)     # a cache of runs, kept between runs
        with path.open("a") as f:
            f.write(json.dumps(run) + "\n")
        log(f"[{n}/{len(points)}] {key}: {run['cycles']} cycles, {run['rays']} rays, "
            f"exact={run['exact']} ({run['seconds']} s)")
    return [have[_key(p)] for p in points if _key(p) in have]


def _rate(run) -> float:
    from .tracer_timing import rate_of
    return float(rate_of(run["rate"]))


def predict(run, row_unit=None, cells_unit=None) -> int:
    """The model's cycles of a run (a line of ``runs.jsonl``)."""
    from .frame_time import frame_cycles
    return frame_cycles(run["width"], run["height"], run["rays"], _rate(run), run["latency"],
                        step=run["step"], step_y=run.get("step_y", 0),
                        row_unit=row_unit, cells_unit=cells_unit)


def fit(runs, unit: str):
    """Least-squares constants (relative error, each constant >= 0, the shares <= 1, the
    overlap norm in 1..50) of
    ``unit`` (``"row"`` or ``"cells"``) over ``runs``; returns a ``RowUnitCycles`` or
    ``CellsUnitCycles``."""
    import dataclasses
    import numpy as np
    from scipy.optimize import least_squares
    from .frame_time import CELLS_UNIT, ROW_UNIT, CellsUnitCycles, RowUnitCycles
    cls, start = (RowUnitCycles, ROW_UNIT) if unit == "row" else (CellsUnitCycles, CELLS_UNIT)
    names = [f.name for f in dataclasses.fields(cls)]
    mine = [r for r in runs if r["unit"] == unit]
    measured = np.array([r["cycles"] for r in mine], dtype=float)

    def residuals(values):
        consts = cls(*values)
        kw = {"row_unit": consts} if unit == "row" else {"cells_unit": consts}
        return np.array([predict(r, **kw) for r in mine]) / measured - 1

    hi = [1.0 if n in ("waits_test_bound", "waits_issue_bound") else 50.0 if n == "overlap"
          else np.inf for n in names]
    lo = [1.0 if n == "overlap" else 0.0 for n in names]
    x0 = [min(max(getattr(start, n), low), h) for n, low, h in zip(names, lo, hi)]
    res = least_squares(residuals, x0, bounds=(lo, hi), diff_step=1e-3)
    return cls(*(round(float(v), 3) for v in res.x))


def main(argv=None) -> int:
    """Command-line entry point; exit status 0 when every run is bit-exact, 1 when not, 2 with
    one ``error:`` line on a bad argument or runs file, 130 on Ctrl-C."""
    from cmdline import guarded

    return guarded(_main)(argv)


def _main(argv) -> int:
    from cmdline import ArgumentParser, CommandError, check_path

    ap = ArgumentParser(prog="python -m sim.frame_time_fit", description=__doc__.split("\n")[0])
    ap.add_argument("--unit", choices=("row", "cells", "both"), default="both")
    ap.add_argument("--out", default="build/frame_time",
                    help="folder of runs.jsonl, the runs kept between calls (default build/frame_time)")
    ap.add_argument("--only-done", action="store_true",
                    help="simulate nothing: fit the runs already in runs.jsonl")
    a = ap.parse_args(argv)
    out = check_path(a.out, "--out")
    points = [p for p in GRID if a.unit in ("both", p[0])]
    runs = collect(points, out / "runs.jsonl", only_done=a.only_done)
    if not runs:
        raise CommandError(f"no runs in {out / 'runs.jsonl'} to fit (run without --only-done)")
    fitted = {u: fit(runs, u) for u in sorted({r["unit"] for r in runs})}
    for u, consts in fitted.items():
        print(f"fitted {u}: {consts}")
    print(f"{'run':<34} {'rays':>5} {'cycles':>7} {'model':>7} {'err':>6} {'fitted':>7} {'err':>6}")
    worst = 0.0
    for r in runs:
        kw = {"row_unit": fitted[r["unit"]]} if r["unit"] == "row" else \
            {"cells_unit": fitted[r["unit"]]}
        now, new = predict(r), predict(r, **kw)
        worst = max(worst, abs(now / r["cycles"] - 1))
        print(f"{r['key']:<34} {r['rays']:>5} {r['cycles']:>7} {now:>7} "
              f"{100 * (now / r['cycles'] - 1):>+5.1f}% {new:>7} {100 * (new / r['cycles'] - 1):>+5.1f}%")
    print(f"worst error of the model's constants: {100 * worst:.1f}%")
    return 0 if all(r["exact"] for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
