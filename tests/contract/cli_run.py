"""Running a row of :mod:`cli_table`: in this process (fast checks) or as ``python -m``."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

__all__ = ["REPO", "run_main", "snapshot", "start"]


class StartedWork(Exception):
    """A refusal expected before any work took longer than :data:`REFUSAL_SECONDS`."""


#: A command refuses bad input before its work: well within this (imports included).
REFUSAL_SECONDS = 30


def _too_long(signum, frame):
    raise StartedWork(f"no refusal within {REFUSAL_SECONDS} s: the command started its work")


def run_main(command, argv, capsys) -> tuple[int, str]:
    """Run the command's ``main`` on its sub-command and ``argv``; ``(exit status, stderr)``.

    Stopped with :class:`StartedWork` when it runs on past :data:`REFUSAL_SECONDS`.
    """
    previous = signal.signal(signal.SIGALRM, _too_long)
    signal.alarm(REFUSAL_SECONDS)
    try:
        code = command.function()([*command.argv, *argv])
    except SystemExit as exc:
        code = exc.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return code, capsys.readouterr().err


def snapshot(path: Path) -> list:
    """Everything under ``path``, as sorted relative names."""
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


def start(command, argv, cwd, **env) -> subprocess.Popen:
    """``python -m`` the command in a session of its own (as a terminal's job), stderr piped."""
    environ = {**os.environ, "PYTHONPATH": str(REPO), **env}
    return subprocess.Popen([sys.executable, "-m", command.module, *command.argv, *argv],
                            cwd=cwd, env=environ, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
