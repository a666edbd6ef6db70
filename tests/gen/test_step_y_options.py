"""The generation option ``step_y`` (the 2D adaptive step refine2d) through every entry point.

``python -m gen.verilog --step-y``, ``gen.resources`` (XC2V and ECP5 flows), the FuseSoC
generator, ``sim.cycle_bench`` and ``tb.bench_frame`` take it; a bad value or a combination
``UnitParams`` refuses ends the command with a message naming it; ``UnitParams.golden_kwargs``
maps a unit to the golden model's parameters (refine2d with ``step_y``, refine with
``stagger``). Only parameters and messages are checked here: until the 2D hardware lands a
``step_y`` unit elaborates the row unit, so no generated Verilog is compared.
"""

import json

import numpy as np
import pytest
import yaml

import golden
from hdl.params import UnitParams
from test_gen_verilog import ROOT, _cli

SETTING = ["--width", "24", "--height", "6", "--step", "4", "--eps", "8", "--fill", "linear"]

#: Flags ``UnitParams`` refuses beside ``--step-y 2``, and the words of its message.
REFUSED = [
    (["--stagger", "1"], "stagger applies to the row unit only (step_y = 0)"),
    (["--rows", "2"], "rows belongs to the row unit (step_y = 0)"),
    (["--pending", "8"], "pending belongs to the row unit (step_y = 0)"),
    (["--lanes", "1"], "lanes belongs to the row unit (step_y = 0)"),
    (["--fill-fifo", "8"], "fill_fifo belongs to the row unit (step_y = 0)"),
]


