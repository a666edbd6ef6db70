"""gen.report end to end on a tiny sweep: files, rows, metrics, timing, recommendation."""

import csv
import json
import math

import pytest

import golden
from gen import report
from gen.report import cli as report_cli
from gen.report.hw_cycles import CycleModel
from gen.report.metrics import image_errors
from gen.hw_builds import hardware_builds
from gen.recommendation_file import load_recommendation
from gen.report.recommend import QualityTarget
from gen.report.reference_cache import ReferenceCache, SceneSpec
from gen.report.study_points import SweepGrid, point_of_row

W, H = 48, 32


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    import trimesh

    tmp = tmp_path_factory.mktemp("report")
    mesh = tmp / "box.ply"
    trimesh.creation.box(extents=(1.0, 2.0, 0.5)).export(mesh)
    scenes = [SceneSpec("thin"), SceneSpec.from_mesh(mesh)]
    grid = SweepGrid(steps=(4,))
    target = QualityTarget(share_over_1pct_max=0.02, share_over_25pct_max=0.01)
    cfg = report.ReportConfig(scenes, grid, W, H, tmp / "out", target=target, repeats=1, jobs=0,
                              hw_sim=False, progress=False)
    lines = []
    recs = report.run_report(cfg, log=lines.append)
    rows = json.loads((tmp / "out" / "points.json").read_text())
    return {"cfg": cfg, "recs": recs, "rows": rows, "out": tmp / "out", "lines": lines,
            "grid": grid, "target": target}


def _num(v):
    return math.inf if v == "inf" else v


def test_writes_every_output(tiny):
    out = tiny["out"]
    for name in ("REPORT.md", "points.csv", "points.json", "recommendation.json", "run.json"):
        assert (out / name).is_file(), name
    for scene in ("thin", "box"):
        for png in (out / "strips" / f"{scene}.png", out / "plots" / f"{scene}_fronts.png",
                    out / "errors" / scene / "refine.png"):
            assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (out / "REPORT.md").read_text()
    for needle in ("# Image error against run time (48x32)", "Frames of **48x32** pixels",
                   "**Where the points were evaluated:** the main process",
                   "### What each method leaves wrong", "Rays at the target per step",
                   "## What is measured and what is modelled", "## Scene `thin`", "## Scene `box`",
                   "### The paper's figures", "### Pareto front", "### Baselines", "## Timing",
                   "## Hardware cycle model", "## The default quality target", "## The goal, measured",
                   "## Fewest rays meeting the target, per scene and method", "FLIP 0.0155",
                   "## The hardware goal, measured", "**in hw**", "| in hw |"):
        assert needle in md, needle


def test_one_row_per_point_with_all_columns(tiny):
    rows, grid = tiny["rows"], tiny["grid"]
    assert len({r["key"] for r in rows}) == len(rows)
    with open(tiny["out"] / "points.csv") as f:
        table = list(csv.DictReader(f))
    assert [r["key"] for r in table] == [r["key"] for r in rows]
    assert set(table[0]) == set(report.CSV_COLUMNS)
    for scene in ("thin", "box"):
        assert {r["line"] for r in rows if r["scene"] == scene and r["method"] != "full"} == \
            {ln.label for ln in grid.lines(scene)}
    methods = {r["method"] for r in rows}
    assert methods == {"full", "refine", "fixed", "variable", "refine2d", "naive", "fig1_literal"}
    variants = {r["variant"] for r in rows}
    assert {"refine+coh+stag", "refine+ids11", "refine2d+sy8", "refine2d+sy8+ids11",
            "refine+ctr", "refine2d+sy8+ctr"} <= variants


def test_each_line_reaches_the_largest_tolerance_meeting_the_target(tiny):
    """On the real frames: a searched line's largest tolerance meeting the target has its
    next one evaluated and failing (or is 256); a line that never meets has eps 0..2 failing."""
    target = tiny["target"]
    lines: dict = {}
    for r in tiny["rows"]:
        if r.get("searched"):
            lines.setdefault(r["line"], {})[r["eps"]] = target.met_by(
                {k: _num(v) for k, v in r.items()})
    assert len(lines) > 30
    for label, tried in lines.items():
        met = [e for e, ok in tried.items() if ok]
        if not met:
            assert {0, 1, 2} <= set(tried), label
            continue
        assert max(met) == 256 or tried.get(max(met) + 1) is False, (label, sorted(tried))
        assert len(tried) <= 14, label
