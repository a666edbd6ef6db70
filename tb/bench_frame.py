"""Benchmark: one whole frame co-simulated (cocotb), cycles per pixel at a tracer latency.

Usage::

    python -m tb.bench_frame [--scene cornell] [--size 1024x768] [--latency 128]
                             [--rate 1|1/N] [--sim verilator] [--eps 8] [--out out/]
                             [the generation options of python -m gen.verilog]

Builds the unit (default configuration of the resource report: eps port,
``fill = linear``, ``s = 5``; every other generation option of ``gen.verilog`` at its
default unless given, ``--step-y N`` for the 2D unit), traces ``--scene`` with the
Embree tracer (``cornell``, ``spheres``, ``thin``, ``gradient`` or a real mesh such as
``duck``), runs the cocotb test ``test_frames`` on it with a fixed tracer latency, a
tracer that takes a ray one cycle in ``N`` (``--rate 1/N``, or its decimal ``0.05``) and
no frame-buffer back-pressure, and prints the cycles from ``start`` to ``done``, cycles
per pixel, the ray count and the frame-time model's prediction (:func:`sim.frame_time.
frame_cycles`) with its error, whether the frame is bit-exact against the golden model
(the cocotb test checks the frame, the ray set and the statistics) and the wall time.
This is a measurement, not a test; the result is also written to
``<out>/bench_frame_<scene>_<W>x<H>_lat<L>[_r1-N][_stagger][_sy<N>][_tid<T>].json``.
Exit status 0 when bit-exact, 1 otherwise, 2 on bad arguments.
"""

from __future__ import annotations

import json
import sys
import time

from cmdline import ArgumentParser, Outputs, guarded, int_in, size
from contract import MAX_EPS

__all__ = ["main", "run_frame"]


def run_frame(unit, scene: str, latency: int, sim: str, eps: int, rate: str = "1",
              log=None) -> dict:
    """Build ``unit`` for ``sim`` and run ``test_frames`` on one ``scene`` frame with a tracer
    of ``rate`` (``"1"`` or ``"1/N"``) rays per clock; ``log(text)`` is told each stage.

    Returns
    -------
    dict
        ``cycles``, ``pixels``, ``cycles_per_pixel``, ``rays``, ``exact``,
        ``message`` (the failure, if any), ``trace_s``, ``build_s``, ``sim_s``.
    """
    from tb.frames import scene_frame
    from tb.runner import CocotbFailure, build_unit, run_tests

    log = log or (lambda text: None)
    t0 = time.perf_counter()
    log(f"tracing {scene} {unit.width}x{unit.height} ...")
    path = scene_frame(scene, unit.width, unit.height)
    t1 = time.perf_counter()
    log(f"traced in {t1 - t0:.1f} s; building the unit for {sim} ...")
    build = build_unit(unit, sim, waves=False)
    t2 = time.perf_counter()
    log(f"built in {t2 - t1:.1f} s; simulating the frame (cocotb) ...")
    scenario = {"frames": [{"source": scene, "path": str(path)}],
                "timing": {"latency": latency, "rate": rate}, "eps_values": [eps]}
    message = ""
    run_name = f"bench_frame_lat{latency}_r{rate.replace('/', '-')}"
    try:
        run_tests(build, scenario, testcases=["test_frames"], run_name=run_name)
    except CocotbFailure as exc:
        message = str(exc)[:3000]
    t3 = time.perf_counter()
    log(f"simulated in {t3 - t2:.1f} s")
    mfile = build.build_dir / run_name / "measurements.json"
    meas = json.loads(mfile.read_text()).get("frames", [{}])[0] if mfile.exists() and not message else {}
    pixels = unit.width * unit.height
    cycles = meas.get("cycles")
    return {"scene": scene, "width": unit.width, "height": unit.height, "latency": latency,
            "rate": rate, "sim": sim, "unit": unit.to_dict(), "cycles": cycles, "pixels": pixels,
            "cycles_per_pixel": cycles / pixels if cycles else None, "rays": meas.get("rays"),
            "exact": not message and cycles is not None, "message": message,
            "trace_s": t1 - t0, "build_s": t2 - t1, "sim_s": t3 - t2}


