"""Resource sweep of the interpolation unit over width, step, fill and comparators.

``python -m gen.sweep`` synthesises one configuration per point with
:func:`gen.resources.synthesize` and writes ``sweep.md``, ``sweep.json`` and
PNG plots of LUTs and block RAM against ``W`` and ``s`` to ``--out``
(``build/sweep`` by default).  Every row carries the paper's processing-element
count ``N_PE = X_m / (l_segm + 1)`` beside the measured figures.

Two grids:

- ``axes`` (default): each parameter varied alone around the default
  configuration -- ``W`` in {256, 512, 1024, 2048, 4096} at ``s = 5``, ``s`` in
  {2, 3, 4, 5, 8} at ``W = 1024``, ``lanes`` (parallel comparators) in {1, 2},
  each for both fills;
- ``full``: the whole cross product (200 points; hours of synthesis).

Finished points are kept in ``sweep.json`` and not synthesised again while
the sources are at the same git revision (``--fresh`` starts over), so an
interrupted sweep resumes.  This is outside
CI: it takes tens of minutes.
"""

from __future__ import annotations

import itertools
import json
import os
import sys
import time
from pathlib import Path

from cmdline import replacing
from contract import FILLS as CONTRACT_FILLS

from .devices import FAMILIES, SAARCOR, device_for_family
from .fit import device_share, host_fit
from .resource_report import DEFAULT_CONFIG, paper_n_pe, source_revision
from .yosys import synthesize

__all__ = ["WIDTHS", "STEPS", "FILLS", "LANES", "sweep_points", "point_key", "run_point",
           "run_sweep", "format_sweep_table", "format_sweep_markdown", "plot_sweep", "main"]

#: Widths of the sweep (issue 5).
WIDTHS = (256, 512, 1024, 2048, 4096)
#: Steps of the sweep (issue 5).
STEPS = (2, 3, 4, 5, 8)
#: Fills of the sweep (all of the contract's).
FILLS = CONTRACT_FILLS
#: Parallel comparators (``lanes`` of :class:`hdl.params.UnitParams`).
LANES = (1, 2)


def sweep_points(grid="axes", widths=WIDTHS, steps=STEPS, fills=FILLS, lanes=LANES,
                 base=None):
    """Configurations of a sweep, without duplicates, in a stable order.

    Parameters
    ----------
    grid : {"axes", "full"}
        One parameter at a time around ``base``, or the cross product.
    widths, steps, fills, lanes : sequence
        Values of each axis.
    base : dict, optional
        The configuration the axes vary (default :data:`gen.resources.DEFAULT_CONFIG`
        with two lanes).

    Returns
    -------
    list of dict

    Raises
    ------
    ValueError
        If ``grid`` is neither ``"axes"`` nor ``"full"``, or an axis is empty.
    """
    if grid not in ("axes", "full"):
        raise ValueError(f"grid must be 'axes' or 'full', got {grid!r}")
    for name, axis in (("widths", widths), ("steps", steps), ("fills", fills), ("lanes", lanes)):
        if len(axis) == 0:
            raise ValueError(f"{name} must not be empty")
    base = dict(DEFAULT_CONFIG, lanes=2, **(base or {}))
    points = []
    if grid == "full":
        for w, s, f, n in itertools.product(widths, steps, fills, lanes):
            points.append(dict(base, width=w, step=s, fill=f, lanes=n))
    else:
        for f in fills:
            points += [dict(base, width=w, fill=f) for w in widths]
            points += [dict(base, step=s, fill=f) for s in steps]
            points += [dict(base, lanes=n, fill=f) for n in lanes]
    unique, seen = [], set()
    for p in points:
        key = point_key(p)
        if key not in seen:
            seen.add(key)
            unique.append(p)
    return unique


def point_key(config):
    """A stable string naming one configuration (the cache key of ``sweep.json``)."""
    return json.dumps({k: config[k] for k in sorted(config)}, sort_keys=True)


