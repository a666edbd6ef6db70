"""Emit the interpolation unit as deterministic Verilog, with a JSON of its parameters.

Usage::

    python -m gen.verilog --width W --height H --step S (--eps E | --eps-port) \\
        --fill average|linear [--base B] [--rows R] [--pending P] [--lanes L] \\
        [--fill-fifo D] [--id-bits N] [--step-y N] [--tid-bits T] -o build/interp_unit.v

or, taking width, height, step, eps and fill from the recommendation JSON that
``python -m gen.report`` writes (``gen.report.recommend.load_recommendation``)::

    python -m gen.verilog --from-report build/report/recommendation.json \
        --scene cornell [--width W ...] -o build/interp_unit.v

(a flag given beside ``--from-report`` overrides the file's value, and the
override is reported on stderr; the recommendation's hardware options,
``stagger`` and ``id_bits``, go to ``UnitParams`` too, and a recommendation the
hardware does not build is refused with a message naming what it builds), which
writes ``build/interp_unit.v``, ``build/interp_unit.json`` (the parameters,
every derived width and the port list) and ``build/interp_unit.vlt`` (the
Verilator waivers for Amaranth's unread internal nets). The same arguments give the same
bytes (source locations are not emitted). The Verilog has no attributes but one:
``(* no_rw_check *)`` on the block RAMs the unit marks as never using a word read in the
cycle of a write to its address (:func:`mark_collision_free`; only with ``--tid-bits``). Bad parameters exit with status 2
and a message naming the parameter and its allowed range.
"""

import json
import os
import re
import sys

from gen.unit_options import STEP_Y_HELP as _STEP_Y_HELP, add_unit_options

__all__ = ["generate", "port_list", "lint_waivers", "normalise_rtlil", "mark_collision_free",
           "main", "TOP_NAME"]

#: Module name of the emitted top level.
TOP_NAME = "interp_unit"


def _const_bits(c):
    m = re.fullmatch(r"(\d+)'([01xz]+)", c)
    return m
def _extend(spec, have, want, signed):
    k = want - have
    if k <= 0:
        return spec
    if not signed:
        return "{ %d'%s %s }" % (k, "0" * k, spec)
    m = _const_bits(spec)
    if m:
        bits = m.group(2)
        return "%d'%s" % (want, bits[0] * k + bits)
    if re.fullmatch(r"[\\$][^\s\[\]{}]+", spec):
        msb = f"{spec} [{have - 1}]"
        return "{ " + " ".join([msb] * k) + " " + spec + " }"
    return None
