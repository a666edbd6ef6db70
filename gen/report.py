"""Image error against run time: ``python -m gen.report`` (``make report``).

Sweeps the built-in scenes (and any mesh file given) over mode, fill, step
and tolerance, with the baselines (full tracing, naive subsampling, the
paper's literal Fig. 1 fill), and writes to ``build/report/``:

* ``REPORT.md`` -- the tables: the paper's own figures per scene, the
  recommendation, the Pareto front, the baselines, the timing measurements
  and fits, the hardware cycle model and its check;
* ``points.csv`` and ``points.json`` -- every point;
* ``recommendation.json`` -- per scene the setting with the fewest rays
  meeting the quality target (``python -m gen.verilog --from-report FILE
  --scene NAME`` reads it, see :func:`gen.recommend.load_recommendation`);
* ``plots/<scene>.png`` -- FLIP and PSNR against rays and wall time;
* ``strips/<scene>.png`` -- reference, interpolated, error map, traced mask
  of the recommended setting.

What is measured and what is modelled: rays, frames and every error metric
are exact for every point (the golden model run on the cached reference
frame; a pixel's colour does not depend on which others are traced). The
tracing wall time is measured (golden model with the real tracer answering
on demand, median of ``--repeats`` runs) on a documented subset per scene,
and modelled for the rest from a per-scene fit
``a * rays + c * off_grid + b * calls`` of those measurements. The hardware frame time is the cycle model of
:mod:`gen.hw_cycles`, checked against Amaranth simulations of small frames.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import os
import platform
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

import numpy as np

__all__ = ["build_parser", "main", "run_report", "ReportConfig"]

#: Columns of ``points.csv``, in order.
CSV_COLUMNS = (
    "key", "scene", "method", "fill", "step", "eps", "width", "height", "rays", "ray_fraction",
    "ok_segments", "failed_tests", "trace_calls", "off_grid_rays", "psnr_db", "ssim", "flip_mean",
    "max_channel_error", "mean_abs_error", "share_over_1pct", "share_over_25pct",
    "trace_seconds", "model_seconds", "wall_seconds", "time_source", "hw_cycles",
    "hw_frame_ms", "hw_frame_ms_r1", "pairs_share_below_1pct", "pairs_share_above_25pct",
    "frame_hash", "same_frame_as",
)


# --------------------------------------------------------------------- config
class ReportConfig:
    """Everything one report run needs (validated by the CLI parser or here).

    Parameters
    ----------
    scenes : list of gen.reference_cache.SceneSpec
    grid : gen.sweep_points.SweepGrid
    width, height : int
    out : pathlib.Path
    cache : pathlib.Path
    target : gen.recommend.QualityTarget
    repeats : int
        Runs per tracing-time measurement (median taken), 1..50.
    timing : bool
        Measure the tracing subset (else every wall time is modelled from a
        single measured full render per scene).
    jobs : int
        Metric worker processes, 0..16 (0: in this process).
    tracer_rate : float
        Rays per clock for the hardware estimate, ``(0, 1]``.
    hw_sim : bool
        Re-run the Amaranth cycle check.
    progress : bool
        Show a progress bar.
    encoding : str
    """

    def __init__(self, scenes, grid, width=512, height=512, out=Path("build/report"),
                 cache=None, target=None, repeats=3, timing=True, jobs=2,
                 tracer_rate=None, hw_sim=True, progress=True, encoding="srgb") -> None:
        from .hw_cycles import DEFAULT_TRACER_RATE
        from .recommend import QualityTarget

        if not scenes:
            raise ValueError("scenes must name at least one scene")
        names = [s.name for s in scenes]
        if len(set(names)) != len(names):
            raise ValueError(f"scene names must be distinct, got {names}")
        self.scenes = list(scenes)
        self.grid = grid
        self.width, self.height = int(width), int(height)
        self.out = Path(out)
        self.cache = Path(cache) if cache is not None else self.out / "cache"
        self.target = target if target is not None else QualityTarget()
        if not isinstance(repeats, int) or not 1 <= repeats <= 50:
            raise ValueError(f"repeats must be an integer in 1..50, got {repeats!r}")
        self.repeats = repeats
        self.timing = bool(timing)
        if not isinstance(jobs, int) or not 0 <= jobs <= 16:
            raise ValueError(f"jobs must be an integer in 0..16, got {jobs!r}")
        self.jobs = jobs
        self.tracer_rate = DEFAULT_TRACER_RATE if tracer_rate is None else float(tracer_rate)
        if not 0 < self.tracer_rate <= 1:
            raise ValueError(f"tracer_rate must be in (0, 1] rays per clock, got {tracer_rate!r}")
        self.hw_sim = bool(hw_sim)
        self.progress = bool(progress)
        self.encoding = encoding
        self.argv: list = []


# ------------------------------------------------------------- metric workers
_WORKER_REFS: dict = {}
_WORKER_SRGB = True


def _init_worker(refs: dict, threads: int, srgb: bool) -> None:
    """Pool initializer: the reference frames, and FLIP's OpenMP threads."""
    os.environ["OMP_NUM_THREADS"] = str(threads)
    global _WORKER_REFS, _WORKER_SRGB
    _WORKER_REFS = refs
    _WORKER_SRGB = srgb