def test_full_reference_row(tiny):
    for r in (r for r in tiny["rows"] if r["method"] == "full"):
        assert r["rays"] == W * H and r["ray_fraction"] == 1.0
        assert _num(r["psnr_db"]) == math.inf and r["flip_mean"] == 0.0 and r["ssim"] == 1.0
        assert r["time_source"] == "measured"


def test_metrics_and_rays_match_golden_on_the_cached_reference(tiny):
    cfg = tiny["cfg"]
    cache = ReferenceCache(cfg.cache, W, H)
    ref, meta = cache.get(SceneSpec("thin"))
    assert meta["cached"]  # the report cached it
    ids = cache.ids(SceneSpec("thin"))
    shown = 0
    for r in tiny["rows"]:
        if r["scene"] != "thin" or r["method"] not in golden.MODES:
            continue
        params = point_of_row(r).params(W, H)         # every option of the row
        assert point_of_row(r).key == r["key"] and params.mode == r["method"]
        res = golden.interpolate(ref, params, ids=ids if params.id_bits else None)
        assert r["rays"] == res.accounting.rays, r["key"]
        want = image_errors(ref, res.frame, perceptual=r["flip_mean"] is not None)
        shown += r["flip_mean"] is not None
        for k, v in want.items():
            if v is None:
                assert r[k] is None, (r["key"], k)
                continue
            assert _num(r[k]) == pytest.approx(v, rel=1e-9, abs=1e-12), (r["key"], k)
    # FLIP and SSIM of the points the tables show: each method's fewest rays at the target
    assert shown >= len({r["variant"] for r in tiny["rows"] if r["scene"] == "thin"}) - 2


def test_wall_and_hardware_times(tiny):
    cfg = tiny["cfg"]
    model = CycleModel()
    measured = set()
    for r in tiny["rows"]:
        assert r["trace_seconds"] > 0 and r["wall_seconds"] >= r["trace_seconds"]
        assert r["time_source"] in ("measured", "modelled")
        if r["time_source"] == "measured":
            measured.add((r["scene"], r["method"]))
        # (a refine2d row on the 2D unit)
        assert r["hw_cycles"] == model.row_cycles(r, W, H, cfg.tracer_rate)
        assert r["hw_frame_ms"] == pytest.approx(1e3 * r["hw_cycles"] / 90e6)
    # The documented subset is measured on every scene (the full render is a row).
    run = json.loads((tiny["out"] / "run.json").read_text())
    for scene in ("thin", "box"):
        assert (scene, "full") in measured
        assert len(run["timing"][scene]["measurements"]) == 7


