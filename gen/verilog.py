"""Emit the interpolation unit as deterministic Verilog, with a JSON of its parameters.

Usage::

    python -m gen.verilog --width W --height H --step S (--eps E | --eps-port) \\
        --fill average|linear [--base B] [--rows R] [--pending P] [--lanes L] \\
        [--fill-fifo D] -o build/interp_unit.v

writes ``build/interp_unit.v`` and ``build/interp_unit.json`` (the parameters,
every derived width and the port list). The same arguments give the same
bytes (source locations are not emitted). Bad parameters exit with status 2
and a message naming the parameter and its allowed range.
"""

import argparse
import json
import os
import re
import sys

__all__ = ["generate", "port_list", "main", "TOP_NAME"]

#: Module name of the emitted top level.
TOP_NAME = "interp_unit"


def _params(params):
    from hdl.params import UnitParams
    if isinstance(params, UnitParams):
        return params
    if isinstance(params, dict):
        return UnitParams(**params)
    raise TypeError(f"params must be a UnitParams or a dict of its fields, not {params!r}")


def port_list(verilog_text, module=TOP_NAME):
    """Ports of ``module`` in emitted Verilog as ``{name: (direction, width)}``."""
    body = verilog_text.split(f"module {module}(", 1)[1].split("endmodule", 1)[0]
    ports = {}
    for d, w, name in re.findall(r"^\s*(input|output)\s+(?:\[(\d+):0\]\s+)?(\w+)\s*;", body, re.M):
        ports[name] = (d, int(w) + 1 if w else 1)
    return ports


def generate(params):
    """Elaborate :class:`~hdl.top.InterpUnit` and convert it to Verilog.

    Parameters
    ----------
    params : UnitParams or dict
        Generation parameters (a dict is passed to ``UnitParams(**params)``).

    Returns
    -------
    tuple
        ``(verilog_text, info)``; ``info`` holds ``top``, ``params``,
        ``derived`` (every derived width and size), ``ports`` and notes on
        the AXI4-Stream padding.
    """
    from amaranth.back import verilog
    from hdl.top import InterpUnit
    p = _params(params)
    unit = InterpUnit(params=p)
    text = verilog.convert(unit, name=TOP_NAME, emit_src=False)
    ports = port_list(text)
    info = {
        "top": TOP_NAME,
        "params": p.as_dict(),
        "derived": p.derived(),
        "ports": {k: {"dir": d, "width": w} for k, (d, w) in sorted(ports.items())},
        "notes": {
            "coordinates": "{y, x}: x in bits [xw-1:0], y in bits [xw+yw-1:xw]; "
                           "m_ray_tdata and s_pix_tuser are zero-padded to whole bytes",
            "reset": "rst is synchronous, active high",
            "s_pix_tready": "always high: returns are never refused",
        },
    }
    return text, info


def _build_parser():
    ap = argparse.ArgumentParser(prog="python -m gen.verilog", description=__doc__.split("\n")[0])
    ap.add_argument("--width", type=int, required=True, help="frame width W, 1..8192")
    ap.add_argument("--height", type=int, required=True, help="frame height H, 1..8192")
    ap.add_argument("--step", type=int, required=True, help="grid step s, 1..64")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--eps", type=int, help="fixed tolerance, 0..256")
    g.add_argument("--eps-port", action="store_true", help="9-bit eps input port instead")
    ap.add_argument("--fill", choices=("average", "linear"), required=True)
    ap.add_argument("--base", type=lambda v: int(v, 0), default=0,
                    help="frame-buffer base address, 0..2**32-1 (default 0)")
    ap.add_argument("--rows", type=int, default=None,
                    help="rows in flight, a power of two 2..64 (default clamp(2048 // 2**XW, 2, 16))")
    ap.add_argument("--pending", type=int, default=None,
                    help="PE-array entries, max(1, s//2)..256 (default max(32, s//2))")
    ap.add_argument("--lanes", type=int, default=2, help="segments compared in parallel, 1..2 (default 2)")
    ap.add_argument("--fill-fifo", type=int, default=4, help="fill-job queue depth, 2..64 (default 4)")
    ap.add_argument("-o", "--output", required=True, help="output Verilog file; the JSON goes beside it")
    return ap


def main(argv=None):
    """Command-line entry point; returns the exit status."""
    ap = _build_parser()
    a = ap.parse_args(argv)
    from hdl.params import UnitParams
    try:
        p = UnitParams(width=a.width, height=a.height, step=a.step,
                       eps=None if a.eps_port else a.eps, fill=a.fill, base=a.base,
                       rows=a.rows, pending=a.pending, lanes=a.lanes, fill_fifo=a.fill_fifo)
    except (ValueError, TypeError) as e:
        ap.error(str(e))
    text, info = generate(p)
    out = a.output
    d = os.path.dirname(out)
    if d:
        os.makedirs(d, exist_ok=True)
    with open(out, "w", newline="\n") as f:
        f.write(text)
    js = os.path.splitext(out)[0] + ".json"
    with open(js, "w", newline="\n") as f:
        json.dump(info, f, indent=2, sort_keys=True)
        f.write("\n")
    print(f"wrote {out} and {js}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
