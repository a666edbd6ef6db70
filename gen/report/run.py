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
from .phases import run_hardware, run_sweep, run_timing

__all__ = ["run_report"]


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
def run_report(cfg: ReportConfig, log=print) -> dict:
    """Run the whole report; returns the recommendations.

    Parameters
    ----------
    cfg : ReportConfig
    log : callable
        Called with progress lines.
    """
    from .point_eval import SceneEvaluator
    from .recommend import recommend, write_recommendation
    from .reference_cache import ReferenceCache
    from .pareto_plots import plot_fronts
    from .plots import image_strip, plot_scene
    from .study_points import point_of_row

    t_start = time.perf_counter()
    cfg.out.mkdir(parents=True, exist_ok=True)
    cache = ReferenceCache(cfg.cache, cfg.width, cfg.height, cfg.encoding, also=cfg.cache_also)
    refs, ids = {}, {}
    for spec in cfg.scenes:
        frame, meta = cache.get(spec)
        refs[spec.name] = frame
        ids[spec.name] = cache.ids(spec)
        log(f"reference {spec.name}: {'cached' if meta['cached'] else 'rendered'} "
            f"({meta.get('render_seconds', 0):.1f} s to render)")
    t0 = time.perf_counter()
    rows, checks, sweep_stats = run_sweep(cfg, refs, log, ids)
    elapsed = {"sweep": time.perf_counter() - t0}
    t0 = time.perf_counter()
    timing = run_timing(cfg, rows, log)
    elapsed["timing"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    hw = run_hardware(cfg, rows, refs, log)
    elapsed["hw"] = time.perf_counter() - t0

    recs = recommend(rows, cfg.target)
    write_recommendation(cfg.out / "recommendation.json", recs, cfg.target, (cfg.width, cfg.height))
    t0 = time.perf_counter()
    for spec in cfg.scenes:
        rec = recs[spec.name]["overall"] or recs[spec.name]["hardware"]
        plot_scene(rows, spec.name, cfg.out / "plots" / f"{spec.name}.png",
                   recommended=rec["key"] if rec else None, target_flip=cfg.target.flip_max)
        plot_fronts(rows, spec.name, cfg.out / "plots" / f"{spec.name}_fronts.png",
                    target=cfg.target, recommended=rec["key"] if rec else None)
        if rec is None:  # no setting met the target: show the model point closest to it
            model = [r for r in rows if r["scene"] == spec.name
                     and r["method"] in MODES]
            best = min(model, key=lambda r: (r["share_over_25pct"], r["share_over_1pct"], r["rays"]))
            key, note = best["key"], "target NOT met; setting closest to it shown"
        else:
            key, note = rec["key"], "recommended"
        r = next(x for x in rows if x["key"] == key)
        p = point_of_row(r)
        out = next(iter(SceneEvaluator(refs[spec.name], ids[spec.name]).evaluate([p])))
        image_strip(refs[spec.name], out.frame, out.traced, cfg.out / "strips" / f"{spec.name}.png",
                    title=f"{spec.name}: {p.label} ({note}); rays {100 * r['ray_fraction']:.1f}%, "
                          f"> 1% {100 * r['share_over_1pct']:.3f}%, > 25% {100 * r['share_over_25pct']:.4f}%, "
                          f"FLIP {fmt(r['flip_mean'], '.4f')}")
    elapsed["plots"] = time.perf_counter() - t0
    elapsed["total"] = time.perf_counter() - t_start
    _write_tables(rows, cfg.out)
    (cfg.out / "run.json").write_text(json.dumps(_json_value(
        {"elapsed": elapsed, "sweep": sweep_stats, "timing": timing, "hardware": hw,
         "checks": {k: {"golden_run_seconds": v[0], "golden_run_calls": v[1]} for k, v in checks.items()},
         "target": cfg.target.as_dict(), "size": [cfg.width, cfg.height]}), indent=1) + "\n")
    write_markdown(cfg, rows, recs, timing, hw, checks, elapsed, sweep_stats, cfg.out / "REPORT.md")
    log(f"recommendation ({cfg.target.describe()}):")
    for spec in cfg.scenes:
        for kind in ("hardware", "overall"):
            e = recs[spec.name][kind]
            if e is None:
                log(f"  {spec.name:10s} {kind:8s}: no setting meets the target")
            else:
                m = e["metrics"]
                log(f"  {spec.name:10s} {kind:8s}: {e['key'].split('/', 1)[1]:40s} rays "
                    f"{100 * e['ray_fraction']:5.1f}%  > 1%: {100 * m['share_over_1pct']:.3f}%  "
                    f"> 25%: {100 * m['share_over_25pct']:.4f}%  FLIP {m['flip_mean']:.4f}")
    log(f"wrote {cfg.shown_out}/REPORT.md, points.csv, points.json, recommendation.json, plots/, strips/ "
        f"in {elapsed['total']:.0f} s")
    return recs
