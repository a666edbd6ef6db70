"""Tracer throughput figures (printed, never asserted).

Measures, pinned to one core:

* Embree primary rays per second: one ``embreex`` intersect call on all the
  camera rays of a frame (float32 arrays prepared beforehand), and the whole
  primary pass as the tracer does it (ray generation, the Embree call, hit
  recomputation in float64);
* the full shaded render time of a scene (default ``cornell`` at
  1024 x 1024: camera rays, shadow rays, mirror rays, shading, encoding).

Run ``python -m tracer.bench`` (or ``make bench``). Options: ``--size``,
``--scene``, ``--repeat``, ``--no-pin``.
"""

import os
import platform
import sys
import time

import numpy as np

from cmdline import guarded

from . import scenes
from .tracer import Tracer

__all__ = ["main", "measure_primary", "measure_render"]


def _pin_to_one_core():
    """Restrict this process to one CPU it may run on; returns that CPU or None."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    cpus = sorted(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpus[0]})
    return cpus[0]


def _best(fn, repeat):
    times = []
    result = None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), result


def measure_primary(tracer, repeat=3):
    """Primary-ray throughput of ``tracer`` over its full frame.

    Parameters
    ----------
    tracer : Tracer
        The tracer (its width x height rays are cast).
    repeat : int
        Runs; the fastest counts.

    Returns
    -------
    dict
        ``rays``, ``hits``, ``embree_s`` (the bare Embree call),
        ``pass_s`` (the tracer's whole primary pass).
    """
    ys, xs = np.indices((tracer.height, tracer.width))
    xs, ys = xs.ravel(), ys.ravel()
    d = tracer.scene.camera.ray_directions(xs, ys, tracer.width, tracer.height)
    o = np.broadcast_to(tracer._camera_q, d.shape)
    start = o + tracer._box_start(o, d)[:, None] * d
    o32 = np.ascontiguousarray(start, dtype=np.float32)
    d32 = np.ascontiguousarray(d, dtype=np.float32)
    embree = tracer._embree
    embree.run(o32[:1], d32[:1])  # commit (BVH build) outside the timing
    embree_s, prim = _best(lambda: embree.run(o32, d32, output=1), repeat)

    def primary_pass():
        dd = tracer.scene.camera.ray_directions(xs, ys, tracer.width, tracer.height)
        oo = np.broadcast_to(tracer._camera_q, dd.shape).copy()
        t0 = tracer._box_start(oo, dd)
        face, t, u, v = tracer._intersect(oo + t0[:, None] * dd, dd)
        hit = face >= 0
        return tracer._hit_geometry(oo[hit], dd[hit], face[hit], t[hit] + t0[hit], u[hit], v[hit])

    pass_s, _ = _best(primary_pass, repeat)
    return {
        "rays": xs.size,
        "hits": int(np.count_nonzero(prim["primID"] >= 0)),
        "embree_s": embree_s,
        "pass_s": pass_s,
    }


def measure_render(scene, width, height, repeat=1):
    """Time a full shaded render.

    Parameters
    ----------
    scene : Scene
        What to render.
    width, height : int
        Frame size.
    repeat : int
        Runs; the fastest counts.

    Returns
    -------
    dict
        ``seconds`` and the ray counters of one render.
    """
    times = []
    counters = None
    for _ in range(repeat):
        tr = Tracer(scene, width, height)
        t = time.perf_counter()
        tr.render()
        times.append(time.perf_counter() - t)
        counters = tr.counters
    return {
        "seconds": min(times),
        "primary": counters.primary,
        "shadow": counters.shadow,
        "reflection": counters.reflection,
        "nan_pixels": counters.nan_pixels,
    }


@guarded
def main(argv=None):
    """Print the tracer's throughput figures (2 with one ``error:`` line on a bad argument, 130
    on Ctrl-C).

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments (``sys.argv[1:]`` when None).

    Returns
    -------
    int
        Exit status 0.
    """
    from cmdline import ArgumentParser, int_in
    from contract import MAX_SIDE

    p = ArgumentParser(prog="python -m tracer.bench", description=__doc__.split("\n")[0])
    p.add_argument("--scene", default="cornell", choices=scenes.SCENE_NAMES)
    p.add_argument("--size", type=int_in(1, MAX_SIDE, "--size"), default=1024,
                   help=f"frame width and height (1..{MAX_SIDE})")
    p.add_argument("--repeat", type=int_in(1, 20, "--repeat"), default=3,
                   help="runs per figure, 1..20 (fastest counts)")
    p.add_argument("--no-pin", action="store_true", help="do not pin to one core")
    args = p.parse_args(argv)
    cpu = None if args.no_pin else _pin_to_one_core()
    import embreex

    print(f"tracer bench: {platform.processor() or platform.machine()}, python "
          f"{platform.python_version()}, numpy {np.__version__}, embreex {embreex.__version__}")
    print(f"pinned to CPU {cpu}" if cpu is not None else "not pinned")
    scene = scenes.build(args.scene)
    n = args.size
    build_t = time.perf_counter()
    tr = Tracer(scene, n, n)
    build_s = time.perf_counter() - build_t
    print(f"scene {scene.name}: {scene.triangle_count} triangles, {len(scene.lights)} lights, "
          f"{n}x{n}; tracer setup (frame, Embree scene) {build_s * 1e3:.1f} ms")
    prim = measure_primary(tr, args.repeat)
    print(f"primary rays: {prim['rays']} ({prim['hits']} hit)")
    print(f"  Embree intersect call alone: {prim['embree_s']:.3f} s = "
          f"{prim['rays'] / prim['embree_s'] / 1e6:.2f} M rays/s")
    print(f"  whole primary pass (rays, Embree, float64 hits): {prim['pass_s']:.3f} s = "
          f"{prim['rays'] / prim['pass_s'] / 1e6:.2f} M rays/s")
    ren = measure_render(scene, n, n, repeat=max(1, min(args.repeat, 2)))
    total = ren["primary"] + ren["shadow"] + ren["reflection"]
    print(f"full shaded render {scene.name} {n}x{n}: {ren['seconds']:.2f} s; rays: "
          f"{ren['primary']} primary, {ren['shadow']} shadow, {ren['reflection']} reflection "
          f"= {total / ren['seconds'] / 1e6:.2f} M rays/s overall; nan pixels {ren['nan_pixels']}")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
