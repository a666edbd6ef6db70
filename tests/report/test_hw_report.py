"""Issue 14 in the report: what the hardware builds, its recommendation, the marking, the refusals."""

import argparse
import json

import numpy as np
import pytest

import contract
import golden
from gen import verilog
from gen.hw_builds import HardwareOptionError, describe_hardware, hardware_builds, unit_kwargs
from gen.recommendation_file import FORMAT, RecommendationError, load_entry, load_recommendation
from gen.report.hw_tables import LEGEND, hardware_goal, hardware_goal_section, in_hardware
from gen.report.recommend import QualityTarget, recommend, write_recommendation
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
    assert contract.HW_MODES == ("refine", "refine2d")
    assert contract.HW_OPTIONS == {"stagger": (0, 1), "id_bits": (0, contract.limits.MAX_ID_BITS),
                                   "step_y": (0, contract.limits.MAX_STEP_Y)}
    text = describe_hardware()
    assert "stagger 0..1" in text and "id_bits 0..16" in text and "no coherence" in text
    assert "mode refine2d with the paper's test, step_y 1..16" in text and "no stagger" in text
    assert "no contrast test" in text and "no step_y" not in text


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
    ({"method": "refine2d", "step_y": 8}, True),
    ({"method": "refine2d", "step": 12}, True),                      # cell height min(s, 16)
    ({"mode": "refine2d", "step": 40, "step_y": None, "id_bits": 11}, True),
    ({"method": "refine2d", "step_y": 16, "stagger": 0, "coherence": 0, "test": "abs"}, True),
    ({"method": "refine2d", "step_y": 8, "test": "contrast"}, False),
    ({"method": "refine2d", "step": 8, "test": "contrast"}, False),
    ({"method": "refine2d", "step_y": 8, "coherence": 1}, False),
    ({"method": "refine2d", "step_y": 8, "stagger": 1}, False),      # stagger is the row unit's
    ({"method": "refine2d", "step_y": 8, "id_bits": 17}, False),
    ({"method": "refine2d", "step_y": 17}, False),
    ({"method": "refine2d", "step_y": 0}, False),                    # 0 is the row unit
    ({"method": "refine2d"}, False),                                 # no step, no step_y
    ({"method": "refine", "step_y": 8}, False),                      # step_y is refine2d's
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
    with pytest.raises(ValueError, match="does not build test='contrast'"):
        unit_kwargs({"params": {"mode": "refine2d", "step_y": 8, "test": "contrast"}})
    with pytest.raises(ValueError, match="does not build coherence=1"):
        unit_kwargs({"params": {"mode": "refine2d", "step": 8, "coherence": 1}})
    with pytest.raises(ValueError, match="stagger=1 with mode 'refine2d'"):
        unit_kwargs({"params": {"mode": "refine2d", "step_y": 4, "stagger": 1}})


@pytest.mark.parametrize("params, kwargs", [
    ({"mode": "refine2d", "step": 12, "step_y": 8}, {"step_y": 8}),           # explicit
    ({"mode": "refine2d", "step": 12, "step_y": None}, {"step_y": 12}),       # min(s, 16)
    ({"mode": "refine2d", "step": 40}, {"step_y": 16}),
    ({"mode": "refine2d", "step": 6, "step_y": 1, "id_bits": 11}, {"step_y": 1, "id_bits": 11}),
    ({"mode": "refine2d", "step": 6, "id_bits": 0, "stagger": 0}, {"step_y": 6}),
])
def test_unit_kwargs_of_refine2d_give_its_cell_height(params, kwargs):
    assert unit_kwargs({"params": params}) == kwargs
    golden_p = SweepPoint("s", "refine2d", "linear", params["step"], 4,
                          **{k: params[k] for k in ("step_y", "id_bits") if params.get(k)})
    assert kwargs["step_y"] == golden_p.params(64, 32).cell_height


