"""Cycles per frame of the interpolation unit (Amaranth simulation).

Run ``python -m sim.cycle_bench [--scene cornell] [--sizes 64x64,256x16]
[--latencies 0,16,128] [--rate 1|1/N]`` and any generation option of ``python -m
gen.verilog`` (the same flags, :mod:`gen.unit_options`; default ``s = 5``, ``eps = 8``,
``linear``; ``--eps-port`` drives the port with 8): for each frame size and fixed tracer
latency, with a tracer ready one cycle in ``N`` (default every cycle) and no frame-buffer
back-pressure, prints the cycles from ``start`` to ``done``, the ratio to ``W*H``, the
ray count and the frame-time model's prediction (:func:`sim.frame_time.frame_cycles`)
with its error, and checks the frame against the golden model. Not a test: the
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

``--spread J`` draws each return's latency from ``L-J .. L+J`` (at least 0) and returns a
random one of the due returns each cycle (``simulate_frame(reorder=True)``): returns in random
order within the window of rays in flight. ``--fb-rate R`` holds ``m_fb_tready`` high with
probability ``R`` per clock (frame-buffer back-pressure; default 1, none); the cycles per
pixel are then at least ``1/R``. Both draw from ``--seed``.

``--tid-bits T`` builds the unit with request IDs (``m_ray_tid`` echoed on ``s_pix_tid``,
no associative tag match); the tracer model echoes each request's ID and checks them
(grid rays the grid ID, centre rays a free entry number).
"""

import sys
import time

import numpy as np

