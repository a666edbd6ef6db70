"""The work units of a study, run where the reference frames are (a worker process or a
Dask worker): a line's points with their tolerance searched, a point's perceptual
errors, a shortcut's check against :func:`golden.run`.

Every task takes the scene's reference frame and ID words first (:mod:`gen.report.task_pool`
supplies them) and returns plain dicts.
"""

from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["evaluate_line", "evaluate_points", "perceptual_errors", "check_shortcut",
           "frame_digest"]


def frame_digest(frame: np.ndarray) -> str:
    """A short hash of a frame's pixels."""
    return hashlib.blake2b(np.ascontiguousarray(frame).tobytes(), digest_size=10).hexdigest()


def _row(out, width: int, height: int) -> dict:
    """The row of a point's outcome, without its image errors."""
    from .trace_timing import off_grid_rays

    p, acc = out.point, out.accounting
    return dict(p.as_dict(), key=p.key, width=width, height=height, rays=out.rays,
                ray_fraction=out.ray_fraction, ok_segments=acc["ok_segments"],
                failed_tests=acc["failed_tests"], trace_calls=out.trace_calls,
                model_seconds=out.model_seconds, off_grid_rays=off_grid_rays(out.traced, p.step),
                pairs_share_below_1pct=acc["share_below_1pct"],
                pairs_share_above_25pct=acc["share_above_25pct"],
                frame_hash=frame_digest(out.frame))


def _measured(ref, out, target, srgb: bool) -> dict:
    """The point's row with its errors: the cheap ones, and FLIP and SSIM only when the
    target bounds them (else None, filled in later for the points the report shows)."""
    from .metrics import image_errors

    h, w = ref.shape
    perceptual = target is not None and (target.flip_max is not None or target.ssim_min is not None)
    errors = image_errors(ref, out.frame, perceptual=perceptual, srgb=srgb)
    if errors["flip_mean"] is None and errors["max_channel_error"] == 0:  # the frame is exact
        errors.update(flip_mean=0.0, ssim=1.0)
    return {**_row(out, w, h), **errors}


def evaluate_points(ref, ids, points: list, target, srgb: bool) -> list:
    """Rows of the given points (any order)."""
    from .point_eval import SceneEvaluator

    ev = SceneEvaluator(ref, ids)
    return [_measured(ref, out, target, srgb) for out in ev.evaluate(points)]


def evaluate_line(ref, ids, line, target, srgb: bool) -> list:
    """Rows of a line's points: its tolerance searched for the largest that meets
    ``target`` (:func:`gen.report.eps_search.search_eps`), or its list of tolerances.
    Each row has ``searched`` (bool) and ``line`` (the line's label)."""
    from contract import MAX_EPS

    from .eps_search import search_eps
    from .point_eval import SceneEvaluator

    ev = SceneEvaluator(ref, ids)
    rows: dict = {}

    def at(eps):
        out = next(iter(ev.evaluate([line.point(eps)])))
        rows[eps] = _measured(ref, out, target, srgb)
        return rows[eps]

    if not line.has_eps:
        at(None)
    elif line.eps is None:
        search_eps(lambda e: target.met_by(at(e)), 0, MAX_EPS)
    else:
        for e in line.eps:
            at(e)
    for r in rows.values():
        r["searched"] = line.eps is None and line.has_eps
        r["line"] = line.label
    return [rows[k] for k in sorted(rows, key=lambda e: -1 if e is None else e)]


def perceptual_errors(ref, ids, point, srgb: bool) -> dict:
    """``flip_mean`` and ``ssim`` of a point (its frame made again by the golden model)."""
    from .metrics import image_errors
    from .point_eval import SceneEvaluator

    out = next(iter(SceneEvaluator(ref, ids).evaluate([point])))
    errors = image_errors(ref, out.frame, srgb=srgb)
    return {"flip_mean": errors["flip_mean"], "ssim": errors["ssim"]}


def check_shortcut(ref, ids, point) -> tuple:
    """:meth:`SceneEvaluator.check_against_golden` of a ``fixed`` or ``variable`` point:
    ``(golden.run seconds, its tracer calls)``; raises when they differ."""
    from .point_eval import SceneEvaluator

    ev = SceneEvaluator(ref, ids)
    return ev.check_against_golden(next(iter(ev.evaluate([point]))))
