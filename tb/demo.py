"""Demo: the report's best hardware setting beside the paper's refine, and the unit in Icarus.

Usage::

    python -m tb.demo --out out/demo [--report docs/report/recommendation.json]
                      [--scene cornell] [--size 64x48] [--sim icarus] [--no-cosim]

Reads, at run time, the report's recommendation file: for ``--scene`` its ``paper`` entry
(the paper's refine with the fewest rays meeting the report's target) and its ``hardware``
entry (the setting with the fewest rays that the generated unit builds:
``gen.report.hw_builds``). When the scene has one of the two only (no setting of the
paper's refine met the target), that one is shown alone and the demo says why. A missing
file, a scene it does not have or with neither entry, or an entry the hardware does not
build is an error naming the file (exit status 2).

1. **Golden model, at the report's frame size** (1024x768 for the committed report): the scene is traced in full
   and both settings run on it; their rays and errors (the report's target metrics and
   FLIP, ``gen.report.metrics.image_errors``) are printed, with the report's figures
   beside them, and written to ``summary.md``; the frames, error maps and ray masks go
   to PNGs (``reference.png``, ``paper.png``, ``hardware.png``, ``*_error.png``,
   ``*_traced.png``).
2. **Co-simulation** (``--size``, default 64x48, in Icarus): the unit generated for
   each setting runs one frame of the scene, checked by the testbench against the golden
   model; ``cosim_paper_*`` and ``cosim_hardware_*`` files (Verilog, the simulated
   hardware's frame and the model's). The hardware setting's options (``stagger``,
   ``id_bits``) go to the generator through ``gen.report.hw_builds.unit_kwargs``; when
   this revision's ``hdl.params.UnitParams`` does not take them, that setting is not
   co-simulated and the demo says so.

Exit status 0 when every co-simulation that ran was bit-exact, 1 otherwise, 2 on bad
arguments or a bad recommendation file.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np

from cmdline import ArgumentParser, Outputs, guarded, size, write_png

__all__ = ["main", "build_parser", "DEFAULT_REPORT", "unit_accepts"]

#: The recommendation file the demo reads by default (committed with the report).
DEFAULT_REPORT = Path(__file__).resolve().parent.parent / "docs" / "report" / "recommendation.json"
#: The two entries shown, in order.
KINDS = ("paper", "hardware")


def _files() -> tuple:
    from gen.report.side_by_side import IMAGE_FILES

    cosim = tuple(f"cosim_{k}_{f}" for k in KINDS for f in ("unit.v", "hw.png", "model.png"))
    return ("summary.md",) + IMAGE_FILES + cosim


def _committed_entries() -> str:
    """The scenes of the committed report with the entries each has, for ``--help``."""
    try:
        scenes = json.loads(DEFAULT_REPORT.read_text())["scenes"]
    except (OSError, ValueError, KeyError, TypeError):
        return "(the committed report cannot be read)"
    shown = []
    for name, entry in scenes.items():
        kinds = [k for k in KINDS if isinstance(entry, dict) and entry.get(k)]
        shown.append(f"{name} ({' and '.join(kinds) if kinds else 'neither: refused'})")
    return ", ".join(shown)


def build_parser() -> ArgumentParser:
    """The argument parser of ``python -m tb.demo``."""
    from tracer.scenes import SCENE_NAMES

    ap = ArgumentParser(prog="python -m tb.demo", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="out",
                    help="output folder (default out/): summary.md, the PNGs and the "
                         "co-simulation files, written together at the end")
    ap.add_argument("--report", type=Path, default=DEFAULT_REPORT,
                    help="recommendation.json of python -m gen.report (default: the committed "
                         "docs/report/recommendation.json)")
    ap.add_argument("--scene", choices=SCENE_NAMES, default="cornell",
                    help=f"built-in scene of the report: {', '.join(SCENE_NAMES)} (default "
                         f"cornell); a scene with one of the two settings shows it alone; the "
                         f"committed report has: {_committed_entries()}")
    ap.add_argument("--size", type=size, default=(64, 48),
                    help="WxH of the co-simulated frame (default 64x48; Icarus runs about a "
                         "thousand pixels a second)")
    ap.add_argument("--sim", choices=("icarus", "verilator"), default="icarus")
    ap.add_argument("--no-cosim", action="store_true", help="the golden-model comparison only")
    return ap


def _entries(ap, a) -> tuple[dict, dict, dict]:
    """The paper and hardware entries of the scene, their generator settings, and the file's doc."""
    from gen.recommendation_file import RecommendationError, load_entry, load_recommendation

    entries, settings, doc, failed = {}, {}, {}, {}
    for kind in KINDS:
        try:
            entry, doc, _ = load_entry(a.report, f"{a.scene}/{kind}")
            settings[kind] = load_recommendation(a.report, f"{a.scene}/{kind}")
            entries[kind] = entry
        except RecommendationError as exc:
            failed[kind] = str(exc)
    scene = doc.get("scenes", {}).get(a.scene) if entries else None
    # shown alone only when the other entry is absent (null): any other fault is an error
    absent = {k for k in failed if isinstance(scene, dict) and scene.get(k) is None}
    if not entries or set(failed) - absent:
        ap.error("--report: " + "; and ".join(dict.fromkeys(failed.values())))
    for kind in KINDS:
        if kind in absent:
            print(f"note: the {kind} setting is not shown: {failed[kind]}")
    return entries, settings, doc


