"""The resource report of one configuration: assembled, as a terminal table, Markdown and JSON."""

from __future__ import annotations

import json
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from .devices import DEVICES, SAARCOR
from .fit import GOAL_BRAMS, GOAL_LUT_FRACTION, HostFit, device_share, host_fit
from .ecp5_calibration import MEASURED_FACTOR, calibrated_ns

__all__ = ["DEFAULT_CONFIG", "ResourceReport", "build_report", "paper_n_pe", "source_revision", "format_table",
           "format_markdown", "report_json"]

#: The configuration CI checks and the report defaults to (issue 5).
DEFAULT_CONFIG = {"width": 1024, "height": 768, "step": 5, "eps": None, "fill": "linear"}


@dataclass
class ResourceReport:
    """Everything the report prints and writes for one configuration."""

    config: dict
    info: dict
    results: list
    host: HostFit | None
    breakdown: dict = field(default_factory=dict)
    generate_seconds: float = 0.0
    revision: str = ""

    def as_dict(self):
        """Return the report as a JSON-serialisable dict."""
        fams = {}
        for r in self.results:
            d = r.as_dict()
            d["share"] = device_share(r.counts, r.device).as_dict()
            d["device_table"] = r.device.as_dict()
            fams[r.family] = d
        return {"config": self.config, "revision": self.revision,
                "info": _jsonable(self.info), "families": fams,
                "saarcor": self.host.as_dict() if self.host else None,
                "breakdown": self.breakdown, "generate_seconds": round(self.generate_seconds, 2),
                "paper_n_pe": paper_n_pe(self.config.get("width"), self.config.get("step"))}


def _jsonable(obj):
    try:
        json.dumps(obj)
        return obj
    except TypeError:
        if isinstance(obj, dict):
            return {str(k): _jsonable(v) for k, v in obj.items()}
        if isinstance(obj, (list, tuple)):
            return [_jsonable(v) for v in obj]
        return repr(obj)


def paper_n_pe(width, step):
    """The paper's processing-element count ``N_PE = X_m / (l_segm + 1)``, ``l_segm = s - 1``.

    Parameters
    ----------
    width : int
        Screen width ``X_m``.
    step : int
        Step ``s``.

    Returns
    -------
    float or None
        ``width / step`` (None when either is missing).
    """
    if width is None or step is None:
        return None
    return width / ((step - 1) + 1)


def source_revision():
    """The last commit of the unit's sources (hdl/, gen/verilog.py); ``+dirty`` when they differ.

    Returns
    -------
    str
        ``"unknown"`` outside a git checkout.
    """
    root = Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(["git", "log", "-1", "--format=%h", "--abbrev=12", "--", "hdl",
                               "gen/verilog.py"], cwd=root,
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                "hdl/*.py", "gen/verilog.py"], cwd=root,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def build_report(config, info, results, breakdown=None, generate_seconds=0.0, host=SAARCOR):
    """Assemble a :class:`ResourceReport` from synthesis results.

    Parameters
    ----------
    config : dict
        The configuration (width, height, step, eps, fill, ...).
    info : dict
        What the generator reported about the unit.
    results : list of SynthResult
    breakdown : dict, optional
        Family to :func:`hierarchy_breakdown` rows.
    generate_seconds : float
        Time spent generating the Verilog.
    host : HostUsage

    Returns
    -------
    ResourceReport
    """
    fit = None
    for r in results:
        if r.device.name == host.device:
            fit = host_fit(r.counts, r.device, host)
    return ResourceReport(config=dict(config), info=dict(info or {}), results=list(results),
                          host=fit, breakdown=breakdown or {}, generate_seconds=generate_seconds,
                          revision=source_revision())


def _pct(x):
    return f"{100.0 * x:.2f}%"


def _num(x):
    return f"{x:g}" if isinstance(x, float) else str(x)


