"""``python -m tb.demo``: the report's best hardware setting beside the paper's refine."""

import json

import numpy as np
import pytest

import golden
import tb.demo
from gen.report.metrics import image_errors
from gen.report.recommend import QualityTarget, recommend, write_recommendation
from gen.report.study_points import SweepPoint
from tracer import Tracer
from tracer.scenes import build

W, H = 32, 24


def _row(method, rays, step, eps, **options):
    p = SweepPoint("cornell", method, "linear", step, eps, **options)
    return {"key": p.key, "scene": "cornell", "method": method, "variant": p.variant,
            "fill": "linear", "step": step, "eps": eps, "width": W, "height": H, "rays": rays,
            "ray_fraction": rays / (W * H), "flip_mean": 0.001, "share_over_1pct": 0.0,
            "share_over_25pct": 0.0, **p.as_dict()}


@pytest.fixture
def report(tmp_path):
    """A recommendation file whose ray counts are deliberately not the model's (12345, 54321)."""
    rows = [_row("refine", 54321, 4, 8), _row("refine", 12345, 6, 4, stagger=1, id_bits=11)]
    target = QualityTarget()
    return write_recommendation(tmp_path / "rec.json", recommend(rows, target), target, (W, H))


def _run(argv, capsys):
    try:
        code = tb.demo.main(argv)
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr()


def test_demo_numbers_and_frames_come_from_the_golden_model(report, tmp_path, capsys):
    out = tmp_path / "demo"
    code, cap = _run(["--report", str(report), "--out", str(out), "--no-cosim"], capsys)
    assert code == 0, cap.err
    for name in ("summary.md", "reference.png", "paper.png", "hardware.png", "paper_error.png",
                 "hardware_error.png", "paper_traced.png", "hardware_traced.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG" or name == "summary.md", name
    frame, ids = Tracer(build("cornell"), W, H).render_ids()
    frame = np.asarray(frame, dtype=np.uint32)
    summary = (out / "summary.md").read_text()
    for kind, params in (("paper", golden.Params(width=W, height=H, step=4, eps=8, fill="linear")),
                         ("hardware", golden.Params(width=W, height=H, step=6, eps=4,
                                                    fill="linear", stagger=1, id_bits=11))):
        res = golden.interpolate(frame, params, ids=np.asarray(ids))
        m = image_errors(frame, res.frame)
        line = next(ln for ln in summary.splitlines() if ln.startswith(f"| {kind} |"))
        assert f"| {res.accounting.rays} (" in line
        assert f"{100 * m['share_over_1pct']:.3f}%" in line and f"{m['flip_mean']:.4f}" in line
        assert f"{m['psnr_db']:.2f}" in line
    assert "stagger=1, id_bits=11" in summary
    # the report's figures are shown beside the model's, and the difference is said
    assert "| 12345, " in summary and "the report 12345" in cap.out
    assert "co-simulation skipped (--no-cosim)" in cap.out
    assert "is the paper's refine itself" not in summary


def test_demo_says_when_the_best_hardware_setting_is_the_papers(tmp_path, capsys):
    rows = [_row("refine", 500, 4, 8), _row("refine", 600, 6, 4, stagger=1)]
    target = QualityTarget()
    report = write_recommendation(tmp_path / "rec.json", recommend(rows, target), target, (W, H))
    code, cap = _run(["--report", str(report), "--out", str(tmp_path / "d"), "--no-cosim"], capsys)
    assert code == 0, cap.err
    assert "On cornell the best setting the hardware builds is the paper's refine itself" in cap.out


def test_demo_shows_the_one_setting_a_scene_has(tmp_path, capsys):
    """No setting of the paper's refine met the target (spheres in the committed report): the
    hardware setting is shown alone, and the demo says why."""
    rows = [_row("refine", 600, 6, 4, stagger=1)]
    target = QualityTarget()
    report = write_recommendation(tmp_path / "rec.json", recommend(rows, target), target, (W, H))
    assert json.loads(report.read_text())["scenes"]["cornell"]["paper"] is None
    out = tmp_path / "d"
    code, cap = _run(["--report", str(report), "--out", str(out), "--no-cosim"], capsys)
    assert code == 0, cap.err
    assert "the paper setting is not shown: no setting of the paper's refine" in cap.out
    assert (out / "hardware.png").exists() and not (out / "paper.png").exists()
    line = next(ln for ln in (out / "summary.md").read_text().splitlines()
                if ln.startswith("| hardware |"))
    assert "| n/a |" in line      # no paper's rays to compare with


def test_demo_refuses_a_missing_file_or_an_entry_the_hardware_does_not_build(report, tmp_path,
                                                                             capsys):
    code, cap = _run(["--report", str(tmp_path / "nope.json"), "--out", str(tmp_path / "o")],
                     capsys)
    assert code == 2 and "nope.json" in cap.err and "does not exist" in cap.err
    doc = json.loads(report.read_text())
    doc["scenes"]["cornell"]["hardware"]["params"]["coherence"] = 1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    code, cap = _run(["--report", str(bad), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "bad.json" in cap.err and "does not build coherence=1" in cap.err
    code, cap = _run(["--report", str(report), "--scene", "thin", "--out", str(tmp_path / "o")],
                     capsys)
    assert code == 2 and "scene 'thin' is not in" in cap.err and "it has: cornell" in cap.err
    assert not (tmp_path / "o").exists()


def test_demo_cosimulates_the_paper_unit_and_says_what_it_did_with_the_hardware_one(
        report, tmp_path, capsys):
    out = tmp_path / "demo"
    code, cap = _run(["--report", str(report), "--out", str(out), "--size", "16x4"], capsys)
    assert "co-simulation, paper setting (s=4 eps=8 linear) at 16x4: bit-exact against the " \
           "golden model: yes" in cap.out
    assert (out / "cosim_paper_hw.png").is_file() and (out / "cosim_paper_unit.v").is_file()
    head = "co-simulation, hardware setting (s=6 eps=4 linear, stagger=1, id_bits=11) at 16x4:"
    assert head + " bit-exact" in cap.out and (out / "cosim_hardware_hw.png").is_file()
    assert code == 0