def unit_accepts(kwargs: dict) -> str | None:
    """None when ``hdl.params.UnitParams`` takes the options ``kwargs``, else why not."""
    from hdl.params import UnitParams

    try:
        UnitParams(width=64, height=48, step=4, eps=8, fill="linear", **kwargs)
    except (TypeError, ValueError) as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


def _cosimulate(a, kind, setting, kwargs, outputs, out) -> dict:
    """Co-simulate one setting at ``--size``; returns what happened."""
    from tb.frames import scene_frame
    from tb.runner import CocotbFailure, UnitConfig, build_unit, run_tests

    w, h = a.size
    unit = UnitConfig(w, h, setting["step"], setting["eps"], setting["fill"], extra=dict(kwargs))
    frame_path = scene_frame(a.scene, w, h)
    build = build_unit(unit, a.sim, waves=False)
    shutil.copy(build.verilog, outputs.stage(out / f"cosim_{kind}_unit.v"))
    scenario = {"frames": [{"source": a.scene, "path": str(frame_path)}], "dump": True}
    failure = None
    try:
        run_tests(build, scenario, testcases=["test_frames"], run_name=f"demo_{kind}")
    except CocotbFailure as exc:
        failure = exc
    run_dir = build.build_dir / f"demo_{kind}"
    hw_file, model_file = run_dir / "hw_frame_1.npy", run_dir / "model_frame_1.npy"
    if not hw_file.exists():
        return {"ran": True, "frame": False, "exact": False, "failure": failure}
    hw, model = np.load(hw_file), np.load(model_file)
    write_png(outputs.stage(out / f"cosim_{kind}_hw.png"), hw)
    write_png(outputs.stage(out / f"cosim_{kind}_model.png"), model)
    meas = {}
    if (run_dir / "measurements.json").exists():
        meas = json.loads((run_dir / "measurements.json").read_text()).get("frames", [{}])[0]
    return {"ran": True, "frame": True, "exact": bool(np.array_equal(hw, model)) and failure is None,
            "wrong": int(np.count_nonzero(hw != model)), "failure": failure, "meas": meas,
            "unit": unit}


