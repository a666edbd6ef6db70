"""Pareto fronts of every method: visible-error shares and FLIP against rays and wall time.

:func:`plot_fronts` draws, for one scene, a 3 x 2 figure: rows are the share of
pixels off by more than 1% of full scale, the share off by more than 25%, and
mean FLIP; columns are the ray fraction and the software wall time. Every
method (a golden-model mode with its options beyond the paper, e.g.
``refine+coh+stag``, and the naive baseline) gets its own Pareto front (the
points no other point *of the same method* beats in both cost and error) as a
step line; the default target's bounds are drawn as horizontal lines and the
recommended point is circled. Errors are on a log axis; zero is drawn at
:data:`ZERO_FLOOR`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .pareto import pareto_mask

__all__ = ["plot_fronts", "method_fronts", "ZERO_FLOOR"]

#: Log-axis value at which an error of zero is drawn.
ZERO_FLOOR = 1e-6

_PANELS = (("share_over_1pct", "pixels off by > 1%"), ("share_over_25pct", "pixels off by > 25%"),
           ("flip_mean", "mean FLIP"))
_COSTS = (("ray_fraction", "rays (fraction of W*H)"), ("wall_seconds", "software wall time (s)"))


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
        name = r.get("variant") or r["method"]
        if r["method"] in ("full", "fig1_literal"):
            continue
        groups.setdefault(name, []).append(r)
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
            "share_over_25pct": target.share_over_25pct_max,
            "flip_mean": target.flip_max}[key]


def plot_fronts(rows: list, scene: str, path: str | Path, *, target=None,
                recommended: str | None = None) -> Path:
    """Write the 3 x 2 Pareto-front figure of one scene.

    Parameters
    ----------
    rows : list of dict
        Points of the report (other scenes are ignored).
    scene : str
    path : str or pathlib.Path
        Output PNG.
    target : gen.report.recommend.QualityTarget or None
        Its bounds are drawn as horizontal lines.
    recommended : str or None
        Key of the recommended point (circled).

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
    names = sorted({r.get("variant") or r["method"] for r in mine} - {"full", "fig1_literal"})
    cmap = plt.get_cmap("tab20")
    colour = {n: cmap(i % 20) for i, n in enumerate(names)}
    fig, axes = plt.subplots(3, 2, figsize=(13, 13), constrained_layout=True)
    for i, (ek, elabel) in enumerate(_PANELS):
        for j, (ck, clabel) in enumerate(_COSTS):
            ax = axes[i, j]
            for name, front in method_fronts(mine, ck, ek).items():
                xs = [_num(r.get(ck)) for r in front]
                ys = [max(_num(r.get(ek)), ZERO_FLOOR) for r in front]
                style = "--" if name == "naive" else "-"
                ax.step(xs, ys, where="post", ls=style, color=colour[name], lw=1.2,
                        marker=".", ms=4, label=name)
                for r in front:
                    if r["key"] == recommended:
                        ax.plot([_num(r.get(ck))], [max(_num(r.get(ek)), ZERO_FLOOR)], "o",
                                mfc="none", mec="k", ms=12, mew=1.5)
            b = _bound(target, ek)
            if b is not None:
                ax.axhline(max(b, ZERO_FLOOR), color="k", ls=":", lw=1, label="target bound")
            ax.set_yscale("log")
            ax.set_xscale("log" if ck == "wall_seconds" else "linear")
            ax.set_xlabel(clabel)
            ax.set_ylabel(f"{elabel} ({'share' if ek != 'flip_mean' else 'FLIP'}; 0 drawn at "
                          f"{ZERO_FLOOR:g})")
            ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2, loc="upper right")
    fig.suptitle(f"{scene}: Pareto front of every method (circle: recommended)")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=70)
    plt.close(fig)
    return p