def _frame_errors(ref: np.ndarray, frame: np.ndarray, srgb: bool, flip_rows=None,
                  ssim_rows=None) -> dict:
    """Cheap metrics and FLIP/SSIM row sums of one frame (all rows, or the given ones)."""
    from .metrics import SSIM_RADIUS, image_errors, perceptual_row_sums

    t0 = time.process_time()
    cheap = image_errors(ref, frame, perceptual=False)
    h, w = ref.shape
    if flip_rows is None and np.array_equal(ref, frame):
        # Identical frames: FLIP's map is 0 and SSIM's 1 everywhere (checked in the tests).
        flip = np.zeros(h)
        ssim_sum = np.zeros(h)
        ssim_sum[SSIM_RADIUS:h - SSIM_RADIUS] = 3.0 * (w - 2 * SSIM_RADIUS)
    else:
        flip, ssim_sum = perceptual_row_sums(ref, frame, flip_rows, ssim_rows, srgb=srgb,
                                             full=flip_rows is None)
    return {"cheap": cheap, "flip": flip, "ssim": ssim_sum, "cpu": time.process_time() - t0}


def _worker_errors(scene: str, frame: np.ndarray, flip_rows=None, ssim_rows=None) -> dict:
    return _frame_errors(_WORKER_REFS[scene], frame, _WORKER_SRGB, flip_rows, ssim_rows)