def _print_cosim(kind, setting, kwargs, res, size_) -> None:
    w, h = size_
    opts = "".join(f", {k}={v}" for k, v in kwargs.items())
    head = f"co-simulation, {kind} setting (s={setting['step']} eps={setting['eps']} " \
           f"{setting['fill']}{opts}) at {w}x{h}:"
    if not res["ran"]:
        print(f"{head} NOT co-simulated: {res['why']}")
        return
    if not res["frame"]:
        print(f"{head} produced no frame:\n{str(res['failure'])[:3000]}")
        return
    pixels = w * h
    print(f"{head} bit-exact against the golden model: {'yes' if res['exact'] else 'NO'}"
          + ("" if res["exact"] else f" ({res['wrong']} of {pixels} pixels differ)"))
    meas = res["meas"]
    if meas:
        print(f"  cycles {meas['cycles']} ({meas['cycles'] / pixels:.2f} per pixel), "
              f"rays {meas['rays']} of {pixels} ({100.0 * meas['rays'] / pixels:.1f}%)")
    if res["failure"] is not None:
        print(f"  checks failed:\n{str(res['failure'])[:3000]}")


def _cosim_all(a, entries, settings, outputs, out) -> dict:
    """Co-simulate the paper's and the hardware setting (the latter when UnitParams takes it)."""
    from gen.hw_builds import unit_kwargs

    done = {}
    first = entries.get(KINDS[0], {}).get("key")
    for kind in entries:
        kwargs = unit_kwargs(entries[kind])
        why = unit_accepts(kwargs) if kwargs else None
        if kind != KINDS[0] and entries[kind]["key"] == first:
            done[kind] = {"ran": False, "exact": True,
                          "why": f"it is the {KINDS[0]} setting, co-simulated above"}
        elif why is not None:
            done[kind] = {"ran": False, "why": f"this revision's hdl.params.UnitParams does not "
                                               f"take {kwargs} ({why}); its frame and numbers "
                                               f"above are the golden model's only"}
        else:
            done[kind] = _cosimulate(a, kind, settings[kind], kwargs, outputs, out)
        _print_cosim(kind, settings[kind], kwargs, done[kind], a.size)
    return done


def _compare(a, entries, doc, outputs, out) -> dict:
    """The golden-model side by side at the report's size: numbers, PNGs, summary.md."""
    from gen.report.side_by_side import (evaluate_entries, reference_frame, summary_markdown,
                                         write_side_by_side)

    p = next(iter(entries.values()))["params"]
    encoding = doc.get("encoding", "srgb")
    ref, ids = reference_frame(a.scene, p["width"], p["height"], encoding)
    results = evaluate_entries(ref, ids, entries, srgb=encoding == "srgb")
    write_side_by_side(outputs.stage, out, ref, results)
    text = summary_markdown(a.scene, entries, results, doc.get("target_text", "see the report"),
                            str(a.report))
    outputs.stage(out / "summary.md").write_text(text)
    print(text)
    for kind, r in results.items():
        if r["rays"] != entries[kind].get("rays"):
            print(f"note: the golden model gives the {kind} setting {r['rays']} rays now, the "
                  f"report {entries[kind].get('rays')} (was the tracer or the model changed "
                  f"after the report was made?)")
    return results


@guarded
def main(argv=None) -> int:
    """Run the demo; returns the exit status (0 every co-simulation bit-exact, 1 not, 2 bad
    arguments, recommendation file or output)."""
    ap = build_parser()
    a = ap.parse_args(argv)
    with Outputs() as outputs:
        out = outputs.folder(a.out, "--out", _files())
        entries, settings, doc = _entries(ap, a)
        print(f"demo: {a.scene}, the report's best hardware setting beside the paper's refine "
              f"({a.report})")
        _compare(a, entries, doc, outputs, out)
        done = {} if a.no_cosim else _cosim_all(a, entries, settings, outputs, out)
        outputs.commit()
    if a.no_cosim:
        print("co-simulation skipped (--no-cosim)")
    print(f"wrote {out}/summary.md, reference.png, "
          + ", ".join(f"{kind}*.png" for kind in entries) + ("" if a.no_cosim else ", cosim_*"))
    return 0 if all(d["exact"] for d in done.values() if d["ran"]) else 1


if __name__ == "__main__":
    sys.exit(main())
