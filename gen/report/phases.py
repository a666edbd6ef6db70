"""The phases of the study: the sweep over every point, the timing runs, the hardware check."""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from .config import ReportConfig

__all__ = ["run_sweep", "run_timing", "apply_timing", "run_hardware", "add_hw_times", "middle"]


def middle(values):
    v = sorted(values)
    return v[len(v) // 2]


# --------------------------------------------------------------------- phases
def _progress(cfg, total: int, desc: str):
    if not cfg.progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="task", file=sys.stderr, dynamic_ncols=True)


def _run_tasks(pool, tasks: list, cfg, desc: str, meanwhile=None) -> list:
    """Run ``(fn, scene, *args)`` tasks on the pool; their results in the tasks' order.
    ``meanwhile()`` runs in this process once they are queued."""
    futures = {pool.submit(*t): i for i, t in enumerate(tasks)}
    if meanwhile is not None:
        meanwhile()
    results = [None] * len(tasks)
    bar = _progress(cfg, len(tasks), desc)
    try:
        for fut in pool.as_completed(futures):
            results[futures[fut]] = fut.result()
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return results


def _shown_points(cfg, rows: list) -> dict:
    """The points whose FLIP and SSIM the report shows: per scene and method the point with
    the fewest rays meeting the target (or the closest to it), the recommendations and the
    full reference. ``{key: row}``."""
    from .goal_tables import fewest_rays
    from .recommend import recommend

    out = {}
    for spec in cfg.scenes:
        for _, r in fewest_rays(rows, spec.name, cfg.target).values():
            out[r["key"]] = r
    for rec in recommend(rows, cfg.target).values():
        for kind in ("overall", "hardware", "paper"):
            if rec[kind] is not None:
                key = rec[kind]["key"]
                out[key] = next(r for r in rows if r["key"] == key)
    return out


def _checked_points(cfg, rows: list) -> list:
    """One ``fixed`` and one ``variable`` point per scene (paper's options, last fill, the
    middle step, the fewest rays meeting the target or else the largest tolerance tried),
    checked against golden.run."""
    from .study_points import point_of_row

    out = []
    for spec in cfg.scenes:
        for mode in ("fixed", "variable"):
            mine = [r for r in rows if r["scene"] == spec.name and r["variant"] == mode
                    and r["fill"] == cfg.grid.fills[-1]]
            if not mine:
                continue
            s_mid = middle(sorted({r["step"] for r in mine}))
            at = [r for r in mine if r["step"] == s_mid]
            met = [r for r in at if cfg.target.met_by(r)]
            pick = min(met, key=lambda r: r["rays"]) if met else max(at, key=lambda r: r["eps"])
            out.append(point_of_row(pick))
    return out


def run_sweep(cfg: ReportConfig, refs: dict, log, ids: dict | None = None,
              meanwhile=None) -> tuple[list, dict, dict]:
    """Evaluate every line of the study; returns rows, golden.run checks and statistics.

    Every line (method, fill, step) of ``cfg.grid`` on every scene is a task: its tolerance
    searched (or its grid of tolerances) with the cheap errors. Then FLIP and SSIM of the
    points the report shows (:func:`_shown_points`) and the shortcut checks. ``meanwhile()``
    runs in this process while the workers search (the timing runs).
    """
    from .line_tasks import check_shortcut, evaluate_line, evaluate_points, perceptual_errors
    from .study_points import point_of_row
    from .task_pool import TaskPool

    ids = ids or {}
    srgb = cfg.encoding == "srgb"
    pool = TaskPool({n: (refs[n], ids.get(n)) for n in refs}, cfg.jobs, cfg.scheduler)
    log(f"evaluating on {pool.where}")
    t0 = time.perf_counter()
    try:
        tasks = [(evaluate_points, s.name, [cfg.grid.full_point(s.name)], cfg.target, srgb)
                 for s in cfg.scenes]
        tasks += [(evaluate_line, s.name, line, cfg.target, srgb)
                  for s in cfg.scenes for line in cfg.grid.lines(s.name)]
        results = _run_tasks(pool, tasks, cfg, "sweep", meanwhile)
        order = {s.name: i for i, s in enumerate(cfg.scenes)}
        rows = sorted((r for rs in results for r in rs), key=lambda r: order[r["scene"]])
        t_lines = time.perf_counter() - t0
        shown = [r for r in _shown_points(cfg, rows).values() if r.get("flip_mean") is None]
        errs = _run_tasks(pool, [(perceptual_errors, r["scene"], point_of_row(r), srgb)
                                 for r in shown], cfg, "FLIP")
        by_hash = {(r["scene"], r["frame_hash"]): e for r, e in zip(shown, errs)}
        for r in rows:
            r.update(by_hash.get((r["scene"], r["frame_hash"]), {}))
        points = _checked_points(cfg, rows)
        checks = dict(zip((p.key for p in points), _run_tasks(
            pool, [(check_shortcut, p.scene, p) for p in points], cfg, "checks")))
    finally:
        pool.close()
    first_of: dict = {}
    for r in rows:
        r["same_frame_as"] = first_of.get((r["scene"], r["frame_hash"]), "")
        first_of.setdefault((r["scene"], r["frame_hash"]), r["key"])
    stats = {"points": len(rows), "lines": len(tasks) - len(cfg.scenes),
             "searched": cfg.grid.searched, "perceptual_points": len(shown),
             "where": pool.where, "workers": pool.jobs,
             "line_seconds": t_lines, "seconds": time.perf_counter() - t0}
    log(f"sweep: {stats['lines']} lines, {len(rows)} points in {t_lines:.0f} s, FLIP and SSIM "
        f"of {len(shown)} of them; on {pool.where}")
    return rows, checks, stats


