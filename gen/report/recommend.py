"""The recommended setting per scene: fewest rays that meet a quality target.

:class:`QualityTarget` is the user's target. The default measures **visible**
error: at most 0.1% of the pixels off by more than 1% of full scale (largest
channel error above 2.55) and at most 0.01% off by more than 25% (above
63.75); mean FLIP is reported beside it, not bounded (REPORT.md says why).
:func:`recommend` picks, per scene, among the swept points that meet it

* ``overall`` -- *the recommendation*: the fewest rays among every
  golden-model method, the paper's and those beyond it, with all its
  parameters;
* ``hardware`` -- the best setting the hardware can build today: the fewest
  rays among the settings the generated unit implements (:data:`contract.HW_MODES`
  = ``refine`` with the paper's test, no option beyond the paper; the naive
  baseline is ``refine`` at ``eps = 256`` and counts too).

Ties go to the lower share of pixels off by more than 1%, then 25%, then the
lower mean FLIP, then the point key. :func:`write_recommendation` writes the JSON
that ``python -m gen.verilog --from-report FILE --scene NAME`` reads through
:func:`load_recommendation` (``--scene NAME/hardware`` for the hardware entry).
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass
from pathlib import Path

from contract import FILLS, HW_MODES, MODES, MAX_EPS, MAX_SIDE, MAX_STEP

__all__ = [
    "FORMAT",
    "QualityTarget",
    "RecommendationError",
    "recommend",
    "write_recommendation",
    "load_recommendation",
    "hardware_builds",
    "variant_of",
]

#: Value of the ``format`` field of the recommendation JSON.
FORMAT = "interpix-recommendation/2"
#: Formats :func:`load_recommendation` reads (``/1``: hardware entries only, refine mode).
READ_FORMATS = ("interpix-recommendation/1", FORMAT)
#: Default bounds of :class:`QualityTarget` (fractions of the pixels).
DEFAULT_SHARE_OVER_1PCT = 0.001
DEFAULT_SHARE_OVER_25PCT = 0.0001


class RecommendationError(ValueError):
    """A recommendation file cannot give generator parameters for a scene."""


def _opt_real(name: str, value: object, lo: float, hi: float) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(float(value)):
        raise TypeError(f"{name} must be a real number in [{lo}, {hi}] or None, got {value!r}")
    if not lo <= float(value) <= hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {value!r}")
    return float(value)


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


def _sort_key(row: dict):
    flip = row.get("flip_mean")
    return (int(row["rays"]), float(row.get("share_over_1pct") or 0.0),
            float(row.get("share_over_25pct") or 0.0), math.inf if flip is None else float(flip),
            row["key"])


#: Options beyond the paper a row may carry, with the paper's values.
_OPTIONS = {"step_y": None, "coherence": 0, "stagger": 0, "id_bits": 0, "test": "abs"}


def variant_of(row: dict) -> str:
    """A row's method with its options (``refine``, ``refine+coh+stag``, ...)."""
    return row.get("variant") or row["method"]


def hardware_builds(row: dict) -> bool:
    """Whether the generated unit implements a row's method (refine, paper test, or naive)."""
    if row["method"] == "naive":
        return True
    return (row["method"] in HW_MODES
            and all((row.get(k) or d) == d for k, d in _OPTIONS.items()))


def _hardware_params(row: dict) -> dict:
    """Generator parameters of a refine (or naive) point."""
    eps = 256 if row["method"] == "naive" else int(row["eps"])
    return {"width": int(row["width"]), "height": int(row["height"]), "step": int(row["step"]),
            "eps": eps, "fill": row["fill"], "mode": "refine"}