@guarded
def main(argv=None) -> int:
    """Run the benchmark; returns the exit status (0 bit-exact, 1 not, 2 bad arguments)."""
    from gen.unit_options import add_unit_options, unit_kwargs
    from sim.frame_time import frame_cycles
    from sim.tracer_timing import rate_arg, rate_of
    from tb.runner import SIMULATORS, UnitConfig
    from tracer.scenes import ALL_SCENE_NAMES

    ap = ArgumentParser(prog="python -m tb.bench_frame", description=__doc__.split("\n")[0])
    ap.add_argument("--scene", choices=ALL_SCENE_NAMES, default="cornell",
                    help=f"scene: {', '.join(ALL_SCENE_NAMES)} (default cornell)")
    ap.add_argument("--size", type=size, default=(1024, 768), help="WxH (default 1024x768)")
    ap.add_argument("--latency", type=int_in(0, 256, "--latency"), default=128,
                    help="fixed tracer latency in cycles, 0..256 (default 128)")
    ap.add_argument("--rate", type=rate_arg, default="1",
                    help="rays the tracer takes per clock: 1 (default) or 1/N, N in 2..1024 "
                         "(ready one cycle in N), as 1/N or its decimal (0.05 = 1/20)")
    ap.add_argument("--sim", choices=SIMULATORS, default="verilator")
    ap.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=8,
                    help=f"tolerance driven on the eps port, 0..{MAX_EPS} (default 8)")
    add_unit_options(ap, frame_size=False, eps=False, defaults={"step": 5, "fill": "linear"})
    ap.add_argument("--out", default="out", help="output folder of the JSON (default out/)")
    a = ap.parse_args(argv)
    options = unit_kwargs(a)
    step, fill = options.pop("step"), options.pop("fill")
    base = options.pop("base")
    # generation options passed only when given (the build folder is named by them)
    extra = {k: v for k, v in options.items() if v is not None and v != ap.get_default(k)}
    try:
        from hdl.params import UnitParams
        params = UnitParams(a.size[0], a.size[1], step, None, fill, base=base, **extra)
        unit = UnitConfig(a.size[0], a.size[1], step, None, fill, base=base, extra=extra)
    except (ValueError, TypeError) as exc:
        ap.error(str(exc))
    name = (f"bench_frame_{a.scene}_{a.size[0]}x{a.size[1]}_lat{a.latency}"
            f"{'' if a.rate == '1' else '_r' + a.rate.replace('/', '-')}"
            f"{'_stagger' if a.stagger else ''}{f'_sy{a.step_y}' if a.step_y else ''}"
            f"{f'_tid{a.tid_bits}' if a.tid_bits else ''}.json")
    print(f"bench_frame: {a.scene} {a.size[0]}x{a.size[1]} s={step} eps={a.eps} (port) "
          f"fill={fill} rows={params.rows} pending={params.pending}"
          f"{f' step_y={a.step_y}' if a.step_y else ''}, latency {a.latency}, "
          f"{a.rate} ray/clock, {a.sim}", flush=True)
    with Outputs() as outputs:
        out = outputs.folder(a.out, "--out", [name])
        r = run_frame(unit, a.scene, a.latency, a.sim, a.eps, a.rate,
                      log=lambda text: print(f"  {text}", flush=True))
        r["rows"], r["pending"] = params.rows, params.pending
        if r["rays"] is not None:
            r["model_cycles"] = frame_cycles(a.size[0], a.size[1], r["rays"],
                                             float(rate_of(a.rate)), a.latency, step=step,
                                             step_y=a.step_y)
        outputs.stage(out / name).write_text(json.dumps(r, indent=1))
        outputs.commit()
    if r["cycles"] is not None:
        model = r["model_cycles"]
        print(f"{'':>10} {'cycles':>10} {'per pixel':>10} {'rays':>8} {'rays/pixel':>10}")
        print(f"{'measured':>10} {r['cycles']:>10} {r['cycles_per_pixel']:>10.4f} {r['rays']:>8} "
              f"{r['rays'] / r['pixels']:>10.4f}")
        print(f"{'model':>10} {model:>10} {model / r['pixels']:>10.4f}   (sim.frame_time; "
              f"error {100 * (model / r['cycles'] - 1):+.1f}%)")
    print(f"bit-exact against the golden model: {'yes' if r['exact'] else 'NO'}")
    print(f"wall time: trace {r['trace_s']:.1f} s, build {r['build_s']:.1f} s, "
          f"simulation {r['sim_s']:.1f} s ({a.sim})")
    if r["message"]:
        print(f"failure:\n{r['message']}")
    print(f"wrote {out / name}")
    return 0 if r["exact"] else 1


if __name__ == "__main__":
    sys.exit(main())
