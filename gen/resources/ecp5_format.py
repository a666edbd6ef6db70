"""Text, Markdown and JSON output of :mod:`gen.resources.ecp5_pnr` (the ECP5 place-and-route report)."""

from __future__ import annotations

import json

from .devices import ECP5_PNR_DEVICE as DEVICE
from .ecp5_calibration import MEASURED_FACTOR

__all__ = ["format_table", "format_markdown", "result_json"]



def _config_line(config):
    keys = ("width", "height", "step", "eps", "fill", "rows", "pending", "lanes", "fill_fifo",
            "id_bits")
    parts = []
    for k in keys:
        if k in config:
            v = config[k]
            parts.append(f"{k}={'port' if k == 'eps' and v is None else v}")
    for k in ("stagger", "step_y", "tid_bits"):    # generation options, named only when set
        if config.get(k):
            parts.append(f"{k}={config[k]}")
    return ", ".join(parts)


def _summary_rows(result, calibration=None):
    crit = result.critical
    res = result.resources()
    verdict = "meets" if result.meets_target else "FAILS"
    rows = [
        ("device", f"{DEVICE['name']}, speed grade {DEVICE['speed']}, {DEVICE['package']}, "
                   "out of context"),
        ("configuration", _config_line(result.config)),
        ("post-route Fmax (nextpnr timing analysis)",
         f"{result.fmax_mhz:.2f} MHz: {verdict} the {result.target_mhz:g} MHz target"),
        ("LUT4 (TRELLIS_COMB)", f"{res['LUT4']:,} of {result.utilisation.get('TRELLIS_COMB', {}).get('available', 0):,}"),
        ("FF (TRELLIS_FF)", f"{res['FF']:,}"),
        ("DP16KD", f"{res['DP16KD']}"),
        ("MULT18X18D", f"{res['MULT18X18D']}"),
        ("LUT-RAM write ports (TRELLIS_RAMW)", f"{res['RAMW']}"),
    ]
    if crit is not None:
        rows += [
            ("critical path", f"{crit.delay_ns:.2f} ns: {crit.logic_ns:.2f} ns logic, "
                              f"{crit.routing_ns:.2f} ns routing"),
            ("critical path levels", f"{crit.logic_levels} cells: {crit.lut_levels} LUT4, "
                                     f"{crit.count('mux')} wide mux, {crit.count('carry')} carry, "
                                     f"{crit.count('other')} other"),
            ("critical path from", crit.start),
            ("critical path to", crit.end),
        ]
    if result.seconds:
        s = result.seconds
        rows.append(("run time", f"{s.get('total', 0):.0f} s (generate {s.get('generate', 0):.0f}"
                                 f" s, synth {s.get('synth', 0):.0f} s, place and route "
                                 f"{s.get('pnr', 0):.0f} s)"))
    if calibration is not None:
        c = calibration
        rows += [
            ("Virtex-II estimate (raw)", f"{c.raw_ns:.2f} ns, {c.raw_mhz:.1f} MHz, "
                                         f"{c.raw_lut_levels} LUT levels"),
            ("Virtex-II estimate, calibrated", f"{c.apply(c.raw_ns, MEASURED_FACTOR):.2f} ns, "
                                               f"{1000 / c.apply(c.raw_ns, MEASURED_FACTOR):.1f}"
                                               f" MHz (x{MEASURED_FACTOR}, gen.resources.ecp5_calibration)"),
            ("calibration factor (ECP5 / estimate)", f"{c.factor:.3f}; LUT4 levels "
                                                     f"x{c.depth_ratio:.2f}, routing "
                                                     f"{c.routing_per_level_ns:.2f} ns per level "
                                                     f"(t_net assumed {c.t_net:.2f})"),
        ]
    return rows


def format_table(result, calibration=None):
    """Plain-text table of a result (what the command prints)."""
    rows = _summary_rows(result, calibration)
    w = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{w}}  {v}" for k, v in rows)


def format_markdown(result, calibration=None):
    """Markdown report: the summary table and the critical path's nets."""
    lines = ["# ECP5 place and route of the interpolation unit", "",
             "Post-route figures from nextpnr's timing analysis (not an estimate): "
             "`python -m gen.resources --family ecp5`.", "", "| | |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in _summary_rows(result, calibration)]
    crit = result.critical
    if crit is not None:
        lines += ["", "## Critical path", "", "| step | class | delay (ns) | cell.port / net |",
                  "|---|---|---|---|"]
        for s in crit.steps:
            what = s.net if s.kind == "routing" else f"{s.cell}.{s.from_port}->{s.to_port}"
            lines.append(f"| {s.kind} | {s.logic_class or ''} | {s.delay_ns:.3f} | `{what}` |")
    return "\n".join(lines) + "\n"


def result_json(result, calibration=None):
    """JSON text of a result (with the calibration when given)."""
    data = result.as_dict()
    data["calibration"] = calibration.as_dict() if calibration else None
    return json.dumps(data, indent=2) + "\n"