def _exit_message(main, argv, capsys):
    """Run ``main(argv)``, expect exit status 2; return its stderr."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    return capsys.readouterr().err


def _flat(text):
    return " ".join(text.split())


# ---- UnitParams.golden_kwargs and as_dict ----------------------------------------------

def test_golden_kwargs_give_refine2d_with_step_y_and_refine_with_stagger():
    frame = np.random.default_rng(5).integers(0, 1 << 24, (7, 13)).astype(np.uint32)
    two_d = UnitParams(13, 7, 4, 9, "linear", step_y=3, id_bits=2)
    kw = two_d.golden_kwargs()
    assert kw["mode"] == "refine2d" and kw["step_y"] == 3 and "stagger" not in kw
    assert (kw["width"], kw["height"], kw["step"], kw["eps"], kw["fill"], kw["id_bits"]) == \
        (13, 7, 4, 9, "linear", 2)
    ids = np.ones((7, 13), dtype=np.uint16)
    got = golden.interpolate(frame, golden.Params(**kw), ids=ids)
    want = golden.interpolate(frame, golden.Params(13, 7, 4, 9, "linear", "refine2d", step_y=3,
                                                   id_bits=2), ids=ids)
    assert np.array_equal(got.traced, want.traced) and got.accounting == want.accounting
    row = UnitParams(13, 7, 4, 9, "linear", stagger=1).golden_kwargs()
    assert row["mode"] == "refine" and row["stagger"] == 1 and "step_y" not in row
    assert UnitParams(13, 7, 4, 9, "linear").golden_kwargs()["stagger"] == 0


def test_golden_kwargs_of_an_eps_port_unit_need_the_port_value():
    p = UnitParams(13, 7, 4, None, "average", step_y=2)
    with pytest.raises(ValueError, match=r"eps port: give the eps value \(0\.\.256\)"):
        p.golden_kwargs()
    assert p.golden_kwargs(12)["eps"] == 12


def test_as_dict_names_step_y_only_when_set():
    assert "step_y" not in UnitParams(24, 6, 4, 8).as_dict()
    assert "step_y" not in UnitParams(24, 6, 4, 8, step_y=0).as_dict()
    assert UnitParams(24, 6, 4, 8, step_y=5).as_dict()["step_y"] == 5


# ---- python -m gen.verilog ---------------------------------------------------------------

def test_step_y_flag_reaches_the_json_beside_the_verilog_only_when_set(tmp_path):
    a, b = tmp_path / "a.v", tmp_path / "b.v"
    r = _cli(*SETTING, "--step-y", "3", "-o", str(a))
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "a.json").read_text())["params"]["step_y"] == 3
    assert _cli(*SETTING, "-o", str(b)).returncode == 0
    assert "step_y" not in json.loads((tmp_path / "b.json").read_text())["params"]


@pytest.mark.parametrize("bad", ["17", "-1", "x"])
def test_bad_step_y_flag_names_the_range(bad, tmp_path, capsys):
    from gen.verilog import main
    err = _exit_message(main, [*SETTING, "--step-y", bad, "-o", str(tmp_path / "x.v")], capsys)
    assert "--step-y" in err and "0..16" in err
    assert not (tmp_path / "x.v").exists()


@pytest.mark.parametrize("flags,words", REFUSED)
def test_step_y_with_a_row_unit_option_is_refused_naming_it(flags, words, tmp_path, capsys):
    from gen.verilog import main
    err = _exit_message(main, [*SETTING, "--step-y", "2", *flags, "-o", str(tmp_path / "x.v")],
                        capsys)
    assert words in err and "step_y=2" in err
    assert not list(tmp_path.iterdir())


def test_help_of_every_entry_point_explains_step_y(capsys):
    from gen.verilog import STEP_Y_HELP, _cli_parser
    from gen.resources.cli import build_parser as resources_parser
    from gen.resources.ecp5_pnr import build_parser as ecp5_parser
    from sim.cycle_bench import main as cycle_bench
    from tb.bench_frame import main as bench_frame
    assert STEP_Y_HELP.startswith("2D adaptive step refine2d (docs/CONTRACT.md, Generation "
                                  "options): cells of step x N pixels, 0 = off (the paper's "
                                  "row unit), 1..16")
    for parser in (_cli_parser(), resources_parser(), ecp5_parser()):
        assert _flat(STEP_Y_HELP) in _flat(parser.format_help())
    for main in (cycle_bench, bench_frame):
        with pytest.raises(SystemExit):
            main(["--help"])
        assert _flat(STEP_Y_HELP) in _flat(capsys.readouterr().out)


# ---- gen.resources (XC2V / XC7 and ECP5) -------------------------------------------------

def test_resources_cli_takes_step_y_and_refuses_it_with_stagger(tmp_path, capsys):
    from gen.resources.cli import _resolved_config, build_parser, config_from_args, main
    config = _resolved_config(config_from_args(build_parser().parse_args(["--step-y", "3"])))
    assert config["step_y"] == 3
    assert "step_y" not in _resolved_config(config_from_args(build_parser().parse_args([])))
    out = tmp_path / "res"
    err = _exit_message(main, ["--step-y", "3", "--stagger", "1", "--out", str(out)], capsys)
    assert "stagger applies to the row unit only" in err
    err = _exit_message(main, ["--step-y", "17", "--out", str(out)], capsys)
    assert "--step-y must be in 0..16" in err
    assert not out.exists()


def test_ecp5_flow_takes_step_y_and_refuses_it_with_rows(tmp_path, capsys):
    from gen.resources import cli
    from gen.resources.ecp5_format import _config_line
    from gen.resources.ecp5_pnr import _config, build_parser
    config = _config(build_parser().parse_args(["--step-y", "3"]))
    assert config["step_y"] == 3 and "step_y=3" in _config_line(config)
    plain = _config(build_parser().parse_args([]))
    assert "step_y" not in plain and "step_y" not in _config_line(plain)
    out = tmp_path / "pnr"
    err = _exit_message(cli.main, ["--family", "ecp5", "--step-y", "2", "--rows", "8",
                                   "--out", str(out)], capsys)
    assert "rows belongs to the row unit (step_y = 0)" in err
    assert not out.exists()


# ---- FuseSoC generator ---------------------------------------------------------------------

def test_fusesoc_generator_takes_step_y_and_names_a_bad_one(tmp_path, capsys):
    from gen import fusesoc_generator as fg
    assert "step_y" in fg.PARAMETERS
    p = fg.unit_params({"width": 24, "height": 6, "step": 4, "step_y": 4})
    assert p.step_y == 4 and p.as_dict()["step_y"] == 4
    assert "step_y" not in fg.unit_params({}).as_dict()
    with pytest.raises(ValueError, match=r"step_y must be an integer in 0\.\.16"):
        fg.unit_params({"step_y": 17})
    with pytest.raises(ValueError, match="stagger applies to the row unit only"):
        fg.unit_params({"step_y": 2, "stagger": 1})
    gapi = tmp_path / "in.yml"
    gapi.write_text(yaml.safe_dump({"gapi": "1.0", "vlnv": "x:y:unit:0", "files_root": ".",
                                    "parameters": {"step_y": -1}}))
    assert fg.main([str(gapi)]) == 2
    assert "step_y must be an integer in 0..16" in capsys.readouterr().err


def test_core_file_lists_every_generator_parameter():
    from gen import fusesoc_generator as fg
    with open(f"{ROOT}/interpix.core") as f:
        core = yaml.safe_load(f.read().split("\n", 1)[1])
    usage = core["generators"]["interp_unit_gen"]["usage"]
    for name in fg.PARAMETERS:
        assert name in usage, name


# ---- sim.cycle_bench and tb.bench_frame ----------------------------------------------------

@pytest.mark.parametrize("flags,words", [
    (["--step-y", "17"], "--step-y must be in 0..16"),      # gen.verilog's flag (gen.unit_options)
    (["--step-y", "-1"], "--step-y must be in 0..16"),
    *[(["--step-y", "2", *f], w) for f, w in REFUSED if f[0] in ("--stagger", "--rows",
                                                                 "--pending", "--lanes")],
])
def test_cycle_bench_step_y_flag(flags, words, capsys):
    from sim.cycle_bench import main
    err = _exit_message(main, ["--sizes", "24x6", "--latencies", "0", *flags], capsys)
    assert words in err


@pytest.mark.parametrize("flags,words", [
    (["--step-y", "17"], "--step-y must be in 0..16"),
    (["--step-y", "-1"], "--step-y must be in 0..16"),
    *[(["--step-y", "2", *f], w) for f, w in REFUSED if f[0] in ("--stagger", "--rows",
                                                                 "--pending")],
])
def test_bench_frame_step_y_flag(flags, words, tmp_path, capsys):
    from tb.bench_frame import main
    err = _exit_message(main, ["--size", "24x6", "--out", str(tmp_path / "o"), *flags], capsys)
    assert words in err
    assert not (tmp_path / "o").exists()


# ---- a 2D unit too large to build, from every entry point ------------------------------------

#: 9 band rows of 8,192 words: band buffer, flags and cell queue over the XC2V6000's block RAM.
TOO_BIG = ["--width", "8192", "--height", "16", "--step", "8", "--step-y", "8"]
TOO_BIG_WORDS = ("band storage of step_y=8 at width=8192", "at most 2,654,208 bits",
                 "144 RAMB16")


def test_band_storage_limit_in_unit_params():
    from contract.limits import MAX_BAND_BITS
    p = UnitParams(1024, 768, 8, 8, "linear", step_y=8)
    assert 0 < p.band_storage_bits <= MAX_BAND_BITS and UnitParams(1024, 768, 8).band_storage_bits == 0
    # the figure grows with the band rows and the width's power of two, the ID bits per pixel
    assert UnitParams(1024, 768, 8, 8, step_y=4).band_storage_bits < p.band_storage_bits
    assert UnitParams(1024, 768, 8, 8, step_y=8, id_bits=4).band_storage_bits > p.band_storage_bits
    with pytest.raises(ValueError) as exc:
        UnitParams(8192, 16, 8, 8, "linear", step_y=8)
    assert all(w in str(exc.value) for w in TOO_BIG_WORDS)
    UnitParams(8192, 16, 8, 8, "linear", step_y=4)       # 5 rows fit
    UnitParams(8192, 16, 8, 8, "linear")                 # the row unit has no band storage


@pytest.mark.parametrize("entry", ["gen.verilog", "gen.resources", "ecp5", "cycle_bench"])
def test_band_storage_too_large_is_one_error_and_no_output(entry, tmp_path, capsys):
    out = tmp_path / "out"
    if entry == "gen.verilog":
        from gen.verilog import main
        argv = [*TOO_BIG, "--eps", "8", "--fill", "linear", "-o", str(tmp_path / "x.v")]
    elif entry == "cycle_bench":
        from sim.cycle_bench import main
        argv = ["--sizes", "8192x16", "--latencies", "0", "--step-y", "8"]
    else:
        from gen.resources.cli import main
        argv = [*TOO_BIG, "--out", str(out)] + (["--family", "ecp5"] if entry == "ecp5" else [])
    err = _exit_message(main, argv, capsys)
    assert all(w in err for w in TOO_BIG_WORDS), err
    assert len([line for line in err.splitlines() if "error" in line]) == 1, err
    assert not list(tmp_path.iterdir())


def test_fusesoc_generator_refuses_a_band_storage_too_large(tmp_path, capsys):
    from gen import fusesoc_generator as fg
    gapi = tmp_path / "in.yml"
    gapi.write_text(yaml.safe_dump({"gapi": "1.0", "vlnv": "x:y:unit:0", "files_root": ".",
                                    "parameters": {"width": 8192, "height": 16, "step": 8,
                                                   "step_y": 8}}))
    assert fg.main([str(gapi)]) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in TOO_BIG_WORDS), err
    assert [p.name for p in tmp_path.iterdir()] == ["in.yml"]
