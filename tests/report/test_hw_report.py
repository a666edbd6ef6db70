"""Issue 14 in the report: what the hardware builds, its recommendation, the marking, the refusals."""

import argparse
import json

import pytest

import contract
from gen import verilog
from gen.report.hw_builds import (HardwareOptionError, describe_hardware, hardware_builds,
                                  unit_kwargs)
from gen.report.hw_tables import LEGEND, hardware_goal, hardware_goal_section, in_hardware
from gen.report.recommend import (FORMAT, QualityTarget, RecommendationError, load_entry,
                                  load_recommendation, recommend, write_recommendation)
from gen.report.study_points import SweepPoint

_SHORT = {"coherence": "coh", "stagger": "stag", "step_y": "sy", "id_bits": "ids", "test": ""}


def _row(scene, method, rays, step=8, eps=4, fill="linear", share1=0.0, share25=0.0, **options):
    """A swept point; its variant and key as the sweep names them (``SweepPoint``)."""
    p = SweepPoint(scene, method, fill, step, eps, **options)
    return {"key": p.key, "scene": scene, "method": method, "variant": p.variant, "fill": fill,
            "step": step, "eps": eps, "width": 64, "height": 32, "rays": rays,
            "ray_fraction": rays / 2048, "flip_mean": 0.001, "share_over_1pct": share1,
            "share_over_25pct": share25, "psnr_db": 50.0, **p.as_dict()}


# ------------------------------------------------------------ what the hardware builds
def test_hw_options_describe_the_generation_options():
    assert contract.HW_MODES == ("refine",)
    assert contract.HW_OPTIONS == {"stagger": (0, 1), "id_bits": (0, contract.limits.MAX_ID_BITS)}
    text = describe_hardware()
    assert "stagger 0..1" in text and "id_bits 0..16" in text and "no coherence" in text


@pytest.mark.parametrize("setting, builds", [
    ({"method": "refine"}, True),
    ({"method": "naive"}, True),
    ({"method": "refine", "stagger": 1}, True),
    ({"method": "refine", "id_bits": 11}, True),
    ({"mode": "refine", "stagger": 1, "id_bits": 16}, True),
    ({"method": "refine", "stagger": 0, "id_bits": 0, "coherence": 0, "test": "abs"}, True),
    ({"method": "refine", "coherence": 1}, False),
    ({"method": "refine", "stagger": 1, "coherence": 1}, False),
    ({"method": "refine", "test": "contrast"}, False),
    ({"method": "refine", "id_bits": 17}, False),
    ({"method": "refine", "stagger": 2}, False),
    ({"method": "refine2d", "step_y": 8}, False),
    ({"method": "fixed"}, False),
    ({"method": "variable"}, False),
])
def test_hardware_builds(setting, builds):
    assert hardware_builds(setting) is builds


def test_unit_kwargs_gives_only_options_away_from_their_defaults():
    assert unit_kwargs({"params": {"mode": "refine", "step": 4}}) == {}
    assert unit_kwargs({"params": {"mode": "refine", "stagger": 0, "id_bits": 0}}) == {}
    assert unit_kwargs({"params": {"mode": "refine", "stagger": 1}}) == {"stagger": 1}
    assert unit_kwargs({"mode": "refine", "stagger": 1, "id_bits": 8}) == {"stagger": 1, "id_bits": 8}
    with pytest.raises(HardwareOptionError, match=r"coherence=1: it builds mode refine .*stagger 0\.\.1"):
        unit_kwargs({"params": {"mode": "refine", "coherence": 1, "stagger": 1}})
    with pytest.raises(ValueError, match=r"id_bits=20 \(the hardware takes 0\.\.16\)"):
        unit_kwargs({"params": {"mode": "refine", "id_bits": 20}})
    with pytest.raises(ValueError, match="mode 'refine2d', step_y=8"):
        unit_kwargs({"params": {"mode": "refine2d", "step_y": 8}})


# ------------------------------------------------------------ the hardware recommendation
def _rows():
    return [
        # win: the option meets the target with fewer rays than the paper's refine
        _row("win", "refine", 1000),
        _row("win", "refine", 700, stagger=1, id_bits=11),
        _row("win", "refine", 400, coherence=1),                     # fewer, but not built
        # lose: the option needs more rays, the paper's refine stays the hardware entry
        _row("lose", "refine", 800, eps=2),
        _row("lose", "refine", 900, stagger=1),
        # tie: the option gives the same rays and errors, the paper's unit is the hardware entry
        _row("tie", "refine", 800, eps=2, id_bits=8),
        _row("tie", "refine", 800, eps=2),
        # fail: the option has fewer rays but misses the target
        _row("fail", "refine", 1200),
        _row("fail", "refine", 500, id_bits=8, share1=0.01),
        _row("fail", "refine", 600, id_bits=8, share25=0.001, step=4),
    ]


