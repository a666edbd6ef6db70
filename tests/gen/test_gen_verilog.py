"""gen.verilog: determinism, JSON, parameter errors, omissions, Verilator lint."""

import json
import os
import re
import shutil
import subprocess
import sys

import pytest

from gen.verilog import generate, port_list, lint_waivers, mark_collision_free
from hdl.params import UnitParams

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _cli(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=ROOT)
    return subprocess.run([sys.executable, "-m", "gen.verilog", *args], cwd=cwd or ROOT,
                          env=env, capture_output=True, text=True)


def test_cli_is_deterministic_and_writes_json(tmp_path):
    args = ["--width", "40", "--height", "6", "--step", "5", "--eps", "8", "--fill", "linear",
            "--pending", "4"]
    a, b = tmp_path / "a" / "interp_unit.v", tmp_path / "b" / "interp_unit.v"
    assert _cli(*args, "-o", str(a)).returncode == 0
    assert _cli(*args, "-o", str(b)).returncode == 0
    assert a.read_bytes() == b.read_bytes()
    info = json.loads((tmp_path / "a" / "interp_unit.json").read_text())
    assert info["params"]["width"] == 40 and info["params"]["fill"] == "linear"
    assert info["xw"] == 6 and info["yw"] == 3
    assert info["derived"]["m_ray_tdata_width"] == 16
    assert info["ports"]["m_ray_tdata"]["width"] == 16
    assert info["ports"]["m_fb_addr"]["width"] == (40 * 6 - 1).bit_length()
    # in-process generation gives the same text as the CLI
    text, _ = generate(UnitParams(40, 6, 5, 8, "linear", pending=4))
    assert text == a.read_text()


@pytest.mark.parametrize("args,word", [
    (["--width", "0", "--height", "4", "--step", "5", "--eps", "8"], "1..8192"),
    (["--width", "9000", "--height", "4", "--step", "5", "--eps", "8"], "1..8192"),
    (["--width", "8", "--height", "8193", "--step", "5", "--eps", "8"], "1..8192"),
    (["--width", "8", "--height", "4", "--step", "65", "--eps", "8"], "1..64"),
    (["--width", "8", "--height", "4", "--step", "0", "--eps", "8"], "1..64"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "257"], "0..256"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "-1"], "0..256"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--rows", "3"], "power of two"),
    (["--width", "8", "--height", "4", "--step", "40", "--eps", "8", "--pending", "3"], "20..256"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--lanes", "3"], "1..2"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--base", "-5"], "0..4294967295"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--id-bits", "17"], "0..16"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--id-bits", "-1"], "0..16"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--step-y", "17"], "0..16"),
    (["--width", "8", "--height", "4", "--step", "5", "--eps", "8", "--step-y", "-1"], "0..16"),
])
def test_bad_parameters_exit_nonzero_naming_the_range(args, word, tmp_path):
    r = _cli(*args, "--fill", "average", "-o", str(tmp_path / "x.v"))
    assert r.returncode != 0
    assert word in r.stderr
    assert not (tmp_path / "x.v").exists()


def test_eps_port_only_when_not_fixed():
    fixed, _ = generate(UnitParams(24, 4, 5, 8, "average", pending=2))
    port, info = generate(UnitParams(24, 4, 5, None, "average", pending=2))
    assert "eps" not in port_list(fixed)
    assert port_list(port)["eps"] == ("input", 9)
    assert info["eps_port"] is True