def recommend(rows: list, target: QualityTarget) -> dict:
    """Pick the recommended settings of every scene in ``rows``.

    Parameters
    ----------
    rows : list of dict
        One per point: ``key``, ``scene``, ``method``, ``fill``, ``step``,
        ``eps``, ``width``, ``height``, ``rays``, ``ray_fraction`` and the
        metrics of :data:`gen.report.metrics.ERROR_KEYS`.
    target : QualityTarget

    Returns
    -------
    dict
        ``{scene: {"hardware": entry or None, "overall": entry or None,
        "candidates": {"hardware": n, "overall": n}}}``, an entry being
        ``{"key", "method", "params", "rays", "ray_fraction", "metrics"}``.
    """
    from .metrics import ERROR_KEYS

    if not isinstance(target, QualityTarget):
        raise TypeError(f"target must be a QualityTarget, got {type(target).__name__}")
    out: dict = {}
    scenes = sorted({r["scene"] for r in rows})
    for scene in scenes:
        mine = [r for r in rows if r["scene"] == scene]
        hw = sorted((r for r in mine if hardware_builds(r) and target.met_by(r)), key=_sort_key)
        allm = sorted((r for r in mine if r["method"] in MODES
                       and target.met_by(r)), key=_sort_key)

        def entry(r):
            if r is None:
                return None
            if hardware_builds(r):
                params = _hardware_params(r)
            else:
                params = {"width": int(r["width"]), "height": int(r["height"]),
                          "step": int(r["step"]), "eps": int(r["eps"]), "fill": r["fill"],
                          "mode": r["method"]}
                params.update({k: r[k] for k, d in _OPTIONS.items() if r.get(k, d) not in (d, None)})
            return {"key": r["key"], "method": variant_of(r), "mode": params["mode"],
                    "hardware_builds": hardware_builds(r), "params": params,
                    "rays": int(r["rays"]), "ray_fraction": float(r["ray_fraction"]),
                    "metrics": {k: r.get(k) for k in ERROR_KEYS}}

        out[scene] = {"hardware": entry(hw[0] if hw else None),
                      "overall": entry(allm[0] if allm else None),
                      "candidates": {"hardware": len(hw), "overall": len(allm)}}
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
                         size: tuple[int, int]) -> Path:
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

    Returns
    -------
    pathlib.Path
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    doc = {"format": FORMAT, "target": target.as_dict(), "target_text": target.describe(),
           "size": [int(size[0]), int(size[1])],
           "hardware_modes": list(HW_MODES),
           "note": "'overall' is the recommendation: the fewest rays among every method, with all "
                   "its parameters (python -m gen.verilog --from-report FILE --scene NAME reads it "
                   "and refuses a method the hardware does not have yet); 'hardware' is the best "
                   "setting the hardware can build today (refine mode, the paper's test; "
                   "--scene NAME/hardware).",
           "scenes": recommendations}
    p.write_text(json.dumps(_json_safe(doc), indent=1, sort_keys=False) + "\n")
    return p