def test_unit_kwargs_of_refine2d_run_the_golden_setting():
    """The unit of a refine2d setting runs that setting: ``UnitParams.golden_kwargs`` of its
    generator keywords gives the same frame and ray set as the swept point's golden run."""
    from hdl.params import UnitParams

    rng = np.random.default_rng(7)
    frame = (rng.integers(0, 3, size=(32, 64)) * 0x303030).astype(np.uint32)   # flat regions
    ids = rng.integers(0, 2, size=(32, 64)).astype(np.uint16) * 0x0f00
    for step, step_y, id_bits in ((12, None, 0), (5, 3, 12), (40, None, 11)):
        p = SweepPoint("s", "refine2d", "average", step, 8, step_y=step_y, id_bits=id_bits)
        kw = unit_kwargs({"mode": "refine2d", "step": step, "step_y": step_y, "id_bits": id_bits})
        unit = UnitParams(width=64, height=32, step=step, eps=8, fill="average", **kw)
        want = golden.interpolate(frame, p.params(64, 32), ids=ids)
        got = golden.interpolate(frame, golden.Params(**unit.golden_kwargs()), ids=ids)
        assert np.array_equal(got.traced, want.traced) and np.array_equal(got.frame, want.frame)
        assert got.params.cell_height == want.params.cell_height == kw["step_y"]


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
        # 2d: the 2D step beats every row-unit setting; with the contrast test it is the
        # overall recommendation, which the hardware does not build
        _row("2d", "refine", 1000),
        _row("2d", "refine", 800, stagger=1, id_bits=8),
        _row("2d", "refine2d", 600, step=12, step_y=8),
        _row("2d", "refine2d", 650, step=12),                        # cell height 12, more rays
        _row("2d", "refine2d", 300, step=12, step_y=8, test="contrast"),
        _row("2d", "refine2d", 500, step=16, step_y=8, share1=0.01),  # misses the target
        # tie2d: a tie between the 2D unit and row units goes to fewer options, the 2D unit's
        # cell height counting as one even when it is the default min(s, 16)
        _row("tie2d", "refine", 800, eps=2),
        _row("tie2d", "refine2d", 800, eps=2),
        _row("tie2d", "refine", 700, eps=2, id_bits=8, step=6),
        _row("tie2d", "refine2d", 700, eps=2, step=6),
        _row("tie2d", "refine", 600, eps=2, id_bits=8, stagger=1, step=4),
        _row("tie2d", "refine2d", 600, eps=2, step=4, id_bits=8),
        _row("tie2d", "refine", 500, eps=2, id_bits=8, stagger=1, step=3),
        _row("tie2d", "refine2d", 500, eps=2, step=3, step_y=2),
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


def test_hardware_entry_is_a_refine2d_setting_when_it_needs_fewer_rays():
    recs = recommend(_rows(), QualityTarget())
    two = recs["2d"]
    hw = two["hardware"]
    assert hw["key"] == "2d/refine2d+sy8/linear/s12/e4" and hw["hardware_builds"] is True
    assert hw["mode"] == "refine2d" and hw["unit_kwargs"] == {"step_y": 8}
    assert hw["params"] == {"width": 64, "height": 32, "step": 12, "eps": 4, "fill": "linear",
                            "mode": "refine2d", "step_y": 8}
    assert two["overall"]["method"] == "refine2d+sy8+ctr" and two["overall"]["unit_kwargs"] is None
    assert two["overall"]["hardware_builds"] is False
    assert two["paper"]["rays"] == 1000 and two["hardware_vs_paper"] == pytest.approx(0.6)
    assert two["candidates"] == {"hardware": 4, "overall": 5, "paper": 1}
    rows = [r for r in _rows() if r["key"] != hw["key"]]     # the default cell height is next
    hw = recommend(rows, QualityTarget())["2d"]["hardware"]
    assert hw["key"] == "2d/refine2d/linear/s12/e4" and hw["unit_kwargs"] == {"step_y": 12}
    assert hw["params"]["step_y"] == 12


def test_a_tie_with_a_refine2d_setting_goes_to_fewer_options():
    recs = recommend(_rows(), QualityTarget())
    hw = recs["tie2d"]["hardware"]
    assert hw["key"] == "tie2d/refine2d+sy2/linear/s3/e2"            # 1 option, the row unit's 2
    assert hw["unit_kwargs"] == {"step_y": 2}
    rows = [r for r in _rows() if r["scene"] == "tie2d" and r["step"] != 3]
    hw = recommend(rows, QualityTarget())["tie2d"]["hardware"]
    assert hw["key"] == "tie2d/refine+stag+ids8/linear/s4/e2"        # 2 options each: the key
    assert hw["unit_kwargs"] == {"stagger": 1, "id_bits": 8}
    rows = [r for r in rows if r["step"] != 4]
    assert recommend(rows, QualityTarget())["tie2d"]["hardware"]["key"] == \
        "tie2d/refine+ids8/linear/s6/e2"                             # 1 option each: the key
    rows = [r for r in rows if r["step"] != 6]
    assert recommend(rows, QualityTarget())["tie2d"]["hardware"]["key"] == \
        "tie2d/refine/linear/s8/e2"                                  # the paper's: none


def test_recommendation_file_carries_the_options_and_load_recommendation_returns_them(tmp_path):
    target = QualityTarget()
    path = write_recommendation(tmp_path / "rec.json", recommend(_rows(), target), target, (64, 32))
    doc = json.loads(path.read_text())
    assert doc["format"] == FORMAT and doc["hardware_options"] == {"stagger": [0, 1],
                                                                   "id_bits": [0, 16],
                                                                   "step_y": [0, 16]}
    assert doc["hardware_modes"] == ["refine", "refine2d"]
    assert doc["scenes"]["2d"]["hardware"]["unit_kwargs"] == {"step_y": 8}
    assert load_recommendation(path, "2d/hardware") == {
        "width": 64, "height": 32, "step": 12, "eps": 4, "fill": "linear", "step_y": 8}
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


@pytest.mark.parametrize("older", ["interpix-recommendation/1", "interpix-recommendation/2"])
def test_an_older_file_is_refused_naming_its_format(tmp_path, older):
    """One format is read: an older file gets one line naming its format and the fix."""
    target = QualityTarget()
    path = write_recommendation(tmp_path / "rec.json", recommend(_rows(), target), target, (64, 32))
    doc = json.loads(path.read_text())
    doc["format"] = older
    path.write_text(json.dumps(doc))
    for scene in ("win", "win/hardware", "win/paper"):
        with pytest.raises(RecommendationError, match=f"older recommendation file .*{older}.*"
                                                      f"python -m gen.report"):
            load_recommendation(path, scene)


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


