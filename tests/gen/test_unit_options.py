"""The generation flags are one definition (gen.unit_options) taken by every command line
that builds a unit: gen.verilog, gen.resources, sim.cycle_bench and tb.bench_frame."""

import argparse

import pytest

from gen.unit_options import OPTION_NAMES, add_unit_options, unit_kwargs
from hdl.params import UnitParams


def _flags(parser):
    return {o for a in parser._actions for o in a.option_strings}


def _parser(**kw):
    ap = argparse.ArgumentParser()
    add_unit_options(ap, **kw)
    return ap


def test_every_unit_option_is_a_flag_and_reaches_unit_params():
    ap = _parser()
    for name in OPTION_NAMES:
        assert "--" + name.replace("_", "-") in _flags(ap)
    args = ap.parse_args(["--width", "64", "--height", "17", "--step", "8", "--eps-port",
                          "--fill", "average", "--base", "0x100", "--stagger", "0",
                          "--id-bits", "3", "--step-y", "8"])
    kw = unit_kwargs(args)
    assert kw["eps"] is None and kw["base"] == 256 and kw["step_y"] == 8
    p = UnitParams(width=args.width, height=args.height, **kw)
    assert (p.step, p.eps, p.fill, p.id_bits, p.step_y) == (8, None, "average", 3, 8)


def test_the_command_lines_take_the_same_generation_flags(capsys):
    """sim.cycle_bench has every flag of gen.verilog but the frame size and the output (it
    takes --sizes); tb.bench_frame every one but those and the fixed eps (it drives the port
    with --eps); gen.resources all of them."""
    from gen import verilog as genv
    from gen.resources import cli as resources_cli
    ours = _flags(genv._build_parser()) - {"-h", "--help", "-o", "--output"}
    assert ours <= _flags(resources_cli.build_parser())
    assert ours - {"--width", "--height"} == _flags(_parser(frame_size=False)) - {"-h", "--help"}
    assert _flags(_parser(frame_size=False, eps=False)) == \
        _flags(_parser(frame_size=False)) - {"--eps", "--eps-port"}
    import sim.cycle_bench as cycle_bench
    with pytest.raises(SystemExit) as exc:
        cycle_bench.main(["--sizes", "8x4", "--latencies", "0", "--step", "65"])
    assert exc.value.code == 2
    assert "--step must be in 1..64 (got 65)" in capsys.readouterr().err


def test_defaults_are_the_benches_and_named_in_the_help():
    ap = _parser(frame_size=False, defaults={"step": 5, "eps": 8, "fill": "linear"})
    args = ap.parse_args([])
    assert (args.step, args.eps, args.fill, args.eps_port) == (5, 8, "linear", False)
    assert "(default 5)" in ap.format_help()
    assert _parser().parse_args([]).step is None
