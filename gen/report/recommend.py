"""The recommended setting per scene: the fastest or the fewest rays that meet a quality target.

:class:`QualityTarget` is the user's target. The default measures **visible**
error: at most 0.1% of the pixels off by more than 1% of full scale (largest
channel error above 2.55) and at most 0.01% off by more than 25% (above
63.75); mean FLIP is reported beside it, not bounded (REPORT.md says why).
:func:`recommend` picks, per scene, among the swept points that meet it

* ``overall`` -- *the recommendation*: the fewest rays among every
  golden-model method, the paper's and those beyond it, with all its
  parameters;
* ``hardware`` -- the best setting the hardware can build: the shortest modelled
  hardware frame (``hw_cycles``, :func:`sim.frame_time.frame_cycles` at the report's
  tracer rate: the 2D unit of a ``refine2d`` setting is slower than the row unit at
  equal rays), fewer rays breaking a tie, among the settings the generated unit implements
  (:func:`gen.hw_builds.hardware_builds`: :data:`contract.HW_MODES` with
  the paper's test and the options of :data:`contract.HW_OPTIONS`: ``refine`` with
  ``stagger`` and/or ``id_bits``, ``refine2d`` with ``step_y`` = its cell height and
  ``id_bits``; the naive baseline is ``refine`` at ``eps = 256`` and counts too);
* ``paper`` -- the paper's ``refine`` (no option beyond the paper) with the
  shortest modelled hardware frame, then the fewest rays, the setting the other two are
  measured against.

Rows without ``hw_cycles`` (a study without the hardware phase) are ranked by rays alone.
Ties go to the lower share of pixels off by more than 1%, then 25%, then the
lower mean FLIP, then fewer options beyond the paper (an option that changes
nothing is left out: less hardware; ``refine2d`` counts its cell height ``step_y``
as one even when the point takes the default ``min(step, 16)``, as its unit is
generated with ``step_y``), then the point key. :func:`write_recommendation` writes the JSON
that ``python -m gen.verilog --from-report FILE --scene NAME`` reads through
:func:`load_recommendation` (``--scene NAME/hardware`` for the hardware entry,
``NAME/paper`` for the paper's); it gives the generator the entry's options too
(:func:`gen.hw_builds.unit_kwargs`) and refuses an entry the hardware
does not build.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from contract import HW_MODES, HW_OPTIONS, MODES, check_fraction

from gen.hw_builds import describe_hardware, hardware_builds, hardware_options, unit_kwargs
from gen.recommendation_file import FORMAT

from .study_points import OPTION_DEFAULTS

__all__ = ["QualityTarget", "recommend", "write_recommendation", "variant_of"]

#: Default bounds of :class:`QualityTarget` (fractions of the pixels).
DEFAULT_SHARE_OVER_1PCT = 0.001
DEFAULT_SHARE_OVER_25PCT = 0.0001


def _opt_real(name: str, value: object, lo: float, hi: float) -> float | None:
    """A bound that may be left out: None, or :func:`contract.check_fraction`'s value."""
    return None if value is None else check_fraction(name, value, lo, hi)


