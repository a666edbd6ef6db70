"""The recommended setting per scene: fewest rays that meet a quality target.

:class:`QualityTarget` is the user's target. The default measures **visible**
error: at most 0.1% of the pixels off by more than 1% of full scale (largest
channel error above 2.55) and at most 0.01% off by more than 25% (above
63.75); mean FLIP is reported beside it, not bounded (REPORT.md says why).
:func:`recommend` picks, per scene, among the swept points that meet it

* ``overall`` -- *the recommendation*: the fewest rays among every
  golden-model method, the paper's and those beyond it, with all its
  parameters;
* ``hardware`` -- the best setting the hardware can build: the fewest rays
  among the settings the generated unit implements
  (:func:`gen.report.hw_builds.hardware_builds`: :data:`contract.HW_MODES` with
  the paper's test and the options of :data:`contract.HW_OPTIONS`: ``refine`` with
  ``stagger`` and/or ``id_bits``, ``refine2d`` with ``step_y`` = its cell height and
  ``id_bits``; the naive baseline is ``refine`` at ``eps = 256`` and counts too);
* ``paper`` -- the paper's ``refine`` (no option beyond the paper) with the
  fewest rays, the setting the other two are measured against.

Ties go to the lower share of pixels off by more than 1%, then 25%, then the
lower mean FLIP, then fewer options beyond the paper (an option that changes
nothing is left out: less hardware; ``refine2d`` counts its cell height ``step_y``
as one even when the point takes the default ``min(step, 16)``, as its unit is
generated with ``step_y``), then the point key. :func:`write_recommendation` writes the JSON
that ``python -m gen.verilog --from-report FILE --scene NAME`` reads through
:func:`load_recommendation` (``--scene NAME/hardware`` for the hardware entry,
``NAME/paper`` for the paper's); it gives the generator the entry's options too
(:func:`gen.report.hw_builds.unit_kwargs`) and refuses an entry the hardware
does not build.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass
from pathlib import Path

from contract import FILLS, HW_MODES, HW_OPTIONS, MODES, MAX_EPS, MAX_SIDE, MAX_STEP

from .study_points import OPTION_DEFAULTS
from .hw_builds import (HardwareOptionError, describe_hardware, hardware_builds,
                        hardware_options, unit_kwargs)

__all__ = [
    "FORMAT",
    "QualityTarget",
    "RecommendationError",
    "recommend",
    "write_recommendation",
    "load_recommendation",
    "load_entry",
    "hardware_builds",
    "unit_kwargs",
    "variant_of",
    "KINDS",
]

#: Value of the ``format`` field of the recommendation JSON. Its fields are unchanged since
#: the hardware builds ``refine2d``: a ``hardware`` entry may now have ``mode`` ``refine2d``
#: with ``params["step_y"]`` (its cell height) and ``unit_kwargs["step_y"]``; a ``/3`` file
#: written before that has ``refine`` hardware entries only and reads as it did.
FORMAT = "interpix-recommendation/3"
#: Formats :func:`load_recommendation` reads (``/1``: hardware entries only, refine mode;
#: ``/2``: hardware entries without options, no ``paper`` entry: the hardware entry, the
#: paper's unit then, is read for ``NAME/paper`` too).
READ_FORMATS = ("interpix-recommendation/1", "interpix-recommendation/2", FORMAT)
#: The entries of a scene, as ``--scene NAME/KIND`` names them (``NAME`` alone: ``overall``).
KINDS = ("overall", "hardware", "paper")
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


def _option_count(row: dict) -> int:
    """Options beyond the paper a row has; a ``refine2d`` row's cell height always counts."""
    n = sum(1 for k, d in _OPTIONS.items() if row.get(k, d) not in (d, None))
    return n + int(row["method"] == "refine2d" and row.get("step_y") is None)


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
        "unit_kwargs", "rays", "ray_fraction", "metrics"}`` (``params`` holds
        the options not at their defaults; ``unit_kwargs`` those the hardware
        takes, None when it does not build the entry).
    """
    if not isinstance(target, QualityTarget):
        raise TypeError(f"target must be a QualityTarget, got {type(target).__name__}")
    out: dict = {}
    for scene in sorted({r["scene"] for r in rows}):
        met = sorted((r for r in rows if r["scene"] == scene and target.met_by(r)), key=_sort_key)
        hw = [r for r in met if hardware_builds(r)]
        allm = [r for r in met if r["method"] in MODES]
        paper = [r for r in met if _is_paper_refine(r)]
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
                   "setting the hardware builds (refine with the paper's test and the options "
                   "stagger and id_bits, or refine2d with the paper's test, step_y and id_bits; "
                   "--scene NAME/hardware; 'unit_kwargs' are its generator options, step_y "
                   "always for refine2d); 'paper' is the paper's refine with the fewest rays "
                   "(--scene NAME/paper); 'hardware_vs_paper' is the hardware entry's rays over "
                   "the paper's.",
           "scenes": recommendations}
    p.write_text(json.dumps(_json_safe(doc), indent=1, sort_keys=False) + "\n")
    return p


def _read_doc(path: str | Path) -> tuple[dict, Path]:
    """The JSON of a recommendation file (or of the one in a folder), checked for its format."""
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
    if not isinstance(doc.get("scenes"), dict):
        raise RecommendationError(f"{str(p)!r} has no 'scenes' object")
    return doc, p


def load_entry(path: str | Path, scene: str) -> tuple[dict, dict, Path]:
    """One entry of a recommendation file, as written: ``(entry, file's doc, file's path)``.

    ``scene`` is ``NAME`` (the ``overall`` entry), ``NAME/hardware`` or ``NAME/paper``.
    Raises :class:`RecommendationError` as :func:`load_recommendation` does, except that
    it does not check whether the hardware builds the entry.
    """
    name, _, kind = str(scene).partition("/")
    if kind not in ("",) + KINDS:
        raise RecommendationError(
            f"--scene must be NAME, NAME/hardware or NAME/paper, got {name}/{kind}")
    kind = kind or "overall"
    doc, p = _read_doc(path)
    scenes = doc["scenes"]
    if name not in scenes:
        raise RecommendationError(
            f"scene {name!r} is not in {str(p)!r}; it has: {', '.join(sorted(scenes)) or 'none'}"
        )
    if doc.get("format") == READ_FORMATS[0]:
        kind = "hardware"  # the first format's entries were hardware ones only
    entries = scenes[name] if isinstance(scenes[name], dict) else {}
    if kind == "paper" and doc.get("format") != FORMAT:
        # before /3 the hardware built the paper's unit only: its entry was the paper's refine
        kind = "hardware"
    entry = entries.get(kind)
    if entry is None:
        what = {"hardware": "setting the hardware builds", "paper": "setting of the paper's refine",
                "overall": "setting of any method"}[kind]
        raise RecommendationError(
            f"no {what} of scene {name!r} met the target "
            f"({doc.get('target_text', 'see the file')}) in {str(p)!r}: nothing to generate; "
            f"relax the target (python -m gen.report --target-share1 ... --target-share25 ...) "
            f"or widen the sweep"
        )
    if not isinstance(entry, dict) or not isinstance(entry.get("params"), dict):
        raise RecommendationError(f"scene {name!r} in {str(p)!r} has no 'params' object")
    return entry, doc, p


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
        the best setting the hardware builds, ``NAME/paper`` the paper's
        refine with the fewest rays.

    Returns
    -------
    dict
        ``width``, ``height``, ``step``, ``eps`` (0..256) and ``fill``
        (``'average'`` or ``'linear'``) of a setting the hardware builds, plus
        its hardware options (:func:`unit_kwargs`: for ``refine`` ``stagger`` and
        ``id_bits``, each only when not at its default; for ``refine2d``
        ``step_y``, its cell height, and ``id_bits`` when set), so that the dict
        is a set of ``hdl.params.UnitParams`` keyword arguments.

    Raises
    ------
    RecommendationError
        (a ``ValueError``) if the file does not exist (or the folder holds
        none), is not JSON, is not a recommendation file, has no such scene
        (the message lists those it has), no setting of the scene met the
        target, the recommended method is one the hardware does not build
        (the message names it and what the hardware builds), or the
        parameters are out of range.
    """
    entry, doc, p = load_entry(path, scene)
    name = str(scene).partition("/")[0]
    entries = doc["scenes"][name]
    options = _refuse_unbuilt(entry, name, entries.get("hardware"), p)
    params = entry["params"]
    out = {}
    for key, lo, hi in (("width", 1, MAX_SIDE), ("height", 1, MAX_SIDE), ("step", 1, MAX_STEP),
                        ("eps", 0, MAX_EPS)):
        v = params.get(key)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise RecommendationError(
                f"scene {name!r} in {str(p)!r}: {key} must be an integer in {lo}..{hi}, got {v!r}"
            )
        out[key] = v
    fill = params.get("fill")
    if fill not in FILLS:
        raise RecommendationError(
            f"scene {name!r} in {str(p)!r}: fill must be one of {', '.join(map(repr, FILLS))}, "
            f"got {fill!r}"
        )
    out["fill"] = fill
    out.update(options)
    return out


