"""Messages of single defects found trying the command lines as a new user (the classes of bad
input are checked over every command in ``test_cli_inputs.py`` and ``test_cli_outputs.py``)."""

import subprocess
import sys

import pytest

import gen.verilog
import tb.demo

_VERILOG = ["--width", "8", "--height", "2", "--step", "3", "--eps", "4", "--fill", "linear"]


def _snapshot(path):
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


def test_gen_verilog_checks_every_output_first(tmp_path, capsys):
    """``mkdir -p j/u.json; python -m gen.verilog ... -o j/u.v`` wrote u.v; now it writes nothing."""
    (tmp_path / "j" / "u.json").mkdir(parents=True)
    assert gen.verilog.main([*_VERILOG, "-o", str(tmp_path / "j" / "u.v")]) == 2
    err = capsys.readouterr().err
    assert "u.json" in err and "is a folder" in err
    assert _snapshot(tmp_path) == ["j", "j/u.json"]


def test_gen_verilog_help_documents_the_vlt(capsys):
    with pytest.raises(SystemExit):
        gen.verilog.main(["--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "FILE.vlt" in out and "Verilator waivers" in out and "FILE.json" in out


def test_tb_demo_refuses_an_unknown_scene_listing_the_scenes(capsys):
    from tracer.scenes import SCENE_NAMES

    with pytest.raises(SystemExit) as exc:
        tb.demo.main(["--scene", "nope"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert all(name in err for name in SCENE_NAMES)
    with pytest.raises(SystemExit):
        tb.demo.main(["--help"])
    out = capsys.readouterr().out
    assert all(name in out for name in SCENE_NAMES)


def test_from_report_folder_without_a_recommendation_says_so(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        gen.verilog.main(["--from-report", str(tmp_path), "--scene", "cornell",
                          "-o", str(tmp_path / "u.v")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "no recommendation.json in it" in err and "does not exist" not in err
    assert not any(tmp_path.iterdir())


def test_python_m_entry_points_still_run():
    """``python -m gen.resources``, ``gen.report`` and ``gen.sweep`` (the alias) start and parse
    (``gen.verilog`` runs as a module in ``test_gen_verilog``)."""
    for module in ("gen.resources", "gen.report", "gen.sweep"):
        r = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
                           text=True, timeout=120)
        assert r.returncode == 0 and "usage: python -m" in r.stdout, (module, r.stderr)