@dataclass(frozen=True)
class QualityTarget:
    """A quality target: every bound given must hold.

    Parameters
    ----------
    flip_max : float or None
        Largest mean FLIP, ``[0, 1]`` (default None: reported, not bounded).
    share_over_25pct_max : float or None
        Largest share of pixels whose largest channel error is above 25% of
        full scale, as a fraction ``[0, 1]`` (default 0.0001 = 0.01%).
    psnr_min : float or None
        Smallest PSNR in dB, ``[0, 200]``.
    ssim_min : float or None
        Smallest SSIM, ``[-1, 1]``.
    share_over_1pct_max : float or None
        Largest share of pixels off by more than 1% (largest channel error
        above 2.55), ``[0, 1]`` (default 0.001 = 0.1%).

    Raises
    ------
    ValueError, TypeError
        On a bound out of range, or when no bound is given.
    """

    flip_max: float | None = None
    share_over_25pct_max: float | None = DEFAULT_SHARE_OVER_25PCT
    psnr_min: float | None = None
    ssim_min: float | None = None
    share_over_1pct_max: float | None = DEFAULT_SHARE_OVER_1PCT

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "flip_max", _opt_real("flip_max", self.flip_max, 0.0, 1.0))
        put(self, "share_over_25pct_max",
            _opt_real("share_over_25pct_max", self.share_over_25pct_max, 0.0, 1.0))
        put(self, "psnr_min", _opt_real("psnr_min", self.psnr_min, 0.0, 200.0))
        put(self, "ssim_min", _opt_real("ssim_min", self.ssim_min, -1.0, 1.0))
        put(self, "share_over_1pct_max",
            _opt_real("share_over_1pct_max", self.share_over_1pct_max, 0.0, 1.0))
        if all(v is None for v in self.as_dict().values()):
            raise ValueError("a QualityTarget needs at least one bound (all were None)")

    def as_dict(self) -> dict:
        """The bounds as a JSON-able ``dict`` (``None``: no bound)."""
        return {"flip_max": self.flip_max, "share_over_25pct_max": self.share_over_25pct_max,
                "psnr_min": self.psnr_min, "ssim_min": self.ssim_min,
                "share_over_1pct_max": self.share_over_1pct_max}

    def describe(self) -> str:
        """The target in words."""
        parts = []
        if self.share_over_1pct_max is not None:
            parts.append(f"pixels off by > 1% <= {100 * self.share_over_1pct_max:g}%")
        if self.share_over_25pct_max is not None:
            parts.append(f"pixels off by > 25% <= {100 * self.share_over_25pct_max:g}%")
        if self.flip_max is not None:
            parts.append(f"mean FLIP <= {self.flip_max:g}")
        if self.psnr_min is not None:
            parts.append(f"PSNR >= {self.psnr_min:g} dB")
        if self.ssim_min is not None:
            parts.append(f"SSIM >= {self.ssim_min:g}")
        return " and ".join(parts)

    def met_by(self, metrics: dict) -> bool:
        """Whether a point's metrics meet every bound (a missing metric fails)."""
        def val(key):
            v = metrics.get(key)
            return None if v is None else float(v)

        checks = [
            ("flip_mean", self.flip_max, lambda v, b: v <= b),
            ("share_over_25pct", self.share_over_25pct_max, lambda v, b: v <= b),
            ("share_over_1pct", self.share_over_1pct_max, lambda v, b: v <= b),
            ("psnr_db", self.psnr_min, lambda v, b: v >= b),
            ("ssim", self.ssim_min, lambda v, b: v >= b),
        ]
        for key, bound, good in checks:
            if bound is None:
                continue
            v = val(key)
            if v is None or math.isnan(v) or not good(v, bound):
                return False
        return True


def _option_count(row: dict) -> int:
    """Options beyond the paper a row has; a ``refine2d`` row's cell height always counts."""
    n = sum(1 for k, d in _OPTIONS.items() if row.get(k, d) not in (d, None))
    return n + int(row["method"] == "refine2d" and row.get("step_y") is None)


def _time_key(row: dict):
    """The hardware and paper entries' order: modelled hardware frame cycles, then
    :func:`_sort_key`."""
    return (int(row.get("hw_cycles") or 0), *_sort_key(row))


def _sort_key(row: dict):
    flip = row.get("flip_mean")
    options = _option_count(row)
    return (int(row["rays"]), float(row.get("share_over_1pct") or 0.0),
            float(row.get("share_over_25pct") or 0.0), math.inf if flip is None else float(flip),
            options, row["key"])


#: Options beyond the paper a row may carry, with the paper's values.
_OPTIONS = OPTION_DEFAULTS


def variant_of(row: dict) -> str:
    """A row's method with its options (``refine``, ``refine+coh+stag``, ...)."""
    return row.get("variant") or row["method"]


def _hardware_params(row: dict) -> dict:
    """Generator parameters of a point the hardware builds (refine or naive, or refine2d with
    its cell height ``step_y`` given explicitly, with its options)."""
    eps = 256 if row["method"] == "naive" else int(row["eps"])
    mode = "refine2d" if row["method"] == "refine2d" else "refine"
    return {"width": int(row["width"]), "height": int(row["height"]), "step": int(row["step"]),
            "eps": eps, "fill": row["fill"], "mode": mode, **hardware_options(row)}


def _is_paper_refine(row: dict) -> bool:
    """Whether a row is the paper's refine (no option beyond the paper)."""
    return row["method"] == "refine" and variant_of(row) == "refine"


def _entry(r: dict | None) -> dict | None:
    """The recommendation entry of a row (None for None)."""
    from .metrics import ERROR_KEYS

    if r is None:
        return None
    builds = hardware_builds(r)
    if builds:
        params = _hardware_params(r)
    else:
        params = {"width": int(r["width"]), "height": int(r["height"]),
                  "step": int(r["step"]), "eps": int(r["eps"]), "fill": r["fill"],
                  "mode": r["method"]}
        params.update({k: r[k] for k, d in _OPTIONS.items() if r.get(k, d) not in (d, None)})
    return {"key": r["key"], "method": variant_of(r), "mode": params["mode"],
            "hardware_builds": builds, "params": params,
            "unit_kwargs": unit_kwargs(params) if builds else None,
            "rays": int(r["rays"]), "ray_fraction": float(r["ray_fraction"]),
            **{k: r[k] for k in ("hw_cycles", "hw_frame_ms") if r.get(k) is not None},
            "metrics": {k: r.get(k) for k in ERROR_KEYS}}


