"""Pareto fronts of every method: the visible-error shares against rays, hardware frame time
and software wall time.

:func:`plot_fronts` draws, for one scene, a 2 x 3 figure: rows are the share of pixels
off by more than 1% of full scale and the share off by more than 25%; columns are the ray
fraction, the hardware frame time (``hw_frame_ms``, :mod:`gen.report.hw_cycles`) and the
software wall time. Every method (a mode with its options, e.g. ``refine+coh+stag``, and
the naive baseline) gets its own Pareto front (the points no other point *of the same
method* beats in both cost and error) as a step line. Three are drawn in colour: the
paper's ``refine``, the method of the recommended hardware setting and the best method
(the recommendation); the rest in grey. The target's bounds are dotted lines, the
recommended points are circled, the legend sits below the panels. Errors are on a log
axis; zero is drawn at :data:`ZERO_FLOOR`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .pareto import pareto_mask

__all__ = ["plot_fronts", "method_fronts", "ZERO_FLOOR"]

#: Log-axis value at which an error of zero is drawn.
ZERO_FLOOR = 1e-6

_PANELS = (("share_over_1pct", "pixels off by > 1%"), ("share_over_25pct", "pixels off by > 25%"))
_COSTS = (("ray_fraction", "rays (fraction of W*H)", "linear"),
          ("hw_frame_ms", "hardware frame time (ms)", "linear"),
          ("wall_seconds", "software wall time (s, log)", "log"))
#: Colours of the highlighted methods, in drawing order (later on top).
_HIGHLIGHT = (("paper", "tab:blue", "the paper's refine"),
              ("hardware", "tab:orange", "best the hardware builds"),
              ("overall", "tab:green", "best method"))


def _num(v) -> float:
    try:
        return math.nan if v is None else float(v)
    except (TypeError, ValueError):
        return math.nan


def method_fronts(rows: list, cost: str, error: str) -> dict:
    """Per method, the Pareto-front rows sorted by cost.

    Parameters
    ----------
    rows : list of dict
        Points of one scene (``variant`` or ``method``, the cost and error keys).
    cost, error : str
        Row keys, both minimised.

    Returns
    -------
    dict
        ``{method: [row, ...]}``, ``full`` and ``fig1_literal`` left out.
    """
    groups: dict = {}
    for r in rows:
        if r["method"] not in ("full", "fig1_literal"):
            groups.setdefault(r.get("variant") or r["method"], []).append(r)
    out = {}
    for name, rs in groups.items():
        c = np.array([_num(r.get(cost)) for r in rs])
        e = np.array([_num(r.get(error)) for r in rs])
        mask = pareto_mask(c, e)
        out[name] = sorted((r for r, m in zip(rs, mask) if m), key=lambda r: _num(r.get(cost)))
    return out


def _bound(target, key):
    if target is None:
        return None
    return {"share_over_1pct": target.share_over_1pct_max,
            "share_over_25pct": target.share_over_25pct_max}[key]


def _styles(names, recs: dict) -> dict:
    """``{method: (colour, width, zorder, label or None)}``: highlighted ones in colour."""
    out = {n: ("0.75", 0.8, 1, None) for n in names}
    out.setdefault("refine", ("0.75", 0.8, 1, None))
    for z, (kind, colour, what) in enumerate(_HIGHLIGHT):
        e = recs.get(kind)
        name = "refine" if kind == "paper" else (e["method"] if e else None)
        if name in out:
            prev = out[name][3]
            label = f"{name}: {what}" if prev is None else f"{prev}, {what}"
            out[name] = (colour, 2.0, 3 + z, label)
    return out


def _format_log_axis(ax) -> None:
    """Log ticks at 1-2-5 steps, plain numbers, no minor labels (no colliding labels)."""
    import matplotlib.ticker as ticker

    ax.xaxis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0), numticks=8))
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(ticker.NullFormatter())


def plot_fronts(rows: list, scene: str, path: str | Path, *, target=None,
                recs: dict | None = None) -> Path:
    """Write the 2 x 3 Pareto-front figure of one scene.

    Parameters
    ----------
    rows : list of dict
        Points of the report (other scenes are ignored).
    scene : str
    path : str or pathlib.Path
        Output PNG.
    target : gen.report.recommend.QualityTarget or None
        Its bounds are drawn as horizontal lines.
    recs : dict or None
        The scene's recommendations (:func:`gen.report.recommend.recommend`): their
        methods are drawn in colour, their points circled.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        If no row belongs to ``scene``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mine = [r for r in rows if r["scene"] == scene]
    if not mine:
        raise ValueError(f"no rows of scene {scene!r}")
    recs = recs or {}
    names = sorted({r.get("variant") or r["method"] for r in mine} - {"full", "fig1_literal"})
    style = _styles(names, recs)
    circled = {e["key"] for e in recs.values() if isinstance(e, dict) and "key" in e}
    fig, axes = plt.subplots(2, 3, figsize=(16, 9.5))
    for i, (ek, elabel) in enumerate(_PANELS):
        for j, (ck, clabel, scale) in enumerate(_COSTS):
            ax = axes[i, j]
            for name, front in method_fronts(mine, ck, ek).items():
                colour, width, z, label = style[name]
                xs = [_num(r.get(ck)) for r in front]
                ys = [max(_num(r.get(ek)), ZERO_FLOOR) for r in front]
                ax.step(xs, ys, where="post", color=colour, lw=width, zorder=z,
                        ls="--" if name == "naive" else "-", marker="." if label else None,
                        ms=5, label=label if (i, j) == (0, 0) else None)
            for r in mine:
                if r["key"] in circled:
                    ax.plot([_num(r.get(ck))], [max(_num(r.get(ek)), ZERO_FLOOR)], "o",
                            mfc="none", mec="k", ms=11, mew=1.5, zorder=10)
            b = _bound(target, ek)
            if b is not None:
                ax.axhline(max(b, ZERO_FLOOR), color="k", ls=":", lw=1, zorder=2)
            ax.set_yscale("log")
            ax.set_xscale(scale)
            if scale == "log":
                _format_log_axis(ax)
            ax.set_xlabel(clabel)
            ax.set_ylabel(f"{elabel} (share; 0 at {ZERO_FLOOR:g})")
            ax.grid(True, which="major", alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    handles.append(plt.Line2D([], [], color="0.75", lw=0.8))
    labels.append("other methods (grey; dashed: naive)")
    handles.append(plt.Line2D([], [], color="k", ls=":", lw=1))
    labels.append("target bound")
    handles.append(plt.Line2D([], [], ls="none", marker="o", mfc="none", mec="k", ms=11))
    labels.append("recommended settings")
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=10, frameon=False)
    fig.suptitle(f"{scene}: Pareto front of every method", fontsize=13)
    fig.tight_layout(rect=(0, 0.09, 1, 0.97))
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=72)
    plt.close(fig)
    return p
