"""Every command line refuses an unusable output path with one ``error:`` line, exit status 2,
before any work, and leaves nothing behind; and the messages of the other defects found trying
the command lines as a new user (issue 11)."""

import subprocess
import sys

import pytest

import gen.verilog
import tb.demo
import tracer.cli
from gen.report import cli as report_cli
from gen.resources import cli as resources_cli

_VERILOG = ["--width", "8", "--height", "2", "--step", "3", "--eps", "4", "--fill", "linear"]

#: command -> (its main, arguments before the output, output flag, output kind)
COMMANDS = {
    "tracer render": (tracer.cli.main, ["render", "--scene", "gradient", "--size", "8x4"], "-o",
                      "folder"),
    "gen.verilog": (gen.verilog.main, _VERILOG, "-o", "file"),
    "gen.resources": (resources_cli.main, ["--family", "xc2v", "--no-depth"], "--out", "folder"),
    "gen.report": (report_cli.main, ["--scenes", "gradient", "--size", "16x8", "--no-progress"],
                   "-o", "folder"),
    "tb.demo": (tb.demo.main, ["--size", "8x4"], "--out", "folder"),
}

#: case -> (output for a folder command, output for a file command, words of the message)
CASES = {
    "/proc": (lambda t: "/proc/x", lambda t: "/proc/x/u.v", "cannot write in /proc"),
    "file in the way": (lambda t: t / "file", lambda t: t / "file" / "u.v", "file"),
    "/dev/full": (lambda t: "/dev/full", lambda t: "/dev/full", "/dev/full"),
    "folder in the way": (lambda t: t / "file" / "sub", lambda t: t / "dir", "folder"),
    "empty": (lambda t: "", lambda t: "", "is empty"),
}


def _snapshot(path):
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("command", COMMANDS)
def test_unusable_output_is_one_error_line_and_leaves_nothing(command, case, tmp_path, capsys,
                                                              monkeypatch):
    main, args, flag, kind = COMMANDS[command]
    folder_out, file_out, needle = CASES[case]
    (tmp_path / "file").write_text("x")
    (tmp_path / "dir").mkdir()
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    out = folder_out(tmp_path) if kind == "folder" else file_out(tmp_path)
    assert main([*args, flag, str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert needle in err and flag in err, err
    assert _snapshot(tmp_path) == before


def test_gen_verilog_checks_every_output_first(tmp_path, capsys):
    """``mkdir -p j/u.json; python -m gen.verilog ... -o j/u.v`` wrote u.v; now it writes nothing."""
    (tmp_path / "j" / "u.json").mkdir(parents=True)
    assert gen.verilog.main([*_VERILOG, "-o", str(tmp_path / "j" / "u.v")]) == 2
    err = capsys.readouterr().err
    assert "u.json" in err and "is a folder" in err
    assert _snapshot(tmp_path) == ["j", "j/u.json"]


@pytest.mark.parametrize("command, name", [
    ("tracer render", "traced.png"), ("gen.resources", "resources.json"),
    ("gen.report", "REPORT.md"), ("tb.demo", "cosim_paper_hw.png")])
def test_a_folder_where_an_output_file_goes_is_refused_first(command, name, tmp_path, capsys):
    main, args, flag, _ = COMMANDS[command]
    (tmp_path / "o" / name).mkdir(parents=True)
    assert main([*args, flag, str(tmp_path / "o")]) == 2
    assert name in capsys.readouterr().err
    assert _snapshot(tmp_path) == ["o", f"o/{name}"]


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


def test_report_steps_range_backwards_says_so(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        report_cli.main(["--steps", "8-2", "-o", str(tmp_path / "r")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "8-2 is empty" in err and "2-8" in err and "distinct" not in err


def test_python_m_entry_points_still_run():
    """``python -m gen.resources``, ``gen.report`` and ``gen.sweep`` (the alias) start and parse
    (``gen.verilog`` runs as a module in ``test_gen_verilog``)."""
    for module in ("gen.resources", "gen.report", "gen.sweep"):
        r = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
                           text=True, timeout=120)
        assert r.returncode == 0 and "usage: python -m" in r.stdout, (module, r.stderr)