def _rows(report):
    """Table rows: (resource, then per family count and share)."""
    rows = []
    for r in report.results:
        c, d = r.counts, r.device
        s = device_share(c, d)
        rows.append((r.family, d.name, [
            ("LUTs (logic)", _num(c.lut), ""),
            ("LUTs (RAM/SRL)", _num(c.lutram), ""),
            (f"LUT{d.lut_inputs} total", _num(c.luts_total), f"{_pct(s.luts)} of {d.luts:,}"),
            ("flip-flops", _num(c.ff), f"{_pct(s.ffs)} of {d.ffs:,}"),
            ("carry cells", _num(c.carry), ""),
            ("MUXF cells", _num(c.muxf), ""),
            (d.bram_name, _num(c.bram), f"{_pct(s.brams)} of {d.brams:,}"),
            (d.mult_name, _num(c.mult), f"{_pct(s.mults)} of {d.mults:,}"),
            ("slices (at least)", _num(s.slices_bound),
             f"{_pct(s.slices)} of {d.slices:,} (set by {s.slices_limit})"),
            ("other cells", _num(sum(c.other.values())),
             ", ".join(f"{k}={v}" for k, v in c.other.items())),
        ]))
    return rows


def _config_line(config):
    eps = "port" if config.get("eps") is None else config.get("eps")
    extra = "".join(f" {k}={v}" for k, v in config.items()
                    if k not in ("width", "height", "step", "eps", "fill") and v is not None)
    return (f"W={config.get('width')} H={config.get('height')} s={config.get('step')} "
            f"eps={eps} fill={config.get('fill')}{extra}")


def _host_lines(report):
    f = report.host
    if f is None:
        return []
    h = f.host
    share_l = f.logic_total - h.logic
    share_m = f.memory_total - h.memory
    r = next(r for r in report.results if r.device.name == h.device)
    return [
        f"{h.name} on {h.device}: LUTs {_pct(h.logic)} + {_pct(share_l)} = {_pct(f.logic_total)}"
        f" (margin {_pct(f.logic_margin)}), block RAM {_pct(h.memory)} + {_pct(share_m)} = "
        f"{_pct(f.memory_total)} (margin {_pct(f.memory_margin)}): "
        f"{'FITS' if f.fits else 'DOES NOT FIT'}",
        f"headroom used: {share_l / h.logic_headroom * 100:.1f}% of the {_pct(h.logic_headroom)} "
        f"LUTs left, {share_m / h.memory_headroom * 100:.1f}% of the {_pct(h.memory_headroom)} "
        f"block RAM left",
        f"goal (<= {_pct(GOAL_LUT_FRACTION)} LUTs, <= {GOAL_BRAMS} RAMB16): "
        f"{'met' if f.goal_met else 'NOT met'} ({_pct(share_l)}, {_num(r.counts.bram)} RAMB16)",
        f"also: flip-flops {_pct(r.counts.ff / r.device.ffs)} of {r.device.ffs:,}, "
        f"{r.device.mult_name} {_num(r.counts.mult)} of {r.device.mults} "
        f"({_pct(r.counts.mult / r.device.mults)}); the paper gives no SaarCOR figure for either",
    ]


def _depth_lines(report):
    lines = []
    for r in report.results:
        d = r.depth
        if d is None:
            continue
        m = d.model
        lines.append(
            f"{r.family}: {d.lut_levels} LUT levels max; slowest path {d.critical_ns:.2f} ns "
            f"({d.critical_lut_levels} LUT levels, {len(d.critical_cells)} cells, "
            f"{d.critical_from} -> {d.critical_to}) => Fmax ~ {d.fmax_mhz:.0f} MHz "
            f"[{m.name}: {m.t_level:.2f} ns per LUT level = {m.t_lut} LUT + {m.t_net} net, "
            f"FF {m.t_cko} + {m.t_setup}]")
        if r.family == "xc2v":
            target = SAARCOR.clock_mhz
            lines.append(f"  SaarCOR clock {target:g} MHz: "
                         f"{'reached' if d.fmax_mhz >= target else 'NOT reached'} by the estimate")
            cal = calibrated_ns(d.critical_ns)
            lines.append(f"  calibrated against ECP5 place and route (x{MEASURED_FACTOR}, measured "
                         f"on the default configuration; see gen/resources/ecp5_calibration.py): "
                         f"{cal:.2f} ns => Fmax ~ {1000 / cal:.0f} MHz, "
                         f"{'reached' if 1000 / cal >= target else 'NOT reached'}")
    return lines


