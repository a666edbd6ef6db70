"""The generation option ``tid_bits`` (request IDs) through every entry point.

``python -m gen.verilog --tid-bits``, ``gen.resources`` (XC2V and ECP5 flows), the FuseSoC
generator and ``sim.cycle_bench`` take it; a bad value, or one too small for the PE entries,
ends the command with a message naming the limit. Without the option the Verilog has no trace
of the ID path; with it, it has the two ID ports and no associative tag match.
"""

import json
import re

import pytest

from gen.verilog import generate, port_list
from hdl.params import UnitParams
from test_gen_verilog import _cli
from test_step_y_options import _exit_message

SETTING = ["--width", "40", "--height", "6", "--step", "5", "--eps", "8", "--fill", "linear",
           "--pending", "4"]


def test_verilog_without_the_option_has_no_trace_of_the_id_path(tmp_path):
    """--tid-bits 3: the ports m_ray_tid (out) and s_pix_tid (in), 3 bits, every other port
    as without it, the entries' tag registers gone; at 0 (default) the Verilog names no
    ``tid`` and keeps the tag match, and is the text of a unit built without the keyword.
    Only with it do memories carry ``no_rw_check``: the payloads, the return queue and the
    centre tags."""
    a, b = tmp_path / "a.v", tmp_path / "b.v"
    assert _cli(*SETTING, "-o", str(a)).returncode == 0
    r = _cli(*SETTING, "--tid-bits", "3", "-o", str(b))
    assert r.returncode == 0, r.stderr
    ta, tb = a.read_text(), b.read_text()
    pa, pb = port_list(ta), port_list(tb)
    assert pb.pop("m_ray_tid") == ("output", 3) and pb.pop("s_pix_tid") == ("input", 3)
    assert pa == pb
    assert "tid" not in ta.lower()
    assert "tag_x" in ta and "tag_x" not in tb          # no per-entry tag registers
    # the block RAMs whose collisions are excluded (or forwarded) say so, only with the option
    assert "no_rw_check" not in ta
    assert sorted(re.findall(r"^\s*\(\* no_rw_check \*\) reg \S+ \\(\S+)", tb, re.M)) == [
        "pe.match.tags", "pe.store.pay", "pe.store.ret_q.storage"]
    info = json.loads((tmp_path / "b.json").read_text())
    assert info["params"]["tid_bits"] == 3 and (info["tid_width"], info["grid_tid"]) == (3, 7)
    plain = json.loads((tmp_path / "a.json").read_text())
    assert "tid_bits" not in plain["params"] and "tid_width" not in plain
    text, _ = generate(UnitParams(40, 6, 5, 8, "linear", pending=4, tid_bits=0))
    assert text == ta


@pytest.mark.parametrize("flags,words", [
    (["--tid-bits", "17"], "--tid-bits must be in 0..16"),
    (["--tid-bits", "2"], "tid_bits=2 is too small for pending=4"),
    (["--tid-bits", "6", "--pending", "64"], "2**tid_bits > pending, i.e. tid_bits >= 7"),
])
def test_bad_tid_bits_flag_names_the_limit(flags, words, tmp_path, capsys):
    from gen.verilog import main
    err = _exit_message(main, [*SETTING, *flags, "-o", str(tmp_path / "x.v")], capsys)
    assert words in " ".join(err.split())
    assert not list(tmp_path.iterdir())


def test_resources_flows_take_tid_bits(tmp_path, capsys):
    from gen.resources.cli import _resolved_config, build_parser, config_from_args, main
    from gen.resources.ecp5_format import _config_line
    from gen.resources.ecp5_pnr import _config, build_parser as ecp5_parser
    config = _resolved_config(config_from_args(build_parser().parse_args(["--tid-bits", "7"])))
    assert config["tid_bits"] == 7
    assert "tid_bits" not in _resolved_config(config_from_args(build_parser().parse_args([])))
    ecp5 = _config(ecp5_parser().parse_args(["--tid-bits", "7"]))
    assert ecp5["tid_bits"] == 7 and "tid_bits=7" in _config_line(ecp5)
    assert "tid_bits" not in _config_line(_config(ecp5_parser().parse_args([])))
    out = tmp_path / "res"
    err = _exit_message(main, ["--tid-bits", "6", "--pending", "64", "--out", str(out)], capsys)
    assert "tid_bits=6 is too small for pending=64" in err
    assert not out.exists()


def test_fusesoc_generator_takes_tid_bits(tmp_path):
    from gen import fusesoc_generator as fg
    assert "tid_bits" in fg.PARAMETERS
    p = fg.unit_params({"width": 24, "height": 6, "step": 4, "tid_bits": 8})
    assert p.tid_bits == 8 and p.as_dict()["tid_bits"] == 8
    assert "tid_bits" not in fg.unit_params({}).as_dict()
    with pytest.raises(ValueError, match=r"tid_bits=5 is too small for pending=64"):
        fg.unit_params({"tid_bits": 5, "pending": 64})


@pytest.mark.parametrize("flags,words", [
    (["--tid-bits", "17"], "--tid-bits must be in 0..16"),
    (["--tid-bits", "3", "--pending", "64"], "tid_bits=3 is too small for pending=64"),
])
def test_cycle_bench_tid_bits_flag(flags, words, capsys):
    from sim.cycle_bench import main
    err = _exit_message(main, ["--sizes", "24x6", "--latencies", "0", *flags], capsys)
    assert words in err


def test_cycle_bench_runs_a_tid_unit_bit_exact(capsys):
    from sim.cycle_bench import main
    assert main(["--sizes", "40x3", "--latencies", "0,16", "--tid-bits", "7"]) == 0
    out = capsys.readouterr().out
    assert "tid_bits=7" in out and out.count(" True ") == 2


@pytest.mark.parametrize("flags,words", [
    (["--spread", "257"], "--spread must be in 0..256"),
    (["--fb-rate", "0"], "--fb-rate must be in [0.01, 1]"),
])
def test_cycle_bench_spread_and_fb_rate_flags(flags, words, capsys):
    from sim.cycle_bench import main
    err = _exit_message(main, ["--sizes", "24x6", "--latencies", "0", *flags], capsys)
    assert words in err


def test_cycle_bench_random_order_and_back_pressure_bit_exact(capsys):
    """--spread draws the latencies and returns in random order, --fb-rate holds m_fb_tready
    low: the frame stays bit-exact and the back-pressure costs at least its share of cycles."""
    from sim.cycle_bench import main
    assert main(["--sizes", "40x3", "--latencies", "16", "--tid-bits", "7", "--spread", "16",
                 "--fb-rate", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "L-16..L+16, random order" in out and "m_fb_tready 0.5 per clock" in out
    row = next(line.split() for line in out.splitlines() if line.split()[:1] == ["40"])
    assert row[10] == "True" and float(row[4]) >= 1.9     # cycles / (W*H) >= 1 / 0.5 - 5%


def test_bench_frame_tid_bits_flag(tmp_path, capsys):
    from tb.bench_frame import main
    err = _exit_message(main, ["--size", "24x6", "--tid-bits", "17", "--out", str(tmp_path)],
                        capsys)
    assert "--tid-bits must be in 0..16" in err
    err = _exit_message(main, ["--size", "24x6", "--tid-bits", "5", "--pending", "64",
                               "--out", str(tmp_path)], capsys)
    assert "tid_bits=5 is too small for pending=64" in err