def run_point(config, family, workdir=None):
    """Generate and synthesise one configuration; return its sweep row.

    Parameters
    ----------
    config : dict
        :class:`hdl.params.UnitParams` fields.
    family : str
        ``"xc2v"`` or ``"xc7"``.
    workdir : str or Path, optional
        Where Yosys writes its files (temporary when omitted).

    Returns
    -------
    dict
        The configuration, the counts, the device shares, the host line (for
        the XC2V6000), the logic depth, the wall times and ``n_pe``.
    """
    from gen import verilog as genv
    device = device_for_family(family)
    t0 = time.monotonic()
    verilog, info = genv.generate(config)
    gen_s = time.monotonic() - t0
    result = synthesize(verilog, family, top=info.get("top"), workdir=workdir)
    c = result.counts
    share = device_share(c, device)
    row = {
        "config": dict(config), "family": family, "device": device.name,
        "luts": c.luts_total, "lut_logic": c.lut, "lutram": c.lutram, "ffs": c.ff,
        "carry": c.carry, "muxf": c.muxf, "brams": c.bram, "mults": c.mult,
        "other": dict(c.other), "share": share.as_dict(),
        "lut_levels": result.depth.lut_levels if result.depth else None,
        "fmax_mhz": round(result.depth.fmax_mhz, 1) if result.depth else None,
        "synth_seconds": round(result.seconds, 1), "generate_seconds": round(gen_s, 1),
        "n_pe": paper_n_pe(config["width"], config["step"]),
        "revision": source_revision(),
    }
    if device.name == SAARCOR.device:
        fit = host_fit(c, device)
        row["fits"] = fit.fits
        row["goal_met"] = fit.goal_met
        row["logic_total"] = fit.logic_total
        row["memory_total"] = fit.memory_total
    return row


def run_sweep(points, families, out, fresh=False, log=print):
    """Run (or resume) a sweep; write ``sweep.json`` after every point.

    Parameters
    ----------
    points : list of dict
        From :func:`sweep_points`.
    families : list of str
        Yosys families.
    out : str or Path
        Output directory.
    fresh : bool
        Ignore finished points in an existing ``sweep.json``.
    log : callable
        Progress messages.

    Returns
    -------
    list of dict
        The rows, in point order, for every family.
    """
    out = Path(out)
    created = next((q for q in reversed([out, *out.parents]) if not q.exists()), None)
    store = out / "sweep.json"
    try:
        return _sweep(points, families, out, store, fresh, log)
    except (KeyboardInterrupt, SystemExit):     # Ctrl-C, SIGTERM: the finished points stay
        _remove_unfinished(out, store, created)
        raise


def _sweep(points, families, out, store, fresh, log):
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    kept = []          # rows of other source revisions: kept in the file, never reused
    revision = source_revision()
    if store.exists() and not fresh:
        for row in stored_rows(store):
            if row.get("revision") == revision:
                done[(point_key(row["config"]), row["family"])] = row
            else:
                kept.append(row)
    rows = []
    total = len(points) * len(families)
    for i, (config, family) in enumerate(itertools.product(points, families), 1):
        key = (point_key(config), family)
        if key in done:
            rows.append(done[key])
            continue
        t0 = time.monotonic()
        try:
            row = run_point(config, family, workdir=out / "work")
        except (RuntimeError, ValueError) as exc:
            row = {"config": dict(config), "family": family, "error": str(exc)[-2000:],
                   "n_pe": paper_n_pe(config["width"], config["step"])}
        rows.append(row)
        done[key] = row
        with replacing(store) as tmp:
            tmp.write_text(json.dumps({"rows": kept + list(done.values())}, indent=1))
        log(f"[{i}/{total}] {family} W={config['width']} s={config['step']} "
            f"fill={config['fill']} lanes={config.get('lanes')}: "
            f"{row.get('luts', 'error')} LUTs, {row.get('brams', '-')} BRAM "
            f"({time.monotonic() - t0:.0f} s)")
    return rows


_COLUMNS = ("family", "W", "s", "fill", "lanes", "N_PE", "LUTs", "LUT %", "FF", "BRAM",
            "BRAM %", "mult", "levels", "Fmax", "fits", "synth s")