class _MetricPool:
    """Computes image errors in worker processes (or inline), once per distinct frame.

    A frame that differs from an earlier frame of the same scene in a few
    rows only (``variable`` mode at neighbouring start steps) is a *delta*:
    only the FLIP and SSIM row sums near the changed rows are computed, the
    rest is taken from the earlier frame (exact: both maps are local, see
    :mod:`gen.metrics`).
    """

    def __init__(self, refs: dict, jobs: int, srgb: bool) -> None:
        self._refs = refs
        self._srgb = srgb
        self._jobs = jobs
        self._pool = None
        if jobs > 0:
            import multiprocessing

            threads = max(1, (os.cpu_count() or 1) // jobs)
            self._pool = ProcessPoolExecutor(max_workers=jobs,
                                             mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_init_worker,
                                             initargs=(refs, threads, srgb))
        self._pending: dict = {}
        self._raw: dict = {}     # frame hash -> worker result
        self._base: dict = {}    # frame hash -> (base hash, flip rows, ssim rows) of a delta
        self.waiting: dict = {}  # frame hash -> rows waiting for it
        self.computed = 0
        self.deltas = 0
        self.cpu_seconds = 0.0
        self.on_rows_done = None

    def known(self, digest: str) -> bool:
        """Whether the frame was submitted already."""
        return digest in self._raw or digest in self._pending

    def submit(self, digest: str, scene: str, frame: np.ndarray, base: tuple | None = None) -> None:
        """Queue a frame's errors; ``base = (hash, flip_rows, ssim_rows)`` makes it a delta."""
        self.waiting[digest] = self.waiting.get(digest, 0) + 1
        if digest in self._raw:
            self._finish(digest)
            return
        if digest in self._pending:
            return
        rows = (None, None)
        if base is not None:
            self._base[digest] = base
            rows = (base[1], base[2])
            self.deltas += 1
        if self._pool is None:
            self._store(digest, _frame_errors(self._refs[scene], frame, self._srgb, *rows))
            return
        while len(self._pending) >= 2 * self._jobs + 2:
            self._collect(block=True)
        self._pending[digest] = self._pool.submit(_worker_errors, scene, frame, *rows)

    def _store(self, digest: str, result: dict) -> None:
        self._raw[digest] = result
        self.computed += 1
        self.cpu_seconds += result["cpu"]
        n = self.waiting.pop(digest, 0)
        if self.on_rows_done is not None and n:
            self.on_rows_done(n)

    def _finish(self, digest: str) -> None:
        n = self.waiting.pop(digest, 0)
        if self.on_rows_done is not None and n:
            self.on_rows_done(n)

    def _collect(self, block: bool) -> None:
        if not self._pending:
            return
        futs = {f: d for d, f in self._pending.items()}
        finished, _ = wait(list(futs), timeout=None if block else 0, return_when=FIRST_COMPLETED)
        for f in finished:
            d = futs[f]
            del self._pending[d]
            self._store(d, f.result())

    def poll(self) -> None:
        """Collect finished work without waiting."""
        self._collect(block=False)

    def drain(self) -> None:
        """Wait for all queued work."""
        while self._pending:
            self._collect(block=True)

    def rows(self, digest: str) -> tuple[np.ndarray, np.ndarray]:
        """Full FLIP and SSIM row sums of a frame (deltas resolved through their bases)."""
        raw = self._raw[digest]
        if digest not in self._base:
            return raw["flip"], raw["ssim"]
        base, fr, sr = self._base[digest]
        flip, ssim_sum = (a.copy() for a in self.rows(base))
        flip[fr] = raw["flip"][fr]
        ssim_sum[sr] = raw["ssim"][sr]
        return flip, ssim_sum

    def metrics(self, digest: str, width: int) -> dict:
        """The :data:`gen.metrics.ERROR_KEYS` of a frame."""
        from .metrics import ERROR_KEYS, means_from_row_sums

        out = dict(self._raw[digest]["cheap"])
        out["flip_mean"], out["ssim"] = means_from_row_sums(*self.rows(digest), width)
        if out["psnr_db"] == math.inf:  # identical to the reference
            out["flip_mean"], out["ssim"] = 0.0, 1.0
        return {k: out[k] for k in ERROR_KEYS}

    def close(self) -> None:
        """Stop the workers."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


# ------------------------------------------------------------------- helpers
def _digest(frame: np.ndarray) -> str:
    return hashlib.blake2b(np.ascontiguousarray(frame).tobytes(), digest_size=10).hexdigest()


def _fmt(v, spec: str, none: str = "n/a") -> str:
    if v is None:
        return none
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return format(v, spec)


def _pct(v, digits: int = 2) -> str:
    return "n/a" if v is None else f"{100 * v:.{digits}f}%"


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


def _middle(values):
    v = sorted(values)
    return v[len(v) // 2]


# --------------------------------------------------------------------- phases
def _sweep(cfg: ReportConfig, refs: dict, log) -> tuple[list, dict]:
    """Evaluate every point; returns rows and golden.run check times."""
    from .metrics import rows_to_update
    from .point_eval import SceneEvaluator
    from .trace_timing import off_grid_rays

    pool = _MetricPool(refs, cfg.jobs, cfg.encoding == "srgb")
    rows: list = []
    checks: dict = {}
    total = sum(cfg.grid.size() for _ in cfg.scenes)
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=total, desc="sweep", unit="pt", file=sys.stderr, dynamic_ncols=True)
        pool.on_rows_done = bar.update
    s_mid, e_mid = _middle(cfg.grid.steps), _middle(cfg.grid.eps)
    try:
        for spec in cfg.scenes:
            ev = SceneEvaluator(refs[spec.name])
            first_of: dict = {}
            last: dict = {}  # (method, fill) -> (frame, hash) of the last frame submitted
            for out in ev.evaluate(cfg.grid.points(spec.name)):
                p = out.point
                if (p.method in ("fixed", "variable") and p.fill == cfg.grid.fills[-1]
                        and p.step == s_mid and p.eps == e_mid):
                    checks[p.key] = ev.check_against_golden(out)
                digest = _digest(out.frame)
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
                prev = last.get((p.method, p.fill))
                if prev is not None and not pool.known(digest):
                    fr, sr = rows_to_update(prev[0], out.frame)
                    if fr.size <= cfg.height // 2:
                        base = (prev[1], fr, sr)
                pool.submit(digest, spec.name, out.frame, base)
                last[(p.method, p.fill)] = (out.frame, digest)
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


def _timing(cfg: ReportConfig, rows: list, log) -> dict:
    """Measure the tracing subset per scene and fill in every point's wall time."""
    import golden
    from tracer import Tracer

    from .baselines import naive_params
    from .sweep_points import SweepPoint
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


def _hardware(cfg: ReportConfig, rows: list, refs: dict, log) -> dict:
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
    for r in rows:
        r["hw_cycles"] = model.cycles(cfg.width, cfg.height, r["rays"], cfg.tracer_rate)
        r["hw_frame_ms"] = 1e3 * r["hw_cycles"] / model.clock_hz
        r["hw_frame_ms_r1"] = 1e3 * model.seconds(cfg.width, cfg.height, r["rays"], 1.0)
    return {"model": {"c0": model.c0, "c1": model.c1, "clock_hz": model.clock_hz},
            "rate": cfg.tracer_rate, "simulations": sims}


# ------------------------------------------------------------------ writing
def _row_cells(r: dict) -> list:
    src = "M" if r.get("time_source") == "measured" else "m"
    return [r["key"].split("/", 1)[1] if r["method"] != "full" else "full",
            _pct(r["ray_fraction"], 1), f"{1e3 * r['wall_seconds']:.0f} {src}",
            f"{r['hw_frame_ms']:.2f}", _fmt(r["psnr_db"], ".2f"), _fmt(r["ssim"], ".4f"),
            _fmt(r["flip_mean"], ".5f"), str(r["max_channel_error"]),
            _pct(r["share_over_1pct"], 2), _pct(r["share_over_25pct"], 3)]


_HEAD = ["setting", "rays", "wall ms", "hw ms", "PSNR dB", "SSIM", "FLIP", "max err",
         "> 1%", "> 25%"]


def _table(head: list, body: list) -> list:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    return lines


def _write_markdown(cfg, rows, recs, timing, hw, checks, elapsed, sweep_stats, path: Path) -> None:
    from .pareto import pareto_mask

    L: list = []
    W, H = cfg.width, cfg.height
    L += [f"# Image error against run time ({W}x{H})", "",
          f"Generated by `python -m gen.report` in {elapsed['total']:.0f} s on {platform.node()} "
          f"({os.cpu_count()} cores; sweep {elapsed['sweep']:.0f} s, timing {elapsed['timing']:.0f} s, "
          f"hardware check {elapsed['hw']:.0f} s, plots {elapsed['plots']:.0f} s). "
          f"{len(rows)} points: modes {', '.join(cfg.grid.modes)}; fills {', '.join(cfg.grid.fills)}; "
          f"s in {list(cfg.grid.steps)}; eps in {list(cfg.grid.eps)}; plus the baselines. "
          f"Every point is in `points.csv` / `points.json`. {sweep_stats['distinct_frames']} distinct "
          f"frames had their errors computed ({sweep_stats['delta_frames']} of them as row deltas of a "
          f"frame differing in a few rows only), {sweep_stats['metric_cpu_seconds']:.0f} s of metric "
          f"CPU time.", "",
          "## What is measured and what is modelled", "",
          "* **Exact for every point:** rays traced, the frame, and every error metric against the "
          "full reference (PSNR; SSIM of scikit-image with `data_range=255`; mean LDR-FLIP of "
          "`flip-evaluator`, 67 pixels per degree; largest channel error; shares of pixels whose "
          "largest channel error is above 1% and 25% of full scale). The golden model (`golden/`) "
          "runs on the cached reference frame: a pixel's colour does not depend on which other "
          "pixels are traced (SPEC 5), so this gives the same rays and frame as tracing on demand.",
          "* **Measured** (`M` in the wall-ms column): the tracing wall time (Embree plus shading, "
          f"median of {cfg.repeats} runs of `golden.run(tracer.trace, params)`, the tracer answering "
          "on demand) and the model's own overhead (the rest of that run), on a subset per scene: the "
          "full render and the points listed under *Timing*.",
          "* **Modelled** (`m`): the tracing time of every other point, from the per-scene fit "
          "`t = a * rays + c * off_grid + b * calls` of the measured runs (`off_grid` = rays off the "
          "step's column grid, i.e. where tests failed: edges, whose shading costs more; `calls` = "
          "tracer calls the golden model makes); the model overhead there is the golden model's wall time on the cached frame. "
          "`variable` points are evaluated with rows walked together (see `gen/point_eval.py`; "
          "checked bit for bit against `golden.run`), so their call count is that of a batched walk; "
          "`golden.run` itself makes one tracer call per segment test in that mode (see *Timing*).",
          f"* **Hardware frame time** (`hw ms`): the cycle model of `gen/hw_cycles.py`, "
          f"`max(W*H, rays / r) + {hw['model']['c0']:.0f} + {hw['model']['c1']:.1f} * W` cycles at "
          f"{hw['model']['clock_hz'] / 1e6:.0f} MHz with a tracer accepting **r = {hw['rate']:g} rays per "
          "clock** (an assumption: a SaarCOR-class tracer of about 4.5 M rays/s; not a figure of the "
          "paper). `hw_frame_ms_r1` in the CSV is the same at r = 1, where the unit's one "
          "frame-buffer write per clock bounds the frame.",
          "* Naive subsampling is the golden `refine` mode at `eps = 256` with linear fill (every "
          "test passes, no centre pixel is traced); the literal Fig. 1 fill uses the golden `fixed` "
          "walk (same rays) and writes ColAvrg over the segment's end pixels too (`gen/baselines.py`).",
          "", f"## Quality target: {cfg.target.describe()}", ""]
    body = []
    for spec in cfg.scenes:
        rec = recs[spec.name]
        for kind in ("hardware", "overall"):
            e = rec[kind]
            if e is None:
                body.append([spec.name, kind, "**target not met**", "", "", "", ""])
            else:
                m = e["metrics"]
                body.append([spec.name, kind, e["key"].split("/", 1)[1], _pct(e["ray_fraction"], 1),
                             _fmt(m["flip_mean"], ".4f"), _pct(m["share_over_25pct"], 3),
                             _fmt(m["psnr_db"], ".2f")])
    L += _table(["scene", "kind", "setting", "rays", "FLIP", "> 25%", "PSNR dB"], body)
    L += ["", "`hardware`: fewest rays among `refine` settings (what `gen.verilog` builds; naive = refine "
          "at eps 256); `overall`: fewest rays among all modes. `recommendation.json` holds both; "
          "`python -m gen.verilog --from-report build/report/recommendation.json --scene NAME` "
          "builds the hardware one.", ""]

    for spec in cfg.scenes:
        mine = [r for r in rows if r["scene"] == spec.name]
        by = {r["key"]: r for r in mine}
        name = spec.name
        L += [f"## Scene `{name}`", "", f"![plots](plots/{name}.png)", "",
              f"![strip](strips/{name}.png)", ""]
        full = next(r for r in mine if r["method"] == "full")
        L += ["### The paper's figures", "",
              "The paper: in a scene of medium complexity about 70% of pixel segments differ by less "
              "than 1% and about 8% (edges) by more than 25%.", ""]
        body = [["neighbouring pixels (s = 1)", _pct(full["pairs_share_below_1pct"], 1),
                 _pct(full["pairs_share_above_25pct"], 1)]]
        for s in (3, 5):
            nk = f"{name}/naive/linear/s{s}/e-"
            if nk in by:
                body.append([f"grid segments, s = {s} (ends s pixels apart)",
                             _pct(by[nk]["pairs_share_below_1pct"], 1),
                             _pct(by[nk]["pairs_share_above_25pct"], 1)])
        L += _table(["pairs", "< 1% apart", "> 25% apart"], body)
        L += ["", "Rays saved (1 - rays / W*H) at s = 3 and s = 5 (linear fill):", ""]
        head = ["eps"] + [f"{m} s={s}" for m in cfg.grid.modes for s in (3, 5)]
        body = []
        for e in cfg.grid.eps:
            cells = [str(e)]
            for m in cfg.grid.modes:
                for s in (3, 5):
                    r = by.get(f"{name}/{m}/{cfg.grid.fills[-1]}/s{s}/e{e}")
                    cells.append(_pct(1 - r["ray_fraction"], 1) if r else "-")
            body.append(cells)
        cells = ["naive"] + [(_pct(1 - by[f"{name}/naive/linear/s{s}/e-"]["ray_fraction"], 1)
                              if f"{name}/naive/linear/s{s}/e-" in by else "-")
                             for _ in cfg.grid.modes for s in (3, 5)]
        body.append(cells)
        L += _table(head, body)

        model = [r for r in mine if r["method"] in ("refine", "fixed", "variable")]
        flips = np.array([np.nan if r["flip_mean"] is None else r["flip_mean"] for r in model])
        front = pareto_mask(np.array([r["ray_fraction"] for r in model]), flips)
        fr = sorted((r for r, f in zip(model, front) if f), key=lambda r: r["ray_fraction"])
        L += ["", "### Pareto front: fewest rays for the mean FLIP (model points)", ""]
        L += _table(_HEAD, [_row_cells(r) for r in fr])
        L += ["", "### Baselines", "",
              "Full tracing, naive subsampling per step, and the literal Fig. 1 fill against the same "
              f"walk with traced end pixels kept (`fixed average`, eps = {_middle(cfg.grid.eps)}):", ""]
        body = [_row_cells(full)]
        e_mid = _middle(cfg.grid.eps)
        for s in cfg.grid.steps:
            for k in (f"{name}/naive/linear/s{s}/e-", f"{name}/fig1_literal/colavrg/s{s}/e{e_mid}",
                      f"{name}/fixed/average/s{s}/e{e_mid}", f"{name}/refine/linear/s{s}/e{e_mid}"):
                if k in by:
                    body.append(_row_cells(by[k]))
        L += _table(_HEAD, body)
        L += [""]

    L += ["## Timing", "", "Measured runs (median of the runs; `calls` = tracer calls):", ""]
    body = []
    for spec in cfg.scenes:
        t = timing[spec.name]
        for m in t["measurements"]:
            body.append([m["key"], m["rays"], m["off_grid"], m["calls"], f"{1e3 * m['trace_seconds']:.1f}",
                         f"{1e3 * m['model_seconds']:.1f}",
                         " ".join(f"{1e3 * x:.0f}" for x in m["runs"])])
    L += _table(["point", "rays", "off grid", "calls", "tracing ms", "model ms", "tracing ms per run"], body)
    L += ["", "Per-scene fit of the tracing time, `t = a * rays + c * off_grid + b * calls` "
          "(the measured runs above run on a machine shared with other jobs; the spread of the "
          "runs shows the noise):", ""]
    body = [[s.name, f"{1e6 * timing[s.name]['fit']['seconds_per_ray']:.3f}",
             f"{1e6 * timing[s.name]['fit']['seconds_per_off_grid_ray']:.3f}",
             f"{1e3 * timing[s.name]['fit']['seconds_per_call']:.3f}",
             _pct(timing[s.name]['fit']['max_rel_error'], 1)] for s in cfg.scenes]
    L += _table(["scene", "a (us per ray)", "c (us per off-grid ray)", "b (ms per call)",
                 "largest error on the measured runs"], body)
    if checks:
        L += ["", "Shortcut checks: these points were also run through `golden.run` on the cached frame "
              "and matched bit for bit (frame, ray set, accounting). `golden.run` wall time and tracer "
              "calls, against the sweep's evaluation; the last column is the tracing time the scene's "
              "fit gives for `golden.run`'s call pattern (tracing on demand through it):", ""]
        body = []
        for k, (sec, calls) in checks.items():
            r = next(x for x in rows if x["key"] == k)
            fit = timing[r["scene"]]["fit"]
            on_demand = (fit["seconds_per_ray"] * r["rays"] + fit["seconds_per_call"] * calls
                         + fit["seconds_per_off_grid_ray"] * r["off_grid_rays"])
            body.append([k, f"{sec:.2f}", calls, f"{r['model_seconds']:.2f}", r["trace_calls"],
                         f"{on_demand:.1f}"])
        L += _table(["point", "golden.run s", "golden.run calls", "sweep model s", "sweep calls",
                     "on-demand tracing s (fit)"], body)
    L += ["", "## Hardware cycle model", ""]
    if hw["simulations"]:
        L += ["Amaranth simulation of `hdl.top.InterpUnit` (64x16 crop of the first scene, s = 5, "
              "eps = 8, linear, tracer latency 16) against the model:", ""]
        L += _table(["r (rays/clock)", "rays", "simulated cycles", "model cycles", "model error", "exact"],
                    [[f"{s['rate']:g}", s["rays"], s["cycles"], s["model_cycles"],
                      _pct((s["model_cycles"] - s["cycles"]) / s["cycles"], 1), s["exact"]]
                     for s in hw["simulations"]])
    else:
        L += ["No simulation this run (`--no-hw-sim`)."]
    L += ["", "## Reproduce", "", "```", "python -m gen.report " + " ".join(cfg.argv), "```", ""]
    path.write_text("\n".join(L))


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
    from .report_plots import image_strip, plot_scene
    from .sweep_points import SweepPoint

    t_start = time.perf_counter()
    cfg.out.mkdir(parents=True, exist_ok=True)
    cache = ReferenceCache(cfg.cache, cfg.width, cfg.height, cfg.encoding)
    refs = {}
    for spec in cfg.scenes:
        frame, meta = cache.get(spec)
        refs[spec.name] = frame
        log(f"reference {spec.name}: {'cached' if meta['cached'] else 'rendered'} "
            f"({meta.get('render_seconds', 0):.1f} s to render)")
    t0 = time.perf_counter()
    rows, checks, sweep_stats = _sweep(cfg, refs, log)
    elapsed = {"sweep": time.perf_counter() - t0}
    t0 = time.perf_counter()
    timing = _timing(cfg, rows, log)
    elapsed["timing"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    hw = _hardware(cfg, rows, refs, log)
    elapsed["hw"] = time.perf_counter() - t0

    recs = recommend(rows, cfg.target)
    write_recommendation(cfg.out / "recommendation.json", recs, cfg.target, (cfg.width, cfg.height))
    t0 = time.perf_counter()
    for spec in cfg.scenes:
        rec = recs[spec.name]["overall"] or recs[spec.name]["hardware"]
        plot_scene(rows, spec.name, cfg.out / "plots" / f"{spec.name}.png",
                   recommended=rec["key"] if rec else None, target_flip=cfg.target.flip_max)
        if rec is None:  # no setting met the target: show the lowest-FLIP model point
            model = [r for r in rows if r["scene"] == spec.name
                     and r["method"] in ("refine", "fixed", "variable")]
            best = min(model, key=lambda r: (r["flip_mean"] if r["flip_mean"] is not None else 1.0,
                                             r["rays"]))
            key, note = best["key"], "target NOT met; lowest-FLIP setting shown"
        else:
            key, note = rec["key"], "recommended"
        r = next(x for x in rows if x["key"] == key)
        p = SweepPoint(r["scene"], r["method"], r["fill"], r["step"], r["eps"])
        out = next(iter(SceneEvaluator(refs[spec.name]).evaluate([p])))
        image_strip(refs[spec.name], out.frame, out.traced, cfg.out / "strips" / f"{spec.name}.png",
                    title=f"{spec.name}: {p.label} ({note}); rays {100 * r['ray_fraction']:.1f}%, "
                          f"FLIP {_fmt(r['flip_mean'], '.4f')}, PSNR {_fmt(r['psnr_db'], '.2f')} dB")
    elapsed["plots"] = time.perf_counter() - t0
    elapsed["total"] = time.perf_counter() - t_start
    _write_tables(rows, cfg.out)
    (cfg.out / "run.json").write_text(json.dumps(_json_value(
        {"elapsed": elapsed, "sweep": sweep_stats, "timing": timing, "hardware": hw,
         "checks": {k: {"golden_run_seconds": v[0], "golden_run_calls": v[1]} for k, v in checks.items()},
         "target": cfg.target.as_dict(), "size": [cfg.width, cfg.height]}), indent=1) + "\n")
    _write_markdown(cfg, rows, recs, timing, hw, checks, elapsed, sweep_stats, cfg.out / "REPORT.md")
    log(f"recommendation ({cfg.target.describe()}):")
    for spec in cfg.scenes:
        for kind in ("hardware", "overall"):
            e = recs[spec.name][kind]
            if e is None:
                log(f"  {spec.name:10s} {kind:8s}: no setting meets the target")
            else:
                m = e["metrics"]
                log(f"  {spec.name:10s} {kind:8s}: {e['key'].split('/', 1)[1]:32s} rays "
                    f"{100 * e['ray_fraction']:5.1f}%  FLIP {m['flip_mean']:.4f}  "
                    f"> 25%: {100 * m['share_over_25pct']:.4f}%")
    log(f"wrote {cfg.out}/REPORT.md, points.csv, points.json, recommendation.json, plots/, strips/ "
        f"in {elapsed['total']:.0f} s")
    return recs


# ---------------------------------------------------------------------- CLI
def _size(text: str) -> tuple[int, int]:
    from tracer.cli import parse_size

    return parse_size(text)


def _int_list(lo: int, hi: int, what: str):
    def conv(text: str) -> list:
        out = []
        for part in text.split(","):
            part = part.strip()
            try:
                if "-" in part[1:]:
                    a, b = part.split("-", 1)
                    vals = list(range(int(a), int(b) + 1))
                else:
                    vals = [int(part)]
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"{what} must be comma-separated whole numbers or ranges a-b in {lo}..{hi} "
                    f"(got {text!r})") from None
            for v in vals:
                if not lo <= v <= hi:
                    raise argparse.ArgumentTypeError(f"{what} values must be in {lo}..{hi} (got {v})")
            out += vals
        if not out or len(set(out)) != len(out):
            raise argparse.ArgumentTypeError(f"{what} must list distinct values (got {text!r})")
        return out
    return conv


def _name_list(allowed: tuple, what: str):
    def conv(text: str) -> list:
        out = [t.strip() for t in text.split(",") if t.strip()]
        bad = [t for t in out if t not in allowed]
        if not out or bad:
            raise argparse.ArgumentTypeError(f"{what} must be comma-separated values from "
                                             f"{', '.join(allowed)} (got {text!r})")
        return out
    return conv


def _real(lo: float, hi: float, what: str, open_lo: bool = False):
    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a number (got {text!r})") from None
        if math.isnan(v) or v > hi or v < lo or (open_lo and v == lo):
            rng = f"({lo}, {hi}]" if open_lo else f"[{lo}, {hi}]"
            raise argparse.ArgumentTypeError(f"{what} must be in {rng} (got {text!r})")
        return v
    return conv


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m gen.report``."""
    from tracer.scenes import SCENE_NAMES

    from .sweep_points import DEFAULT_EPS, DEFAULT_FILLS, DEFAULT_MODES, DEFAULT_STEPS, MODEL_METHODS

    p = argparse.ArgumentParser(prog="python -m gen.report",
                                description="Image error against run time: sweep, tables, plots, "
                                            "recommendation (build/report/).")
    p.add_argument("--scenes", type=_name_list(SCENE_NAMES, "--scenes"), default=list(SCENE_NAMES),
                   help=f"built-in scenes (default: {','.join(SCENE_NAMES)})")
    p.add_argument("--mesh", type=Path, action="append", default=[],
                   help="a mesh file to add as a scene (repeatable)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--size", type=_size, default=(512, 512), help="WxH (default 512x512)")
    size.add_argument("--hires", action="store_const", dest="size", const=(1024, 1024),
                      help="1024x1024 (about 4x the run time)")
    p.add_argument("--modes", type=_name_list(MODEL_METHODS, "--modes"), default=list(DEFAULT_MODES))
    p.add_argument("--fills", type=_name_list(DEFAULT_FILLS, "--fills"), default=list(DEFAULT_FILLS))
    p.add_argument("--steps", type=_int_list(2, 64, "--steps"), default=list(DEFAULT_STEPS),
                   help="e.g. 2-8 (default) or 3,5")
    p.add_argument("--eps", type=_int_list(0, 256, "--eps"), default=list(DEFAULT_EPS),
                   help="default 1,2,4,8,16,32,64")
    p.add_argument("--no-baselines", action="store_true", help="leave out naive and Fig. 1 literal")
    p.add_argument("--literal-eps", type=_int_list(0, 256, "--literal-eps"), default=None,
                   help="tolerances of the Fig. 1 literal baseline (default: the middle --eps)")
    p.add_argument("--repeats", type=_int_list(1, 50, "--repeats"), default=[3],
                   help="runs per measured tracing time, median taken (default 3)")
    p.add_argument("--no-timing", action="store_true",
                   help="measure only the full render per scene (model the rest from it)")
    p.add_argument("--jobs", type=_int_list(0, 16, "--jobs"), default=[2],
                   help="metric worker processes (default 2; 0 = in this process)")
    p.add_argument("--tracer-rate", type=_real(0.0, 1.0, "--tracer-rate", open_lo=True), default=None,
                   help="rays per clock of the tracer for the hardware estimate (default 0.05)")
    p.add_argument("--no-hw-sim", action="store_true", help="skip the Amaranth cycle check")
    p.add_argument("--target-flip", type=_real(0.0, 1.0, "--target-flip"), default=0.005,
                   help="largest mean FLIP (default 0.005)")
    p.add_argument("--target-share25", type=_real(0.0, 100.0, "--target-share25"), default=0.01,
                   help="largest percentage of pixels off by more than 25%% (default 0.01)")
    p.add_argument("--target-psnr", type=_real(0.0, 200.0, "--target-psnr"), default=None,
                   help="smallest PSNR in dB (default: no bound)")
    p.add_argument("--target-ssim", type=_real(-1.0, 1.0, "--target-ssim"), default=None,
                   help="smallest SSIM (default: no bound)")
    p.add_argument("--encoding", choices=("srgb", "linear"), default="srgb")
    p.add_argument("-o", "--out", type=Path, default=Path("build/report"))
    p.add_argument("--cache", type=Path, default=None, help="reference cache (default OUT/cache)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list | None = None) -> int:
    """Entry point; returns the exit code (2 on bad arguments or a bad mesh)."""
    from .recommend import QualityTarget
    from .reference_cache import SceneSpec
    from .sweep_points import SweepGrid

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    for name in ("repeats", "jobs"):
        v = getattr(args, name)
        if len(v) != 1:
            print(f"error: --{name} takes one value, got {v}", file=sys.stderr)
            return 2
        setattr(args, name, v[0])
    try:
        specs = [SceneSpec(n) for n in args.scenes] + [SceneSpec.from_mesh(m) for m in args.mesh]
        for s in specs:
            if s.mesh is not None:
                s.build()  # a bad mesh file fails here, with the tracer's message
        grid = SweepGrid(args.modes, args.fills, args.steps, args.eps, not args.no_baselines,
                         args.literal_eps)
        target = QualityTarget(flip_max=args.target_flip,
                               share_over_25pct_max=args.target_share25 / 100.0,
                               psnr_min=args.target_psnr, ssim_min=args.target_ssim)
        w, h = args.size
        cfg = ReportConfig(specs, grid, w, h, args.out, args.cache, target, args.repeats,
                           not args.no_timing, args.jobs, args.tracer_rate, not args.no_hw_sim,
                           not args.no_progress, args.encoding)
    except (ValueError, TypeError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    cfg.argv = argv
    run_report(cfg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