def _refine2d_report(tmp_path, scene, **options):
    """recommendation.json of a 16x8 scene where a refine2d setting (600 rays) beats the
    paper's refine (1000 rays)."""
    rows = [_row(scene, "refine", 1000, step=4), _row(scene, "refine2d", 600, step=4, **options)]
    for r in rows:
        r["width"], r["height"] = 16, 8
    target = QualityTarget()
    return write_recommendation(tmp_path / "rec.json", recommend(rows, target), target, (16, 8))


@pytest.mark.parametrize("options, step_y", [({"step_y": 2}, 2), ({}, 4),
                                             ({"step_y": 3, "id_bits": 8}, 3)])
def test_from_report_gives_a_refine2d_entry_its_step_y(tmp_path, options, step_y):
    from hdl.params import UnitParams

    path = _refine2d_report(tmp_path, "cells", **options)
    ap = verilog._cli_parser()
    a = ap.parse_args(["--from-report", str(path), "--scene", "cells/hardware",
                       "-o", str(tmp_path / "u.v")])
    given = verilog._settings(ap, a)
    want = {"step_y": step_y, **({"id_bits": options["id_bits"]} if "id_bits" in options else {})}
    assert given["options"] == want
    unit = UnitParams(width=given["width"], height=given["height"], step=given["step"],
                      eps=given["eps"], fill=given["fill"], **given["options"])
    assert (unit.width, unit.height, unit.step, unit.step_y) == (16, 8, 4, step_y)
    assert unit.golden_kwargs()["mode"] == "refine2d"
    assert unit.golden_kwargs()["step_y"] == step_y
    assert "step_y" not in verilog._settings(ap, ap.parse_args(
        ["--from-report", str(path), "--scene", "cells/paper", "-o", str(tmp_path / "u.v")]))[
        "options"]


def test_from_report_step_y_flag_overrides_the_file(capsys):
    a = argparse.Namespace(scene="cells", step_y=8)                 # the --step-y flag
    assert verilog._report_options(a, {"step": 4, "step_y": 2}) == {"step_y": 8}
    assert "--step-y 8 overrides the report's step_y = 2" in capsys.readouterr().err
    a = argparse.Namespace(scene="cells", step_y=0)                 # not given
    assert verilog._report_options(a, {"step": 4, "step_y": 2, "id_bits": 8}) == {
        "step_y": 2, "id_bits": 8}
    assert "overrides" not in capsys.readouterr().err


# ------------------------------------------------------------ the unit builds, simulated
def test_the_report_checks_every_unit_build_against_fresh_simulation():
    """``run_hardware`` simulates the row unit, the lean row unit (``--tid-bits``) and the 2D
    unit (``--step-y``) on a crop of the first scene, each bit-exact against golden and near
    the frame-time model; REPORT.md's table names each build with its flags."""
    from types import SimpleNamespace

    from gen.report.hw_cycles import CHECKED_UNITS
    from gen.report.markdown import _hardware
    from gen.report.phases import run_hardware

    yy, xx = np.mgrid[0:48, 0:80]
    # A gradient with a bright disc and a thin dark line: both units refine, both pass.
    red = xx + yy
    red = np.where((yy - 24) ** 2 + (xx - 30) ** 2 < 90, 250, red)
    red = np.where(xx == 55, 0, red)
    frame = golden.colour.pack(np.stack([red, (yy * 5) % 256, np.full_like(red, 40)], -1))
    cfg = SimpleNamespace(hw_sim=True, scenes=[SimpleNamespace(name="s")], tracer_rate=0.05,
                          argv=["--size", "80x48"])
    logged = []
    hw = run_hardware(cfg, {"s": frame}, logged.append)
    sims = hw["simulations"]
    assert [(s["unit"], s["rate"]) for s in sims] == \
        [(name, r) for name, _, _ in CHECKED_UNITS for r in (1.0, 0.05)]
    assert all(s["exact"] for s in sims), [(s["unit"], s["rate"]) for s in sims if not s["exact"]]
    assert len(logged) == len(sims)
    by_unit = {(s["unit"], s["rate"]): s for s in sims}
    # The IDs change no ray: the lean row unit traces what the row unit traces.
    assert by_unit[("lean row unit", 1.0)]["rays"] == by_unit[("row unit", 1.0)]["rays"]
    assert by_unit[("2D unit", 1.0)]["step_y"] == 8
    for s in sims:
        assert s["rays"] > 64 * 16 // 64, s                   # refinement happened
        assert abs(s["model_cycles"] - s["cycles"]) <= 0.1 * s["cycles"], s
    text = "\n".join(_hardware(cfg, hw))
    assert "| lean row unit | `--tid-bits 8` | 5 | 1 |" in text
    assert "| 2D unit | `--step-y 8` | 8 | 0.05 |" in text
