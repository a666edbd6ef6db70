"""Every command line answers a bad value or a corrupt input file with one ``error:`` line and
exit status 2, before any work and leaving nothing behind; its ``--help`` names the command
as it is typed and the range of every number it takes. The commands are the rows of
:mod:`cli_table`, which must hold every command the README and the Makefile document."""

import re

import pytest

from cli_run import REPO, assert_refused
from cli_table import COMMANDS, by_name


def _outputs(command, tmp_path):
    """Usable paths for the command's outputs (the argument under test comes after them)."""
    return [a for o in command.outputs for a in (o.flag, str(tmp_path / "o" / o.flag.strip("-")))]


@pytest.mark.parametrize("name, argv, needle", [(c.name, a, w) for c in COMMANDS
                                                for a, w in c.bad])
def test_a_bad_value_is_one_error_line(name, argv, needle, tmp_path, capsys, monkeypatch):
    command = by_name(name)
    assert_refused(command, [*command.args, *_outputs(command, tmp_path), *argv], needle,
                   tmp_path, capsys, monkeypatch)


@pytest.mark.parametrize("name, argv, needle", [(c.name, a, w) for c in COMMANDS
                                                for a, w in c.bad_json])
def test_a_corrupt_json_input_is_one_error_line(name, argv, needle, tmp_path, capsys,
                                                monkeypatch):
    command = by_name(name)
    assert_refused(command, [*command.args, *_outputs(command, tmp_path), *argv], needle,
                   tmp_path, capsys, monkeypatch)


#: A range in a help text: ``1..64``, ``max(1, s//2)..256``, ``[0, 100]``, ``(0, 1]``.
_RANGE = re.compile(r"\d\.\.|\.\.\d|\[[-\d.]+, [-\d.]+\]|\(\d[\d.]*, [\d.]+\]")


def _is_number(action):
    kind = action.type
    return kind in (int, float) or getattr(kind, "__qualname__", "").split(".")[0] in (
        "int_in", "real_in", "int_list", "address")


@pytest.mark.parametrize("name", [c.name for c in COMMANDS])
def test_help_names_the_command_and_every_range(name, monkeypatch, capsys):
    import argparse

    command = by_name(name)
    seen = []
    original = argparse.ArgumentParser.parse_known_args

    def spy(self, args=None, namespace=None):
        seen.append(self)
        return original(self, args, namespace)

    monkeypatch.setattr(argparse.ArgumentParser, "parse_known_args", spy)
    try:
        command.function()([*command.argv, "--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: python -m {name}"), out[:200]
    parser = seen[-1]
    missing = [a.option_strings[-1] for a in parser._actions
               if a.option_strings and _is_number(a) and not a.choices
               and not _RANGE.search(a.help or "")]
    assert not missing, f"{name}: --help gives no range for {', '.join(missing)}"


def _documented_modules():
    """``python -m X`` of the README and docs, and the Makefile's ``$(PY) -m X`` by target."""
    texts = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    modules = set()
    for path in texts:
        modules |= set(re.findall(r"python -m ([a-z_][a-z_.]*[a-z_])", path.read_text()))
    targets = {}
    target = None
    for line in (REPO / "Makefile").read_text().splitlines():
        head = re.match(r"^([a-z][a-z-]*):", line)
        if head:
            target = head.group(1)
        recipe = line.startswith("\t")
        for module in re.findall(r"\$\(PY\) -m ([a-z_][a-z_.]*[a-z_])", line) if recipe else ():
            targets.setdefault(module, set()).add(target)
    return modules - {"pytest"}, {m: t for m, t in targets.items() if m != "pytest"}


def test_cli_table_covers_every_documented_command():
    """A command the README, docs/ or the Makefile documents has a row (so every check runs on
    it), and each Makefile target that runs it is named in that row."""
    modules, targets = _documented_modules()
    rows = {c.module for c in COMMANDS}
    assert not modules - rows, f"commands without a row in cli_table: {sorted(modules - rows)}"
    for module, names in targets.items():
        made = set().union(*(c.make for c in COMMANDS if c.module == module))
        assert names <= made, f"{module}: Makefile targets {sorted(names - made)} not in its row"
