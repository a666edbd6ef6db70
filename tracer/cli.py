"""Command line of the tracer: ``python -m tracer render`` and ``python -m tracer bench``.

``render`` traces a scene fully (the reference) and with the golden model's
interpolation, prints the accounting and the error, and writes PNGs:

* ``reference.png``    the fully traced frame,
* ``interpolated.png`` the frame the interpolation algorithm produces,
* ``error.png``        per-pixel largest channel error (colour map, legend in
  the printed text),
* ``traced.png``       mask of the traced pixels (white = a ray was traced).

``bench`` prints the throughput figures of the foundation issue (Embree rays
per second, full and interpolated render time, model throughput).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from cmdline import ArgumentParser, CommandError, Outputs, guarded, int_in, size, write_png
from contract import ENCODINGS, FILLS, MAX_EPS, MAX_STEP, MODES
from contract.limits import MAX_ID_BITS, MAX_STEP_Y, TESTS

__all__ = ["main", "build_parser"]

#: The files ``render`` writes into its output folder.
RENDER_FILES = ("reference.png", "interpolated.png", "error.png", "traced.png")


def build_parser() -> ArgumentParser:
    """The argument parser of ``python -m tracer``."""
    from tracer.scenes import ALL_SCENE_NAMES, MESH_SCENE_NAMES

    p = ArgumentParser(prog="python -m tracer",
                       description="Embree tracer with interpixel interpolation")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("render", help="render fully and interpolated; write PNGs and figures")
    src = r.add_mutually_exclusive_group()
    src.add_argument("--scene", choices=ALL_SCENE_NAMES, default="cornell",
                     help=f"scene: {', '.join(ALL_SCENE_NAMES)} ({', '.join(MESH_SCENE_NAMES)}: "
                          f"real meshes of pybullet_data; default cornell)")
    src.add_argument("--mesh", type=Path, help="any mesh file trimesh reads")
    r.add_argument("--size", type=size, default=(512, 512), help="WxH, each 1..8192 (default 512x512)")
    r.add_argument("--step", type=int_in(1, MAX_STEP, "--step"), default=5,
                   help=f"s, 1..{MAX_STEP} (default 5)")
    r.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=8,
                   help=f"tolerance, 0..{MAX_EPS} (default 8)")
    r.add_argument("--fill", choices=FILLS, default="linear")
    r.add_argument("--mode", choices=MODES, default="refine",
                   help=f"{', '.join(MODES)} (default refine; refine2d and the options below: "
                        f"docs/METHODS.md)")
    r.add_argument("--step-y", type=int_in(1, MAX_STEP_Y, "--step-y"), default=None,
                   help=f"refine2d only: cell height s_y, 1..{MAX_STEP_Y} (default min(step, 16))")
    r.add_argument("--coherence", action="store_true",
                   help="refine only: inherit the failed tests of the row above")
    r.add_argument("--stagger", action="store_true", help="refine only: shift each row's grid")
    r.add_argument("--id-bits", type=int_in(0, MAX_ID_BITS, "--id-bits"), default=0,
                   help=f"geometry-aware test on this many low bits of the per-pixel ID word, "
                        f"0..{MAX_ID_BITS} (default 0: the paper's test; 8: material, 11: and normal)")
    r.add_argument("--test", choices=TESTS, default="abs",
                   help="segment test: abs (the paper's, default) or contrast (Mitchell's, "
                        "refine and refine2d only; docs/METHODS.md section 5)")
    r.add_argument("--encoding", choices=ENCODINGS, default="srgb")
    r.add_argument("-o", "--out", default="out",
                   help=f"output folder (default out/): {', '.join(RENDER_FILES)}, written "
                        "together at the end, none of them on an error")

    b = sub.add_parser("bench", help="print tracer and model throughput figures")
    b.add_argument("--size", type=size, default=(1024, 1024),
                   help="WxH, each 1..8192 (default 1024x1024)")
    b.add_argument("--step", type=int_in(1, MAX_STEP, "--step"), default=5,
                   help=f"s, 1..{MAX_STEP} (default 5)")
    b.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=8,
                   help=f"tolerance, 0..{MAX_EPS} (default 8)")
    b.add_argument("--repeat", type=int_in(1, 20, "--repeat"), default=3,
                   help="runs per figure, 1..20; the median is printed (default 3)")
    return p


def _load_scene(args):
    from tracer import scenes

    if args.mesh is not None:
        return scenes.load_mesh_scene(args.mesh), str(args.mesh)
    return scenes.build(args.scene), args.scene


def _render(args) -> int:
    import golden
    from gen.report.metrics import ERROR_FULL_SCALE, error_map_rgb, image_errors
    from gen.report.trace_timing import TimedTrace
    from tracer import Tracer

    w, h = args.size
    with Outputs() as outputs:
        out = outputs.folder(args.out, "-o", RENDER_FILES)
        try:
            params = golden.Params(width=w, height=h, step=args.step, eps=args.eps,
                                   fill=args.fill, mode=args.mode, step_y=args.step_y,
                                   coherence=int(args.coherence), stagger=int(args.stagger),
                                   id_bits=args.id_bits, test=args.test)
            scene, label = _load_scene(args)
        except (ValueError, OSError) as exc:
            raise CommandError(str(exc).replace("step_y", "--step-y").replace("id_bits", "--id-bits")
                               .replace("coherence=", "--coherence=").replace("stagger=", "--stagger=")
                               .replace("test=", "--test=")) from None

        tracer = Tracer(scene, w, h, encoding=args.encoding)
        t0 = time.perf_counter()
        reference, ids = tracer.render_ids() if params.id_bits else (tracer.render(), None)
        t_full = time.perf_counter() - t0
        full_counters = _counters_text(tracer)

        tracer.counters.reset()
        t0 = time.perf_counter()
        if params.mode == "refine" and params.is_paper:
            # tracing on demand: the ray set of the interpolated render is traced again
            timed = TimedTrace(tracer.trace)
            result = golden.run(timed, params)
            traced_s = timed.seconds
        else:
            # the other modes run on the known frame (the model's fast path, docs/METHODS.md 6)
            result = golden.interpolate(reference, params, ids=ids)
            traced_s = None
        t_interp = time.perf_counter() - t0
        interp_counters = _counters_text(tracer) if traced_s is not None else "rays from the reference"

        images = (reference, result.frame, error_map_rgb(reference, result.frame), result.traced)
        for name, image in zip(RENDER_FILES, images):
            write_png(outputs.stage(out / name), image)
        outputs.commit()

    m = image_errors(reference, result.frame, perceptual=False)
    extra = "".join(f", {k}={v}" for k, v in params.as_dict().items()
                    if k in ("step_y", "coherence", "stagger", "id_bits", "test"))
    print(f"scene {label}, {w}x{h}, s={args.step}, eps={args.eps}, fill={args.fill}, "
          f"mode={args.mode}{extra}, encoding={args.encoding}")
    print(result.accounting.summary())
    print(f"PSNR {m['psnr_db']:.2f} dB, largest channel error {m['max_channel_error']}, "
          f"mean abs error {m['mean_abs_error']:.3f}, pixels off > 1%: {100 * m['share_over_1pct']:.3f}%, "
          f"> 25%: {100 * m['share_over_25pct']:.4f}%")
    if traced_s is not None:
        print(f"tracing wall time: full {t_full * 1e3:.1f} ms ({full_counters}); interpolated "
              f"{t_interp * 1e3:.1f} ms of which tracing {traced_s * 1e3:.1f} ms, model "
              f"{(t_interp - traced_s) * 1e3:.1f} ms ({interp_counters}); ratio "
              f"{t_interp / t_full:.3f} at ray fraction {result.accounting.ray_fraction:.3f}")
    else:
        print(f"tracing wall time: full {t_full * 1e3:.1f} ms ({full_counters}); model on the "
              f"traced frame {t_interp * 1e3:.1f} ms ({interp_counters}) at ray fraction "
              f"{result.accounting.ray_fraction:.3f}")
    print(f"wrote {', '.join(RENDER_FILES)} to {out}/ (error.png: black = exact, "
          f"brightest = {ERROR_FULL_SCALE:.0f}+ levels off)")
    return 0


def _counters_text(tracer) -> str:
    c = tracer.counters
    return (f"rays: {c.primary} primary, {c.shadow} shadow, {c.reflection} reflection"
            + (f", {c.nan_pixels} NaN pixels" if getattr(c, "nan_pixels", 0) else ""))


def _median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _bench(args) -> int:
    import golden
    from tracer import Tracer, scenes

    w, h = args.size
    scene = scenes.build("cornell")
    tracer = Tracer(scene, w, h)

    # Primary rays only: a scene with the same geometry and no lights, no mirrors.
    from dataclasses import replace
    bare = replace(scene, lights=[])
    bare_tracer = Tracer(bare, w, h)
    t_primary = _median_time(bare_tracer.render, args.repeat)
    print(f"Embree primary rays, one core: {w * h / t_primary / 1e6:.2f} Mrays/s "
          f"({w}x{h} frame, no lights, median of {args.repeat})")

    reference = tracer.render()
    t_full = _median_time(tracer.render, args.repeat)
    print(f"full shaded render of cornell at {w}x{h}: {t_full * 1e3:.1f} ms")

    params = golden.Params(width=w, height=h, step=args.step, eps=args.eps,
                           fill="linear", mode="refine")
    result = golden.run(tracer.trace, params)
    t_interp = _median_time(lambda: golden.run(tracer.trace, params), args.repeat)
    frac = result.accounting.ray_fraction
    target = 1.2 * frac * t_full + 0.050
    print(f"interpolated render (refine, s={args.step}, eps={args.eps}, linear): "
          f"{t_interp * 1e3:.1f} ms, ratio to full {t_interp / t_full:.3f}, "
          f"ray fraction {frac:.3f}; target <= 1.2 x fraction x full + 50 ms = "
          f"{target * 1e3:.1f} ms: {'met' if t_interp <= target else 'NOT met'}")

    for mode in MODES:
        p = golden.Params(width=w, height=h, step=args.step, eps=args.eps,
                          fill="linear", mode=mode)
        t_model = _median_time(lambda: golden.interpolate(reference, p), args.repeat)
        rate = w * h / t_model / 1e6
        note = " (target >= 10)" if mode == "refine" else ""
        print(f"model throughput, {mode}, frame traced in advance: {rate:.2f} Mpixel/s{note}")
    return 0


@guarded
def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code (2 with one ``error:`` line on bad input or an
    unusable output folder)."""
    args = build_parser().parse_args(argv)
    if args.command == "render":
        return _render(args)
    return _bench(args)
