"""Two settings of a recommendation side by side on one scene, through the golden model.

``make demo`` (``python -m tb.demo``) shows the report's best hardware setting beside
the paper's refine. This module does the part that needs no simulator: the settings
of a recommendation file's entries (:func:`entry_params`), their frames, rays and
errors computed now by the golden model on a freshly traced reference
(:func:`evaluate_entries`; the errors are those of the report,
:func:`gen.report.metrics.image_errors`), and the PNGs and the summary of the
comparison (:func:`write_side_by_side`, :func:`summary_markdown`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .study_points import OPTION_DEFAULTS

__all__ = ["entry_params", "evaluate_entries", "write_side_by_side", "summary_markdown",
           "reference_frame", "IMAGE_FILES"]

#: The PNGs :func:`write_side_by_side` writes for entries ``paper`` and ``hardware``.
IMAGE_FILES = ("reference.png", "paper.png", "hardware.png", "paper_error.png",
               "hardware_error.png", "paper_traced.png", "hardware_traced.png")


def entry_params(entry: dict):
    """The :class:`golden.Params` of a recommendation entry (its ``params``, options included)."""
    import golden

    p = entry["params"]
    options = {k: p[k] for k, d in OPTION_DEFAULTS.items() if p.get(k, d) not in (d, None)}
    return golden.Params(width=p["width"], height=p["height"], step=p["step"], eps=p["eps"],
                         fill=p["fill"], mode=p.get("mode", "refine"), **options)


def reference_frame(scene: str, width: int, height: int, encoding: str = "srgb"):
    """The fully traced frame of a built-in scene and its ID words, ``(frame, ids)``."""
    from tracer import Tracer
    from tracer.scenes import build

    frame, ids = Tracer(build(scene), width, height, encoding=encoding).render_ids()
    return np.asarray(frame, dtype=np.uint32), np.asarray(ids, dtype=np.uint16)


def evaluate_entries(reference: np.ndarray, ids: np.ndarray, entries: dict,
                     srgb: bool = True) -> dict:
    """Run the golden model for each entry on the reference and measure its errors.

    Parameters
    ----------
    reference : numpy.ndarray of uint32, shape (H, W)
    ids : numpy.ndarray of uint16, shape (H, W)
        The reference's ID words (read by entries with ``id_bits``).
    entries : dict
        ``{name: recommendation entry}``.
    srgb : bool
        Whether the frames are sRGB-encoded (FLIP's input, as in the report).

    Returns
    -------
    dict
        ``{name: {"params", "frame", "traced", "rays", "ray_fraction", "metrics"}}``,
        ``metrics`` holding :data:`gen.report.metrics.ERROR_KEYS`.
    """
    import golden

    from .metrics import image_errors

    out = {}
    for name, entry in entries.items():
        params = entry_params(entry)
        res = golden.interpolate(reference, params, ids=ids if params.id_bits else None)
        out[name] = {"params": params, "frame": res.frame, "traced": res.traced,
                     "rays": int(res.accounting.rays),
                     "ray_fraction": float(res.accounting.ray_fraction),
                     "metrics": image_errors(reference, res.frame, srgb=srgb)}
    return out


def write_side_by_side(stage, out: Path, reference: np.ndarray, results: dict) -> list:
    """Write the reference, each result's frame, error map and ray mask as PNGs.

    ``stage`` maps a final path to the path to write (``cmdline.Outputs.stage``); the
    files are ``reference.png`` and ``NAME.png``, ``NAME_error.png``, ``NAME_traced.png``
    per result. Returns the final paths.
    """
    from cmdline import write_png

    from .metrics import error_map_rgb

    written = [out / "reference.png"]
    write_png(stage(written[0]), reference)
    for name, r in results.items():
        for suffix, image in (("", r["frame"]), ("_error", error_map_rgb(reference, r["frame"])),
                              ("_traced", r["traced"])):
            path = out / f"{name}{suffix}.png"
            write_png(stage(path), image)
            written.append(path)
    return written


def _pct(v, d):
    return "n/a" if v is None else f"{100 * float(v):.{d}f}%"


def summary_markdown(scene: str, entries: dict, results: dict, target_text: str,
                     source: str) -> str:
    """The demo's summary: rays and visible error of each entry, now and in the report."""
    W, H = results[next(iter(results))]["frame"].shape[::-1]
    paper = results.get("paper")
    L = [f"# Demo: the best hardware setting beside the paper's refine ({scene} {W}x{H})", "",
         f"Settings from `{source}` (the report's `paper` and `hardware` entries of {scene}); "
         f"frames, rays and errors computed now by the golden model on a freshly traced "
         f"reference. Target: {target_text}.", "",
         "| | setting | unit options | rays | of the paper's | > 1% | > 25% | FLIP | PSNR dB "
         "| max err | report: rays, > 1%, > 25% |", "|" + "---|" * 11]
    for name, r in results.items():
        e, m, rm = entries[name], r["metrics"], entries[name].get("metrics", {})
        opts = ", ".join(f"{k}={v}" for k, v in (e.get("unit_kwargs") or {}).items()) or "none"
        ratio = "n/a" if paper is None else f"{r['rays'] / paper['rays']:.2f}"
        L.append("| " + " | ".join([
            name, e["key"].split("/", 1)[1], opts,
            f"{r['rays']} ({_pct(r['ray_fraction'], 1)})", ratio,
            _pct(m["share_over_1pct"], 3), _pct(m["share_over_25pct"], 4),
            f"{m['flip_mean']:.4f}", f"{m['psnr_db']:.2f}", str(m["max_channel_error"]),
            f"{e.get('rays')}, {_pct(rm.get('share_over_1pct'), 3)}, "
            f"{_pct(rm.get('share_over_25pct'), 4)}",
        ]) + " |")
    if len(entries) > 1 and len({e["key"] for e in entries.values()}) == 1:
        L += ["", f"On {scene} the best setting the hardware builds is the paper's refine itself: "
              "no setting with the hardware's options (`stagger`, `id_bits`; refine2d with "
              "`step_y`) meets the target "
              "with fewer rays."]
    L += ["", "Images: `reference.png`; per setting `NAME.png` (its frame), `NAME_error.png` "
          "(largest channel error, black = exact, bright = 16 levels or more), "
          "`NAME_traced.png` (white = traced).", ""]
    return "\n".join(L)
