"""Every command line refuses an unusable output path before any work, with one ``error:``
line and exit status 2, and leaves nothing behind: an empty path, a file where a folder is
needed, a folder where a file is needed, a place nothing can be written, and two outputs of
one command on the same path. The commands are the rows of :mod:`cli_table`."""

import pytest

from cli_table import COMMANDS, by_name
from cli_run import assert_refused, run_main, snapshot

#: case -> (path for a folder output, path for a file output, words of the message)
CASES = {
    "empty": (lambda t: "", lambda t: "", "is empty"),
    "file where a folder goes": (lambda t: t / "file", lambda t: t / "file" / "u.v", "file"),
    "below a file": (lambda t: t / "file" / "sub", lambda t: t / "file" / "sub" / "u.v",
                     "is a file, not a folder"),
    "folder where a file goes": (None, lambda t: t / "dir", "is a folder"),
    "unwritable": (lambda t: "/proc/x", lambda t: "/proc/x/u.v", "cannot write in /proc"),
    "a device": (lambda t: "/dev/full", lambda t: "/dev/full", "/dev/full"),
}

_CASES = [(c.name, o.flag, case) for c in COMMANDS for o in c.outputs for case, paths in CASES.items()
          if paths[0 if o.kind == "folder" else 1] is not None]


def _prepared(tmp_path, monkeypatch):
    (tmp_path / "file").write_text("x")
    (tmp_path / "dir").mkdir()
    monkeypatch.chdir(tmp_path)
    return snapshot(tmp_path)


@pytest.mark.parametrize("name, flag, case", _CASES)
def test_unusable_output_is_one_error_line_and_leaves_nothing(name, flag, case, tmp_path, capsys,
                                                              monkeypatch):
    command = by_name(name)
    output = next(o for o in command.outputs if o.flag == flag)
    folder_path, file_path, needle = CASES[case]
    make = folder_path if output.kind == "folder" else file_path
    before = _prepared(tmp_path, monkeypatch)
    code, err = run_main(command, [*command.args, flag, str(make(tmp_path))], capsys)
    assert code == 2, err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert needle in err and flag in err, err
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("name", [c.name for c in COMMANDS
                                  if any(o.inside for o in c.outputs)])
def test_a_folder_where_an_output_file_goes_is_refused_first(name, tmp_path, capsys, monkeypatch):
    command = by_name(name)
    output = next(o for o in command.outputs if o.inside)
    (tmp_path / "o" / output.inside).mkdir(parents=True)
    monkeypatch.chdir(tmp_path)
    code, err = run_main(command, [*command.args, output.flag, str(tmp_path / "o")], capsys)
    assert code == 2 and output.inside in err and err.count("\n") == 1, err
    assert snapshot(tmp_path) == ["o", f"o/{output.inside}"]


@pytest.mark.parametrize("name, argv, needle", [(c.name, a, w) for c in COMMANDS
                                                for a, w in c.clash])
def test_outputs_that_clash_are_refused_before_any_work(name, argv, needle, tmp_path, capsys,
                                                        monkeypatch):
    """``gen.verilog -o v/x.json`` overwrote its Verilog with the JSON; now nothing is written."""
    command = by_name(name)
    assert_refused(command, [*command.args, *argv], needle, tmp_path, capsys, monkeypatch)
