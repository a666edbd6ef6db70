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

import argparse
import sys
import time
from pathlib import Path

import numpy as np

#: Largest channel error (levels of 255) shown at full brightness in error.png.
ERROR_FULL_SCALE = 16.0

__all__ = ["ERROR_FULL_SCALE", "main", "build_parser", "parse_size", "error_metrics", "write_png",
           "error_map_rgb"]


def parse_size(text: str) -> tuple[int, int]:
    """Parse ``WxH`` into ``(W, H)``, each 1..8192.

    Raises
    ------
    argparse.ArgumentTypeError
        When the text is not ``WxH`` or a dimension is out of range.
    """
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() for p in parts):
        raise argparse.ArgumentTypeError(
            f"size must be WxH with whole numbers, e.g. 512x512 (got {text!r})")
    w, h = int(parts[0]), int(parts[1])
    for name, v in (("width", w), ("height", h)):
        if not 1 <= v <= 8192:
            raise argparse.ArgumentTypeError(
                f"{name} must be in 1..8192 (got {v})")
    return w, h


def _int_in(lo: int, hi: int, what: str):
    def conv(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{what} must be a whole number in {lo}..{hi} (got {text!r})") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{what} must be in {lo}..{hi} (got {v})")
        return v
    return conv


def error_metrics(reference: np.ndarray, image: np.ndarray) -> dict:
    """Error of a packed RGB888 frame against the reference.

    Returns
    -------
    dict
        ``psnr_db`` (inf for identical frames), ``max_channel_error`` (0..255),
        ``mean_abs_error`` (per channel, 0..255), ``share_over_1pct`` and
        ``share_over_25pct`` (share of pixels whose largest channel error is
        above 2.55 resp. 63.75).
    """
    from golden.colour import unpack

    a = unpack(reference).astype(np.int32)
    b = unpack(image).astype(np.int32)
    diff = np.abs(a - b)
    mse = float(np.mean(diff.astype(np.float64) ** 2))
    psnr = float("inf") if mse == 0 else 10.0 * np.log10(255.0 ** 2 / mse)
    per_pixel = diff.max(axis=-1)
    return {
        "psnr_db": psnr,
        "max_channel_error": int(per_pixel.max()) if per_pixel.size else 0,
        "mean_abs_error": float(diff.mean()) if diff.size else 0.0,
        "share_over_1pct": float(np.mean(per_pixel > 2.55)),
        "share_over_25pct": float(np.mean(per_pixel > 63.75)),
    }


def error_map_rgb(reference: np.ndarray, image: np.ndarray) -> np.ndarray:
    """Per-pixel largest channel error as an RGB image (``magma`` colour map,
    black = exact, full scale = :data:`ERROR_FULL_SCALE` or more levels off)."""
    from matplotlib import colormaps
    from golden.colour import unpack

    diff = np.abs(unpack(reference).astype(np.int32) - unpack(image).astype(np.int32))
    level = np.clip(diff.max(axis=-1) / ERROR_FULL_SCALE, 0.0, 1.0)
    rgb = colormaps["magma"](level)[..., :3]
    return (rgb * 255.0 + 0.5).astype(np.uint8)


