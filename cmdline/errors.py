"""The error exit of every command line: one line ``error: ...`` and exit status 2."""

from __future__ import annotations

import argparse
import functools
import os
import signal
import sys
import threading
import warnings

from .starting import restore_interrupt

__all__ = ["EXIT_USAGE", "EXIT_INTERRUPTED", "READY_ENV", "CommandError", "ArgumentParser",
           "guarded", "ignore_interrupts"]

#: Exit status of a command refused for a bad argument, input or output path.
EXIT_USAGE = 2
#: Exit status of a command stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 128 + signal.SIGINT
#: When this environment variable is set, :func:`guarded` prints ``cmdline: ready`` on stderr
#: as the command starts (once per process), so a test can interrupt it at a known point.
READY_ENV = "INTERPIX_CMDLINE_READY"
_announced = []


class CommandError(Exception):
    """A problem the user can fix (bad argument, unusable output path, ...).

    :func:`guarded` prints it as ``error: <message>`` and exits with
    :data:`EXIT_USAGE`.
    """


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


class ArgumentParser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` whose errors are one line, ``error: ...``, exit status 2.

    The line ends with a pointer to ``--help``. Sub-parsers made through
    ``add_subparsers`` are of this class too.
    """

    def error(self, message):  # noqa: D102 - argparse API
        self.exit(EXIT_USAGE, f"error: {_one_line(message)} (see {self.prog} --help)\n")


def guarded(main):
    """Wrap a command's ``main(argv) -> int`` so expected failures exit cleanly.

    A :class:`CommandError` or an ``OSError`` (an output that cannot be
    written, a disk that is full, ...) is printed as one line
    ``error: ...`` on stderr and the wrapper returns :data:`EXIT_USAGE`;
    the command's :class:`~cmdline.outputs.Outputs` have already removed
    what they staged by then. Ctrl-C (``KeyboardInterrupt``) is the one line
    ``interrupted`` and :data:`EXIT_INTERRUPTED` (130), after the same clean-up.
    While the command runs, SIGTERM unwinds it like Ctrl-C does (exit status
    143), so that staged files are removed and child tools are stopped.
    """
    @functools.wraps(main)
    def wrapper(argv=None):
        main_thread = threading.current_thread() is threading.main_thread()
        interrupted = []
        if main_thread:
            restore_interrupt()
            before_int = signal.getsignal(signal.SIGINT)
            if before_int is not signal.SIG_IGN:       # a background job keeps Ctrl-C ignored
                signal.signal(signal.SIGINT, functools.partial(_interrupt, interrupted))
        previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
        before_hook = sys.unraisablehook
        sys.unraisablehook = functools.partial(_unraisable, before_hook)
        try:
            if os.environ.get(READY_ENV) and not _announced:
                _announced.append(True)
                print("cmdline: ready", file=sys.stderr, flush=True)
            code = main(argv)
            if not interrupted:
                return code
            raise KeyboardInterrupt      # swallowed by a library, and the command ran on
        except KeyboardInterrupt:
            interrupted.append(True)
            if main_thread:     # a second Ctrl-C while the command winds down changes nothing
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            # what was half built is dropped now: its warnings (unused Amaranth modules, ...)
            # are noise after the one line
            warnings.simplefilter("ignore")
            print("interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except CommandError as exc:
            print(f"error: {_one_line(exc)}", file=sys.stderr)
        except OSError as exc:
            where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
            print(f"error: {_one_line(exc.strerror or exc)}{where}", file=sys.stderr)
        finally:
            sys.unraisablehook = before_hook
            if main_thread and previous is not None:
                signal.signal(signal.SIGTERM, previous)
            # back to the caller's handler (a test that calls main), unless a real Ctrl-C came:
            # its repeats may still be on their way, and the process is about to end
            signalled = any(isinstance(item, threading.Timer) for item in interrupted)
            if main_thread and not signalled and before_int is not signal.SIG_IGN:
                signal.signal(signal.SIGINT, before_int)
        return EXIT_USAGE
    return wrapper


#: Seconds between repeats of a Ctrl-C that has not ended the command yet.
INTERRUPT_REPEAT_SECONDS = 0.5


def _interrupt(interrupted: list, signum, frame):
    """Ctrl-C while a command runs: ``KeyboardInterrupt``, sent again every
    :data:`INTERRUPT_REPEAT_SECONDS` until it ends the command. Some libraries swallow it
    (trimesh's optional imports catch ``BaseException``), and the command would run on."""
    repeat = threading.Timer(INTERRUPT_REPEAT_SECONDS, os.kill, (os.getpid(), signal.SIGINT))
    repeat.daemon = True
    interrupted.append(repeat)
    repeat.start()
    raise KeyboardInterrupt


def _unraisable(before, unraisable):
    """A Ctrl-C that landed where Python cannot raise it (a weakref callback in the import
    machinery, a ``__del__``) is dropped without its traceback: :func:`_interrupt` sends it
    again until it ends the command. Anything else goes to the hook from before."""
    if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
        return
    before(unraisable)


def _terminate(signum, frame):
    raise SystemExit(128 + signum)


def ignore_interrupts(*_args) -> None:
    """Ignore Ctrl-C in this process: the initializer of a command's worker processes.

    Ctrl-C reaches every process of the terminal's group; the command itself
    stops its workers and says ``interrupted`` once, instead of each worker
    printing a ``KeyboardInterrupt`` traceback.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
