"""A Ctrl-C while ``python -m`` is still importing a command's packages: one line, exit 130.

This module imports nothing but the standard library's ``os``, ``signal`` and ``sys``, so
the package ``__init__`` of every command calls :func:`quiet_interrupt_while_starting`
before its heavy imports (numpy, Embree, Amaranth); :func:`cmdline.guarded` takes over
as the command starts.
"""

from __future__ import annotations

import os
import signal
import sys

__all__ = ["quiet_interrupt_while_starting", "restore_interrupt"]


def quiet_interrupt_while_starting() -> None:
    """Until :func:`restore_interrupt`, a Ctrl-C prints ``interrupted`` and exits with 130.

    Python sets ``sys.argv[0]`` to ``"-m"`` only while it locates the module that
    ``python -m`` runs, so this acts only then: a library user who imports the package
    keeps their own SIGINT handling. Nothing has been written at that point, so the
    process just ends.
    """
    if sys.argv[:1] == ["-m"] and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupted_while_starting)


def restore_interrupt() -> None:
    """Give Ctrl-C back to Python (``KeyboardInterrupt``), where the starting handler is set."""
    if signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _interrupted_while_starting(signum, frame):
    sys.stderr.write("interrupted\n")
    sys.stderr.flush()
    os._exit(128 + signal.SIGINT)
