"""Co-simulation benchmark: cycles per frame against tracer timing, Icarus against Verilator.

Usage::

    python -m tb.bench [--scene cornell] [--size 64x16] [--step 4] [--eps 8] [--fill linear]
                       [--timing-sim icarus] [--out out/]

1. Simulated cycles per frame against ``W*H`` for tracer latency 0, 64 and
   256 cycles crossed with rates 1, 1/2 and 1/8 rays per clock (the cocotb
   test ``test_tracer_timing``), beside the bound ``max(W*H, rays / r)``.
2. Wall time of the same cocotb test (``test_frames`` on the same frame) in
   Icarus and in Verilator, builds excluded, as a ratio from one run.

This is a measurement, not a test: it asserts nothing about speed. Results
are printed and written to ``<out>/bench_cosim.json``.
"""

from __future__ import annotations

import json
import sys
import time
from fractions import Fraction

from cmdline import ArgumentParser, Outputs, guarded, int_in, size
from contract import FILLS, MAX_EPS, MAX_STEP

__all__ = ["main", "timing_table", "wall_ratio"]

GRID = [(lat, rate) for rate in ("1", "1/2", "1/8") for lat in (0, 64, 256)]


def _name(lat: int, rate: str) -> str:
    return f"lat{lat}_r{rate.replace('/', '-')}"


def timing_table(unit, scene: str, sim: str) -> list[dict]:
    """Cycles per frame for each (latency, rate) of :data:`GRID`."""
    from tb.frames import scene_frame
    from tb.runner import build_unit, run_tests

    build = build_unit(unit, sim, waves=False)
    frame = {"source": scene, "path": str(scene_frame(scene, unit.width, unit.height))}
    run_tests(build, {"frames": [frame]}, testcases=[f"test_tracer_timing/timing={_name(l, r)}"
                                                     for l, r in GRID], run_name="bench_timing")
    data = json.loads((build.build_dir / "bench_timing" / "measurements.json").read_text())
    pixels = unit.width * unit.height
    rows = []
    for lat, rate in GRID:
        m = data[f"timing_{_name(lat, rate)}"][0]
        bound = max(pixels, float(m["rays"] / Fraction(rate)))
        rows.append({"latency": lat, "rate": rate, "cycles": m["cycles"], "pixels": pixels,
                     "rays": m["rays"], "cycles_per_pixel": m["cycles"] / pixels,
                     "bound": bound, "cycles_over_bound": m["cycles"] / bound})
    return rows


def wall_ratio(unit, scene: str) -> dict:
    """Wall time of ``test_frames`` in Icarus and Verilator (builds excluded) and their ratio."""
    from tb.frames import scene_frame
    from tb.runner import build_unit, run_tests

    frame = {"source": scene, "path": str(scene_frame(scene, unit.width, unit.height))}
    out = {}
    for sim in ("icarus", "verilator"):
        t0 = time.perf_counter()
        build = build_unit(unit, sim, waves=False)
        t1 = time.perf_counter()
        outcomes = run_tests(build, {"frames": [frame]}, testcases=["test_frames"], run_name="bench_wall")
        t2 = time.perf_counter()
        out[sim] = {"build_s": t1 - t0, "run_s": t2 - t1,
                    "test_real_s": sum(o.real_time_s for o in outcomes),
                    "sim_time_ns": sum(o.sim_time_ns for o in outcomes)}
    out["icarus_over_verilator"] = out["icarus"]["run_s"] / out["verilator"]["run_s"]
    return out


@guarded
def main(argv=None) -> int:
    """Run the benchmark; returns the exit status (2 on bad arguments or an unusable --out)."""
    from tb.runner import UnitConfig
    from tracer.scenes import SCENE_NAMES

    ap = ArgumentParser(prog="python -m tb.bench", description=__doc__.split("\n")[0])
    ap.add_argument("--scene", choices=SCENE_NAMES, default="cornell",
                    help=f"built-in scene: {', '.join(SCENE_NAMES)} (default cornell)")
    ap.add_argument("--size", type=size, default=(64, 16), help="WxH (default 64x16)")
    ap.add_argument("--step", type=int_in(1, MAX_STEP, "--step"), default=4,
                    help=f"grid step s, 1..{MAX_STEP} (default 4)")
    ap.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=8,
                    help=f"tolerance, 0..{MAX_EPS} (default 8)")
    ap.add_argument("--fill", choices=FILLS, default="linear")
    ap.add_argument("--timing-sim", choices=("icarus", "verilator"), default="verilator",
                    help="simulator of the timing table (default verilator)")
    ap.add_argument("--skip-wall", action="store_true", help="only the timing table")
    ap.add_argument("--out", default="out", help="output folder of bench_cosim.json (default out/)")
    a = ap.parse_args(argv)
    try:
        unit = UnitConfig(a.size[0], a.size[1], a.step, a.eps, a.fill)
    except (ValueError, TypeError) as exc:
        ap.error(str(exc))
    with Outputs() as outputs:
        out = outputs.folder(a.out, "--out", ["bench_cosim.json"])
        result = _run(a, unit)
        outputs.stage(out / "bench_cosim.json").write_text(json.dumps(result, indent=1))
        outputs.commit()
    print(f"wrote {out / 'bench_cosim.json'}")
    return 0


def _run(a, unit) -> dict:
    """The timing table and (unless ``--skip-wall``) the wall-time ratio, printed and returned."""
    result = {"unit": unit.to_dict(), "scene": a.scene}
    rows = timing_table(unit, a.scene, a.timing_sim)
    result["timing"] = rows
    print(f"cycles per frame, {a.scene} {unit.width}x{unit.height} s={unit.step} eps={unit.eps} "
          f"({a.timing_sim}); W*H = {unit.width * unit.height}")
    print(f"{'latency':>7} {'rate':>5} {'cycles':>7} {'cyc/px':>7} {'rays':>6} {'bound':>7} {'cyc/bound':>9}")
    for r in rows:
        print(f"{r['latency']:>7} {r['rate']:>5} {r['cycles']:>7} {r['cycles_per_pixel']:>7.2f} "
              f"{r['rays']:>6} {r['bound']:>7.0f} {r['cycles_over_bound']:>9.2f}")
    if not a.skip_wall:
        wall = wall_ratio(unit, a.scene)
        result["wall"] = wall
        print(f"wall time of test_frames (builds excluded): icarus {wall['icarus']['run_s']:.1f} s, "
              f"verilator {wall['verilator']['run_s']:.1f} s, ratio icarus/verilator "
              f"{wall['icarus_over_verilator']:.2f}")
        print(f"  (cocotb test real time: icarus {wall['icarus']['test_real_s']:.2f} s, verilator "
              f"{wall['verilator']['test_real_s']:.2f} s; builds {wall['icarus']['build_s']:.1f} s / "
              f"{wall['verilator']['build_s']:.1f} s)")
    return result


if __name__ == "__main__":
    sys.exit(main())
