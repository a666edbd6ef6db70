"""Inputs a command reads, checked before any long work: JSON files and network addresses."""

from __future__ import annotations

import json
import socket
from pathlib import Path

from .errors import CommandError

__all__ = ["read_json", "check_reachable"]


def read_json(path, hint: str = ""):
    """The JSON value in the file ``path``.

    Raises
    ------
    CommandError
        When the file is missing, unreadable or not valid JSON: ``PATH is not
        valid JSON (what the parser says)``, then ``; hint`` when given (what
        the user can do about it).
    """
    p = Path(path)
    tail = f"; {hint}" if hint else ""
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise CommandError(f"{p}: no such file{tail}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CommandError(f"{p}: cannot be read ({getattr(exc, 'strerror', None) or exc}){tail}") \
            from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise CommandError(f"{p} is not valid JSON ({exc}){tail}") from None


def check_reachable(host: str, port: int, what: str, timeout: float = 5.0) -> None:
    """Refuse an address where nothing accepts a TCP connection within ``timeout`` seconds.

    ``what`` names it in the message (``--scheduler tcp://host:8786``).
    """
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as exc:
        reason = (f"no answer within {timeout:g} s" if isinstance(exc, TimeoutError)
                  else exc.strerror or str(exc))
        raise CommandError(f"{what}: nothing answers at {host}:{port} ({reason})") from None
