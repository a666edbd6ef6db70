"""The recommendation file of ``python -m gen.report`` (``recommendation.json``), read.

``python -m gen.verilog --from-report FILE --scene NAME`` generates the setting the
report recommends for a scene; this module reads that file without the report package
(:mod:`gen.report.recommend` writes it, with :data:`FORMAT`). :func:`load_entry` gives one
entry as written (``NAME``: ``overall``, the fewest rays among every method;
``NAME/hardware``: the best setting the hardware builds; ``NAME/paper``: the paper's
refine); :func:`load_recommendation` its generator parameters and hardware options
(:func:`gen.hw_builds.unit_kwargs`), refusing, with the reason and the scene's hardware
entry, a setting the generated unit does not build.
"""

from __future__ import annotations

import json
from pathlib import Path

from contract import FILLS, HW_OPTIONS, MAX_EPS, MAX_SIDE, MAX_STEP
from golden.params import OPTION_DEFAULTS

from gen.hw_builds import HardwareOptionError, unit_kwargs

__all__ = ["FORMAT", "KINDS", "RecommendationError", "load_entry", "load_recommendation"]

#: Value of the ``format`` field of the recommendation JSON, the only one read: a
#: ``hardware`` entry may have ``mode`` ``refine2d`` with ``params["step_y"]`` (its cell
#: height) and ``unit_kwargs["step_y"]``. A file of an older format is refused, naming it.
FORMAT = "interpix-recommendation/3"
#: The entries of a scene, as ``--scene NAME/KIND`` names them (``NAME`` alone: ``overall``).
KINDS = ("overall", "hardware", "paper")


class RecommendationError(ValueError):
    """A recommendation file cannot give generator parameters for a scene."""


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
    got = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
    if isinstance(got, str) and got.startswith("interpix-recommendation/") and got != FORMAT:
        raise RecommendationError(
            f"{str(p)!r} is an older recommendation file (format {got!r}); this version reads "
            f"{FORMAT!r} only: write it again with python -m gen.report")
    if got != FORMAT:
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
    entries = scenes[name] if isinstance(scenes[name], dict) else {}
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
        A JSON written by :func:`gen.report.recommend.write_recommendation` (``python -m
        gen.report`` writes ``build/report/recommendation.json``), or the
        folder holding it.
    scene : str
        A scene of that report: ``NAME`` reads the scene's recommendation
        (``overall``: the fewest rays among every method), ``NAME/hardware``
        the best setting the hardware builds (the shortest modelled hardware frame),
        ``NAME/paper`` the paper's refine with the shortest modelled frame.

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
    extra = {k: params[k] for k, d in OPTION_DEFAULTS.items() if params.get(k, d) not in (d, None)}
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
