"""Rewrite a report from the stored results of an earlier run: :func:`rebuild_report`.

A run of ``python -m gen.report`` keeps every point in ``points.json`` and the timing
measurements, the hardware check and the run's statistics in ``run.json``. Nothing
the sweep computed depends on how the report presents or chooses among the points,
so ``python -m gen.report --from-run DIR`` re-reads those two files and writes
``REPORT.md``, ``recommendation.json``, the plots, strips and error maps again with
the present code (the reference frames come from the reference cache, rendered afresh
only if the tracer changed), without evaluating the lines again; the hardware times come
from the present cycle model. A study with lines the earlier run did not have is
refused (:class:`RebuildError`, as a size or scenes mismatch is).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .config import ReportConfig

__all__ = ["load_study", "rebuild_report", "RebuildError"]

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


def _refuse_missing_lines(cfg: ReportConfig, study: dict, folder) -> None:
    """Raise :class:`RebuildError` when ``cfg.grid`` has lines the stored run lacks."""
    have = {r.get("line") for r in study["rows"]}
    missing = [ln.label for s in cfg.scenes for ln in cfg.grid.lines(s.name) if ln.label not in have]
    if missing:
        made = " ".join(study["argv"]) or "(not recorded)"
        raise RebuildError(
            f"{str(folder)!r} lacks {len(missing)} lines of the study asked for (e.g. "
            f"{missing[0]}): give the flags of that run (its arguments: {made})")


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
    _refuse_missing_lines(cfg, study, folder)
    cfg.rebuilt_from = list(cfg.argv)
    cfg.argv = study.pop("argv")
    cfg.out.mkdir(parents=True, exist_ok=True)
    refs, ids = references(cfg, log)
    log(f"rebuilding from {len(study['rows'])} stored points of {folder}")
    from .phases import add_hw_times  # the present cycle model's, not the stored run's

    add_hw_times(study["rows"], cfg.width, cfg.height, float(study["hardware"]["rate"]))
    return write_outputs(cfg, study, refs, ids, log)
