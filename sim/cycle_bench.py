"""Cycles per frame of the interpolation unit (Amaranth simulation).

Run ``python -m sim.cycle_bench [--scene cornell] [--sizes 64x64,256x16]
[--latencies 0,16,128]``: for each frame size and fixed tracer latency, at
``s = 5``, ``eps = 8``, one ray per clock and no frame-buffer back-pressure,
prints the cycles from ``start`` to ``done``, the ratio to ``W*H`` and the
ray count, and checks the frame against the golden model. Not a test: the
numbers are measurements.

``--fit`` also runs each frame stacked twice (``W x 2H``, the same rows again),
so the two runs differ only in the number of rows, and prints the cost per
pixel ``a = (cycles(2H) - cycles(H)) / (W*H)`` and the per-frame constant
``c = cycles(H) - a*W*H``: the unit takes ``a*W*H + c`` cycles.

``--id-bits N`` builds the unit with the geometry-aware test and feeds it the
tracer's ID words (``Tracer.render_ids``; for ``synthetic``, the checkerboard's
squares) on ``s_pix_tuser``; the frame is checked against
``golden.interpolate(..., id_bits=N, ids=...)``.

``--step-y N`` builds the 2D unit (``refine2d`` with cells of ``5 x N`` pixels); every frame
is checked against golden at the unit's parameters (``UnitParams.golden_kwargs``), so a
``step_y`` unit against ``refine2d``.

``--tid-bits T`` builds the unit with request IDs (``m_ray_tid`` echoed on ``s_pix_tid``,
no associative tag match); the tracer model echoes each request's ID and checks them
(grid rays the grid ID, centre rays a free entry number).
"""

import sys
import time

import numpy as np

from cmdline import ArgumentParser, guarded, int_in, int_list, size_list
from contract import FILLS
from contract.limits import MAX_ID_BITS, MAX_TID_BITS

__all__ = ["SYNTHETIC", "scene_names", "scene_frame", "scene_frame_ids", "measure", "main"]


#: Scene of a frame without the tracer: a smooth frame with hard edges.
SYNTHETIC = "synthetic"


def scene_names():
    """The scenes ``--scene`` takes: the tracer's, then ``synthetic``."""
    from tracer.scenes import SCENE_NAMES
    return (*SCENE_NAMES, SYNTHETIC)


