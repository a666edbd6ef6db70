"""The phases of the study: the sweep over every point, the timing runs, the hardware check."""

from __future__ import annotations

import hashlib
import sys
import time

import numpy as np

from .config import ReportConfig
from .metric_pool import MetricPool

__all__ = ["run_sweep", "run_timing", "run_hardware", "add_hw_times", "frame_digest", "middle"]


def frame_digest(frame: np.ndarray) -> str:
    return hashlib.blake2b(np.ascontiguousarray(frame).tobytes(), digest_size=10).hexdigest()


def middle(values):
    v = sorted(values)
    return v[len(v) // 2]


# --------------------------------------------------------------------- phases
def run_sweep(cfg: ReportConfig, refs: dict, log, ids: dict | None = None,
              points: dict | None = None) -> tuple[list, dict]:
    """Evaluate every point; returns rows and golden.run check times.

    ``ids`` maps a scene to its per-pixel ID words (points with ``id_bits``);
    ``points`` maps a scene to the points to evaluate (default: the grid's).
    """
    from .metrics import rows_to_update
    from .point_eval import SceneEvaluator
    from .trace_timing import off_grid_rays

    pool = MetricPool(refs, cfg.jobs, cfg.encoding == "srgb", getattr(cfg, "scheduler", None))
    rows: list = []
    checks: dict = {}
    if points is None:
        points = {spec.name: cfg.grid.points(spec.name) for spec in cfg.scenes}
    total = sum(len(points.get(spec.name, ())) for spec in cfg.scenes)
    bar = None
    s_mid, e_mid = middle(cfg.grid.steps), middle(cfg.grid.eps)
    try:
        if cfg.progress:    # in the try: Ctrl-C at any time closes the bar's line
            from tqdm import tqdm

            bar = tqdm(total=total, desc="sweep", unit="pt", file=sys.stderr, dynamic_ncols=True)
            pool.on_rows_done = bar.update
        for spec in cfg.scenes:
            ev = SceneEvaluator(refs[spec.name], (ids or {}).get(spec.name))
            first_of: dict = {}
            last: dict = {}  # (method, fill) -> (frame, hash) of the last frame submitted
            for out in ev.evaluate(points.get(spec.name, ())):
                p = out.point
                if (p.method in ("fixed", "variable") and not p.options and p.fill == cfg.grid.fills[-1]
                        and p.step == s_mid and p.eps == e_mid):
                    checks[p.key] = ev.check_against_golden(out)
                digest = frame_digest(out.frame)
                acc = out.accounting
                row = dict(p.as_dict(), key=p.key, width=cfg.width, height=cfg.height,
                           rays=out.rays, ray_fraction=out.ray_fraction,
                           ok_segments=acc["ok_segments"], failed_tests=acc["failed_tests"],
                           trace_calls=out.trace_calls, model_seconds=out.model_seconds,
                           off_grid_rays=off_grid_rays(out.traced, p.step),
                           pairs_share_below_1pct=acc["share_below_1pct"],
                           pairs_share_above_25pct=acc["share_above_25pct"],
                           frame_hash=digest, same_frame_as=first_of.get(digest, ""))
                first_of.setdefault(digest, p.key)
                rows.append(row)
                base = None
                prev = last.get((p.variant, p.fill))
                if prev is not None and not pool.known(digest):
                    fr, sr = rows_to_update(prev[0], out.frame)
                    if fr.size <= cfg.height // 2:
                        base = (prev[1], fr, sr)
                pool.submit(digest, spec.name, out.frame, base)
                last[(p.variant, p.fill)] = (out.frame, digest)
                pool.poll()
                if bar is not None:
                    bar.set_postfix_str(spec.name, refresh=False)
        pool.drain()
    finally:
        if bar is not None:
            bar.close()
        pool.close()
    for row in rows:
        row.update(pool.metrics(row["frame_hash"], cfg.width))
    stats = {"points": len(rows), "distinct_frames": pool.computed, "delta_frames": pool.deltas,
             "metric_cpu_seconds": pool.cpu_seconds}
    log(f"sweep: {len(rows)} points, {pool.computed} distinct frames ({pool.deltas} of them as "
        f"row deltas), {pool.cpu_seconds:.0f} s of metric CPU time")
    return rows, checks, stats


def run_timing(cfg: ReportConfig, rows: list, log) -> dict:
    """Measure the tracing subset per scene and fill in every point's wall time."""
    import golden
    from tracer import Tracer

    from .baselines import naive_params
    from .study_points import SweepPoint
    from .trace_timing import TraceTimeModel, default_timing_points, measure_full, measure_point

    by_key = {r["key"]: r for r in rows}
    out: dict = {}
    for spec in cfg.scenes:
        t0 = time.perf_counter()
        tracer = Tracer(spec.build(), cfg.width, cfg.height, encoding=cfg.encoding)
        full_key = SweepPoint(spec.name, "full", "none", 1, None).key
        meas = [measure_full(tracer, full_key, cfg.repeats)]
        if cfg.timing:
            for p in default_timing_points(spec.name, cfg.grid.steps, cfg.grid.eps):
                if p.key not in by_key:
                    continue
                if p.method == "naive":
                    params = naive_params(cfg.width, cfg.height, p.step)
                else:
                    params = golden.Params(width=cfg.width, height=cfg.height, step=p.step,
                                           eps=p.eps, fill=p.fill, mode=p.method)
                meas.append(measure_point(tracer, p.key, params, cfg.repeats))
        fit = TraceTimeModel(meas)
        for m in meas:
            r = by_key.get(m.key)
            if r is not None:
                if r["rays"] != m.rays:
                    raise RuntimeError(f"{m.key}: on-demand run traced {m.rays} rays, "
                                       f"the cached evaluation {r['rays']}")
                r["trace_seconds"] = m.trace_seconds
                if m.key != full_key:
                    r["model_seconds"] = m.model_seconds
                r["time_source"] = "measured"
        for r in rows:
            if r["scene"] == spec.name and r.get("time_source") != "measured":
                r["trace_seconds"] = fit.predict(r["rays"], r["trace_calls"], r["off_grid_rays"])
                r["time_source"] = "modelled"
        out[spec.name] = {"measurements": [m.as_dict() for m in meas], "fit": fit.as_dict(),
                          "seconds": time.perf_counter() - t0}
        log(f"timing {spec.name}: {len(meas)} measured runs, {fit.seconds_per_ray * 1e6:.2f} us/ray "
            f"+ {fit.seconds_per_off_grid_ray * 1e6:.2f} us/off-grid ray, "
            f"{fit.seconds_per_call * 1e3:.3f} ms/call, fit within {100 * fit.max_rel_error:.0f}%")
    for r in rows:
        r["wall_seconds"] = r["trace_seconds"] + (r["model_seconds"] or 0.0)
    return out


def add_hw_times(rows: list, width: int, height: int, rate: float, model=None) -> None:
    """Give each row its hardware cycles and frame times (the cycle model at ``rate`` and 1;
    a refine2d row at the refine2d unit's cycles per pixel)."""
    from .hw_cycles import CycleModel, pixel_cycles_of

    model = CycleModel() if model is None else model
    for r in rows:
        pc = pixel_cycles_of(r.get("method", ""))
        r["hw_cycles"] = model.cycles(width, height, r["rays"], rate, pc)
        r["hw_frame_ms"] = 1e3 * r["hw_cycles"] / model.clock_hz
        r["hw_frame_ms_r1"] = 1e3 * model.seconds(width, height, r["rays"], 1.0, pc)


def run_hardware(cfg: ReportConfig, rows: list, refs: dict, log) -> dict:
    from .hw_cycles import CycleModel, simulate_cycles

    model = CycleModel()
    sims = []
    if cfg.hw_sim:
        frame = refs[cfg.scenes[0].name]
        # A 64x16 crop of the first scene's reference (its middle rows).
        h0 = max(0, frame.shape[0] // 2 - 8)
        crop = np.ascontiguousarray(frame[h0:h0 + 16, :64]) if frame.shape[1] >= 64 else None
        if crop is not None and crop.shape == (16, 64):
            for rate in (1.0, cfg.tracer_rate):
                sim = simulate_cycles(crop, 5, 8, "linear", rate)
                sim["model_cycles"] = model.cycles(64, 16, sim["rays"], rate)
                sims.append(sim)
                log(f"hardware check 64x16 r={rate:g}: simulated {sim['cycles']} cycles, "
                    f"model {sim['model_cycles']}, exact={sim['exact']} ({sim['seconds']:.0f} s)")
    add_hw_times(rows, cfg.width, cfg.height, cfg.tracer_rate, model)
    return {"model": {"c0": model.c0, "c1": model.c1, "clock_hz": model.clock_hz},
            "rate": cfg.tracer_rate, "simulations": sims}
