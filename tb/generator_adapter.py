"""Adapter between :class:`tb.runner.UnitConfig` and :func:`gen.verilog.generate`.

The only place that knows how the generator wants its parameters and what its
info dictionary calls the derived widths.
"""

from __future__ import annotations

__all__ = ["make_params", "generate", "normalise_info"]


def make_params(config):
    """Parameters for :func:`gen.verilog.generate` from a ``UnitConfig``."""
    params = {"width": config.width, "height": config.height, "step": config.step,
              "eps": config.eps, "fill": config.fill, "base": config.base, **dict(config.extra)}
    try:
        from hdl.params import UnitParams
    except ImportError:  # pragma: no cover - the generator takes a dict then
        return params
    return UnitParams(**params)


def normalise_info(config, info: dict) -> dict:
    """The generator's info with the keys the testbench reads, checked against SPEC 4."""
    import math
    xw = max(1, math.ceil(math.log2(config.width)))
    yw = max(1, math.ceil(math.log2(config.height)))
    out = dict(info)
    out.setdefault("XW", out.get("xw", xw))
    out.setdefault("YW", out.get("yw", yw))
    if out["XW"] != xw or out["YW"] != yw:
        raise ValueError(f"generator reports XW={out['XW']}, YW={out['YW']}; SPEC 4 gives {xw}, {yw}")
    return out


def generate(config) -> tuple[str, dict]:
    """Run the generator for ``config``; return the Verilog and the normalised info."""
    from gen.verilog import generate as gen_generate
    text, info = gen_generate(make_params(config))
    return text, normalise_info(config, info)