def format_table(report):
    """Plain-text table of a report, for the terminal.

    Parameters
    ----------
    report : ResourceReport

    Returns
    -------
    str
    """
    out = [f"interpix resource report: {_config_line(report.config)}"]
    for family, name, rows in _rows(report):
        r = next(x for x in report.results if x.family == family)
        out.append(f"-- {name} (synth_xilinx -family {family}, {r.seconds:.1f} s) --")
        for label, count, share in rows:
            out.append(f"  {label:<16} {count:>10}  {share}")
    out.extend(_host_lines(report))
    out.extend(_depth_lines(report))
    return "\n".join(out)


def format_markdown(report):
    """Markdown rendering of a report (tables, host line, depth, breakdown, sources).

    Parameters
    ----------
    report : ResourceReport

    Returns
    -------
    str
    """
    out = ["# interpix resource report", "", f"Configuration: `{_config_line(report.config)}`",
           f"(sources at {report.revision or 'unknown'}; Yosys synth_xilinx -flatten -noiopad "
           f"-noclkbuf, core level)", ""]
    fams = _rows(report)
    if fams:
        header = "| resource | " + " | ".join(f"{name} count | {name} share" for _, name, _ in fams) + " |"
        out += [header, "|---" * (1 + 2 * len(fams)) + "|"]
        # rows are aligned by position; the block-RAM and multiplier labels differ per device
        for i in range(len(fams[0][2])):
            label = " / ".join(dict.fromkeys(f[2][i][0] for f in fams))
            cells = " | ".join(f"{f[2][i][1]} | {f[2][i][2]}" for f in fams)
            out.append(f"| {label} | {cells} |")
        out.append("")
        out.append("Synthesis wall time: " + ", ".join(
            f"{r.family} {r.seconds:.1f} s" for r in report.results)
            + f"; Verilog generation {report.generate_seconds:.1f} s.")
        out.append("")
    host = _host_lines(report)
    if host:
        out += ["## SaarCOR headroom (XC2V6000)", ""] + [f"- {line}" for line in host] + [""]
    depth = _depth_lines(report)
    if depth:
        out += ["## Logic depth and Fmax estimate", ""] + [f"- {line}" for line in depth]
        for r in report.results:
            if r.depth:
                out.append(f"- {r.family} delay model: {r.depth.model.source}")
                out.append(f"- {r.family} slowest path cells: {' > '.join(r.depth.critical_cells)}")
        out.append("")
    n_pe = paper_n_pe(report.config.get("width"), report.config.get("step"))
    if n_pe is not None:
        out += [f"Paper: N_PE = X_m / (l_segm + 1) = {report.config.get('width')} / "
                f"{report.config.get('step')} = {n_pe:.1f}", ""]
    for family, rows in report.breakdown.items():
        out += [f"## Where the cells are ({family}, hierarchical synthesis)", "",
                "| module | instances | LUTs own | LUTs total | FF total | BRAM total | mult total |",
                "|---|---|---|---|---|---|---|"]
        for row in rows:
            t, o = row["total"], row["own"]
            out.append(f"| {'&nbsp;&nbsp;' * row['depth']}{row['path']} | {row['instances']} | "
                       f"{o['luts_total']} | "
                       f"{t['luts_total']} | {t['ff']} | {_num(t['bram'])} | {t['mult']} |")
        out.append("")
    out += ["## Device figures and sources", "",
            "| device | LUT | FF | block RAM | multipliers | slices | source |",
            "|---|---|---|---|---|---|---|"]
    for d in DEVICES.values():
        out.append(f"| {d.name} | {d.luts:,} LUT{d.lut_inputs} | {d.ffs:,} | {d.brams:,} "
                   f"{d.bram_name} | {d.mults:,} {d.mult_name} | {d.slices:,} | "
                   f"{d.sources['luts']}; slice contents: {d.sources['per_slice']} |")
    out += ["", f"Host: {SAARCOR.name}, {_pct(SAARCOR.logic)} of logic and {_pct(SAARCOR.memory)} "
            f"of memory, {SAARCOR.clock_mhz:g} MHz. Source: {SAARCOR.source}.", ""]
    return "\n".join(out)


def report_json(report):
    """JSON text of a report.

    Parameters
    ----------
    report : ResourceReport

    Returns
    -------
    str
    """
    return json.dumps(report.as_dict(), indent=2, sort_keys=False)