def scene_frame(scene, width, height):
    """A frame of ``scene`` traced by :mod:`tracer` (or ``"synthetic"``: a smooth
    frame with hard edges, for when the tracer is not available)."""
    if scene == SYNTHETIC:
        yy, xx = np.mgrid[0:height, 0:width]
        r = (xx * 255 // max(1, width - 1)).astype(np.uint32)
        g = np.where(((xx // 9) + (yy // 7)) % 2 == 0, 60, 190).astype(np.uint32)
        b = ((yy * 255) // max(1, height - 1)).astype(np.uint32)
        return (r << 16) | (g << 8) | b
    import tracer
    import tracer.scenes
    return np.asarray(tracer.Tracer(tracer.scenes.build(scene), width, height).render(),
                      dtype=np.uint32)


def scene_frame_ids(scene, width, height):
    """``(frame, ids)``: a frame of ``scene`` and its ID words (``Tracer.render_ids``;
    for ``"synthetic"`` the checkerboard square of each pixel, 1 or 2)."""
    if scene == SYNTHETIC:
        yy, xx = np.mgrid[0:height, 0:width]
        return scene_frame(scene, width, height), (1 + ((xx // 9) + (yy // 7)) % 2).astype(np.uint16)
    import tracer
    import tracer.scenes
    frame, ids = tracer.Tracer(tracer.scenes.build(scene), width, height).render_ids()
    return np.asarray(frame, dtype=np.uint32), np.asarray(ids, dtype=np.uint16)


def measure(width, height, latency, *, scene="cornell", step=5, eps=8, fill="linear",
            frame=None, ids=None, **unit_kw):
    """Simulate one frame; returns a dict of the measurement.

    With ``id_bits`` in ``unit_kw`` the ID words ``ids`` (traced with the frame
    when not given) go on ``s_pix_tuser`` and the model runs with them. The model runs
    the unit's algorithm (``UnitParams.golden_kwargs``: ``refine2d`` with ``step_y``).
    """
    import golden
    from hdl.top import InterpUnit
    from .amaranth_frame import simulate_frame
    m = unit_kw.get("id_bits") or 0
    if frame is None:
        frame, ids = (scene_frame_ids(scene, width, height) if m
                      else (scene_frame(scene, width, height), None))
    elif m and ids is None:
        raise ValueError("id_bits needs the frame's ids (measure(..., ids=...))")
    unit = InterpUnit(width, height, step, eps, fill, **unit_kw)
    run = simulate_frame(unit, frame, latency=latency, reorder=False, ids=ids if m else None)
    ref = golden.interpolate(frame, golden.Params(**unit.params.golden_kwargs(eps)),
                             ids=ids if m else None)
    return {
        "W": width, "H": height, "latency": latency, "cycles": run.stats["stat_cycles"],
        "ratio": run.stats["stat_cycles"] / (width * height), "rays": run.stats["stat_rays"],
        "exact": bool(np.array_equal(run.frame, ref.frame)
                      and np.array_equal(run.traced, ref.traced)),
        "rows": unit.params.rows, "pending": unit.params.pending, "lanes": unit.params.lanes,
    }


@guarded
def main(argv=None):
    """Command-line entry point; exit status 0 when every frame is exact, 1 when not, 2 with one
    ``error:`` line on a bad argument, 130 on Ctrl-C."""
    from gen.verilog import STEP_Y_HELP, TID_BITS_HELP
    ap = ArgumentParser(prog="python -m sim.cycle_bench", description=__doc__.split("\n")[0])
    scenes = scene_names()
    ap.add_argument("--scene", default="cornell", choices=scenes, metavar="SCENE",
                    help=f"scene to trace: {', '.join(scenes)} (default cornell)")
    ap.add_argument("--sizes", type=size_list("--sizes"), default="64x64,256x16",
                    help="WxH,... (each 1..8192; default 64x64,256x16)")
    ap.add_argument("--latencies", type=int_list(0, 256, "--latencies"), default="0,16,128",
                    help="fixed tracer latencies, cycles, each 0..256 (default 0,16,128)")
    ap.add_argument("--fill", default="linear", choices=FILLS)
    ap.add_argument("--rows", type=int, default=None,
                    help="rows in flight, a power of two 2..64 (default: UnitParams' default)")
    ap.add_argument("--pending", type=int_in(1, 256, "--pending"), default=None,
                    help="PE-array entries, max(1, s//2)..256 with s = 5 here (default 64)")
    ap.add_argument("--lanes", type=int_in(1, 2, "--lanes"), default=2,
                    help="segments compared in parallel, 1..2 (default 2)")
    ap.add_argument("--stagger", type=int, choices=(0, 1), default=0,
                    help="staggered grid (generation option), 0 (default) or 1")
    ap.add_argument("--id-bits", type=int_in(0, MAX_ID_BITS, "--id-bits"), default=0, metavar="N",
                    help=f"geometry-aware test with N ID bits, 0..{MAX_ID_BITS}, fed the tracer's IDs "
                         "(default 0: off)")
    ap.add_argument("--step-y", type=int, default=0, metavar="N", help=STEP_Y_HELP)
    ap.add_argument("--tid-bits", type=int_in(0, MAX_TID_BITS, "--tid-bits"), default=0,
                    metavar="T", help=TID_BITS_HELP)
    ap.add_argument("--fit", action="store_true",
                    help="also run each frame stacked twice and print cycles = a*W*H + c")
    a = ap.parse_args(argv)
    from hdl.params import UnitParams
    sizes, lats = a.sizes, a.latencies
    for w, h in sizes:
        try:
            UnitParams(width=w, height=h, step=5, eps=8, fill=a.fill, rows=a.rows,
                       pending=a.pending, lanes=a.lanes, stagger=a.stagger, id_bits=a.id_bits,
                       step_y=a.step_y, tid_bits=a.tid_bits)
        except (ValueError, TypeError) as e:
            ap.error(str(e))
    print(f"scene={a.scene} s=5 eps=8 fill={a.fill} stagger={a.stagger} id_bits={a.id_bits} "
          f"step_y={a.step_y} tid_bits={a.tid_bits} one ray/clock, no FB back-pressure")
    print(f"{'W':>5} {'H':>4} {'lat':>4} {'cycles':>8} {'/(W*H)':>7} {'rays':>6} {'R':>3} {'P':>4} exact")
    ok = True
    for w, h in sizes:
        frame, ids = (scene_frame_ids(a.scene, w, h) if a.id_bits
                      else (scene_frame(a.scene, w, h), None))
        kw = dict(rows=a.rows, pending=a.pending, lanes=a.lanes, id_bits=a.id_bits,
                  stagger=a.stagger, step_y=a.step_y, tid_bits=a.tid_bits)
        for lat in lats:
            t = time.time()
            r = measure(w, h, lat, scene=a.scene, fill=a.fill, frame=frame, ids=ids, **kw)
            ok &= r["exact"]
            print(f"{w:>5} {h:>4} {lat:>4} {r['cycles']:>8} {r['ratio']:>7.3f} {r['rays']:>6} "
                  f"{r['rows']:>3} {r['pending']:>4} {r['exact']}  ({time.time() - t:.0f} s)",
                  flush=True)
            if a.fit:
                r2 = measure(w, 2 * h, lat, scene=a.scene, fill=a.fill,
                             frame=np.vstack([frame, frame]),
                             ids=None if ids is None else np.vstack([ids, ids]), **kw)
                ok &= r2["exact"]
                slope = (r2["cycles"] - r["cycles"]) / (w * h)
                const = r["cycles"] - slope * w * h
                print(f"{w:>5} {2 * h:>4} {lat:>4} {r2['cycles']:>8} {r2['ratio']:>7.3f} "
                      f"{r2['rays']:>6} {r2['rows']:>3} {r2['pending']:>4} {r2['exact']}  "
                      f"(stacked) => cycles = {slope:.3f} * W*H + {const:.0f}", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