def load_recommendation(path: str | Path, scene: str) -> dict:
    """Generator parameters of a scene's recommendation.

    Parameters
    ----------
    path : str or pathlib.Path
        A JSON written by :func:`write_recommendation` (``python -m
        gen.report`` writes ``build/report/recommendation.json``), or the
        folder holding it.
    scene : str
        A scene of that report: ``NAME`` reads the scene's recommendation
        (``overall``: the fewest rays among every method), ``NAME/hardware``
        the best setting the hardware builds today.

    Returns
    -------
    dict
        ``width``, ``height``, ``step``, ``eps`` (0..256) and ``fill``
        (``'average'`` or ``'linear'``) of a ``refine``-mode setting with the
        paper's test.

    Raises
    ------
    RecommendationError
        (a ``ValueError``) if the file does not exist (or the folder holds
        none), is not JSON, is not a recommendation file, has no such scene
        (the message lists those it has), no setting of the scene met the
        target, the recommended method is one the hardware does not have
        (the message names it and the hardware's), or the parameters are out
        of range.
    """
    scene, _, kind = str(scene).partition("/")
    if kind not in ("", "hardware", "overall"):
        raise RecommendationError(f"--scene must be NAME or NAME/hardware, got {scene}/{kind}")
    kind = kind or "overall"
    p = Path(path)
    if p.is_dir():
        if not (p / "recommendation.json").is_file():
            raise RecommendationError(
                f"{str(p)!r} is a folder with no recommendation.json in it (python -m gen.report "
                f"-o {p} writes one there)")
        p = p / "recommendation.json"
    elif not p.exists():
        raise RecommendationError(f"recommendation file {str(p)!r} does not exist "
                                  f"(make it with: python -m gen.report)")
    elif not p.is_file():
        raise RecommendationError(f"{str(p)!r} is not a regular file: give the recommendation.json "
                                  f"python -m gen.report writes")
    try:
        doc = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RecommendationError(f"recommendation file {str(p)!r} is not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") not in READ_FORMATS:
        got = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise RecommendationError(
            f"{str(p)!r} is not an interpix recommendation file (format {got!r}, expected {FORMAT!r})"
        )
    scenes = doc.get("scenes")
    if not isinstance(scenes, dict):
        raise RecommendationError(f"{str(p)!r} has no 'scenes' object")
    if scene not in scenes:
        raise RecommendationError(
            f"scene {scene!r} is not in {str(p)!r}; it has: {', '.join(sorted(scenes)) or 'none'}"
        )
    if doc.get("format") != FORMAT:
        kind = "hardware"  # the first format's entries were hardware ones only
    entries = scenes[scene] if isinstance(scenes[scene], dict) else {}
    hw = entries.get(kind)
    if hw is None:
        what = "refine-mode setting" if kind == "hardware" else "setting of any method"
        raise RecommendationError(
            f"no {what} of scene {scene!r} met the target "
            f"({doc.get('target_text', 'see the file')}) in {str(p)!r}: nothing to generate; "
            f"relax the target (python -m gen.report --target-share1 ... --target-share25 ...) "
            f"or widen the sweep"
        )
    _refuse_unbuilt(hw, scene, entries.get("hardware"), p)
    params = hw.get("params") if isinstance(hw, dict) else None
    if not isinstance(params, dict):
        raise RecommendationError(f"scene {scene!r} in {str(p)!r} has no 'params' object")
    out = {}
    for name, lo, hi in (("width", 1, MAX_SIDE), ("height", 1, MAX_SIDE), ("step", 1, MAX_STEP),
                         ("eps", 0, MAX_EPS)):
        v = params.get(name)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise RecommendationError(
                f"scene {scene!r} in {str(p)!r}: {name} must be an integer in {lo}..{hi}, got {v!r}"
            )
        out[name] = v
    fill = params.get("fill")
    if fill not in FILLS:
        raise RecommendationError(
            f"scene {scene!r} in {str(p)!r}: fill must be one of {', '.join(map(repr, FILLS))}, "
            f"got {fill!r}"
        )
    out["fill"] = fill
    return out


def _refuse_unbuilt(entry: dict, scene: str, hardware: dict | None, p: Path) -> None:
    """Raise when an entry's method is not one the generated unit implements."""
    params = entry.get("params") if isinstance(entry, dict) else None
    params = params if isinstance(params, dict) else {}
    mode = params.get("mode", "refine")
    extra = {k: params[k] for k, d in _OPTIONS.items() if params.get(k, d) not in (d, None)}
    if mode in HW_MODES and not extra:
        return
    method = entry.get("method") or mode
    opts = "".join(f", {k}={v}" for k, v in extra.items())
    if hardware is None:
        alt = "no setting the hardware builds met the target for this scene"
    else:
        alt = (f"the best setting it builds today is {hardware.get('method', 'refine')} "
               f"s={hardware['params']['step']} eps={hardware['params']['eps']} "
               f"{hardware['params']['fill']} at {100 * hardware['ray_fraction']:.1f}% of the rays "
               f"(--scene {scene}/hardware)")
    raise RecommendationError(
        f"scene {scene!r} in {str(p)!r}: the recommended method is {method} (mode {mode!r}{opts}), "
        f"which the hardware does not have yet: the generated unit implements only "
        f"{', '.join(HW_MODES)} with the paper's test (no step_y, coherence, stagger, id_bits or test); "
        f"{alt}"
    )
