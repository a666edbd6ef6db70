"""REPORT.md sections: the default target's justification, the per-scene table of fewest
rays per method, and the goal check.

:func:`fewest_rays` gives, per scene and method (a mode with its options beyond the
paper, ``variant`` of a row), the point with the fewest rays that meets the target,
or, when none does, the point closest to it. :func:`goal_check` compares the best
method with the paper's best ``refine`` setting (the goal: at most half the rays on
every scene, and at most 30% of the rays on spheres; on a scene where no method meets the
default target, the same comparison at :data:`RELAXED_FACTOR` times its bounds).
"""

from __future__ import annotations

import dataclasses
import math

from contract import MODES

from .hw_tables import in_hardware

__all__ = ["GOAL_SCENES", "HARD_SCENES", "HARD_FRACTION", "RELAXED_FACTOR", "fewest_rays",
           "relaxed_target", "goal_check", "goal_sections"]

#: Scenes of the goal (the real meshes as in the report's default scenes).
GOAL_SCENES = ("cornell", "spheres", "thin", "gradient", "duck", "soccerball")
#: Scenes where the best method must meet the target with at most HARD_FRACTION of the rays.
HARD_SCENES = ("spheres",)
#: Ray fraction bound of :data:`HARD_SCENES`.
HARD_FRACTION = 0.30
#: Where no method meets the default target on a scene (one-pixel aliasing of a real mesh),
#: the methods are also compared at this many times its share bounds.
RELAXED_FACTOR = 5


def _variant(r: dict) -> str:
    return r.get("variant") or r["method"]


def _distance(r: dict, target) -> float:
    """How far a point is from the target: the largest ratio of a share to its bound."""
    out = 0.0
    for key, bound in (("share_over_1pct", target.share_over_1pct_max),
                       ("share_over_25pct", target.share_over_25pct_max),
                       ("flip_mean", target.flip_max)):
        if bound is None:
            continue
        v = r.get(key)
        v = math.inf if v is None else float(v)
        out = max(out, v / bound if bound > 0 else (0.0 if v == 0 else math.inf))
    return out


def fewest_rays(rows: list, scene: str, target, by_step: bool = False) -> dict:
    """Per method of a scene: ``(met, row)``, the fewest-ray row meeting the target, or
    (``met`` False) the row closest to it (ties: fewer rays).

    ``full`` is left out, and ``fig1_literal`` unless ``by_step``; ``naive`` is in. With
    ``by_step`` the keys are ``(method, fill, step)``, else the method.
    """
    out: dict = {}
    groups: dict = {}
    for r in rows:
        if r["scene"] == scene and r["method"] != "full" and (by_step or r["method"] != "fig1_literal"):
            key = (_variant(r), r["fill"], r["step"]) if by_step else _variant(r)
            groups.setdefault(key, []).append(r)
    for name, rs in groups.items():
        met = [r for r in rs if target.met_by(r)]
        if met:
            out[name] = (True, min(met, key=lambda r: (r["rays"], r["key"])))
        else:
            out[name] = (False, min(rs, key=lambda r: (_distance(r, target), r["rays"], r["key"])))
    return out


def relaxed_target(target, factor: int = RELAXED_FACTOR):
    """``target`` with its two share bounds ``factor`` times larger (the others as they are)."""
    scale = {k: None if v is None else min(1.0, factor * v)
             for k, v in (("share_over_1pct_max", target.share_over_1pct_max),
                          ("share_over_25pct_max", target.share_over_25pct_max))}
    return dataclasses.replace(target, **scale)


def _compare(rows: list, scene: str, target) -> dict:
    """The paper's best refine and the best model method of ``scene`` at ``target``."""
    table = fewest_rays(rows, scene, target)
    paper = table.get("refine")
    paper = paper[1] if paper and paper[0] else None
    model = [r for ok, r in table.values() if ok and r["method"] in MODES]
    best = min(model, key=lambda r: (r["rays"], r["key"])) if model else None
    ratio = None if (paper is None or best is None) else best["rays"] / paper["rays"]
    return {"paper": paper, "best": best, "ratio": ratio,
            "half": None if ratio is None else ratio <= 0.5}


def goal_check(rows: list, target, scenes=GOAL_SCENES) -> list:
    """The goal per scene: dicts with ``scene``, ``paper`` (row or None), ``best`` (row or
    None), ``ratio`` (best rays / paper rays or None), ``half`` (bool or None: None when the
    paper's refine does not meet the target), ``under_bound`` (bool: the best method's ray
    fraction is at most :data:`HARD_FRACTION`) and ``relaxed`` (when no method meets the
    target: the same ``paper``, ``best``, ``ratio``, ``half`` at :func:`relaxed_target`,
    from the points evaluated, whose tolerances were searched for the default target;
    else None)."""
    out = []
    for scene in scenes:
        if not any(r["scene"] == scene for r in rows):
            continue
        g = {"scene": scene, **_compare(rows, scene, target)}
        g["under_bound"] = g["best"] is not None and g["best"]["ray_fraction"] <= HARD_FRACTION
        g["relaxed"] = _compare(rows, scene, relaxed_target(target)) if g["best"] is None else None
        out.append(g)
    return out


def _verdict(g: dict) -> str:
    if g["paper"] is None and g["best"] is not None:
        return "n/a: refine never meets the target"
    return "n/a" if g["half"] is None else ("**met**" if g["half"] else "**missed**")


def _pct(v, d=2):
    return "n/a" if v is None else f"{100 * float(v):.{d}f}%"


def _setting(r: dict) -> str:
    return r["key"].split("/", 1)[1]


