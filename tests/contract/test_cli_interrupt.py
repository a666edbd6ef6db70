"""Ctrl-C in every command line: the one line ``interrupted``, exit status 130, no traceback,
nothing of its outputs left. Each row of :mod:`cli_table` with a long run is started as
``python -m``, in a session of its own as a terminal's job, and interrupted (SIGINT to the
whole process group, as Ctrl-C sends it) once it says it has started
(:data:`cmdline.errors.READY_ENV`) and, for a row with ``busy``, once its work (with its
worker processes) is under way."""

import signal

import pytest

from cli_run import Started, snapshot
from cli_table import COMMANDS, by_name
from cmdline.errors import EXIT_INTERRUPTED, READY_ENV

#: Seconds a command may take to start (imports) or to reach its work, and to stop.
START_SECONDS, STOP_SECONDS = 180, 90


@pytest.mark.parametrize("name", [c.name for c in COMMANDS if c.long])
def test_ctrl_c_is_one_line_exit_130_and_leaves_nothing(name, tmp_path):
    command = by_name(name)
    work = tmp_path / "work"
    work.mkdir()
    argv = [a.replace("{out}", str(tmp_path / "out")) for a in command.long]
    run = Started(command, argv, work, **{READY_ENV: "1"})
    try:
        for text in ("cmdline: ready\n", command.busy):
            if text is not None:
                assert run.wait_for(text, START_SECONDS), f"no {text!r} in:\n{run.output}"
        assert run.proc.poll() is None, f"it ended before it was interrupted:\n{run.output}"
        code = run.interrupt(STOP_SECONDS)
    finally:
        run.kill()
    out = run.output
    # A shell shows 130 for both: exit(130), or death by SIGINT, which CPython chooses itself
    # at exit when the KeyboardInterrupt passed through code it ran with PyRun_* (rare)
    assert code in (EXIT_INTERRUPTED, -signal.SIGINT), out
    assert out.splitlines()[-1:] == ["interrupted"], out
    assert "Traceback" not in out and "KeyboardInterrupt" not in out, out
    assert not (tmp_path / "out").exists() and snapshot(work) == []
