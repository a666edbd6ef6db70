"""Adapter between :class:`tb.runner.UnitConfig` and :func:`gen.verilog.generate`.

The only place that knows how the generator takes its parameters (a dict of
:class:`hdl.params.UnitParams` fields) and how its info dictionary names the
derived widths (``info["derived"]["xw"]`` ...) and the top module (``info["top"]``).
"""

from __future__ import annotations

import math

__all__ = ["make_params", "generate", "normalise_info", "unit_params"]


def make_params(config) -> dict:
    """Parameters for :func:`gen.verilog.generate` from a ``UnitConfig``."""
    return {"width": config.width, "height": config.height, "step": config.step,
            "eps": config.eps, "fill": config.fill, "base": config.base, **dict(config.extra)}


def unit_params(info: dict):
    """The :class:`hdl.params.UnitParams` of a built unit from its (normalised) info.

    ``info["params"]`` is the generator's ``UnitParams.as_dict()``, the JSON beside the
    Verilog: every generation parameter, the options (``stagger``, ``id_bits``,
    ``step_y``) only when set, so the result is the unit as built.
    """
    from hdl.params import UnitParams
    if "params" not in info:
        raise ValueError("the generator's info has no 'params' (the JSON beside the Verilog)")
    return UnitParams(**info["params"])


def normalise_info(config, info: dict) -> dict:
    """The generator's info plus the keys the testbench reads, checked against CONTRACT.md section 4.

    Adds ``XW``, ``YW`` (coordinate fields) and ``top`` (module name) at the
    top level.

    Raises
    ------
    ValueError
        The generator's widths disagree with CONTRACT.md section 4 for this frame size.
    """
    xw = max(1, math.ceil(math.log2(config.width))) if config.width > 1 else 1
    yw = max(1, math.ceil(math.log2(config.height))) if config.height > 1 else 1
    out = dict(info)
    derived = dict(info.get("derived", {}))
    out["XW"] = int(derived.get("xw", info.get("xw", xw)))
    out["YW"] = int(derived.get("yw", info.get("yw", yw)))
    if (out["XW"], out["YW"]) != (xw, yw):
        raise ValueError(f"generator reports XW={out['XW']}, YW={out['YW']} for "
                         f"{config.width}x{config.height}; CONTRACT.md section 4 gives XW={xw}, YW={yw}")
    return out


def generate(config) -> tuple[str, dict]:
    """Run the generator for ``config``; return the Verilog and the normalised info."""
    from gen.verilog import generate as gen_generate
    text, info = gen_generate(make_params(config))
    return text, normalise_info(config, info)
