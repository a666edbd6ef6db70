"""Measure the per-point cost of a sweep at a size, on 1 and 2 Dask workers (printed only).

``python -m gen.report.scale_probe --size 1024 --workers 1,2 --frames 8`` renders one
scene at the size, makes ``frames`` distinct interpolated frames (refine at several
tolerances), and times their error computation (the sweep's point evaluation, see
:mod:`gen.report.metric_pool`) on a ``distributed.LocalCluster`` of each worker count,
one thread per worker. It prints seconds per point and the extrapolated wall time of
a sweep of ``--points`` distinct frames (default: the default sweep on every default
scene, as ``python -m gen.report`` counts them).
"""

from __future__ import annotations

import argparse
import time

__all__ = ["main"]


def _frames(scene: str, n: int, count: int):
    import golden
    from tracer import Tracer, scenes

    ref = Tracer(scenes.build(scene), n, n).render()
    out = []
    for k in range(count):
        p = golden.Params(n, n, 4 + (k % 5), 2 + 3 * k, "linear")
        out.append(golden.interpolate(ref, p).frame)
    return ref, out


def _time_on(workers: int, ref, frames) -> tuple[float, float]:
    from distributed import Client, LocalCluster

    from .metric_pool import MetricPool
    from .phases import frame_digest

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        pool = MetricPool({"s": ref}, 0, True, client)
        t0 = time.perf_counter()
        for f in frames:
            pool.submit(frame_digest(f), "s", f)
        pool.drain()
        wall = time.perf_counter() - t0
        cpu = pool.cpu_seconds
        pool.close()
    return wall, cpu


def main(argv: list | None = None) -> int:
    """Print the measured per-point costs and the extrapolated sweep times."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--scene", default="spheres")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--points", type=int, default=None,
                    help="distinct frames of the sweep to extrapolate to")
    a = ap.parse_args(argv)
    if not 16 <= a.size <= 4096 or not 1 <= a.frames <= 100:
        ap.error("--size must be in 16..4096 and --frames in 1..100")
    ref, frames = _frames(a.scene, a.size, a.frames)
    for w in (int(x) for x in a.workers.split(",")):
        wall, cpu = _time_on(w, ref, frames)
        line = (f"{a.size}x{a.size}, {w} worker(s): {len(frames)} points in {wall:.1f} s wall "
                f"({wall / len(frames):.2f} s per point; {cpu / len(frames):.2f} s CPU per point)")
        if a.points:
            line += f"; {a.points} points: {a.points * wall / len(frames) / 60:.0f} min"
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
