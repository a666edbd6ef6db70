"""One whole run of the image-quality study: :func:`run_report`."""

from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from contract import MODES

from .config import CSV_COLUMNS, ReportConfig
from .markdown import fmt, write_markdown
from .phases import add_hw_times, apply_timing, run_hardware, run_sweep, run_timing

__all__ = ["run_report", "write_outputs", "references"]


def _json_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return "inf" if v > 0 else ("-inf" if v < 0 else "nan")
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return _json_value(float(v))
    if isinstance(v, dict):
        return {k: _json_value(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_value(x) for x in v]
    return v


def _write_tables(rows: list, out: Path) -> None:
    with open(out / "points.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            w.writerow(["" if r.get(c) is None else r.get(c) for c in CSV_COLUMNS])
    (out / "points.json").write_text(json.dumps(_json_value(rows), indent=0) + "\n")


# ---------------------------------------------------------------------- run
def references(cfg: ReportConfig, log) -> tuple[dict, dict]:
    """The reference frames and ID words of every scene, from the cache or rendered now."""
    from .reference_cache import ReferenceCache

    cache = ReferenceCache(cfg.cache, cfg.width, cfg.height, cfg.encoding, also=cfg.cache_also)
    refs, ids = {}, {}
    for spec in cfg.scenes:
        frame, meta = cache.get(spec)
        refs[spec.name] = frame
        ids[spec.name] = cache.ids(spec)
        log(f"reference {spec.name}: {'cached' if meta['cached'] else 'rendered'} "
            f"({meta.get('render_seconds', 0):.1f} s to render)")
    return refs, ids


def run_report(cfg: ReportConfig, log=print) -> dict:
    """Run the whole report; returns the recommendations.

    Parameters
    ----------
    cfg : ReportConfig
    log : callable
        Called with progress lines.
    """
    t_start = time.perf_counter()
    cfg.out.mkdir(parents=True, exist_ok=True)
    refs, ids = references(cfg, log)
    side: dict = {}

    def meanwhile():  # in this process, while the workers evaluate the lines
        t0 = time.perf_counter()
        side["timing"] = run_timing(cfg, log)
        side["timing_seconds"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        side["hw"] = run_hardware(cfg, refs, log)
        side["hw_seconds"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    rows, checks, sweep_stats = run_sweep(cfg, refs, log, ids, meanwhile)
    elapsed = {"sweep": time.perf_counter() - t0, "timing": side["timing_seconds"],
               "hw": side["hw_seconds"]}
    apply_timing(rows, side["timing"])
    add_hw_times(rows, cfg.width, cfg.height, cfg.tracer_rate)
    study = {"rows": rows, "timing": side["timing"], "hardware": side["hw"], "checks": checks,
             "elapsed": elapsed, "sweep": sweep_stats}
    return write_outputs(cfg, study, refs, ids, log, t_start)


def _pictures(cfg: ReportConfig, rows: list, recs: dict, refs: dict, ids: dict) -> dict:
    """The Pareto plots, the image strip and the error maps of every scene; returns what
    each method leaves wrong, ``{scene: {method: {"row", "met", "regions", "png"}}}``."""
    from .goal_tables import fewest_rays
    from .misses import save_error_map, wrong_regions
    from .pareto_plots import plot_fronts
    from .plots import image_strip
    from .point_eval import SceneEvaluator
    from .study_points import point_of_row

    misses: dict = {}
    for spec in cfg.scenes:
        name = spec.name
        plot_fronts(rows, name, cfg.out / "plots" / f"{name}_fronts.png", target=cfg.target,
                    recs=recs[name])
        ev = SceneEvaluator(refs[name], ids[name])
        table = fewest_rays(rows, name, cfg.target)
        misses[name] = {}
        for method, (met, r) in sorted(table.items()):
            out = next(iter(ev.evaluate([point_of_row(r)])))
            png = f"errors/{name}/{method}.png"
            save_error_map(cfg.out / png, refs[name], out.frame)
            misses[name][method] = {"row": r, "met": met, "png": png,
                                    "regions": wrong_regions(refs[name], out.frame)}
        rec = recs[name]["overall"] or recs[name]["hardware"]
        if rec is None:  # no setting met the target: show the model point closest to it
            model = [(ok, r) for ok, r in table.values() if r["method"] in MODES]
            r = min((r for _, r in model), key=lambda r: (r["share_over_25pct"], r["share_over_1pct"], r["rays"]))
            note = "target NOT met; setting closest to it shown"
        else:
            r, note = next(x for x in rows if x["key"] == rec["key"]), "recommended"
        p = point_of_row(r)
        out = next(iter(ev.evaluate([p])))
        image_strip(refs[name], out.frame, out.traced, cfg.out / "strips" / f"{name}.png",
                    title=f"{name}: {p.label} ({note}); rays {100 * r['ray_fraction']:.1f}%, "
                          f"> 1% {100 * r['share_over_1pct']:.3f}%, > 25% {100 * r['share_over_25pct']:.4f}%, "
                          f"FLIP {fmt(r['flip_mean'], '.4f')}")
    return misses


def write_outputs(cfg: ReportConfig, study: dict, refs: dict, ids: dict, log=print,
                  t_start: float | None = None) -> dict:
    """Write every file of the report from a study's results; returns the recommendations.

    Parameters
    ----------
    cfg : ReportConfig
    study : dict
        ``rows`` (one per point), ``timing``, ``hardware``, ``checks``, ``elapsed`` and
        ``sweep`` (statistics) of :func:`run_report`'s phases, or as read back from an
        earlier run's ``points.json`` and ``run.json`` (:mod:`gen.report.rebuild`).
    refs, ids : dict
        Reference frames and ID words per scene (for the strips).
    log : callable
    t_start : float or None
        ``time.perf_counter()`` at the start of the run: the plots' and the total
        time are recorded then; None (a rebuild) keeps the study's ``elapsed``.
    """
    from .recommend import recommend, write_recommendation

    rows, elapsed = study["rows"], dict(study["elapsed"])
    recs = recommend(rows, cfg.target)
    write_recommendation(cfg.out / "recommendation.json", recs, cfg.target, (cfg.width, cfg.height),
                         cfg.encoding)
    t0 = time.perf_counter()
    misses = _pictures(cfg, rows, recs, refs, ids)
    if t_start is not None:
        elapsed["plots"] = time.perf_counter() - t0
        elapsed["total"] = time.perf_counter() - t_start
    _write_tables(rows, cfg.out)
    checks = study["checks"]
    (cfg.out / "run.json").write_text(json.dumps(_json_value(
        {"elapsed": elapsed, "sweep": study["sweep"], "timing": study["timing"],
         "hardware": study["hardware"],
         "checks": {k: {"golden_run_seconds": v[0], "golden_run_calls": v[1]} for k, v in checks.items()},
         "target": cfg.target.as_dict(), "size": [cfg.width, cfg.height],
         "argv": list(cfg.argv)}), indent=1) + "\n")
    write_markdown(cfg, rows, recs, study["timing"], study["hardware"], checks, elapsed,
                   study["sweep"], misses, cfg.out / "REPORT.md")
    _log_recommendations(cfg, recs, log)
    log(f"wrote {cfg.shown_out}/REPORT.md, points.csv, points.json, recommendation.json, plots/, strips/ "
        f"in {time.perf_counter() - (t_start if t_start is not None else t0):.0f} s")
    return recs


def _log_recommendations(cfg: ReportConfig, recs: dict, log) -> None:
    log(f"recommendation ({cfg.target.describe()}):")
    for spec in cfg.scenes:
        for kind in ("paper", "hardware", "overall"):
            e = recs[spec.name][kind]
            if e is None:
                log(f"  {spec.name:10s} {kind:8s}: no setting meets the target")
            else:
                m = e["metrics"]
                flip = "n/a" if m.get("flip_mean") is None else f"{m['flip_mean']:.4f}"
                log(f"  {spec.name:10s} {kind:8s}: {e['key'].split('/', 1)[1]:40s} rays "
                    f"{100 * e['ray_fraction']:5.1f}%  > 1%: {100 * m['share_over_1pct']:.3f}%  "
                    f"> 25%: {100 * m['share_over_25pct']:.4f}%  FLIP {flip}")
