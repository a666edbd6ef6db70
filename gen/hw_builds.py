"""What the generated hardware builds, and a setting's generator keywords.

The hardware unit (``hdl/``) implements :data:`contract.HW_MODES` with the paper's
test and the generation options of :data:`contract.HW_OPTIONS`: ``refine`` (the
paper's row unit) alone or with ``stagger`` and/or ``id_bits``, and ``refine2d`` (the
2D adaptive step, ``docs/METHODS.md`` section 2) with ``step_y`` = its cell height,
alone or with ``id_bits`` (never with ``stagger``). :func:`hardware_builds` says
whether a setting (a row of the report, or the ``params`` of a recommendation entry)
is one of those; :func:`unit_kwargs` gives the ``hdl.params.UnitParams`` keyword
arguments of its options (for ``refine`` only those not at their defaults, so that a
paper setting gives ``{}`` and the unit is the paper's; for ``refine2d`` always
``step_y``, the golden model's ``Params.cell_height``); :func:`describe_hardware`
puts it in words for messages and the report. The naive baseline is ``refine`` at
``eps = 256``, which the hardware builds.
"""

from __future__ import annotations

import numbers

from contract import HW_MODES, HW_OPTIONS

from golden.params import OPTION_DEFAULTS

__all__ = ["hardware_builds", "hardware_options", "unit_kwargs", "describe_hardware",
           "cell_height", "HardwareOptionError"]

#: The options of the row unit (``refine``) and of the 2D unit (``refine2d``).
_ROW_OPTIONS = ("stagger", "id_bits")
_CELL_OPTIONS = ("step_y", "id_bits")


class HardwareOptionError(ValueError):
    """A setting the generated hardware does not build."""


def _mode(setting: dict) -> str:
    """The mode of a row (``method``) or of a ``params`` dict (``mode``); naive is refine."""
    mode = setting.get("mode", setting.get("method", "refine"))
    return "refine" if mode == "naive" else mode


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def cell_height(setting: dict) -> int:
    """``s_y`` of a ``refine2d`` setting: the golden model's ``Params.cell_height``.

    ``step_y`` when the setting gives it, else ``min(step, 16)``.

    Raises
    ------
    ValueError, TypeError
        If ``step_y`` (or, without it, ``step``) is missing or out of range (golden's message).
    """
    import golden

    step_y = setting.get("step_y")
    step = setting.get("step", 1) if step_y is not None else setting.get("step")
    return golden.Params(width=1, height=1, step=step, eps=0, mode="refine2d",
                         step_y=step_y).cell_height


def _mode_problems(setting: dict, mode: str) -> list:
    """What a setting of a built mode has that its unit does not take."""
    stagger, step_y = setting.get("stagger"), setting.get("step_y")
    if mode == "refine":
        return [f"step_y={step_y!r} with mode 'refine' (step_y is the cell height of refine2d)"
                ] if step_y not in (None, 0) else []
    out = [f"stagger={stagger!r} with mode 'refine2d' (the staggered grid is the row unit's)"
           ] if stagger not in (None, 0) else []
    if step_y == 0:
        out.append("step_y=0 with mode 'refine2d' (its cell height s_y is 1..16; 0 is the "
                   "row unit)")
    elif step_y is None:
        try:
            cell_height(setting)
        except (TypeError, ValueError) as exc:
            out.append(f"mode 'refine2d' without a cell height ({exc})")
    return out


def _problems(setting: dict) -> list:
    """Why a setting is not one the hardware builds (empty when it is)."""
    if not isinstance(setting, dict):
        return [f"a setting must be a dict of parameters, got {type(setting).__name__}"]
    out = []
    mode = _mode(setting)
    if mode not in HW_MODES:
        out.append(f"mode {mode!r}")
    for name, default in OPTION_DEFAULTS.items():
        value = setting.get(name)
        if value is None or value == default:
            continue
        if name not in HW_OPTIONS:
            out.append(f"{name}={value!r}")
            continue
        lo, hi = HW_OPTIONS[name]
        if not _is_int(value) or not lo <= value <= hi:
            out.append(f"{name}={value!r} (the hardware takes {lo}..{hi})")
    if not out and mode in HW_MODES:
        out += _mode_problems(setting, mode)
    return out


def describe_hardware() -> str:
    """What the hardware builds, in words (for messages and the report)."""
    row = ", ".join(f"{k} {HW_OPTIONS[k][0]}..{HW_OPTIONS[k][1]}" for k in _ROW_OPTIONS)
    _, sy_hi = HW_OPTIONS["step_y"]
    ids_lo, ids_hi = HW_OPTIONS["id_bits"]
    others = ["no contrast test" if k == "test" else f"no {k}"
              for k in OPTION_DEFAULTS if k not in HW_OPTIONS]
    return (f"mode refine with the paper's test and the options {row} (alone or together), "
            f"and mode refine2d with the paper's test, step_y 1..{sy_hi} (its cell height) "
            f"and id_bits {ids_lo}..{ids_hi} (no stagger); {', '.join(others)}, no other mode")


def hardware_builds(setting: dict) -> bool:
    """Whether the generated unit implements a setting.

    Parameters
    ----------
    setting : dict
        A report row (``method`` and the options of
        :data:`golden.params.OPTION_DEFAULTS`) or the ``params`` of a
        recommendation entry (``mode`` and the options); a missing option is at
        its default.

    Returns
    -------
    bool
        True for ``refine`` (or the naive baseline) with the paper's test and the
        options ``stagger`` and ``id_bits`` within :data:`contract.HW_OPTIONS`, and
        for ``refine2d`` with the paper's test, a cell height of 1..16 (``step_y``,
        or ``min(step, 16)``) and ``id_bits`` within range, without ``stagger``.
    """
    return not _problems(setting)


def hardware_options(setting: dict) -> dict:
    """The generator options of a setting the hardware builds.

    ``refine``: those of ``stagger`` and ``id_bits`` away from their defaults (0).
    ``refine2d``: ``step_y`` (its :func:`cell_height`) and ``id_bits`` when not 0.
    """
    if _mode(setting) == "refine2d":
        out = {"step_y": cell_height(setting)}
        if setting.get("id_bits"):
            out["id_bits"] = int(setting["id_bits"])
        return out
    return {k: int(setting[k]) for k in _ROW_OPTIONS
            if setting.get(k) not in (None, OPTION_DEFAULTS[k])}


def unit_kwargs(entry: dict) -> dict:
    """``hdl.params.UnitParams`` keyword arguments of a recommendation entry's options.

    Parameters
    ----------
    entry : dict
        A recommendation entry (its ``params`` are read) or a ``params`` dict.

    Returns
    -------
    dict
        ``refine``: ``stagger`` and ``id_bits``, each only when not at its default
        (0): ``{}`` for the paper's unit. ``refine2d``: ``step_y`` (the cell height,
        ``step_y`` or ``min(step, 16)``) and ``id_bits`` when not 0.

    Raises
    ------
    HardwareOptionError
        (a ``ValueError``) if the setting is not one the hardware builds; the
        message names what is not and what the hardware builds.
    """
    params = entry.get("params", entry) if isinstance(entry, dict) else entry
    problems = _problems(params)
    if problems:
        raise HardwareOptionError(
            f"the hardware does not build {', '.join(problems)}: it builds {describe_hardware()}")
    return hardware_options(params)
