"""The generation flags of the unit, defined once for every command line that builds one.

``python -m gen.verilog`` (and ``gen.resources``, which takes its parser), ``python -m
sim.cycle_bench`` and ``python -m tb.bench_frame`` add them with :func:`add_unit_options` and
read them back with :func:`unit_kwargs`, so a new option of :class:`hdl.params.UnitParams` is
one entry here. Importing this module imports no hardware.
"""

from __future__ import annotations

__all__ = ["STEP_Y_HELP", "TID_BITS_HELP", "OPTION_NAMES", "add_unit_options", "unit_kwargs"]

#: Help of ``--step-y``; 16 is ``contract.limits.MAX_STEP_Y``.
STEP_Y_HELP = ("2D adaptive step refine2d (docs/CONTRACT.md, Generation options): cells of step "
               "x N pixels, 0 = off (the paper's row unit), 1..16 (default 0)")

#: Help of ``--tid-bits``; 16 is ``contract.limits.MAX_TID_BITS``.
TID_BITS_HELP = ("request IDs (docs/CONTRACT.md, Generation options): a T-bit m_ray_tid the "
                 "tracer echoes on s_pix_tid, so a return addresses its PE entry (no tag match); "
                 "0..16 with 2**T > pending (default 0: off, no ID port)")

#: The ``UnitParams`` keywords :func:`unit_kwargs` reads besides ``width``/``height``.
OPTION_NAMES = ("step", "eps", "fill", "base", "rows", "pending", "lanes", "fill_fifo",
                "stagger", "id_bits", "step_y", "tid_bits")


def add_unit_options(parser, *, frame_size=True, eps=True, defaults=None):
    """Add the generation flags to ``parser``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    frame_size : bool
        Also add ``--width`` and ``--height`` (a bench that takes sizes of its own leaves them
        out).
    eps : bool
        Add ``--eps N`` / ``--eps-port`` (a bench that drives the port with an ``--eps`` of its
        own leaves them out).
    defaults : dict or None
        Defaults of ``step``, ``eps`` and ``fill`` (``None``: required unless given some
        other way; ``eps`` then means the choice of ``--eps N`` or ``--eps-port``).
    """
    from cmdline import address, int_in
    from contract import FILLS, MAX_EPS, MAX_SIDE, MAX_STEP
    from contract.limits import MAX_ID_BITS, MAX_STEP_Y, MAX_TID_BITS

    defaults = dict(defaults or {})
    unless = {name: f" (default {defaults[name]})" if name in defaults else ""
              for name in ("step", "eps", "fill")}
    if frame_size:
        parser.add_argument("--width", type=int_in(1, MAX_SIDE, "--width"), default=None,
                            help=f"frame width W, 1..{MAX_SIDE}")
        parser.add_argument("--height", type=int_in(1, MAX_SIDE, "--height"), default=None,
                            help=f"frame height H, 1..{MAX_SIDE}")
    parser.add_argument("--step", type=int_in(1, MAX_STEP, "--step"),
                        default=defaults.get("step"),
                        help=f"grid step s, 1..{MAX_STEP}{unless['step']}")
    if eps:
        g = parser.add_mutually_exclusive_group()
        g.add_argument("--eps", type=int_in(0, MAX_EPS, "--eps"), default=defaults.get("eps"),
                       help=f"fixed tolerance, 0..{MAX_EPS}{unless['eps']}")
        g.add_argument("--eps-port", action="store_true", help="9-bit eps input port instead")
    parser.add_argument("--fill", choices=FILLS, default=defaults.get("fill"),
                        help=f"fill of the interpolated pixels{unless['fill']}")
    parser.add_argument("--base", type=address("--base"), default=0,
                        help="frame-buffer base address, 0..2**32-1, decimal or 0x hex "
                             "(default 0)")
    parser.add_argument("--rows", type=int, default=None,
                        help="rows in flight, a power of two 2..64 (default clamp(min(4096 // "
                             "2**XW, 2**YW), 2, 16) rounded down to a power of two: 4 at W=1024)")
    parser.add_argument("--pending", type=int_in(1, 256, "--pending"), default=None,
                        help="PE-array entries, max(1, s//2)..256 (default max(64, s//2); with "
                             "--tid-bits T min(160, 2**T-1), Little's law for latency 256)")
    parser.add_argument("--lanes", type=int_in(1, 2, "--lanes"), default=2,
                        help="segments compared in parallel, 1..2 (default 2)")
    parser.add_argument("--fill-fifo", type=int, default=None,
                        help="fill-job queue depth, 2..64 (default 4; with --tid-bits 8, half "
                             "of it kept for the fill jobs of returned entries)")
    parser.add_argument("--stagger", type=int, choices=(0, 1), default=0,
                        help="staggered grid (docs/CONTRACT.md, Generation options): 1 shifts "
                             "row y's grid by ((s//2+1)*y) mod s; 0 (default) is the paper's grid")
    parser.add_argument("--id-bits", type=int_in(0, MAX_ID_BITS, "--id-bits"), default=0,
                        metavar="N",
                        help=f"geometry-aware test: the N low bits of the tracer's ID word ride "
                             f"on s_pix_tuser above {{y, x}} and a test also fails where they "
                             f"differ, 0..{MAX_ID_BITS} (default 0: no ID logic, no ID bit)")
    parser.add_argument("--step-y", type=int_in(0, MAX_STEP_Y, "--step-y"), default=0,
                        metavar="N", help=STEP_Y_HELP)
    parser.add_argument("--tid-bits", type=int_in(0, MAX_TID_BITS, "--tid-bits"), default=0,
                        metavar="T", help=TID_BITS_HELP)


def unit_kwargs(args) -> dict:
    """The :class:`hdl.params.UnitParams` keywords of parsed flags (``eps`` is ``None`` with
    ``--eps-port``; absent when the parser has no ``--eps``), without ``width`` and ``height``."""
    out = {name: getattr(args, name) for name in OPTION_NAMES if hasattr(args, name)}
    if getattr(args, "eps_port", False):
        out["eps"] = None
    return out
