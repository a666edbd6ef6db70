"""Rewrite a report from the stored results of an earlier run: :func:`rebuild_report`.

A run of ``python -m gen.report`` keeps every point in ``points.json`` and the timing
measurements, the hardware check and the run's statistics in ``run.json``. Nothing
the sweep computed depends on how the report presents or chooses among the points,
so ``python -m gen.report --from-run DIR`` re-reads those two files and writes
``REPORT.md``, ``recommendation.json``, the plots and the strips again with the
present code (the reference frames come from the reference cache, rendered afresh
only if the tracer changed), without the 25 minutes of the sweep. A grid with points
the earlier run did not have is refused (:class:`RebuildError`, as a size or scenes
mismatch is), unless ``--complete-grid`` asks to evaluate them now
(:func:`complete_study`: rays, frames and errors exactly as in a run; their
tracing time modelled with the earlier run's per-scene fit, their hardware time
from the cycle model); stored points the grid no longer has are kept.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .config import ReportConfig

__all__ = ["load_study", "complete_study", "rebuild_report", "RebuildError"]

_NON_FINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


class RebuildError(ValueError):
    """An earlier run's results are missing, unreadable or do not fit the configuration."""


def _number(value):
    """Undo the JSON spelling of non-finite floats (PSNR of identical frames is ``"inf"``)."""
    return _NON_FINITE.get(value, value) if isinstance(value, str) else value


def _read(path: Path) -> object:
    if not path.is_file():
        raise RebuildError(f"{str(path)!r} does not exist: --from-run needs the folder of an "
                           f"earlier python -m gen.report run (points.json and run.json)")
    try:
        return json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RebuildError(f"{str(path)!r} is not valid JSON: {exc}") from None


def load_study(folder: str | Path, cfg: ReportConfig) -> dict:
    """The results of an earlier run in ``folder``, checked against ``cfg``.

    Returns
    -------
    dict
        ``rows``, ``timing``, ``hardware``, ``checks``, ``elapsed``, ``sweep`` (as
        :func:`gen.report.run.write_outputs` takes them) and ``argv`` (the earlier
        run's command line, ``[]`` if it did not record one).

    Raises
    ------
    RebuildError
        If a file is missing or unreadable, or its frame size or scenes are not
        those of ``cfg`` (the message names both).
    """
    from .metrics import ERROR_KEYS

    folder = Path(folder)
    rows = _read(folder / "points.json")
    run = _read(folder / "run.json")
    if not isinstance(rows, list) or not isinstance(run, dict):
        raise RebuildError(f"{str(folder)!r}: points.json must hold a list and run.json an object")
    size = [cfg.width, cfg.height]
    if run.get("size") != size:
        raise RebuildError(f"{str(folder)!r} is a {run.get('size')} run; the report asked for "
                           f"{size[0]}x{size[1]} (give --size to match)")
    stored = sorted({r.get("scene") for r in rows})
    wanted = sorted(s.name for s in cfg.scenes)
    if stored != wanted:
        raise RebuildError(f"{str(folder)!r} has the scenes {', '.join(map(str, stored))}; the "
                           f"report asked for {', '.join(wanted)} (give --scenes to match)")
    for r in rows:
        for k in ERROR_KEYS:
            r[k] = _number(r.get(k))
    checks = {k: (v["golden_run_seconds"], v["golden_run_calls"])
              for k, v in (run.get("checks") or {}).items()}
    try:
        return {"rows": rows, "timing": run["timing"], "hardware": run["hardware"],
                "checks": checks, "elapsed": run["elapsed"], "sweep": run["sweep"],
                "argv": list(run.get("argv") or [])}
    except KeyError as exc:
        raise RebuildError(f"{str(folder / 'run.json')!r} has no {exc} entry") from None


def complete_study(cfg: ReportConfig, study: dict, refs: dict, ids: dict, log=print) -> int:
    """Evaluate the points of ``cfg.grid`` that ``study`` lacks and add them; returns how many.

    The new rows are those of a run (:func:`gen.report.phases.run_sweep`), with
    ``time_source = "modelled"`` from the study's fit of their scene and the hardware
    times of :func:`gen.report.phases.add_hw_times`, placed after the other rows of their scene.
    """
    from .phases import add_hw_times, run_sweep

    have = {r["key"] for r in study["rows"]}
    grid = {s.name: cfg.grid.points(s.name) for s in cfg.scenes}
    missing = {name: [p for p in pts if p.key not in have] for name, pts in grid.items()}
    n = sum(len(v) for v in missing.values())
    if n == 0:
        return 0
    log(f"evaluating {n} points of the grid the stored run does not have")
    rows, checks, stats = run_sweep(cfg, refs, log, ids, points=missing)
    for r in rows:
        fit = study["timing"][r["scene"]]["fit"]
        r["trace_seconds"] = (fit["seconds_per_ray"] * r["rays"]
                              + fit["seconds_per_off_grid_ray"] * r["off_grid_rays"]
                              + fit["seconds_per_call"] * r["trace_calls"])
        r["time_source"] = "modelled"
        r["wall_seconds"] = r["trace_seconds"] + (r["model_seconds"] or 0.0)
    add_hw_times(rows, cfg.width, cfg.height, float(study["hardware"]["rate"]))
    scene_at = {name: i for i, name in enumerate(grid)}
    study["rows"] = sorted(study["rows"] + rows,  # stable: each scene's new rows after its others
                           key=lambda r: scene_at.get(r["scene"], len(scene_at)))
    study["checks"].update(checks)
    sweep = dict(study["sweep"])
    for k in ("points", "distinct_frames", "delta_frames", "metric_cpu_seconds"):
        sweep[k] = sweep.get(k, 0) + stats[k]
    sweep["completed_points"] = sweep.get("completed_points", 0) + n
    study["sweep"] = sweep
    return n


def _refuse_missing_points(cfg: ReportConfig, study: dict, folder) -> None:
    """Raise :class:`RebuildError` when ``cfg.grid`` has points the stored run lacks."""
    have = {r["key"] for r in study["rows"]}
    missing = [p.key for s in cfg.scenes for p in cfg.grid.points(s.name) if p.key not in have]
    if missing:
        made = " ".join(study["argv"]) or "(not recorded)"
        raise RebuildError(
            f"{str(folder)!r} lacks {len(missing)} points of the grid asked for (e.g. "
            f"{missing[0]}): give the grid flags of that run (its arguments: {made}), or "
            f"--complete-grid to evaluate the missing points")


def rebuild_report(cfg: ReportConfig, folder: str | Path, log=print) -> dict:
    """Write the report of ``cfg`` from the results stored in ``folder``.

    ``cfg.argv`` becomes the earlier run's command line (the report's *Reproduce*
    section gives it), ``cfg.rebuilt_from`` the command line of this rebuild.

    Returns
    -------
    dict
        The recommendations (:func:`gen.report.recommend.recommend`).
    """
    from .run import references, write_outputs

    study = load_study(folder, cfg)
    if not cfg.complete_grid:
        _refuse_missing_points(cfg, study, folder)
    cfg.rebuilt_from = list(cfg.argv)
    cfg.argv = study.pop("argv")
    cfg.out.mkdir(parents=True, exist_ok=True)
    refs, ids = references(cfg, log)
    log(f"rebuilding from {len(study['rows'])} stored points of {folder}")
    complete_study(cfg, study, refs, ids, log)
    # the hardware times come from the current cycle model (not the stored run's)
    from .phases import add_hw_times
    add_hw_times(study["rows"], cfg.width, cfg.height, float(study["hardware"]["rate"]))
    return write_outputs(cfg, study, refs, ids, log)