def _row_cells(row):
    c = row["config"]
    if "error" in row:
        return [row["family"], c["width"], c["step"], c["fill"], c.get("lanes"),
                f"{row['n_pe']:.1f}", "error"] + [""] * (len(_COLUMNS) - 7)
    fits = row.get("fits")
    return [row["family"], c["width"], c["step"], c["fill"], c.get("lanes"),
            f"{row['n_pe']:.1f}", row["luts"], f"{100 * row['share']['luts']:.2f}", row["ffs"],
            f"{row['brams']:g}", f"{100 * row['share']['brams']:.2f}", row["mults"],
            row["lut_levels"], row["fmax_mhz"], "" if fits is None else ("yes" if fits else "NO"),
            row["synth_seconds"]]


def format_sweep_table(rows):
    """Plain-text table of sweep rows (N_PE beside each row).

    Parameters
    ----------
    rows : list of dict

    Returns
    -------
    str
    """
    table = [list(_COLUMNS)] + [[str(x) for x in _row_cells(r)] for r in rows]
    widths = [max(len(r[i]) for r in table) for i in range(len(_COLUMNS))]
    return "\n".join("  ".join(cell.rjust(w) for cell, w in zip(r, widths)) for r in table)


def format_sweep_markdown(rows, plots=()):
    """Markdown table of sweep rows, with the plots linked.

    Parameters
    ----------
    rows : list of dict
    plots : sequence of str
        File names of the PNG plots beside the Markdown.

    Returns
    -------
    str
    """
    out = ["# interpix resource sweep", "",
           "N_PE = X_m / (l_segm + 1) = W / s is the paper's processing-element count "
           "(Barkalov et al. 2012, section 3); the unit itself keeps `pending` PE entries "
           "(see hdl/params.py).", "",
           "Source revision (last commit of hdl/ and gen/verilog.py): "
           + (", ".join(sorted({str(r.get("revision")) for r in rows})) or "-"), "",
           "| " + " | ".join(_COLUMNS) + " |", "|---" * len(_COLUMNS) + "|"]
    out += ["| " + " | ".join(str(x) for x in _row_cells(r)) + " |" for r in rows]
    out.append("")
    out += [f"![{p}]({p})" for p in plots]
    return "\n".join(out) + "\n"