def test_hardware_entry_is_the_fewest_rays_the_hardware_builds_under_the_target():
    recs = recommend(_rows(), QualityTarget())
    win = recs["win"]
    assert win["hardware"]["method"] == "refine+stag+ids11"
    assert win["hardware"]["params"]["stagger"] == 1 and win["hardware"]["params"]["id_bits"] == 11
    assert win["hardware"]["unit_kwargs"] == {"stagger": 1, "id_bits": 11}
    assert win["paper"]["method"] == "refine" and win["paper"]["rays"] == 1000
    assert win["overall"]["method"] == "refine+coh" and win["overall"]["unit_kwargs"] is None
    assert win["hardware_vs_paper"] == pytest.approx(0.7)
    lose = recs["lose"]
    assert lose["hardware"]["key"] == lose["paper"]["key"] == "lose/refine/linear/s8/e2"
    assert lose["hardware"]["unit_kwargs"] == {} and "stagger" not in lose["hardware"]["params"]
    assert lose["hardware_vs_paper"] == 1.0
    assert recs["tie"]["hardware"]["key"] == "tie/refine/linear/s8/e2"
    assert recs["tie"]["hardware"]["unit_kwargs"] == {}
    fail = recs["fail"]
    assert fail["hardware"]["method"] == "refine" and fail["hardware"]["rays"] == 1200
    assert fail["candidates"]["hardware"] == 1


def test_recommendation_file_carries_the_options_and_load_recommendation_returns_them(tmp_path):
    target = QualityTarget()
    path = write_recommendation(tmp_path / "rec.json", recommend(_rows(), target), target, (64, 32))
    doc = json.loads(path.read_text())
    assert doc["format"] == FORMAT and doc["hardware_options"] == {"stagger": [0, 1],
                                                                   "id_bits": [0, 16]}
    assert doc["scenes"]["win"]["hardware"]["unit_kwargs"] == {"stagger": 1, "id_bits": 11}
    assert load_recommendation(path, "win/hardware") == {
        "width": 64, "height": 32, "step": 8, "eps": 4, "fill": "linear", "stagger": 1,
        "id_bits": 11}
    assert load_recommendation(path, "win/paper") == {
        "width": 64, "height": 32, "step": 8, "eps": 4, "fill": "linear"}
    assert load_recommendation(path, "lose/hardware") == load_recommendation(path, "lose/paper")
    entry, _, _ = load_entry(path, "win")
    assert entry["method"] == "refine+coh"
    with pytest.raises(RecommendationError) as exc:
        load_recommendation(path, "win")
    msg = str(exc.value)
    assert "refine+coh" in msg and "does not build coherence=1" in msg
    assert "it builds mode refine with the paper's test and the options stagger 0..1, id_bits 0..16" in msg
    assert "refine+stag+ids11 s=8 eps=4 linear stagger=1 id_bits=11" in msg
    assert "--scene win/hardware" in msg
    with pytest.raises(RecommendationError, match="NAME, NAME/hardware or NAME/paper"):
        load_recommendation(path, "win/other")


def test_an_entry_with_options_the_hardware_lacks_is_refused_even_as_hardware(tmp_path):
    target = QualityTarget()
    recs = recommend(_rows(), target)
    recs["win"]["hardware"]["params"]["coherence"] = 1      # a hand-edited file
    path = write_recommendation(tmp_path / "rec.json", recs, target, (64, 32))
    with pytest.raises(RecommendationError, match="does not build coherence=1"):
        load_recommendation(path, "win/hardware")
    recs["win"]["hardware"]["params"].pop("coherence")
    recs["win"]["hardware"]["params"]["id_bits"] = 40
    path = write_recommendation(tmp_path / "rec.json", recs, target, (64, 32))
    with pytest.raises(RecommendationError, match=r"id_bits=40 \(the hardware takes 0\.\.16\)"):
        load_recommendation(path, "win/hardware")


