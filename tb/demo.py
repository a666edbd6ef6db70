"""Demo: emit the unit's Verilog, co-simulate one frame of the default scene in Icarus.

Usage::

    python -m tb.demo --out out/ [--scene cornell] [--size 64x48] [--step 4] [--eps 8]
                      [--fill linear] [--sim icarus]

Prints whether the frame the simulated hardware wrote is bit-exact against
the golden model, the cycles it took (and per pixel), and the rays saved, and
writes ``<out>/cosim_hw.png`` (the simulated hardware's frame) beside
``<out>/cosim_model.png`` (the model's). The Verilog goes to ``<out>/cosim_unit.v``.
Exit status 0 when bit-exact, 1 otherwise, 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

__all__ = ["main", "to_png"]


def to_png(frame: np.ndarray, path: Path) -> None:
    """Write an (H, W) ``0xRRGGBB`` frame as an 8-bit RGB PNG."""
    from PIL import Image
    f = np.asarray(frame, dtype=np.uint32)
    rgb = np.stack([(f >> 16) & 0xFF, (f >> 8) & 0xFF, f & 0xFF], axis=-1).astype(np.uint8)
    Image.fromarray(rgb, "RGB").save(path)


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size {text!r} is not WxH") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size {text!r}: W and H must be in 1..8192")
    return w, h


def main(argv=None) -> int:
    """Run the demo; returns the exit status."""
    ap = argparse.ArgumentParser(prog="python -m tb.demo", description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=Path("out"), help="output folder (default out/)")
    ap.add_argument("--scene", default="cornell", help="built-in scene (default cornell)")
    ap.add_argument("--size", type=_size, default=(64, 48), help="WxH (default 64x48)")
    ap.add_argument("--step", type=int, default=4, help="grid step s, 1..64 (default 4)")
    ap.add_argument("--eps", type=int, default=8, help="tolerance 0..256 (default 8)")
    ap.add_argument("--fill", choices=("average", "linear"), default="linear")
    ap.add_argument("--sim", choices=("icarus", "verilator"), default="icarus")
    a = ap.parse_args(argv)

    from tb.frames import scene_frame
    from tb.runner import CocotbFailure, UnitConfig, build_unit, run_tests

    width, height = a.size
    try:
        unit = UnitConfig(width, height, a.step, a.eps, a.fill)
    except (ValueError, TypeError) as exc:
        ap.error(str(exc))
    a.out.mkdir(parents=True, exist_ok=True)
    print(f"demo: {a.scene} {width}x{height}, s={a.step}, eps={a.eps}, fill={a.fill}, {a.sim}")
    frame_path = scene_frame(a.scene, width, height)
    build = build_unit(unit, a.sim, waves=False)
    shutil.copy(build.verilog, a.out / "cosim_unit.v")
    print(f"Verilog: {a.out / 'cosim_unit.v'} (module {build.toplevel})")
    scenario = {"frames": [{"source": a.scene, "path": str(frame_path)}], "dump": True}
    failure = None
    try:
        run_tests(build, scenario, testcases=["test_frames"], run_name="demo")
    except CocotbFailure as exc:
        failure = exc
    run_dir = build.build_dir / "demo"
    hw_file, model_file = run_dir / "hw_frame_1.npy", run_dir / "model_frame_1.npy"
    if not hw_file.exists():
        print(f"co-simulation produced no frame:\n{failure}")
        return 1
    hw, model = np.load(hw_file), np.load(model_file)
    to_png(hw, a.out / "cosim_hw.png")
    to_png(model, a.out / "cosim_model.png")
    exact = bool(np.array_equal(hw, model)) and failure is None
    wrong = int(np.count_nonzero(hw != model))
    meas = {}
    mfile = run_dir / "measurements.json"
    if mfile.exists():
        meas = json.loads(mfile.read_text()).get("frames", [{}])[0]
    pixels = width * height
    print(f"bit-exact against the golden model: {'yes' if exact else 'NO'}"
          + ("" if exact else f" ({wrong} of {pixels} pixels differ)"))
    if meas:
        rays = meas["rays"]
        print(f"cycles: {meas['cycles']} for {pixels} pixels ({meas['cycles'] / pixels:.2f} per pixel)")
        print(f"rays: {rays} of {pixels} ({100.0 * rays / pixels:.1f}%), "
              f"saved {pixels - rays} ({100.0 * (pixels - rays) / pixels:.1f}%)")
    print(f"wrote {a.out / 'cosim_hw.png'} (simulated hardware) and {a.out / 'cosim_model.png'} (model)")
    if failure is not None:
        print(f"checks failed:\n{str(failure)[:3000]}")
    return 0 if exact else 1


if __name__ == "__main__":
    sys.exit(main())
