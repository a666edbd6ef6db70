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

import json
import shutil
import sys

import numpy as np

from cmdline import ArgumentParser, Outputs, guarded, int_in, size, write_png
from contract import FILLS, MAX_EPS, MAX_STEP

__all__ = ["main", "build_parser"]

#: The files the demo writes into ``--out``.
_FILES = ("cosim_unit.v", "cosim_hw.png", "cosim_model.png")


def build_parser() -> ArgumentParser:
    """The argument parser of ``python -m tb.demo``."""
    from tracer.scenes import SCENE_NAMES

    ap = ArgumentParser(prog="python -m tb.demo", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="out",
                    help="output folder (default out/): cosim_unit.v, cosim_hw.png and "
                         "cosim_model.png, written together at the end")
    ap.add_argument("--scene", choices=SCENE_NAMES, default="cornell",
                    help=f"built-in scene: {', '.join(SCENE_NAMES)} (default cornell)")
    ap.add_argument("--size", type=size, default=(64, 48), help="WxH, each 1..8192 (default 64x48)")
    ap.add_argument("--step", type=int_in(1, MAX_STEP, "--step"), default=4,
                    help=f"grid step s, 1..{MAX_STEP} (default 4)")
    ap.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=8,
                    help=f"tolerance 0..{MAX_EPS} (default 8)")
    ap.add_argument("--fill", choices=FILLS, default="linear")
    ap.add_argument("--sim", choices=("icarus", "verilator"), default="icarus")
    return ap


def _cosimulate(a, unit, outputs, out):
    """Build, run ``test_frames`` and stage the outputs; returns (failure, hw, model, measurements)."""
    from tb.frames import scene_frame
    from tb.runner import CocotbFailure, build_unit, run_tests

    frame_path = scene_frame(a.scene, unit.width, unit.height)
    build = build_unit(unit, a.sim, waves=False)
    shutil.copy(build.verilog, outputs.stage(out / "cosim_unit.v"))
    print(f"Verilog: {out / 'cosim_unit.v'} (module {build.toplevel})")
    scenario = {"frames": [{"source": a.scene, "path": str(frame_path)}], "dump": True}
    failure = None
    try:
        run_tests(build, scenario, testcases=["test_frames"], run_name="demo")
    except CocotbFailure as exc:
        failure = exc
    run_dir = build.build_dir / "demo"
    hw_file, model_file = run_dir / "hw_frame_1.npy", run_dir / "model_frame_1.npy"
    if not hw_file.exists():
        return failure, None, None, {}
    hw, model = np.load(hw_file), np.load(model_file)
    write_png(outputs.stage(out / "cosim_hw.png"), hw)
    write_png(outputs.stage(out / "cosim_model.png"), model)
    meas = {}
    mfile = run_dir / "measurements.json"
    if mfile.exists():
        meas = json.loads(mfile.read_text()).get("frames", [{}])[0]
    return failure, hw, model, meas


@guarded
def main(argv=None) -> int:
    """Run the demo; returns the exit status (0 bit-exact, 1 not, 2 bad arguments or output)."""
    from tb.runner import UnitConfig

    ap = build_parser()
    a = ap.parse_args(argv)
    width, height = a.size
    try:
        unit = UnitConfig(width, height, a.step, a.eps, a.fill)
    except (ValueError, TypeError) as exc:
        ap.error(str(exc))
    with Outputs() as outputs:
        out = outputs.folder(a.out, "--out", _FILES)
        print(f"demo: {a.scene} {width}x{height}, s={a.step}, eps={a.eps}, fill={a.fill}, {a.sim}")
        failure, hw, model, meas = _cosimulate(a, unit, outputs, out)
        outputs.commit()
    if hw is None:
        print(f"co-simulation produced no frame:\n{failure}")
        return 1
    exact = bool(np.array_equal(hw, model)) and failure is None
    wrong = int(np.count_nonzero(hw != model))
    pixels = width * height
    print(f"bit-exact against the golden model: {'yes' if exact else 'NO'}"
          + ("" if exact else f" ({wrong} of {pixels} pixels differ)"))
    if meas:
        rays = meas["rays"]
        print(f"cycles: {meas['cycles']} for {pixels} pixels ({meas['cycles'] / pixels:.2f} per pixel)")
        print(f"rays: {rays} of {pixels} ({100.0 * rays / pixels:.1f}%), "
              f"saved {pixels - rays} ({100.0 * (pixels - rays) / pixels:.1f}%)")
    print(f"wrote {out / 'cosim_hw.png'} (simulated hardware) and {out / 'cosim_model.png'} (model)")
    if failure is not None:
        print(f"checks failed:\n{str(failure)[:3000]}")
    return 0 if exact else 1


if __name__ == "__main__":
    sys.exit(main())