def test_spec_ports_exactly():
    text, _ = generate(UnitParams(100, 30, 5, 8, "linear", base=4096, pending=2))
    ports = port_list(text)
    cw = 8 * ((7 + 5 + 7) // 8)
    want = {
        "clk": ("input", 1), "rst": ("input", 1), "start": ("input", 1),
        "busy": ("output", 1), "done": ("output", 1),
        "m_ray_tvalid": ("output", 1), "m_ray_tready": ("input", 1), "m_ray_tdata": ("output", cw),
        "s_pix_tvalid": ("input", 1), "s_pix_tready": ("output", 1), "s_pix_tdata": ("input", 24),
        "s_pix_tuser": ("input", cw),
        "m_fb_tvalid": ("output", 1), "m_fb_tready": ("input", 1), "m_fb_tdata": ("output", 24),
        "m_fb_tuser": ("output", 1), "m_fb_tlast": ("output", 1),
        "m_fb_addr": ("output", (4096 + 100 * 30 - 1).bit_length()),
    }
    for k, v in want.items():
        assert ports.get(k) == v, k
    extra = set(ports) - set(want)
    assert extra == {"stat_rays", "stat_ok_segments", "stat_failed_tests", "stat_cycles",
                     "stat_errors", "error"}


def test_average_has_no_multiplier_or_divider_and_linear_has_them():
    avg, _ = generate(UnitParams(64, 8, 5, 8, "average", pending=4))
    lin, _ = generate(UnitParams(64, 8, 5, 8, "linear", pending=4))
    assert " * " not in avg and " / " not in avg and " % " not in avg
    assert " * " in lin
    assert " / " not in lin and " % " not in lin


@pytest.mark.parametrize("w,h", [(8, 8), (640, 480), (8192, 8192), (1, 1)])
def test_address_and_counter_widths_follow_w_and_h(w, h):
    text, info = generate(UnitParams(w, h, 5, 8, "average", pending=2, rows=2))
    ports = port_list(text)
    xw, yw = max(1, (w - 1).bit_length()), max(1, (h - 1).bit_length())
    assert info["xw"] == xw and info["yw"] == yw
    assert ports["m_ray_tdata"][1] == 8 * ((xw + yw + 7) // 8)
    assert ports["m_fb_addr"][1] == max(1, (w * h - 1).bit_length())
    assert ports["stat_rays"][1] == (w * h).bit_length()
    assert info["line_buffer_depth"] == 2 * 2 ** xw


def test_id_bits_flag_widens_s_pix_tuser_only(tmp_path):
    """--id-bits N: s_pix_tuser is the byte-padded coordinate width plus N, every other
    port as without it; at 0 (the default) no ID bit at all."""
    args = ["--width", "40", "--height", "6", "--step", "5", "--eps", "8", "--fill", "linear",
            "--pending", "4"]
    a, b = tmp_path / "a.v", tmp_path / "b.v"
    assert _cli(*args, "-o", str(a)).returncode == 0
    assert _cli(*args, "--id-bits", "3", "-o", str(b)).returncode == 0
    pa, pb = port_list(a.read_text()), port_list(b.read_text())
    p = UnitParams(40, 6, 5, 8, "linear", pending=4)
    assert pa["s_pix_tuser"] == ("input", p.coord_bytes_width)
    assert pb["s_pix_tuser"] == ("input", p.coord_bytes_width + 3)
    assert {k: v for k, v in pa.items() if k != "s_pix_tuser"} == \
        {k: v for k, v in pb.items() if k != "s_pix_tuser"}
    info = json.loads((tmp_path / "b.json").read_text())
    assert info["params"]["id_bits"] == 3 and info["s_pix_tuser_width"] == p.coord_bytes_width + 3
    assert "id_bits" not in json.loads((tmp_path / "a.json").read_text())["params"]
    text, _ = generate(UnitParams(40, 6, 5, 8, "linear", pending=4, id_bits=0))
    assert text == a.read_text()        # id_bits = 0 is the unit without the option


def test_resources_cli_takes_id_bits():
    from gen.resources.cli import build_parser, config_from_args
    config = config_from_args(build_parser().parse_args(["--id-bits", "11"]))
    assert config["id_bits"] == 11
    assert config_from_args(build_parser().parse_args([]))["id_bits"] == 0


def _verilator():
    if shutil.which("verilator"):
        return ["verilator"], dict(os.environ)
    cli = os.path.join(ROOT, ".venv", "bin", "verilator-cli")
    if os.path.exists(cli):
        return [cli], dict(os.environ)
    pytest.fail("no verilator found (system or .venv/bin/verilator-cli)")


@pytest.mark.parametrize("cfg", [
    dict(width=64, height=64, step=5, eps=8, fill="linear"),
    dict(width=40, height=6, step=7, eps=None, fill="average", lanes=1, pending=4),
    dict(width=1, height=1, step=1, eps=0, fill="linear"),
    dict(width=40, height=6, step=7, eps=None, fill="linear", pending=4, id_bits=11),
    dict(width=64, height=64, step=5, eps=8, fill="linear", stagger=1),
    dict(width=3, height=6, step=5, eps=None, fill="average", lanes=1, pending=2, stagger=1),
    dict(width=64, height=24, step=8, eps=8, fill="linear", step_y=8),
    dict(width=40, height=9, step=5, eps=None, fill="average", step_y=4, id_bits=3),
    dict(width=1, height=1, step=1, eps=0, fill="linear", step_y=1),
    dict(width=40, height=6, step=7, eps=None, fill="average", lanes=1, pending=5, tid_bits=3,
         stagger=1, id_bits=2),
])
def test_verilator_lint_wall_passes(cfg, tmp_path):
    text, _ = generate(UnitParams(**cfg))
    v = tmp_path / "interp_unit.v"
    vlt = tmp_path / "interp_unit.vlt"
    v.write_text(text)
    vlt.write_text(lint_waivers(text))
    cmd, env = _verilator()
    r = subprocess.run(cmd + ["--lint-only", "-Wall", str(vlt), str(v)], cwd=tmp_path,
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    # the waivers name internal nets only, never a port
    waived = set(re.findall(r"-match \"\*: '([^']+)'", vlt.read_text()))
    assert not waived & set(port_list(text))


def _recommendation_file(path):
    """A recommendation JSON written by gen.recommend's own writer from swept points."""
    from gen.report.recommend import QualityTarget, recommend, write_recommendation

    def row(scene, key, method, step, eps, fill, rays, flip):
        return {"key": key, "scene": scene, "method": method, "fill": fill, "step": step,
                "eps": eps, "width": 48, "height": 12, "rays": rays,
                "ray_fraction": rays / (48 * 12), "flip_mean": flip, "share_over_25pct": 0.0}

    rows = [row("cornell", "c1", "refine", 6, 12, "linear", 200, 0.001),
            row("cornell", "c2", "refine", 8, 20, "average", 150, 0.002),    # fewest rays
            row("cornell", "c3", "refine", 16, 40, "linear", 90, 0.5),       # misses target
            row("thin", "t1", "refine", 3, 4, "average", 400, 0.004),
            row("bad", "b1", "refine", 4, 4, "average", 100, 0.9)]           # nothing meets it
    target = QualityTarget(flip_max=0.005, share_over_1pct_max=None)  # these rows have FLIP only
    write_recommendation(path, recommend(rows, target), target, (48, 12))
    return path


def test_from_report_takes_the_recommended_setting(tmp_path):
    rec = _recommendation_file(tmp_path / "recommendation.json")
    out = tmp_path / "rec" / "interp_unit.v"
    r = _cli("--from-report", str(rec), "--scene", "cornell", "-o", str(out))
    assert r.returncode == 0, r.stderr
    params = json.loads((tmp_path / "rec" / "interp_unit.json").read_text())["params"]
    assert {k: params[k] for k in ("width", "height", "step", "eps", "fill")} == \
        {"width": 48, "height": 12, "step": 8, "eps": 20, "fill": "average"}
    text, _ = generate(UnitParams(48, 12, 8, 20, "average"))
    assert out.read_text() == text
    assert "overrides" not in r.stderr


def test_from_report_explicit_flags_override_the_file(tmp_path):
    rec = _recommendation_file(tmp_path / "recommendation.json")
    out = tmp_path / "o" / "interp_unit.v"
    r = _cli("--from-report", str(rec), "--scene", "thin", "--step", "5", "--eps-port",
             "--width", "48", "-o", str(out))
    assert r.returncode == 0, r.stderr
    params = json.loads((tmp_path / "o" / "interp_unit.json").read_text())["params"]
    assert (params["step"], params["eps"], params["fill"], params["width"]) == \
        (5, None, "average", 48)
    assert "--step 5 overrides the report's step = 3" in r.stderr
    assert "--eps port overrides the report's eps = 4" in r.stderr
    assert "width" not in r.stderr.split("wrote")[0]     # same value: not an override


@pytest.mark.parametrize("extra, needle", [
    (["--scene", "nosuch"], "it has: bad, cornell, thin"),
    (["--scene", "bad"], "met the target"),
    ([], "--from-report FILE and --scene NAME go together"),
    (["--scene", "cornell", "--step", "65"], "1..64"),
])
def test_from_report_refusals(extra, needle, tmp_path):
    rec = _recommendation_file(tmp_path / "recommendation.json")
    r = _cli("--from-report", str(rec), *extra, "-o", str(tmp_path / "x.v"))
    assert r.returncode == 2 and needle in r.stderr, r.stderr
    assert not (tmp_path / "x.v").exists()


def test_without_a_report_the_setting_flags_are_required(tmp_path):
    r = _cli("--width", "8", "--height", "2", "--fill", "average", "-o", str(tmp_path / "x.v"))
    assert r.returncode == 2
    assert "missing --step, --eps or --eps-port" in r.stderr
    r = _cli("--scene", "cornell", "--width", "8", "-o", str(tmp_path / "x.v"))
    assert r.returncode == 2 and "go together" in r.stderr


def test_ecp5_flow_takes_id_bits():
    from gen.resources.ecp5_format import _config_line
    from gen.resources.ecp5_pnr import _config, build_parser
    config = _config(build_parser().parse_args(["--id-bits", "11"]))
    assert config["id_bits"] == 11 and "id_bits=11" in _config_line(config)
    assert "id_bits" not in _config(build_parser().parse_args([]))


def test_no_rw_check_kept_on_the_memories_marked_in_the_rtlil():
    """``write_verilog -noattr`` drops attributes; ``mark_collision_free`` puts back
    ``no_rw_check`` on the declaration of each memory the RTLIL marks (escaped name or
    not), no other, and refuses a marked memory it cannot find."""
    rtlil = "\n".join([
        '  attribute \\hdlname "a b"', "  attribute \\no_rw_check 1",
        '  attribute \\ram_style "block"', "  memory width 8 size 16 \\a.b",
        '  attribute \\ram_style "block"', "  memory width 8 size 16 \\c.d",
        "  attribute \\no_rw_check 1", "  memory width 1 size 4 \\plain"])
    verilog = "\n".join(["  reg [7:0] \\a.b  [15:0];", "  reg [7:0] \\c.d  [15:0];",
                          "  reg plain [3:0];", "  reg [7:0] \\a.b.x ;"])
    assert mark_collision_free(rtlil, verilog).split("\n") == [
        "  (* no_rw_check *) reg [7:0] \\a.b  [15:0];", "  reg [7:0] \\c.d  [15:0];",
        "  (* no_rw_check *) reg plain [3:0];", "  reg [7:0] \\a.b.x ;"]
    with pytest.raises(RuntimeError, match="c.d marked no_rw_check: found 0"):
        mark_collision_free(rtlil.replace("ram_style", "no_rw_check"), verilog.replace("c.d", "e"))