def test_recommendation_meets_the_target_fewest_rays_or_fastest_hardware_frame(tiny):
    target, rows = tiny["target"], tiny["rows"]
    path = tiny["out"] / "recommendation.json"
    for scene in ("thin", "box"):
        mine = [r for r in rows if r["scene"] == scene]
        ok = [r for r in mine if r["method"] in golden.MODES
              and target.met_by({k: _num(v) for k, v in r.items()})]
        overall = tiny["recs"][scene]["overall"]
        assert (overall is None) == (not ok)
        if ok:
            assert overall["rays"] == min(r["rays"] for r in ok)
        hw_ok = [r for r in mine if (r["method"] == "naive" or r in ok) and hardware_builds(r)
                 and target.met_by({k: _num(v) for k, v in r.items()})]
        assert all(r["variant"] in ("refine", "naive", "refine+stag", "refine+ids8", "refine+ids11",
                                    "refine+stag+ids8", "refine+stag+ids11", "refine2d",
                                    "refine2d+sy4", "refine2d+sy8", "refine2d+sy8+ids11")
                   for r in hw_ok)
        assert any(r["method"] == "refine2d" for r in mine if hardware_builds(r))
        assert all(r["variant"] not in ("refine", "naive", "refine2d") and not hardware_builds(r)
                   for r in mine if r["method"] in golden.MODES and r not in hw_ok
                   and r["coherence"] + (r["test"] != "abs"))
        entry = tiny["recs"][scene]["hardware"]
        if not hw_ok:
            assert entry is None
            continue
        # the hardware entry is the shortest modelled hardware frame, fewer rays breaking a tie
        fastest = min(r["hw_cycles"] for r in hw_ok)
        assert entry["hw_cycles"] == fastest
        assert entry["rays"] == min(r["rays"] for r in hw_ok if r["hw_cycles"] == fastest)
        params = load_recommendation(path, scene + "/hardware")
        chosen = next(r for r in mine if r["key"] == entry["key"])
        assert params["step"] == chosen["step"] and params["fill"] == chosen["fill"]
        assert params["eps"] == (256 if chosen["method"] == "naive" else chosen["eps"])
        assert (params["width"], params["height"]) == (W, H)
        assert params.get("stagger", 0) == chosen["stagger"]
        assert params.get("id_bits", 0) == chosen["id_bits"]
        cell = 0 if chosen["method"] != "refine2d" else golden.Params(
            W, H, chosen["step"], chosen["eps"], mode="refine2d", step_y=chosen["step_y"]).cell_height
        assert params.get("step_y", 0) == cell
        paper = tiny["recs"][scene]["paper"]
        refine_ok = [r for r in hw_ok if r["variant"] == "refine"]
        assert (paper is None) == (not refine_ok)
        if paper is not None:
            assert paper["hw_cycles"] == min(r["hw_cycles"] for r in refine_ok) >= fastest
    assert any("recommendation" in line for line in tiny["lines"])


def test_cli_rejects_bad_arguments(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        report_cli.main(["--steps", "1", "-o", str(tmp_path)])
    assert exc.value.code == 2
    assert "--steps values must be in 2..64" in capsys.readouterr().err
    bad = tmp_path / "broken.obj"
    bad.write_text("this is not a mesh\n")
    empty = tmp_path / "empty.ply"
    empty.write_bytes(b"")
    out = tmp_path / "out"
    for args, needle in ((["--mesh", str(bad)], "broken.obj"), (["--mesh", str(empty)], "empty"),
                         (["--size", "6x6"], "at least 8x8"),
                         (["--target-share25", "101"], "--target-share25 must be in [0.0, 100.0]")):
        try:
            rc = report_cli.main(["--scenes", "gradient", *args, "-o", str(out)])
        except SystemExit as stop:  # argparse's own refusal
            rc = stop.code
        err = capsys.readouterr().err
        assert rc == 2 and err.startswith("error: ") and err.count("\n") == 1, (args, err)
        assert needle in err, (args, err)
        assert not out.exists()


def test_rebuild_from_the_stored_results_gives_the_same_report(tiny, tmp_path):
    from gen.report.rebuild import RebuildError, rebuild_report

    def cfg(out, size=(W, H)):
        c = tiny["cfg"]
        new = report.ReportConfig(c.scenes, c.grid, size[0], size[1], out, cache=c.cache,
                                  target=c.target, repeats=1, jobs=0, hw_sim=False,
                                  progress=False)
        new.argv = ["--from-run", str(tiny["out"])]
        return new

    lines = []
    recs = rebuild_report(cfg(tmp_path / "again"), tiny["out"], log=lines.append)
    assert recs == tiny["recs"]
    for name in ("recommendation.json", "points.json", "points.csv"):
        assert (tmp_path / "again" / name).read_text() == (tiny["out"] / name).read_text(), name
    old = (tiny["out"] / "REPORT.md").read_text()
    new = (tmp_path / "again" / "REPORT.md").read_text()
    assert new.startswith(old.rstrip("\n")) and "written again from that run's stored points" in new
    assert "--from-run" in new and any("rebuilding from" in ln for ln in lines)
    with pytest.raises(RebuildError, match=r"\[48, 32\] run; the report asked for 64x32"):
        rebuild_report(cfg(tmp_path / "x", (64, 32)), tiny["out"])
    with pytest.raises(RebuildError, match="points.json.*does not exist"):
        rebuild_report(cfg(tmp_path / "x"), tmp_path)