ARITH = {"$add", "$sub", "$mul", "$and", "$or", "$xor", "$xnor"}
LOGIC = {"$logic_not"}
CMP = {"$eq", "$ne", "$lt", "$le", "$gt", "$ge"}
UNARY = {"$not", "$neg", "$shl", "$shr"}
def normalise_rtlil(text):
    """Give every binary/compare cell of an RTLIL text operands as wide as it computes.

    Yosys' Verilog backend prints an ``$add`` with a 2-bit ``B`` and a 14-bit
    ``Y`` as ``a + b``, which Verilator's ``-Wall`` flags (WIDTH). Zero- (or
    sign-) extending the operands in the netlist first changes no value and
    makes every expression width-exact; a ``$logic_not`` of a vector becomes
    ``x == 0`` so it is not printed as a multi-bit ``!x``.
    """
    out = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^(\s*)cell (\$\w+) (\S+)$", line)
        if m and m.group(2) in LOGIC:
            j = i
            while lines[j].strip() != "end":
                j += 1
            block = lines[i:j + 1]
            aw = int(next(re.match(r"^\s*parameter \\A_WIDTH (\d+)$", b).group(1)
                          for b in block if re.match(r"^\s*parameter \\A_WIDTH ", b)))
            if aw > 1:   # !x on a vector -> x == 0
                ind = m.group(1)
                out.append(f"{ind}cell $eq {m.group(3)}")
                out.append(f"{ind}  parameter \\B_SIGNED 0")
                out.append(f"{ind}  parameter \\B_WIDTH {aw}")
                out.append(f"{ind}  connect \\B {aw}'" + "0" * aw)
                out.extend(block[1:])
            else:
                out.extend(block)
            i = j + 1
            continue
        if not m or m.group(2) not in ARITH | CMP | UNARY:
            out.append(line); i += 1; continue
        j = i
        while lines[j].strip() != "end":
            j += 1
        block = lines[i:j + 1]
        kind = m.group(2)
        par = {}
        con = {}
        for b in block:
            pm = re.match(r"^\s*parameter \\(\w+) (\S+)$", b)
            if pm: par[pm.group(1)] = int(pm.group(2))
            cm = re.match(r"^\s*connect \\([ABY]) (.+)$", b)
            if cm: con[cm.group(1)] = cm.group(2)
        aw, yw = par["A_WIDTH"], par["Y_WIDTH"]
        bw = par.get("B_WIDTH")
        sa, sb = par.get("A_SIGNED", 0), par.get("B_SIGNED", 0)
        if kind in ARITH:
            ta, tb = max(aw, yw), max(bw, yw)
        elif kind in CMP:
            ta = tb = max(aw, bw)
        else:
            ta, tb = max(aw, yw), bw
        na = _extend(con["A"], aw, ta, sa)
        nb = _extend(con["B"], bw, tb, sb) if bw is not None else con.get("B")
        if na is None or nb is None:
            out.extend(block); i = j + 1; continue
        for b in block:
            if re.match(r"^\s*parameter \\A_WIDTH ", b):
                b = re.sub(r"\d+$", str(ta), b)
            elif re.match(r"^\s*parameter \\B_WIDTH ", b) and bw is not None:
                b = re.sub(r"\d+$", str(tb), b)
            elif re.match(r"^\s*connect \\A ", b):
                b = re.sub(r"connect \\A .*$", lambda _: "connect \\A " + na, b)
            elif re.match(r"^\s*connect \\B ", b) and bw is not None:
                b = re.sub(r"connect \\B .*$", lambda _: "connect \\B " + nb, b)
            out.append(b)
        i = j + 1
    return "\n".join(out)


def mark_collision_free(rtlil_text, verilog_text):
    """Put ``(* no_rw_check *)`` on the Verilog memories that carry it in the RTLIL.

    ``write_verilog -noattr`` drops every attribute; this one is kept because it is part of
    the design, not a hint: a memory the unit marks so
    (:data:`hdl.block_queue.BLOCK_RAM_NO_RW_CHECK`)
    is never read at the address written in the same cycle, so a synthesis tool need not
    build logic for that case (Yosys otherwise emulates it around a block RAM whose two
    ports do not define it). Memories without it are untouched, so a unit with none (the
    default configuration) keeps its bytes.
    """
    names = []
    marked = False           # the attributes read so far (they precede their object) have it
    for line in rtlil_text.split("\n"):
        words = line.split()
        if words[:1] == ["attribute"]:
            marked = marked or words[1] == "\\no_rw_check"
            continue
        if marked and words[:1] == ["memory"]:
            names.append(words[-1])
        marked = False
    for name in names:
        ident = re.escape(name[1:] if name.startswith("\\") else name)
        pattern = re.compile(r"^(\s*)(reg (?:\[\d+:\d+\] )?\\?" + ident + r"\s+\[)", re.M)
        verilog_text, n = pattern.subn(r"\1(* no_rw_check *) \2", verilog_text)
        if n != 1:
            raise RuntimeError(f"memory {name} marked no_rw_check: found {n} declarations")
    return verilog_text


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


