"""Argument types for ``argparse``: whole numbers, reals, sizes and lists, each with its range.

Every type refuses a bad value with a message naming the flag, the allowed
range and the value given, e.g. ``--step must be in 1..64 (got 65)``.
"""

from __future__ import annotations

import argparse
import math

from contract import MAX_BASE, MAX_SIDE

__all__ = ["int_in", "real_in", "size", "int_list", "name_list", "address", "endpoint", "size_list"]


def _whole(text: str, what: str, lo: int, hi: int, values: bool = False) -> int:
    noun = f"{what} values" if values else what
    try:
        v = int(text)
    except ValueError:
        kind = "whole numbers" if values else "a whole number"
        raise argparse.ArgumentTypeError(
            f"{noun} must be {kind} in {lo}..{hi} (got {text!r})") from None
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(f"{noun} must be in {lo}..{hi} (got {v})")
    return v


def int_in(lo: int, hi: int, what: str):
    """An ``argparse`` type: a whole number in ``lo..hi``.

    Parameters
    ----------
    lo, hi : int
        Inclusive bounds.
    what : str
        The flag, as the message names it (``"--step"``).
    """
    def conv(text: str) -> int:
        return _whole(text, what, lo, hi)
    conv.__name__ = what
    return conv


def real_in(lo: float, hi: float, what: str, open_lo: bool = False):
    """An ``argparse`` type: a real number in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``)."""
    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a number (got {text!r})") from None
        if math.isnan(v) or v > hi or v < lo or (open_lo and v == lo):
            rng = f"({lo}, {hi}]" if open_lo else f"[{lo}, {hi}]"
            raise argparse.ArgumentTypeError(f"{what} must be in {rng} (got {text!r})")
        return v
    conv.__name__ = what
    return conv


def size(text: str) -> tuple[int, int]:
    """An ``argparse`` type: ``WxH`` (``x`` or ``X``), each side in 1..8192.

    Raises
    ------
    argparse.ArgumentTypeError
        When the text is not ``WxH`` or a side is out of range.
    """
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() for p in parts):
        raise argparse.ArgumentTypeError(
            f"size must be WxH with whole numbers, e.g. 512x512 (got {text!r})")
    w, h = int(parts[0]), int(parts[1])
    for name, v in (("width", w), ("height", h)):
        if not 1 <= v <= MAX_SIDE:
            raise argparse.ArgumentTypeError(f"{name} must be in 1..{MAX_SIDE} (got {v})")
    return w, h


def size_list(what: str):
    """An ``argparse`` type: comma-separated sizes ``WxH,...`` (each as :func:`size`)."""
    def conv(text: str) -> list:
        out = []
        for part in text.split(","):
            try:
                out.append(size(part.strip()))
            except argparse.ArgumentTypeError as exc:
                raise argparse.ArgumentTypeError(f"{exc} in {text!r}") from None
        return out
    conv.__name__ = what
    return conv


def int_list(lo: int, hi: int, what: str):
    """An ``argparse`` type: comma-separated whole numbers and ranges ``a-b``, each in ``lo..hi``.

    ``2-5,8`` gives ``[2, 3, 4, 5, 8]``. A range must run upwards, and no
    value may appear twice; the message says which.
    """
    def part_values(part: str) -> list:
        dash = part.find("-", 1)
        if dash > 0:
            a = _whole(part[:dash], what, lo, hi, True)
            b = _whole(part[dash + 1:], what, lo, hi, True)
            if b < a:
                raise argparse.ArgumentTypeError(
                    f"the range {part} is empty; write the low end first ({b}-{a})")
            return list(range(a, b + 1))
        return [_whole(part, what, lo, hi, True)]

    def conv(text: str) -> list:
        out = []
        for part in text.split(","):
            part = part.strip()
            if not part:
                raise argparse.ArgumentTypeError(
                    f"{what} must be comma-separated whole numbers or ranges a-b in {lo}..{hi} "
                    f"(got {text!r})")
            out += part_values(part)
        twice = sorted({v for v in out if out.count(v) > 1})
        if twice:
            raise argparse.ArgumentTypeError(
                f"{what} lists {', '.join(map(str, twice))} more than once (got {text!r})")
        return out
    conv.__name__ = what
    return conv


def name_list(allowed, what: str):
    """An ``argparse`` type: comma-separated names, each one of ``allowed``."""
    allowed = tuple(allowed)

    def conv(text: str) -> list:
        out = [t.strip() for t in text.split(",") if t.strip()]
        bad = [t for t in out if t not in allowed]
        if not out or bad:
            raise argparse.ArgumentTypeError(f"{what} must be comma-separated values from "
                                             f"{', '.join(allowed)} (got {text!r})")
        return out
    conv.__name__ = what
    return conv


def address(what: str, hi: int = MAX_BASE):
    """An ``argparse`` type: an address, decimal or ``0x`` hexadecimal, in ``0..hi``."""
    def conv(text: str) -> int:
        try:
            v = int(text, 0)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{what} must be a whole number (decimal or 0x hex) in 0..{hi} (got {text!r})"
            ) from None
        if not 0 <= v <= hi:
            raise argparse.ArgumentTypeError(f"{what} must be in 0..{hi} (got {v})")
        return v
    conv.__name__ = what
    return conv


def endpoint(what: str, schemes=("tcp", "tls")):
    """An ``argparse`` type: a network address ``[SCHEME://]HOST:PORT``, port in 1..65535.

    Returns ``(text, host, port)``: the text as given (what the client library takes)
    and its host and port (what :func:`cmdline.inputs.check_reachable` tries).
    """
    def conv(text: str) -> tuple:
        scheme, sep, rest = text.partition("://")
        if not sep:
            scheme, rest = schemes[0], text
        host, colon, port = rest.rpartition(":")
        host = host.strip("[]")
        ok = scheme in schemes and colon and host and port.isdigit() and 1 <= int(port) <= 65535
        if not ok:
            raise argparse.ArgumentTypeError(
                f"{what} must be an address {'|'.join(schemes)}://HOST:PORT with a port in "
                f"1..65535, e.g. tcp://127.0.0.1:8786 (got {text!r})")
        return text, host, int(port)
    conv.__name__ = what
    return conv