def plot_sweep(rows, out, family="xc2v"):
    """PNG plots of LUTs and block RAM against ``W`` and against ``s``.

    Parameters
    ----------
    rows : list of dict
    out : str or Path
        Directory for the PNGs.
    family : str
        Which family's rows to plot.

    Returns
    -------
    list of str
        File names written (``luts_vs_width.png``, ``bram_vs_width.png``,
        ``luts_vs_step.png``, ``bram_vs_step.png``).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    device = device_for_family(family)
    base = dict(DEFAULT_CONFIG, lanes=2)
    good = [r for r in rows if r["family"] == family and "error" not in r]
    written = []
    for axis, label, fixed in (("width", "W (pixels)", "step"), ("step", "s (step)", "width")):
        for metric, ylabel, cap in (("luts", f"LUT{device.lut_inputs}s", device.luts),
                                    ("brams", device.bram_name, device.brams)):
            fig, ax = plt.subplots(figsize=(6, 4))
            for fill in FILLS:
                pts = sorted((r["config"][axis], r[metric]) for r in good
                             if r["config"]["fill"] == fill
                             and r["config"][fixed] == base[fixed]
                             and r["config"].get("lanes") == base["lanes"])
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=fill)
            if family == "xc2v":
                head = (SAARCOR.logic_headroom if metric == "luts" else SAARCOR.memory_headroom) * cap
                ax.axhline(head, color="red", linestyle="--", linewidth=1,
                           label=f"SaarCOR headroom ({head:,.0f})")
                goal = 0.03 * cap if metric == "luts" else 4
                ax.axhline(goal, color="green", linestyle=":", linewidth=1,
                           label=f"goal ({goal:,.0f})")
            if axis == "width":
                ax.set_xscale("log", base=2)
            ax.set_xlabel(label)
            ax.set_ylabel(f"{ylabel} ({device.name})")
            ax.set_title(f"{ylabel} vs {axis} ({fixed} = {base[fixed]}, {base['lanes']} lanes)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
            fig.tight_layout()
            name = f"{'luts' if metric == 'luts' else 'bram'}_vs_{axis}.png"
            fig.savefig(Path(out) / name, dpi=100)
            plt.close(fig)
            written.append(name)
    return written


def _remove_unfinished(out, store, created) -> None:
    """Remove the work folder of the point in progress, and the folders this run made
    (``created``: the first of them) while nothing is stored yet."""
    import shutil

    shutil.rmtree(out / "work", ignore_errors=True)
    if created is not None and not store.exists() \
            and not any(files for _, _, files in os.walk(created)):
        shutil.rmtree(created, ignore_errors=True)


def stored_rows(store) -> list:
    """The rows of a ``sweep.json``; a file that is not one is a :class:`cmdline.CommandError`."""
    from cmdline import CommandError, read_json

    hint = "delete it, or run again with --fresh to start the sweep over"
    doc = read_json(store, hint)
    if not isinstance(doc, dict) or not isinstance(doc.get("rows", []), list):
        raise CommandError(f"{store} is not a sweep.json (no list of rows); {hint}")
    return doc.get("rows", [])


def main(argv=None):
    """Run the sweep; return the exit status (2 with one ``error:`` line on bad arguments).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
    """
    from cmdline import guarded

    return guarded(_main)(argv)


def _main(argv=None):
    """The sweep's command line (see :func:`main`).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
    """
    from cmdline import ArgumentParser, check_path, int_in
    from contract import MAX_SIDE, MAX_STEP

    ap = ArgumentParser(prog="python -m gen.sweep", description=__doc__.split("\n")[0])
    ap.add_argument("--grid", choices=("axes", "full"), default="axes",
                    help="one axis at a time around the default (default) or the cross product")
    ap.add_argument("--family", choices=[*FAMILIES, "both"], default="xc2v")
    ap.add_argument("--out", default="build/sweep",
                    help="output directory (default build/sweep); sweep.json is rewritten after "
                         "every point, so an interrupted sweep resumes")
    ap.add_argument("--widths", type=int_in(1, MAX_SIDE, "--widths"), nargs="+", default=list(WIDTHS),
                    help="frame widths, each 1..8192")
    ap.add_argument("--steps", type=int_in(1, MAX_STEP, "--steps"), nargs="+", default=list(STEPS),
                    help="grid steps, each 1..64")
    ap.add_argument("--fills", nargs="+", choices=FILLS, default=list(FILLS))
    ap.add_argument("--lanes", type=int_in(1, 2, "--lanes"), nargs="+", default=list(LANES),
                    help="segments compared in parallel, each 1..2")
    ap.add_argument("--fresh", action="store_true", help="ignore points finished earlier")
    ap.add_argument("--plot-only", action="store_true", help="only redraw from sweep.json")
    ap.add_argument("--revision", default=None,
                    help="tabulate and plot the rows of this source revision (default: the "
                         "current one; 'any' for all rows of sweep.json)")
    a = ap.parse_args(argv)
    families = list(FAMILIES) if a.family == "both" else [a.family]
    out = Path(check_path(a.out, "--out"))
    try:
        points = sweep_points(a.grid, a.widths, a.steps, a.fills, a.lanes)
    except ValueError as exc:
        ap.error(str(exc))
    if a.plot_only:
        store = out / "sweep.json"
        if not store.exists():
            ap.error(f"--plot-only needs {store}")
        rows = stored_rows(store)
    else:
        run_sweep(points, families, out, fresh=a.fresh,
                  log=lambda m: print(m, file=sys.stderr, flush=True))
        rows = stored_rows(out / "sweep.json")
    revision = a.revision or source_revision()
    if revision != "any":
        rows = [r for r in rows if r.get("revision") == revision]
    plots = []
    for f in families:
        plots += [f"{f}/{p}" for p in plot_sweep(rows, _mkdir(out / f), f)]
    with replacing(out / "sweep.md") as tmp:
        tmp.write_text(format_sweep_markdown(rows, plots))
    print(format_sweep_table(rows))
    print(f"written: {out / 'sweep.md'}, {out / 'sweep.json'}, {len(plots)} plots")
    return 0


def _mkdir(path):
    path.mkdir(parents=True, exist_ok=True)
    return path


if __name__ == "__main__":
    sys.exit(main())
