"""REPORT.md parts of issue 14: which methods the hardware has, and the hardware goal.

:func:`in_hardware` is the marker of a setting or a method variant in the report's
tables (``yes`` when the generated unit builds it: :func:`gen.hw_builds.hardware_builds`),
:data:`LEGEND` says what it means. :func:`hardware_goal_section` compares, per scene,
the ``hardware`` recommendation (the best setting the hardware builds under the
target, :func:`gen.report.recommend.recommend`) with the paper's refine with the
fewest rays (the issue's goal: at most half its rays on every scene).
"""

from __future__ import annotations

from gen.hw_builds import describe_hardware, hardware_builds

__all__ = ["in_hardware", "LEGEND", "HALF", "hardware_goal", "hardware_goal_section",
           "entry_setting"]

#: The issue's bound on the hardware recommendation's rays over the paper's refine's.
HALF = 0.5


def in_hardware(row: dict) -> str:
    """``yes`` when the generated unit builds the row's setting, ``no`` otherwise (``-`` for
    full tracing, the reference)."""
    if row.get("method") == "full":
        return "-"
    return "yes" if hardware_builds(row) else "no"


#: What the ``in hw`` marker of the tables means.
LEGEND = ("**in hw** (a column of the tables below): `yes` when the generated hardware unit "
          f"builds the setting: {describe_hardware()} (`contract.HW_MODES`, "
          "`contract.HW_OPTIONS`; `stag` is `stagger = 1`, `idsN` is `id_bits = N`, `syN` is "
          "`step_y = N`, refine2d without `syN` has the cell height min(s, 16); naive is "
          "refine at eps 256); `no` for every other method of `docs/METHODS.md`, which only the "
          "golden model runs (`-`: full tracing, the reference).")


def entry_setting(entry: dict) -> str:
    """A recommendation entry's setting without the scene (``refine+stag/linear/s8/e2``)."""
    return entry["key"].split("/", 1)[1]


def hardware_goal(recs: dict, scenes) -> list:
    """Per scene: ``scene``, ``paper`` and ``hardware`` entries (or None), ``ratio`` (the
    hardware entry's rays over the paper's, or None) and ``half`` (``ratio <= 0.5``, or None
    when there is no ratio)."""
    out = []
    for scene in scenes:
        rec = recs.get(scene)
        if rec is None:
            continue
        paper, hw = rec.get("paper"), rec.get("hardware")
        ratio = None if paper is None or hw is None else hw["rays"] / paper["rays"]
        out.append({"scene": scene, "paper": paper, "hardware": hw, "ratio": ratio,
                    "half": None if ratio is None else ratio <= HALF})
    return out


def _pct(v, d=1):
    return "n/a" if v is None else f"{100 * float(v):.{d}f}%"


def _verdict(g: dict) -> str:
    if g["hardware"] is None:
        return "**missed**: no setting the hardware builds meets the target"
    if g["paper"] is None:
        return "n/a: the paper's refine never meets the target"
    return "**met**" if g["half"] else "**missed**"


def hardware_goal_section(recs: dict, scenes) -> list:
    """The ``## The hardware goal, measured`` section (markdown lines)."""
    L = ["## The hardware goal, measured", "",
         "Issue 14's goal at the default target: on every scene the `hardware` recommendation "
         "(the setting with the fewest rays that the generated unit builds and that meets the "
         "target) needs at most half the rays of the paper's refine with the fewest rays. "
         "Measured, not bent:", "",
         "| scene | paper's refine | hardware recommendation | its options | its rays | ratio "
         "| <= half | > 1% | > 25% | FLIP |", "|---|---|---|---|---|---|---|---|---|---|"]
    for g in hardware_goal(recs, scenes):
        p, h = g["paper"], g["hardware"]
        opts = "none (the paper's unit)" if h is not None and not h.get("unit_kwargs") else (
            "n/a" if h is None else ", ".join(f"{k}={v}" for k, v in h["unit_kwargs"].items()))
        m = h["metrics"] if h is not None else {}
        L.append("| " + " | ".join([
            g["scene"],
            "not met" if p is None else f"{_pct(p['ray_fraction'])} ({entry_setting(p)})",
            "none meets the target" if h is None else entry_setting(h), opts,
            "n/a" if h is None else _pct(h["ray_fraction"]),
            "n/a" if g["ratio"] is None else f"{g['ratio']:.2f}", _verdict(g),
            _pct(m.get("share_over_1pct"), 3), _pct(m.get("share_over_25pct"), 4),
            "n/a" if m.get("flip_mean") is None else f"{float(m['flip_mean']):.4f}",
        ]) + " |")
    return L + [""]
