"""What the generated hardware builds, and a setting's generator keywords.

The hardware unit (``hdl/``) implements :data:`contract.HW_MODES` (``refine``) with
the paper's test and the generation options of :data:`contract.HW_OPTIONS`
(``stagger``, ``id_bits``), alone or together. :func:`hardware_builds` says whether
a setting (a row of the report, or the ``params`` of a recommendation entry) is one
of those; :func:`unit_kwargs` gives the ``hdl.params.UnitParams`` keyword arguments
of its options (only those not at their defaults, so that a paper setting gives
``{}`` and the unit is the paper's); :func:`describe_hardware` puts it in words for
messages and the report. The naive baseline is ``refine`` at ``eps = 256``, which
the hardware builds.
"""

from __future__ import annotations

import numbers

from contract import HW_MODES, HW_OPTIONS

from .study_points import OPTION_DEFAULTS

__all__ = ["hardware_builds", "hardware_options", "unit_kwargs", "describe_hardware",
           "HardwareOptionError"]


class HardwareOptionError(ValueError):
    """A setting the generated hardware does not build."""


def _mode(setting: dict) -> str:
    """The mode of a row (``method``) or of a ``params`` dict (``mode``); naive is refine."""
    mode = setting.get("mode", setting.get("method", "refine"))
    return "refine" if mode == "naive" else mode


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
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not lo <= value <= hi:
            out.append(f"{name}={value!r} (the hardware takes {lo}..{hi})")
    return out


def describe_hardware() -> str:
    """What the hardware builds, in words (for messages and the report)."""
    opts = ", ".join(f"{k} {lo}..{hi}" for k, (lo, hi) in HW_OPTIONS.items())
    others = ["no contrast test" if k == "test" else f"no {k}"
              for k in OPTION_DEFAULTS if k not in HW_OPTIONS]
    return (f"mode {', '.join(HW_MODES)} with the paper's test and the options {opts} "
            f"(alone or together; {', '.join(others)}, no other mode)")


def hardware_builds(setting: dict) -> bool:
    """Whether the generated unit implements a setting.

    Parameters
    ----------
    setting : dict
        A report row (``method`` and the options of
        :data:`gen.report.study_points.OPTION_DEFAULTS`) or the ``params`` of a
        recommendation entry (``mode`` and the options); a missing option is at
        its default.

    Returns
    -------
    bool
        True for ``refine`` (or the naive baseline) with the paper's test and
        options within :data:`contract.HW_OPTIONS` only.
    """
    return not _problems(setting)


def hardware_options(setting: dict) -> dict:
    """The options of :data:`contract.HW_OPTIONS` a setting has away from their defaults."""
    return {k: int(setting[k]) for k in HW_OPTIONS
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
        ``stagger`` and ``id_bits``, each only when not at its default (0): ``{}``
        for the paper's unit.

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
