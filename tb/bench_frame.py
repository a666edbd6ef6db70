"""Benchmark: one whole frame co-simulated (cocotb), cycles per pixel at a tracer latency.

Usage::

    python -m tb.bench_frame [--scene cornell] [--size 1024x768] [--latency 128]
                             [--sim verilator] [--step 5] [--eps 8] [--fill linear]
                             [--rows R] [--pending P] [--stagger 0|1] [--step-y N] [--tid-bits T]
                             [--out out/]

Builds the unit (default configuration of the resource report: eps port,
``fill = linear``, ``s = 5``; ``rows`` / ``pending`` at their defaults unless
given), traces ``--scene`` with the Embree tracer (``cornell``, ``spheres``,
``thin``, ``gradient`` or a real mesh such as ``duck``), runs the cocotb test
``test_frames`` on it with a fixed tracer latency at one ray per clock and no
frame-buffer back-pressure, and prints the cycles from ``start`` to ``done``,
cycles per pixel, the ray count, whether the frame is bit-exact against the
golden model (the cocotb test checks the frame, the ray set and the
statistics) and the wall time. This is a measurement, not a test; the result
is also written to ``<out>/bench_frame_<scene>_<W>x<H>_lat<L>.json`` (``_stagger`` /
``_sy<N>`` / ``_tid<T>`` before ``.json`` with ``--stagger 1`` / ``--step-y N`` /
``--tid-bits T``).
Exit status 0 when bit-exact, 1 otherwise, 2 on bad arguments.
"""

from __future__ import annotations

import json
import sys
import time

from cmdline import ArgumentParser, Outputs, guarded, int_in, size
from contract import FILLS, MAX_EPS, MAX_STEP

__all__ = ["main", "run_frame"]


def run_frame(unit, scene: str, latency: int, sim: str, eps: int) -> dict:
    """Build ``unit`` for ``sim`` and run ``test_frames`` on one ``scene`` frame.

    Returns
    -------
    dict
        ``cycles``, ``pixels``, ``cycles_per_pixel``, ``rays``, ``exact``,
        ``message`` (the failure, if any), ``trace_s``, ``build_s``, ``sim_s``.
    """
    from tb.frames import scene_frame
    from tb.runner import CocotbFailure, build_unit, run_tests

    t0 = time.perf_counter()
    path = scene_frame(scene, unit.width, unit.height)
    t1 = time.perf_counter()
    build = build_unit(unit, sim, waves=False)
    t2 = time.perf_counter()
    scenario = {"frames": [{"source": scene, "path": str(path)}],
                "timing": {"latency": latency, "rate": "1"}, "eps_values": [eps]}
    message = ""
    try:
        run_tests(build, scenario, testcases=["test_frames"], run_name=f"bench_frame_lat{latency}")
    except CocotbFailure as exc:
        message = str(exc)[:3000]
    t3 = time.perf_counter()
    mfile = build.build_dir / f"bench_frame_lat{latency}" / "measurements.json"
    meas = json.loads(mfile.read_text()).get("frames", [{}])[0] if mfile.exists() and not message else {}
    pixels = unit.width * unit.height
    cycles = meas.get("cycles")
    return {"scene": scene, "width": unit.width, "height": unit.height, "latency": latency,
            "rate": "1", "sim": sim, "unit": unit.to_dict(), "cycles": cycles, "pixels": pixels,
            "cycles_per_pixel": cycles / pixels if cycles else None, "rays": meas.get("rays"),
            "exact": not message and cycles is not None, "message": message,
            "trace_s": t1 - t0, "build_s": t2 - t1, "sim_s": t3 - t2}