def write_png(path: Path, image: np.ndarray) -> None:
    """Write a packed (H, W) uint32 frame, an (H, W, 3) uint8 image or an
    (H, W) bool mask as PNG."""
    from PIL import Image
    from golden.colour import unpack

    if image.dtype == bool:
        arr = np.where(image, 255, 0).astype(np.uint8)
    elif image.ndim == 2:
        arr = unpack(image)
    else:
        arr = image
    Image.fromarray(arr).save(path)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m tracer``."""
    from tracer.scenes import SCENE_NAMES

    p = argparse.ArgumentParser(prog="python -m tracer",
                                description="Embree tracer with interpixel interpolation")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("render", help="render fully and interpolated; write PNGs and figures")
    src = r.add_mutually_exclusive_group()
    src.add_argument("--scene", choices=SCENE_NAMES, default="cornell",
                     help="built-in scene (default: cornell)")
    src.add_argument("--mesh", type=Path, help="any mesh file trimesh reads")
    r.add_argument("--size", type=parse_size, default=(512, 512), help="WxH, each 1..8192 (default 512x512)")
    r.add_argument("--step", type=_int_in(1, 64, "--step"), default=5, help="s, 1..64 (default 5)")
    r.add_argument("--eps", type=_int_in(0, 256, "--eps"), default=8, help="tolerance, 0..256 (default 8)")
    r.add_argument("--fill", choices=("average", "linear"), default="linear")
    r.add_argument("--mode", choices=("refine", "fixed", "variable"), default="refine")
    r.add_argument("--encoding", choices=("srgb", "linear"), default="srgb")
    r.add_argument("-o", "--out", type=Path, default=Path("out"), help="output folder (default out/)")

    b = sub.add_parser("bench", help="print tracer and model throughput figures")
    b.add_argument("--size", type=parse_size, default=(1024, 1024))
    b.add_argument("--step", type=_int_in(1, 64, "--step"), default=5)
    b.add_argument("--eps", type=_int_in(0, 256, "--eps"), default=8)
    b.add_argument("--repeat", type=_int_in(1, 20, "--repeat"), default=3,
                   help="runs per figure; the median is printed (default 3)")
    return p


def _load_scene(args):
    from tracer import scenes

    if args.mesh is not None:
        return scenes.load_mesh_scene(args.mesh), str(args.mesh)
    return scenes.build(args.scene), args.scene


class _TimedTrace:
    """Wrap a trace callback, adding up the wall time spent inside it."""

    def __init__(self, trace):
        self._trace = trace
        self.seconds = 0.0

    def __call__(self, xs, ys):
        t0 = time.perf_counter()
        try:
            return self._trace(xs, ys)
        finally:
            self.seconds += time.perf_counter() - t0


def _render(args) -> int:
    import golden
    from tracer import Tracer

    w, h = args.size
    try:
        params = golden.Params(width=w, height=h, step=args.step, eps=args.eps,
                               fill=args.fill, mode=args.mode)
        scene, label = _load_scene(args)
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

    tracer = Tracer(scene, w, h, encoding=args.encoding)
    t0 = time.perf_counter()
    reference = tracer.render()
    t_full = time.perf_counter() - t0
    full_counters = _counters_text(tracer)

    tracer.counters.reset()
    timed = _TimedTrace(tracer.trace)
    t0 = time.perf_counter()
    result = golden.run(timed, params)
    t_interp = time.perf_counter() - t0
    interp_counters = _counters_text(tracer)

    args.out.mkdir(parents=True, exist_ok=True)
    write_png(args.out / "reference.png", reference)
    write_png(args.out / "interpolated.png", result.frame)
    write_png(args.out / "error.png", error_map_rgb(reference, result.frame))
    write_png(args.out / "traced.png", result.traced)

    m = error_metrics(reference, result.frame)
    print(f"scene {label}, {w}x{h}, s={args.step}, eps={args.eps}, fill={args.fill}, "
          f"mode={args.mode}, encoding={args.encoding}")
    print(result.accounting.summary())
    print(f"PSNR {m['psnr_db']:.2f} dB, largest channel error {m['max_channel_error']}, "
          f"mean abs error {m['mean_abs_error']:.3f}, pixels off > 1%: {100 * m['share_over_1pct']:.3f}%, "
          f"> 25%: {100 * m['share_over_25pct']:.4f}%")
    print(f"tracing wall time: full {t_full * 1e3:.1f} ms ({full_counters}); interpolated "
          f"{t_interp * 1e3:.1f} ms of which tracing {timed.seconds * 1e3:.1f} ms, model "
          f"{(t_interp - timed.seconds) * 1e3:.1f} ms ({interp_counters}); ratio "
          f"{t_interp / t_full:.3f} at ray fraction {result.accounting.ray_fraction:.3f}")
    print(f"wrote {', '.join(n for n in ('reference.png', 'interpolated.png', 'error.png', 'traced.png'))} "
          f"to {args.out}/ (error.png: black = exact, "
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

    for mode in ("refine", "fixed", "variable"):
        p = golden.Params(width=w, height=h, step=args.step, eps=args.eps,
                          fill="linear", mode=mode)
        t_model = _median_time(lambda: golden.interpolate(reference, p), args.repeat)
        rate = w * h / t_model / 1e6
        note = " (target >= 10)" if mode == "refine" else ""
        print(f"model throughput, {mode}, frame traced in advance: {rate:.2f} Mpixel/s{note}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = build_parser().parse_args(argv)
    if args.command == "render":
        return _render(args)
    return _bench(args)