def test_an_older_file_gives_its_hardware_entry_as_the_paper_one(tmp_path):
    target = QualityTarget()
    path = write_recommendation(tmp_path / "rec.json", recommend(_rows(), target), target, (64, 32))
    doc = json.loads(path.read_text())
    doc["format"] = "interpix-recommendation/2"
    for s in doc["scenes"].values():        # /2 hardware entries were the paper's unit
        s["hardware"] = s.pop("paper")
    path.write_text(json.dumps(doc))
    assert load_recommendation(path, "lose/hardware")["step"] == 8
    assert load_entry(path, "win/paper")[0]["method"] == "refine"
    assert load_recommendation(path, "win/paper") == load_recommendation(path, "win/hardware")


# ------------------------------------------------------------ the marking in REPORT.md
def test_marking_and_hardware_goal_section():
    rows = _rows()
    assert [in_hardware(r) for r in rows[:3]] == ["yes", "yes", "no"]
    assert in_hardware({"method": "full"}) == "-" and in_hardware({"method": "naive"}) == "yes"
    assert in_hardware({"method": "fig1_literal"}) == "no"
    assert "**in hw**" in LEGEND and describe_hardware() in LEGEND
    recs = recommend(rows, QualityTarget())
    goal = {g["scene"]: g for g in hardware_goal(recs, ["win", "lose", "fail"])}
    assert goal["win"]["ratio"] == pytest.approx(0.7) and goal["win"]["half"] is False
    assert goal["lose"]["half"] is False
    recs["win"]["hardware"]["rays"] = 500                        # exactly half: met
    lines = hardware_goal_section(recs, ["win", "lose", "nowhere"])
    table = [ln for ln in lines if ln.startswith("| win") or ln.startswith("| lose")]
    assert "stagger=1, id_bits=11" in table[0] and "0.50" in table[0] and "**met**" in table[0]
    assert "none (the paper's unit)" in table[1] and "**missed**" in table[1]
    assert not any(ln.startswith("| nowhere") for ln in lines)
    recs["lose"]["hardware"] = None
    text = "\n".join(hardware_goal_section(recs, ["lose"]))
    assert "no setting the hardware builds meets the target" in text


# ------------------------------------------------------------ gen.verilog --from-report
def test_from_report_takes_the_options_and_flags_override_them(capsys):
    a = argparse.Namespace(scene="win")
    assert verilog._report_options(a, {"step": 4, "stagger": 1, "id_bits": 11}) == {
        "stagger": 1, "id_bits": 11}
    assert verilog._report_options(a, {"step": 4}) == {}
    a = argparse.Namespace(scene="win", stagger=0, id_bits=8)       # flags of a later revision
    assert verilog._report_options(a, {"stagger": 1, "id_bits": 11}) == {"stagger": 1, "id_bits": 8}
    assert "--id-bits 8 overrides the report's id_bits = 11" in capsys.readouterr().err


def _code(argv) -> int:
    """Exit status of ``python -m gen.verilog argv`` (its usage errors exit through SystemExit)."""
    try:
        return verilog.main(argv)
    except SystemExit as exc:
        return exc.code


def _small_report(tmp_path, scene, rays, **options):
    """recommendation.json of an 8x2 scene where the paper's refine (1000 rays) loses to
    the same step with ``options`` (``rays``)."""
    rows = [_row(scene, "refine", 1000, step=3), _row(scene, "refine", rays, step=3, **options)]
    for r in rows:
        r["width"], r["height"] = 8, 2
    target = QualityTarget()
    return write_recommendation(tmp_path / "rec.json", recommend(rows, target), target, (8, 2))


def test_from_report_builds_the_hardware_entry_with_its_options(tmp_path, capsys):
    path = _small_report(tmp_path, "win", 700, stagger=1)
    out = tmp_path / "u.v"
    code = _code(["--from-report", str(path), "--scene", "win/hardware", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert json.loads(out.with_suffix(".json").read_text())["params"]["stagger"] == 1
    assert _code(["--from-report", str(path), "--scene", "win/paper", "-o", str(out)]) == 0
    assert "stagger" not in json.loads(out.with_suffix(".json").read_text())["params"]


def test_from_report_builds_an_id_bits_entry_with_the_wider_tuser(tmp_path, capsys):
    path = _small_report(tmp_path, "ids", 600, id_bits=8)
    out = tmp_path / "u.v"
    code = _code(["--from-report", str(path), "--scene", "ids/hardware", "-o", str(out)])
    assert code == 0, capsys.readouterr().err
    info = json.loads(out.with_suffix(".json").read_text())
    assert info["params"]["id_bits"] == 8 and "stagger" not in info["params"]
    assert info["derived"]["s_pix_tuser_width"] == info["derived"]["m_ray_tdata_width"] + 8
