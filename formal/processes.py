"""Child processes of the formal runner: started in a session of their own, ended together.

``yowasp-sby`` starts Yosys, ``smtbmc`` and the solver, each in a process
group of its own but inside the session ``sby`` runs in. Every ``sby`` is
therefore started with ``start_new_session=True`` (its pid is the session id),
and ending it means ending *every* process of that session: a ``SIGTERM`` to
``sby``'s group first (sby then ends its tools), and after a short grace a
``SIGKILL`` to each process still in the session.

:class:`ProcessSet` keeps the live sessions of a run so that an interrupt
(``SIGINT``/``SIGTERM`` of the runner) ends all of them, and refuses to start
new ones once a stop was asked for.
"""

import os
import signal
import subprocess
import threading
import time

__all__ = ["session_members", "end_session", "ProcessSet", "Stopped"]


class Stopped(Exception):
    """A process was not started because the run is being stopped."""


def session_members(sid):
    """Pids of the processes whose session id is ``sid`` (read from ``/proc``).

    Parameters
    ----------
    sid : int
        A session id (the pid of the session leader).

    Returns
    -------
    list of int
    """
    pids = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as f:
                stat = f.read()
        except OSError:
            continue
        # the command name is in parentheses and may hold spaces; fields follow the last ')'
        fields = stat[stat.rfind(b")") + 2:].split()
        if len(fields) > 3 and int(fields[3]) == sid:
            pids.append(int(name))
    return pids


def end_session(proc, grace=5.0):
    """End ``proc`` (a session leader) and every process of its session.

    Sends ``SIGTERM`` to the leader's process group, waits up to ``grace``
    seconds for the session to empty, then sends ``SIGKILL`` to every process
    left in it (again, until none is left or another ``2 * grace`` seconds have
    passed) and reaps the leader.

    Parameters
    ----------
    proc : subprocess.Popen
        Started with ``start_new_session=True``.
    grace : float
        Seconds between ``SIGTERM`` and ``SIGKILL``.
    """
    sid = proc.pid
    try:
        os.killpg(sid, signal.SIGTERM)
    except (ProcessLookupError, PermissionError):
        pass
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline:
        proc.poll()
        if not session_members(sid):
            break
        time.sleep(0.1)
    # a tool may still be forking while the first SIGKILLs land: repeat until none is left
    deadline = time.monotonic() + 2 * grace
    while True:
        left = session_members(sid)
        if not left or time.monotonic() > deadline:
            break
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        proc.poll()
        time.sleep(0.05)
    try:
        proc.wait(timeout=grace)
    except subprocess.TimeoutExpired:  # pragma: no cover - a process that ignores SIGKILL
        pass


class ProcessSet:
    """The live child sessions of one run, ended together on a stop."""

    def __init__(self):
        self._lock = threading.Lock()
        self._live = set()
        self.stopping = False

    def start(self, args, **kwargs):
        """``subprocess.Popen(args, start_new_session=True, **kwargs)``, registered.

        Raises
        ------
        Stopped
            :meth:`stop` was called before.
        """
        with self._lock:
            if self.stopping:
                raise Stopped()
            proc = subprocess.Popen(args, start_new_session=True, **kwargs)
            self._live.add(proc)
            return proc

    def forget(self, proc):
        """Drop a finished process from the set."""
        with self._lock:
            self._live.discard(proc)

    def stop(self):
        """Refuse new processes and end every live session (see :func:`end_session`)."""
        with self._lock:
            self.stopping = True
            live = list(self._live)
        for proc in live:
            end_session(proc)