@guarded
def main(argv=None) -> int:
    """Run the benchmark; returns the exit status (0 bit-exact, 1 not, 2 bad arguments)."""
    from contract.limits import MAX_STEP_Y, MAX_TID_BITS
    from gen.verilog import STEP_Y_HELP, TID_BITS_HELP
    from tb.runner import SIMULATORS, UnitConfig
    from tracer.scenes import ALL_SCENE_NAMES

    ap = ArgumentParser(prog="python -m tb.bench_frame", description=__doc__.split("\n")[0])
    ap.add_argument("--scene", choices=ALL_SCENE_NAMES, default="cornell",
                    help=f"scene: {', '.join(ALL_SCENE_NAMES)} (default cornell)")
    ap.add_argument("--size", type=size, default=(1024, 768), help="WxH (default 1024x768)")
    ap.add_argument("--latency", type=int_in(0, 256, "--latency"), default=128,
                    help="fixed tracer latency in cycles, 0..256 (default 128)")
    ap.add_argument("--sim", choices=SIMULATORS, default="verilator")
    ap.add_argument("--step", type=int_in(1, MAX_STEP, "--step"), default=5,
                    help=f"grid step s, 1..{MAX_STEP} (default 5)")
    ap.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=8,
                    help=f"tolerance driven on the eps port, 0..{MAX_EPS} (default 8)")
    ap.add_argument("--fill", choices=FILLS, default="linear")
    ap.add_argument("--rows", type=int, default=None,
                    help="rows in flight, a power of two 2..64 (default: the unit's)")
    ap.add_argument("--pending", type=int, default=None,
                    help="PE-array entries, max(1, s//2)..256 (default: the unit's, 64 at s=5)")
    ap.add_argument("--stagger", type=int, choices=(0, 1), default=0,
                    help="staggered grid (generation option), 0 (default) or 1")
    ap.add_argument("--step-y", type=int_in(0, MAX_STEP_Y, "--step-y"), default=0, metavar="N",
                    help=STEP_Y_HELP)
    ap.add_argument("--tid-bits", type=int_in(0, MAX_TID_BITS, "--tid-bits"), default=0,
                    metavar="T", help=TID_BITS_HELP)
    ap.add_argument("--out", default="out", help="output folder of the JSON (default out/)")
    a = ap.parse_args(argv)
    extra = {k: v for k, v in (("rows", a.rows), ("pending", a.pending)) if v is not None}
    for name in ("stagger", "step_y", "tid_bits"):      # generation options, passed only when set
        if getattr(a, name):
            extra[name] = getattr(a, name)
    try:
        from hdl.params import UnitParams
        params = UnitParams(a.size[0], a.size[1], a.step, None, a.fill, **extra)
        unit = UnitConfig(a.size[0], a.size[1], a.step, None, a.fill, extra=extra)
    except (ValueError, TypeError) as exc:
        ap.error(str(exc))
    name = (f"bench_frame_{a.scene}_{a.size[0]}x{a.size[1]}_lat{a.latency}"
            f"{'_stagger' if a.stagger else ''}{f'_sy{a.step_y}' if a.step_y else ''}"
            f"{f'_tid{a.tid_bits}' if a.tid_bits else ''}.json")
    print(f"bench_frame: {a.scene} {a.size[0]}x{a.size[1]} s={a.step} eps={a.eps} (port) "
          f"fill={a.fill} rows={params.rows} pending={params.pending}"
          f"{f' step_y={a.step_y}' if a.step_y else ''}, latency {a.latency}, "
          f"1 ray/clock, {a.sim}", flush=True)
    with Outputs() as outputs:
        out = outputs.folder(a.out, "--out", [name])
        r = run_frame(unit, a.scene, a.latency, a.sim, a.eps)
        r["rows"], r["pending"] = params.rows, params.pending
        outputs.stage(out / name).write_text(json.dumps(r, indent=1))
        outputs.commit()
    if r["cycles"] is not None:
        print(f"cycles: {r['cycles']} for {r['pixels']} pixels = {r['cycles_per_pixel']:.4f} per "
              f"pixel; rays {r['rays']}")
    print(f"bit-exact against the golden model: {'yes' if r['exact'] else 'NO'}")
    print(f"wall time: trace {r['trace_s']:.1f} s, build {r['build_s']:.1f} s, "
          f"simulation {r['sim_s']:.1f} s ({a.sim})")
    if r["message"]:
        print(f"failure:\n{r['message']}")
    print(f"wrote {out / name}")
    return 0 if r["exact"] else 1


if __name__ == "__main__":
    sys.exit(main())