def _refuse_unbuilt(entry: dict, scene: str, hardware: dict | None, p: Path) -> dict:
    """The entry's hardware options; raise when the generated unit does not build it."""
    params = entry["params"]
    try:
        return unit_kwargs(params)
    except HardwareOptionError as exc:
        reason = str(exc)
    mode = params.get("mode", "refine")
    extra = {k: params[k] for k, d in _OPTIONS.items() if params.get(k, d) not in (d, None)}
    method = entry.get("method") or mode
    opts = "".join(f", {k}={v}" for k, v in extra.items())
    if hardware is None:
        alt = "no setting the hardware builds met the target for this scene"
    else:
        hp = hardware.get("params", {})
        hopts = "".join(f" {k}={hp[k]}" for k in HW_OPTIONS if hp.get(k))
        alt = (f"the best setting it builds is {hardware.get('method', 'refine')} "
               f"s={hp.get('step')} eps={hp.get('eps')} {hp.get('fill')}{hopts} at "
               f"{100 * float(hardware.get('ray_fraction', 0)):.1f}% of the rays "
               f"(--scene {scene}/hardware)")
    raise RecommendationError(
        f"scene {scene!r} in {str(p)!r}: the recommended method is {method} (mode {mode!r}{opts}), "
        f"which the hardware does not build ({reason}); {alt}"
    )