def recommend(rows: list, target: QualityTarget) -> dict:
    """Pick the recommended settings of every scene in ``rows``.

    Parameters
    ----------
    rows : list of dict
        One per point: ``key``, ``scene``, ``method``, ``fill``, ``step``,
        ``eps``, ``width``, ``height``, ``rays``, ``ray_fraction``, the options
        beyond the paper (``variant``, ``stagger``, ``id_bits``, ...) and the
        metrics of :data:`gen.report.metrics.ERROR_KEYS`.
    target : QualityTarget

    Returns
    -------
    dict
        ``{scene: {"hardware": entry or None, "overall": entry or None,
        "paper": entry or None, "hardware_vs_paper": rays ratio or None,
        "candidates": {"hardware": n, "overall": n, "paper": n}}}``, an entry
        being ``{"key", "method", "mode", "hardware_builds", "params",
        "unit_kwargs", "rays", "ray_fraction", "metrics"}`` and, when the row has them,
        ``hw_cycles`` and ``hw_frame_ms`` (``params`` holds
        the options not at their defaults; ``unit_kwargs`` those the hardware
        takes, None when it does not build the entry).
    """
    if not isinstance(target, QualityTarget):
        raise TypeError(f"target must be a QualityTarget, got {type(target).__name__}")
    out: dict = {}
    for scene in sorted({r["scene"] for r in rows}):
        met = sorted((r for r in rows if r["scene"] == scene and target.met_by(r)), key=_sort_key)
        hw = sorted((r for r in met if hardware_builds(r)), key=_time_key)
        allm = [r for r in met if r["method"] in MODES]
        paper = sorted((r for r in met if _is_paper_refine(r)), key=_time_key)
        ratio = hw[0]["rays"] / paper[0]["rays"] if hw and paper else None
        out[scene] = {"hardware": _entry(hw[0] if hw else None),
                      "overall": _entry(allm[0] if allm else None),
                      "paper": _entry(paper[0] if paper else None),
                      "hardware_vs_paper": ratio,
                      "candidates": {"hardware": len(hw), "overall": len(allm),
                                     "paper": len(paper)}}
    return out


def _json_safe(value):
    """Replace non-finite floats (PSNR of identical frames) by strings JSON accepts."""
    if isinstance(value, float) and not math.isfinite(value):
        return "inf" if value > 0 else ("-inf" if value < 0 else "nan")
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def write_recommendation(path: str | Path, recommendations: dict, target: QualityTarget,
                         size: tuple[int, int], encoding: str = "srgb") -> Path:
    """Write the recommendation JSON.

    Parameters
    ----------
    path : str or pathlib.Path
        Output file (its folder is created).
    recommendations : dict
        From :func:`recommend`.
    target : QualityTarget
    size : (int, int)
        ``(W, H)`` of the sweep.
    encoding : str
        The tracer's colour encoding of the sweep's reference frames.

    Returns
    -------
    pathlib.Path
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    doc = {"format": FORMAT, "target": target.as_dict(), "target_text": target.describe(),
           "size": [int(size[0]), int(size[1])],
           "encoding": encoding,
           "hardware_modes": list(HW_MODES),
           "hardware_options": {k: list(v) for k, v in HW_OPTIONS.items()},
           "hardware_text": describe_hardware(),
           "note": "'overall' is the recommendation: the fewest rays among every method, with all "
                   "its parameters (python -m gen.verilog --from-report FILE --scene NAME reads it "
                   "and refuses a method the hardware does not build); 'hardware' is the best "
                   "setting the hardware builds: the shortest modelled hardware frame "
                   "(hw_cycles, sim.frame_time at the report's tracer rate), then the fewest "
                   "rays (refine with the paper's test and the options "
                   "stagger and id_bits, or refine2d with the paper's test, step_y and id_bits; "
                   "--scene NAME/hardware; 'unit_kwargs' are its generator options, step_y "
                   "always for refine2d); 'paper' is the paper's refine with the shortest "
                   "modelled hardware frame, then the fewest rays (--scene NAME/paper); 'hardware_vs_paper' is the hardware entry's rays over "
                   "the paper's.",
           "scenes": recommendations}
    p.write_text(json.dumps(_json_safe(doc), indent=1, sort_keys=False) + "\n")
    return p