def _justification(cfg) -> list:
    t = cfg.target
    return [
        f"## The default quality target: {t.describe()}", "",
        "The target bounds **visible** error, pixel by pixel, in the units of the 8-bit frame: a "
        "pixel is *off by more than 1%* when its largest channel error exceeds 2.55 levels (3 or "
        "more: a step a viewer can see in smooth regions, and a level that 8-bit rounding alone "
        "never produces), and *off by more than 25%* when it exceeds 63.75 (a wrong colour: a "
        "missed edge, line or texture detail).",
        f"* **<= {100 * (t.share_over_1pct_max or 0):g}% off by more than 1%** allows about one "
        "pixel in a thousand to show a small visible error (262 pixels of a 512x512 frame), "
        "scattered along edges, where the eye masks them;",
        f"* **<= {100 * (t.share_over_25pct_max or 0):g}% off by more than 25%** allows one pixel in "
        "ten thousand (26 of 512x512) to be plainly wrong: an isolated speck, not a missing "
        "feature. A missed thin line of 512 pixels is 0.2%, 20 times over the bound.",
        "* **Mean FLIP is reported beside the target, not in it.** It sums tiny errors: an error of "
        "+-1 LSB on every pixel of cornell (no pixel visibly off) gives FLIP 0.0155, and the "
        "paper's linear fill at 26% of the rays, which leaves 82% of the pixels exact and 18% off "
        "by one level, gives 0.006. A FLIP bound of 0.005 (the previous default) therefore sits "
        "below the floor that 8-bit rounding sets and rejects frames with no visible error, while a "
        "FLIP bound loose enough to pass them (0.02) would let a missed feature through, since "
        "a few hundred wrong pixels move the mean very little.",
        "Change it with `--target-share1 PCT`, `--target-share25 PCT`, `--target-flip F` "
        "(`--target-psnr`, `--target-ssim` add bounds).", ""]


def _scene_table(rows, scene, target) -> list:
    table = fewest_rays(rows, scene, target)
    body = []
    for name, (met, r) in sorted(table.items(), key=lambda kv: (not kv[1][0], kv[1][1]["rays"])):
        if met:
            body.append([name, in_hardware(r), f"**{_pct(r['ray_fraction'], 1)}**", _setting(r),
                         _pct(r["share_over_1pct"], 3), _pct(r["share_over_25pct"], 4),
                         f"{float(r['flip_mean']):.4f}" if r.get("flip_mean") is not None else "n/a"])
        else:
            body.append([name, in_hardware(r), "not met",
                         f"closest: {_setting(r)} at {_pct(r['ray_fraction'], 1)}",
                         _pct(r["share_over_1pct"], 3), _pct(r["share_over_25pct"], 4),
                         f"{float(r['flip_mean']):.4f}" if r.get("flip_mean") is not None else "n/a"])
    L = [f"### `{scene}`", "", "| method | in hw | fewest rays meeting the target | setting | > 1% "
         "| > 25% | FLIP |", "|---|---|---|---|---|---|---|"]
    L += ["| " + " | ".join(c) + " |" for c in body]
    return L + [""]


def goal_sections(cfg, rows) -> list:
    """The target's justification, the goal check and the per-scene method tables."""
    t = cfg.target
    L = _justification(cfg)
    L += ["## The goal, measured", "",
          "The goal at the default target: on each scene the best method needs at most half the "
          "rays of the paper's best `refine` setting, and on spheres it meets the target with at "
          f"most {100 * HARD_FRACTION:.0f}% of the rays. Where no method meets the default target "
          f"(one-pixel aliasing of a real mesh), the last column compares them at {RELAXED_FACTOR} "
          "times its bounds, from the points the search evaluated (their tolerances were searched "
          "for the default target, so a method may need fewer rays than shown there). Measured, "
          "not bent:", "",
          "| scene | paper's best refine | best method | its rays | ratio | <= half | "
          f"<= {100 * HARD_FRACTION:.0f}% | at {RELAXED_FACTOR}x the bounds |",
          "|---|---|---|---|---|---|---|---|"]
    for g in goal_check(rows, t, [s.name for s in cfg.scenes]):
        p, b, x = g["paper"], g["best"], g["relaxed"]
        L.append("| " + " | ".join([
            g["scene"],
            "not met" if p is None else f"{_pct(p['ray_fraction'], 1)} ({_setting(p)})",
            "none meets it" if b is None else _setting(b),
            "n/a" if b is None else _pct(b["ray_fraction"], 1),
            "n/a" if g["ratio"] is None else f"{g['ratio']:.2f}",
            _verdict(g),
            ("**met**" if g["under_bound"] else "**missed**") if g["scene"] in HARD_SCENES
            else ("yes" if g["under_bound"] else "no"),
            "-" if x is None else (
                f"paper {_pct(x['paper']['ray_fraction'], 1) if x['paper'] else 'not met'}, "
                f"best {_setting(x['best']) + ' ' + _pct(x['best']['ray_fraction'], 1) if x['best'] else 'none'}"
                f", ratio {'n/a' if x['ratio'] is None else format(x['ratio'], '.2f')}: {_verdict(x)}"),
        ]) + " |")
    L += ["", "## Fewest rays meeting the target, per scene and method", "",
          "For each method (a mode with its options beyond the paper: `coh` coherence across rows, "
          "`stag` staggered grid, `idsN` the ID test on N bits, `syN` the 2D cell height, "
          "`ctr` Mitchell's contrast test; "
          "`docs/METHODS.md`), the swept point with the fewest rays that meets the target, or "
          "`not met` and the point closest to it (largest ratio of a share to its bound). "
          "`in hw`: `yes` when the generated hardware unit builds the method (refine with the "
          "paper's test, `stag` and `idsN` alone or together; refine2d with the paper's test, "
          "with or without `syN` and `idsN`; see the legend at the top).", ""]
    for spec in cfg.scenes:
        L += _scene_table(rows, spec.name, t)
    return L