def lint_waivers(verilog_text, module=TOP_NAME):
    """Verilator configuration waiving UNUSEDSIGNAL on Amaranth's internal nets only.

    Amaranth keeps a named copy of every submodule port and Yosys keeps its
    ``$``-temporaries; some are (partly) unread. One ``lint_off`` line per
    such *non-port* net, by exact name; top-level ports are never waived.

    Returns
    -------
    str
        Contents of a ``.vlt`` file.
    """
    body = verilog_text.split(f"module {module}(", 1)[1].split("endmodule", 1)[0]
    ports = set(port_list(verilog_text, module))
    names = []
    for name in re.findall(r"^\s*(?:wire|reg)\s+(?:signed\s+)?(?:\[\d+:0\]\s+)?(\\\S+|\w+)\s*(?:=[^;]*)?;",
                           body, re.M):
        name = name[1:] if name.startswith("\\") else name
        if name not in ports:
            names.append(name)
    lines = ["`verilator_config", "// Amaranth/Yosys internal nets (not ports) that are partly or wholly unread"]
    for n in sorted(set(names)):
        lines.append(f'lint_off -rule UNUSEDSIGNAL -file "*" -match "*: \'{n}\'"')
        lines.append(f'lint_off -rule UNUSEDSIGNAL -file "*" -match "*: \'{n}\'[*"')
    return "\n".join(lines) + "\n"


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
    from amaranth.back import rtlil
    from amaranth._toolchain.yosys import find_yosys
    from hdl.top import InterpUnit
    p = _params(params)
    unit = InterpUnit(params=p)
    il = rtlil.convert(unit, name=TOP_NAME, emit_src=False)
    yosys = find_yosys(lambda ver: ver >= (0, 40))
    # the flow of amaranth.back.verilog, flattened, with operand widths made exact
    il = yosys.run(["-q", "-"], "\n".join([
        f"read_rtlil <<rtlil\n{il}\nrtlil",
        "proc -nomux -norom",
        "flatten",
        "memory_collect",
        "opt_clean -purge",
        "write_rtlil -",
    ]), ignore_warnings=True)
    il = normalise_rtlil(il)
    text = yosys.run(["-q", "-"], "\n".join([
        f"read_rtlil <<rtlil\n{il}\nrtlil",
        "write_verilog -norename -noattr",
    ]), ignore_warnings=True)
    text = mark_collision_free(il, text)
    ports = port_list(text)
    info = {
        **p.derived(),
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


#: Parameters ``--from-report`` takes from the recommendation file.
REPORT_PARAMS = ("width", "height", "step", "eps", "fill")
#: Hardware options ``--from-report`` takes from the file when the recommendation has them
#: (``contract.HW_OPTIONS``; ``gen.hw_builds.unit_kwargs``): ``step_y`` is the cell
#: height of a ``refine2d`` entry (0 or absent: the row unit).
REPORT_OPTIONS = ("stagger", "id_bits", "step_y")

#: Help of ``--step-y`` (every command line that builds a unit says the same).
STEP_Y_HELP = _STEP_Y_HELP

_OUTPUTS_HELP = ("output Verilog file FILE.v; FILE.json (the parameters, every derived width and "
                 "the port list) and FILE.vlt (Verilator waivers for Amaranth's unread internal "
                 "nets: pass it to verilator before the .v) go beside it")


def _build_parser():
    """The unit-configuration flags (:mod:`gen.unit_options`, shared with ``python -m
    gen.resources``, ``sim.cycle_bench`` and ``tb.bench_frame``) and ``-o``."""
    from cmdline import ArgumentParser

    ap = ArgumentParser(prog="python -m gen.verilog", description=__doc__.split("\n")[0])
    add_unit_options(ap)
    ap.add_argument("-o", "--output", required=True, metavar="FILE.v", help=_OUTPUTS_HELP)
    return ap


def _cli_parser():
    """:func:`_build_parser` plus ``--from-report FILE --scene NAME``."""
    ap = _build_parser()
    ap.epilog = ("--width, --height, --step, --eps/--eps-port and --fill are required unless "
                 "--from-report FILE --scene NAME gives them (the setting python -m gen.report "
                 "recommends for that scene; NAME/hardware: the best setting the hardware "
                 "builds, with its options stagger and id_bits; NAME/paper: the paper's refine); "
                 "any of them given as well overrides the file's value (each override is "
                 "reported on stderr). "
                 "Writes FILE.v, FILE.json and FILE.vlt all together or, on an error, none.")
    ap.add_argument("--from-report", metavar="FILE", default=None,
                    help="recommendation.json of python -m gen.report, or the report folder "
                         "holding it (needs --scene); explicit flags override its values")
    ap.add_argument("--scene", default=None, help="scene of --from-report to generate for")
    return ap


def _settings(ap, a):
    """Width, height, step, eps and fill from the flags and ``--from-report``."""
    given = {"width": a.width, "height": a.height, "step": a.step, "fill": a.fill,
             "eps": "port" if a.eps_port else a.eps}
    if (a.from_report is None) != (a.scene is None):
        ap.error("--from-report FILE and --scene NAME go together")
    if a.from_report is not None:
        from gen.recommendation_file import load_recommendation
        try:
            rec = load_recommendation(a.from_report, a.scene)
        except ValueError as e:
            ap.error(str(e))
        for name in REPORT_PARAMS:
            if given[name] is None:
                given[name] = rec[name]
            elif given[name] != rec[name]:
                print(f"--{name} {given[name]} overrides the report's {name} = {rec[name]!r} "
                      f"(scene {a.scene})", file=sys.stderr)
        given["options"] = _report_options(a, rec)
    missing = [n for n in REPORT_PARAMS if given[n] is None]
    if missing:
        ap.error(f"missing {', '.join('--eps or --eps-port' if n == 'eps' else '--' + n for n in missing)}"
                 " (or take them from --from-report FILE --scene NAME)")
    return given


def _report_options(a, rec):
    """The recommendation's hardware options (``stagger``, ``id_bits``, ``step_y`` of a
    ``refine2d`` entry) as ``UnitParams`` keywords, each only when not at its default (0); a
    ``--stagger`` / ``--id-bits`` / ``--step-y`` flag given with a non-default value overrides
    the file's (reported on stderr) and is in the result, so the result is every option of a
    ``--from-report`` run."""
    out = {}
    for name in REPORT_OPTIONS:
        flag = getattr(a, name, None)
        mine = rec.get(name, 0)
        if flag not in (None, 0) and flag != mine:
            print(f"--{name.replace('_', '-')} {flag} overrides the report's {name} = {mine!r} "
                  f"(scene {a.scene})", file=sys.stderr)
            mine = flag
        if mine:
            out[name] = mine
    return out


def _main(argv=None):
    from cmdline import Outputs
    from hdl.params import UnitParams

    ap = _cli_parser()
    a = ap.parse_args(argv)
    given = _settings(ap, a)
    try:
        p = UnitParams(width=given["width"], height=given["height"], step=given["step"],
                       eps=None if given["eps"] == "port" else given["eps"], fill=given["fill"],
                       base=a.base,
                       rows=a.rows, pending=a.pending, lanes=a.lanes, fill_fifo=a.fill_fifo,
                       tid_bits=a.tid_bits,
                       **{"stagger": a.stagger, "id_bits": a.id_bits, "step_y": a.step_y,
                          **given.get("options", {})})
    except (ValueError, TypeError) as e:
        ap.error(str(e))
    with Outputs() as outputs:
        out = outputs.file(a.output, "-o")
        stem = os.path.splitext(out)[0]
        js = outputs.file(stem + ".json", "FILE.json (beside -o)")
        vlt = outputs.file(stem + ".vlt", "FILE.vlt (beside -o)")
        text, info = generate(p)
        with open(outputs.stage(out), "w", newline="\n") as f:
            f.write(text)
        with open(outputs.stage(js), "w", newline="\n") as f:
            json.dump(info, f, indent=2, sort_keys=True)
            f.write("\n")
        with open(outputs.stage(vlt), "w", newline="\n") as f:
            f.write(lint_waivers(text))
        outputs.commit()
    print(f"wrote {out}, {js} and {vlt}", file=sys.stderr)
    return 0


def main(argv=None):
    """Command-line entry point; returns the exit status (2 with one ``error:`` line on bad input)."""
    from cmdline import guarded
    return guarded(_main)(argv)


if __name__ == "__main__":
    sys.exit(main())
