"""``python -m gen.verilog --from-report``: a recommendation the hardware cannot build is refused
(a refine2d one with the contrast test among them)."""

import subprocess
import sys

from gen.report.recommend import QualityTarget, recommend, write_recommendation


def _row(scene, key, method, rays, **options):
    short = {"coherence": "coh", "stagger": "stag", "step_y": "sy", "test": "ctr"}
    variant = "+".join([method] + [short[k] for k in options])
    return {"key": f"{scene}/{key}", "scene": scene, "method": method, "variant": variant,
            "fill": "linear", "step": 8, "eps": 8, "width": 48, "height": 12, "rays": rays,
            "ray_fraction": rays / 576, "flip_mean": 0.01, "share_over_1pct": 0.0,
            "share_over_25pct": 0.0, **options}


def _gen(*args):
    return subprocess.run([sys.executable, "-m", "gen.verilog", *args], capture_output=True,
                          text=True, timeout=600)


def test_from_report_refuses_a_method_the_hardware_lacks_and_builds_the_hardware_entry(tmp_path):
    rows = [_row("thin", "r", "refine", 300),
            _row("thin", "c", "refine", 200, coherence=1, stagger=1),
            _row("gradient", "2d", "refine2d", 50, step_y=8, test="contrast")]
    target = QualityTarget()
    rec = write_recommendation(tmp_path / "recommendation.json", recommend(rows, target), target,
                               (48, 12))
    r = _gen("--from-report", str(rec), "--scene", "thin", "-o", str(tmp_path / "a.v"))
    assert r.returncode == 2
    assert "refine+coh+stag" in r.stderr and "does not build coherence=1" in r.stderr
    assert "it builds mode refine with the paper's test and the options stagger 0..1, id_bits 0..16" \
        in r.stderr and "mode refine2d with the paper's test, step_y 1..16" in r.stderr
    assert "--scene thin/hardware" in r.stderr
    assert not (tmp_path / "a.v").exists()
    r = _gen("--from-report", str(rec), "--scene", "gradient", "-o", str(tmp_path / "b.v"))
    assert r.returncode == 2 and "refine2d" in r.stderr and "step_y=8" in r.stderr
    assert "does not build test='contrast'" in r.stderr
    assert "no setting the hardware builds met the target" in r.stderr
    r = _gen("--from-report", str(rec), "--scene", "thin/hardware", "-o", str(tmp_path / "c.v"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "c.v").is_file()
