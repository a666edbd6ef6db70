"""Running a row of :mod:`cli_table`: in this process (fast checks) or as ``python -m``."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

__all__ = ["REPO", "Started", "run_main", "snapshot", "filled", "assert_refused"]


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


def filled(argv, tmp_path) -> list:
    """``argv`` with its placeholders: ``{out}`` the test's folder, ``{json}`` a corrupt JSON file,
    ``{json_dir}`` a folder of corrupt JSON files (``sweep.json``, ``points.json``, ...)."""
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir(exist_ok=True)
    for name in ("bad.json", "sweep.json", "points.json", "run.json", "recommendation.json"):
        (corrupt / name).write_text('{"rows": [1, 2')
    subs = {"{out}": str(tmp_path), "{json}": str(corrupt / "bad.json"),
            "{json_dir}": str(corrupt)}
    out = []
    for a in argv:
        for key, value in subs.items():
            a = a.replace(key, value)
        out.append(a)
    return out


def assert_refused(command, argv, needle, tmp_path, capsys, monkeypatch) -> None:
    """Run ``argv`` (placeholders :func:`filled`) in ``tmp_path``: one ``error:`` line holding
    ``needle``, exit status 2, no traceback, nothing written."""
    monkeypatch.chdir(tmp_path)
    argv = filled(argv, tmp_path)
    before = snapshot(tmp_path)
    code, err = run_main(command, argv, capsys)
    assert code == 2, err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and needle in err, err
    assert snapshot(tmp_path) == before


def snapshot(path: Path) -> list:
    """Everything under ``path``, as sorted relative names."""
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


class Started:
    """``python -m`` a command in a session of its own (as a terminal's job), its stderr read
    as it comes."""

    def __init__(self, command, argv, cwd, **env) -> None:
        environ = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONUNBUFFERED": "1", **env}
        # stderr only: the ready line, progress bars and the one line at the end go there
        self.proc = subprocess.Popen([sys.executable, "-m", command.module, *command.argv, *argv],
                                     cwd=cwd, env=environ, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     start_new_session=True)
        self._chunks: list = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for chunk in iter(lambda: self.proc.stderr.read1(4096), b""):
            self._chunks.append(chunk)

    @property
    def output(self) -> str:
        return b"".join(self._chunks).decode(errors="replace")

    def wait_for(self, text: str, seconds: float) -> bool:
        """Whether ``text`` appears in the output within ``seconds`` while the command runs."""
        deadline = time.monotonic() + seconds
        while text not in self.output:
            if self.proc.poll() is not None or time.monotonic() > deadline:
                return text in self.output
            time.sleep(0.05)
        return True

    def interrupt(self, seconds: float) -> int:
        """Ctrl-C: SIGINT to the whole group; the exit status (killed after ``seconds``)."""
        os.killpg(self.proc.pid, signal.SIGINT)
        try:
            self.proc.wait(timeout=seconds)
        finally:
            self.kill()
        self._reader.join(timeout=5)
        return self.proc.returncode

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