def run_timing(cfg: ReportConfig, log) -> dict:
    """Measure the tracing subset of every scene and fit its tracing-time model."""
    import golden
    from tracer import Tracer

    from .baselines import naive_params
    from .trace_timing import TraceTimeModel, default_timing_points, measure_full, measure_point

    out: dict = {}
    for spec in cfg.scenes:
        t0 = time.perf_counter()
        tracer = Tracer(spec.build(), cfg.width, cfg.height, encoding=cfg.encoding)
        meas = [measure_full(tracer, cfg.grid.full_point(spec.name).key, cfg.repeats)]
        if cfg.timing:
            for p in default_timing_points(spec.name):
                if p.method == "naive":
                    params = naive_params(cfg.width, cfg.height, p.step)
                else:
                    params = golden.Params(width=cfg.width, height=cfg.height, step=p.step,
                                           eps=p.eps, fill=p.fill, mode=p.method)
                meas.append(measure_point(tracer, p.key, params, cfg.repeats))
        fit = TraceTimeModel(meas)
        out[spec.name] = {"measurements": [m.as_dict() for m in meas], "fit": fit.as_dict(),
                          "seconds": time.perf_counter() - t0}
        log(f"timing {spec.name}: {len(meas)} measured runs, {fit.seconds_per_ray * 1e6:.2f} us/ray "
            f"+ {fit.seconds_per_off_grid_ray * 1e6:.2f} us/off-grid ray, "
            f"{fit.seconds_per_call * 1e3:.3f} ms/call, fit within {100 * fit.max_rel_error:.0f}%")
    return out


def apply_timing(rows: list, timing: dict) -> None:
    """Give every row its tracing and wall time: measured where the row was measured (same
    key and rays), else from its scene's fit."""
    for r in rows:
        t = timing[r["scene"]]
        m = next((m for m in t["measurements"] if m["key"] == r["key"]), None)
        if m is not None and m["rays"] == r["rays"]:
            r["trace_seconds"], r["time_source"] = m["trace_seconds"], "measured"
            if r["method"] != "full":
                r["model_seconds"] = m["model_seconds"]
        else:
            fit = t["fit"]
            r["trace_seconds"] = (fit["seconds_per_ray"] * r["rays"]
                                  + fit["seconds_per_off_grid_ray"] * r["off_grid_rays"]
                                  + fit["seconds_per_call"] * r["trace_calls"])
            r["time_source"] = "modelled"
        r["wall_seconds"] = r["trace_seconds"] + (r["model_seconds"] or 0.0)


def add_hw_times(rows: list, width: int, height: int, rate: float, model=None) -> None:
    """Give each row its hardware cycles and frame times (the frame-time model of its unit,
    :meth:`gen.report.hw_cycles.CycleModel.row_cycles`, at ``rate`` and at 1)."""
    from .hw_cycles import CycleModel

    model = CycleModel() if model is None else model
    for r in rows:
        r["hw_cycles"] = model.row_cycles(r, width, height, rate)
        r["hw_frame_ms"] = 1e3 * r["hw_cycles"] / model.clock_hz
        r["hw_frame_ms_r1"] = 1e3 * model.row_cycles(r, width, height, 1.0) / model.clock_hz


def run_hardware(cfg: ReportConfig, refs: dict, log) -> dict:
    """The cycle model, checked against Amaranth simulations of a crop of the first scene, for
    each unit build of :data:`gen.report.hw_cycles.CHECKED_UNITS`."""
    from sim.frame_time import CELLS_UNIT, ROW_UNIT
    from .hw_cycles import CHECKED_UNITS, CycleModel, simulate_cycles, unit_flags

    model = CycleModel()
    sims = []
    if cfg.hw_sim:
        frame = refs[cfg.scenes[0].name]
        # A 64x16 crop of the first scene's reference (its middle rows).
        h0 = max(0, frame.shape[0] // 2 - 8)
        crop = np.ascontiguousarray(frame[h0:h0 + 16, :64]) if frame.shape[1] >= 64 else None
        if crop is not None and crop.shape == (16, 64):
            for name, step, options in CHECKED_UNITS:
                for rate in (1.0, cfg.tracer_rate):
                    sim = simulate_cycles(crop, step, 8, "linear", rate, **options)
                    sim["unit"] = name
                    sim["flags"] = unit_flags(options)
                    sims.append(sim)
                    log(f"hardware check 64x16 {name} r={rate:g}: simulated {sim['cycles']} "
                        f"cycles, model {sim['model_cycles']}, exact={sim['exact']} "
                        f"({sim['seconds']:.0f} s)")
    return {"model": {"latency": model.latency, "clock_hz": model.clock_hz,
                      "row_unit": dataclasses.asdict(ROW_UNIT),
                      "cells_unit": dataclasses.asdict(CELLS_UNIT)},
            "rate": cfg.tracer_rate, "simulations": sims}