from cmdline import ArgumentParser, guarded, int_in, int_list, real_in, size_list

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
            frame=None, ids=None, rate="1", seed=0, eps_port=False, spread=0, fb_rate=1.0,
            **unit_kw):
    """Simulate one frame; returns a dict of the measurement.

    With ``id_bits`` in ``unit_kw`` the ID words ``ids`` (traced with the frame
    when not given) go on ``s_pix_tuser`` and the model runs with them. The model runs
    the unit's algorithm (``UnitParams.golden_kwargs``: ``refine2d`` with ``step_y``).
    ``rate`` is the tracer's rate: ``"1"`` or ``"1/N"`` (ready one cycle in N), or a
    probability per clock (a float; ``seed`` draws those cycles). With ``eps_port`` the unit
    has an ``eps`` port, driven with ``eps``. ``spread > 0``: latencies uniform in
    ``max(0, latency - spread) .. latency + spread`` and returns in random order (a random due
    one each cycle); ``fb_rate``: the probability of ``m_fb_tready`` per clock.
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
    unit = InterpUnit(width, height, step, None if eps_port else eps, fill, **unit_kw)
    lat = (max(0, latency - spread), latency + spread) if spread else latency
    run = simulate_frame(unit, frame, latency=lat, reorder=bool(spread), ids=ids if m else None,
                         ray_rate=rate, seed=seed, eps=eps if eps_port else None,
                         fb_rate=fb_rate)
    ref = golden.interpolate(frame, golden.Params(**unit.params.golden_kwargs(eps)),
                             ids=ids if m else None)
    return {
        "W": width, "H": height, "latency": latency, "rate": rate, "cycles": run.stats["stat_cycles"],
        "ratio": run.stats["stat_cycles"] / (width * height), "rays": run.stats["stat_rays"],
        "exact": bool(np.array_equal(run.frame, ref.frame)
                      and np.array_equal(run.traced, ref.traced)),
        "rows": unit.params.rows, "pending": unit.params.pending, "lanes": unit.params.lanes,
    }


@guarded
def main(argv=None):
    """Command-line entry point; exit status 0 when every frame is exact, 1 when not, 2 with one
    ``error:`` line on a bad argument, 130 on Ctrl-C."""
    from gen.unit_options import add_unit_options, unit_kwargs
    from .frame_time import frame_cycles
    from .tracer_timing import rate_arg, rate_of
    ap = ArgumentParser(prog="python -m sim.cycle_bench", description=__doc__.split("\n")[0])
    scenes = scene_names()
    ap.add_argument("--scene", default="cornell", choices=scenes, metavar="SCENE",
                    help=f"scene to trace: {', '.join(scenes)} (default cornell)")
    ap.add_argument("--sizes", type=size_list("--sizes"), default="64x64,256x16",
                    help="WxH,... (each 1..8192; default 64x64,256x16)")
    ap.add_argument("--latencies", type=int_list(0, 256, "--latencies"), default="0,16,128",
                    help="fixed tracer latencies, cycles, each 0..256 (default 0,16,128)")
    ap.add_argument("--rate", type=rate_arg, default="1",
                    help="rays the tracer takes per clock: 1 (default) or 1/N, N in 2..1024 "
                         "(ready one cycle in N), as 1/N or its decimal")
    ap.add_argument("--spread", type=int_in(0, 256, "--spread"), default=0,
                    help="latency spread J, 0..256: each return's latency uniform in L-J..L+J "
                         "(at least 0) and returns in random order (default 0: fixed latency, "
                         "in order)")
    ap.add_argument("--fb-rate", type=real_in(0.01, 1, "--fb-rate"), default=1.0,
                    help="probability of m_fb_tready per clock, 0.01..1 (default 1: no "
                         "frame-buffer back-pressure)")
    ap.add_argument("--seed", type=int_in(0, 2**31 - 1, "--seed"), default=0,
                    help="seed of the random latencies, order and back-pressure, "
                         "0..2147483647 (default 0)")
    add_unit_options(ap, frame_size=False, defaults={"step": 5, "eps": 8, "fill": "linear"})
    ap.add_argument("--fit", action="store_true",
                    help="also run each frame stacked twice and print cycles = a*W*H + c")
    a = ap.parse_args(argv)
    from hdl.params import UnitParams
    sizes, lats = a.sizes, a.latencies
    kw = unit_kwargs(a)
    step, eps, fill = kw.pop("step"), kw.pop("eps"), kw.pop("fill")
    for w, h in sizes:
        try:
            UnitParams(width=w, height=h, step=step, eps=eps, fill=fill, **kw)
        except (ValueError, TypeError) as e:
            ap.error(str(e))
    rate = float(rate_of(a.rate))
    spread, seed = a.spread, a.seed
    timing = (f"latency L-{spread}..L+{spread}, random order" if spread
              else "fixed latency, in order")
    fb = f"m_fb_tready {a.fb_rate:g} per clock" if a.fb_rate < 1 else "no FB back-pressure"
    print(f"scene={a.scene} s={step} eps={'port (8)' if eps is None else eps} fill={fill} "
          f"stagger={a.stagger} id_bits={a.id_bits} step_y={a.step_y} tid_bits={a.tid_bits}, "
          f"tracer rate {a.rate} "
          f"ray/clock, {timing}, {fb}, seed {seed}; model: sim.frame_time")
    print(f"{'W':>5} {'H':>4} {'lat':>4} {'cycles':>8} {'/(W*H)':>7} {'rays':>6} {'R':>3} {'P':>4} "
          f"{'model':>8} {'err':>6} exact")
    ok = True

    def line(r, suffix):
        model = frame_cycles(r["W"], r["H"], r["rays"], rate, r["latency"], step=step,
                             step_y=a.step_y)
        print(f"{r['W']:>5} {r['H']:>4} {r['latency']:>4} {r['cycles']:>8} {r['ratio']:>7.3f} "
              f"{r['rays']:>6} {r['rows']:>3} {r['pending']:>4} {model:>8} "
              f"{100 * (model / r['cycles'] - 1):>+5.1f}% {r['exact']}  {suffix}", flush=True)

    for w, h in sizes:
        frame, ids = (scene_frame_ids(a.scene, w, h) if a.id_bits
                      else (scene_frame(a.scene, w, h), None))
        for lat in lats:
            t = time.time()
            r = measure(w, h, lat, scene=a.scene, step=step, eps=8 if eps is None else eps,
                        fill=fill, frame=frame, ids=ids, rate=a.rate, spread=spread,
                        fb_rate=a.fb_rate, seed=seed, **{**kw, "eps_port": eps is None})
            ok &= r["exact"]
            line(r, f"({time.time() - t:.0f} s)")
            if a.fit:
                r2 = measure(w, 2 * h, lat, scene=a.scene, step=step,
                             eps=8 if eps is None else eps, fill=fill,
                             frame=np.vstack([frame, frame]),
                             ids=None if ids is None else np.vstack([ids, ids]), rate=a.rate,
                             spread=spread, fb_rate=a.fb_rate, seed=seed,
                             **{**kw, "eps_port": eps is None})
                ok &= r2["exact"]
                slope = (r2["cycles"] - r["cycles"]) / (w * h)
                const = r["cycles"] - slope * w * h
                line(r2, f"(stacked) => cycles = {slope:.3f} * W*H + {const:.0f}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
