"""Tests of the resource report machinery (gen.resources, its devices and resource sweep).

The arithmetic (classification, shares, SaarCOR line, timing model) is checked
on hand-built inputs whose answers are worked out in the test; the synthesis
path is checked on a small configuration of the real unit in
``tests/gen/test_resources_synth.py``.
"""

import json

import pytest

from gen import resources as R
from gen.resources import cli as RC
from gen.resources import timing as RT
from gen.resources.devices import DEVICES, SAARCOR, Device, HostUsage, device_for_family
from gen.resources.resource_sweep import point_key, sweep_points


# ---- device table ------------------------------------------------------------------------

def test_device_table_figures_of_issue():
    v2 = DEVICES["xc2v"]
    assert (v2.name, v2.luts, v2.ffs, v2.brams, v2.mults) == ("XC2V6000", 67_584, 67_584, 144, 144)
    assert (v2.lut_inputs, v2.bram_name, v2.mult_name) == (4, "RAMB16", "MULT18X18")
    v7 = DEVICES["xc7"]
    assert (v7.name, v7.luts, v7.ffs, v7.brams, v7.mults) == ("XC7VX485T", 303_600, 607_200, 1_030, 2_800)
    for d in DEVICES.values():
        assert set(d.sources) >= {"luts", "ffs", "brams", "mults"}
        assert all(len(text) > 20 for text in d.sources.values())


def test_saarcor_headroom():
    assert SAARCOR.logic_headroom == pytest.approx(0.44)
    assert SAARCOR.memory_headroom == pytest.approx(0.22)
    assert SAARCOR.clock_mhz == 90
    assert SAARCOR.device == DEVICES["xc2v"].name


def test_device_rejects_bad_figures():
    with pytest.raises(ValueError, match="luts"):
        Device("X", "xc2v", 4, 0, 1, "B", 1, 18, "M", 1, 1, {"LUT": 2})
    with pytest.raises(ValueError, match="lut_inputs"):
        Device("X", "xc2v", 5, 1, 1, "B", 1, 18, "M", 1, 1, {"LUT": 2})
    with pytest.raises(ValueError, match="slices"):
        Device("X", "xc2v", 4, 1, 1, "B", 1, 18, "M", 1, 0, {"LUT": 2})
    with pytest.raises(ValueError, match="memory"):
        HostUsage("H", "X", 0.5, 1.5, 90, "s")
    with pytest.raises(ValueError, match="family"):
        device_for_family("xc3s")


# ---- classification ----------------------------------------------------------------------

def test_classify_virtex2_cells():
    cells = {"LUT1": 2, "LUT2": 3, "LUT4": 5, "INV": 1, "FDRE": 7, "FDSE": 1, "MUXCY": 4,
             "XORCY": 4, "MULT_AND": 1, "MUXF5": 6, "MUXF6": 2, "RAMB16_S36_S36": 1,
             "RAMB16_S9_S9": 3, "MULT18X18": 2, "RAM64X1D": 1, "RAM16X1S": 2, "SRL16E": 3,
             "$scopeinfo": 9, "FOO": 2}
    c = R.classify_cells(cells, 4)
    assert c.lut == 2 + 3 + 5 + 1
    assert c.lutram == 8 + 2 * 1 + 3 * 1          # RAM64X1D = 8 LUT4, RAM16X1S = 1, SRL16E = 1
    assert c.luts_total == 11 + 13
    assert c.ff == 8
    assert c.carry == 9
    assert c.muxf == 8
    assert c.bram == 4
    assert c.mult == 2
    assert c.other == {"FOO": 2}                  # unknown cells are kept, never dropped
    assert c.by_type["$scopeinfo"] == 9


def test_classify_virtex7_cells():
    c = R.classify_cells({"LUT6": 10, "CARRY4": 3, "RAMB36E1": 2, "RAMB18E1": 3, "DSP48E1": 1,
                          "RAM64X1D": 2, "SRLC32E": 1, "FDRE": 4}, 6)
    assert c.lut == 10 and c.lutram == 2 * 2 + 1
    assert c.bram == pytest.approx(3.5)           # a RAMB18 is half a RAMB36
    assert (c.carry, c.mult, c.ff) == (3, 1, 4)


def test_classify_rejects_bad_input():
    with pytest.raises(ValueError, match="lut_inputs"):
        R.classify_cells({}, 5)
    with pytest.raises(ValueError, match="LUT4"):
        R.classify_cells({"LUT4": -1}, 4)


def test_slice_bound():
    # Virtex-II: one MUXF5 and one MUXFX per slice, two LUTs
    c = R.classify_cells({"LUT4": 100, "MUXF5": 80, "MUXF6": 30, "MUXF7": 20, "FDRE": 10}, 4)
    assert R.slice_bound(c, DEVICES["xc2v"]) == (80, "MUXF5")
    c = R.classify_cells({"LUT4": 101, "MUXF5": 3, "FDRE": 10}, 4)
    assert R.slice_bound(c, DEVICES["xc2v"]) == (51, "LUT")
    # 7-series: eight flip-flops, four LUTs per slice
    c = R.classify_cells({"LUT6": 10, "FDRE": 100, "CARRY4": 2}, 6)
    assert R.slice_bound(c, DEVICES["xc7"]) == (13, "FF")
    share = R.device_share(c, DEVICES["xc7"])
    assert share.slices == pytest.approx(13 / 75_900)


# ---- shares and the SaarCOR line ---------------------------------------------------------

def _counts(luts=0, brams=0, ffs=0, mults=0):
    return R.CellCounts(lut=luts, ff=ffs, bram=brams, mult=mults)


def test_share_and_host_line():
    v2 = DEVICES["xc2v"]
    fit = R.host_fit(_counts(luts=2000, brams=8), v2)
    assert fit.logic_total == pytest.approx(0.56 + 2000 / 67_584)
    assert fit.memory_total == pytest.approx(0.78 + 8 / 144)
    assert fit.logic_margin == pytest.approx(0.44 - 2000 / 67_584)
    assert fit.fits and fit.goal_met                 # 2.96% LUTs, 8 RAMB16
    assert not R.host_fit(_counts(luts=2100, brams=8), v2).goal_met      # 3.11% LUTs
    assert R.host_fit(_counts(luts=100, brams=16), v2).goal_met          # the RAMB16 edge
    assert not R.host_fit(_counts(luts=100, brams=17), v2).goal_met


def test_headroom_boundaries():
    v2 = DEVICES["xc2v"]
    # 44% of 67,584 is 29,736.96: 29,736 LUTs fit, 29,737 do not
    assert R.host_fit(_counts(luts=29_736), v2).fits
    assert not R.host_fit(_counts(luts=29_737), v2).fits
    # 22% of 144 is 31.68: 31 RAMB16 fit, 32 do not
    assert R.host_fit(_counts(brams=31), v2).fits
    bad = R.host_fit(_counts(brams=32), v2)
    assert not bad.fits and bad.memory_margin < 0


def test_host_fit_needs_host_device():
    with pytest.raises(ValueError, match="XC2V6000"):
        R.host_fit(_counts(), DEVICES["xc7"])


def test_paper_n_pe():
    # 1024 pixels, segments of l_segm = 4 interpolated pixels (s = 5): 5x fewer PEs
    assert R.paper_n_pe(1024, 5) == pytest.approx(1024 / 5)
    assert R.paper_n_pe(2048, 2) == 1024
    assert R.paper_n_pe(None, 5) is None


# ---- logic depth on hand-made netlists -------------------------------------------------

def _cell(ctype, conns, dirs, params=None):
    return {"type": ctype, "parameters": params or {}, "port_directions": dirs,
            "connections": conns}


_FF = {"C": "input", "CE": "input", "D": "input", "R": "input", "Q": "output"}
_L2 = {"I0": "input", "I1": "input", "O": "output"}
_MUXCY = {"CI": "input", "DI": "input", "S": "input", "O": "output"}


def _netlist(cells, ports=None, names=None):
    netnames = {name: {"hide_name": 0, "bits": bits} for name, bits in (names or {}).items()}
    return {"modules": {"top": {"attributes": {"top": "00000000000000000000000000000001"},
                                "ports": ports or {"clk": {"direction": "input", "bits": [1]}},
                                "cells": cells, "netnames": netnames}}}


def test_depth_two_luts_between_registers():
    m = R.DELAY_MODELS["xc2v"]
    cells = {
        "ff_a": _cell("FDRE", {"C": [1], "CE": ["1"], "R": ["0"], "D": [20], "Q": [10]}, _FF),
        "lut1": _cell("LUT2", {"I0": [10], "I1": [10], "O": [11]}, _L2),
        "lut2": _cell("LUT2", {"I0": [11], "I1": [10], "O": [12]}, _L2),
        "ff_b": _cell("FDRE", {"C": [1], "CE": ["1"], "R": ["0"], "D": [12], "Q": [20]}, _FF),
    }
    d = R.logic_depth(_netlist(cells, names={"a": [10], "b": [20]}), "xc2v")
    assert d.lut_levels == 2 and d.critical_lut_levels == 2
    # two routed LUT levels; the last LUT feeds its own slice's flip-flop without a net
    assert d.critical_ns == pytest.approx(m.t_cko + 2 * (m.t_net + m.t_lut) + m.t_setup)
    assert d.fmax_mhz == pytest.approx(1000 / d.critical_ns)
    assert d.critical_cells == ["FDRE", "LUT2", "LUT2"]
    assert d.critical_from == "a" and d.critical_to.startswith("<bit 12>") and "FDRE b" in d.critical_to
    assert d.cells_on_longest == 2


def test_depth_carry_chain_uses_dedicated_wires():
    m = R.DELAY_MODELS["xc2v"]
    cells = {"ff": _cell("FDRE", {"C": [1], "CE": ["1"], "R": ["0"], "D": [40], "Q": [10]}, _FF),
             "lut": _cell("LUT2", {"I0": [10], "I1": [10], "O": [11]}, _L2)}
    ci = "0"
    for k in range(8):                               # an 8-bit MUXCY chain selected by the LUT
        cells[f"cy{k}"] = _cell("MUXCY", {"CI": [ci], "DI": ["0"], "S": [11], "O": [30 + k]},
                                _MUXCY)
        ci = 30 + k
    cells["xor"] = _cell("XORCY", {"CI": [ci], "LI": [11], "O": [39]},
                         {"CI": "input", "LI": "input", "O": "output"})
    cells["ff2"] = _cell("FDRE", {"C": [1], "CE": ["1"], "R": ["0"], "D": [39], "Q": [40]}, _FF)
    d = R.logic_depth(_netlist(cells), "xc2v")
    assert d.lut_levels == 1                          # carry cells are not LUT levels
    assert d.cells_on_longest == 10
    # one routed net into the LUT; LUT -> MUXCY.S, the chain, XORCY and its FF are dedicated
    assert d.critical_ns == pytest.approx(m.t_cko + m.t_net + m.t_lut + m.t_carry_in
                                          + 7 * m.t_carry_bit + m.t_xor + m.t_setup)
    assert d.critical_cells == ["FDRE", "LUT2"] + ["MUXCY"] * 8 + ["XORCY"]


def test_dedicated_wire_rules():
    assert RT._dedicated("LUT4", "muxf5") and RT._dedicated("MUXF5", "muxf6")
    assert not RT._dedicated("MUXF8", "muxf8")        # no dedicated MUXF8 -> MUXF8 wire
    assert RT._dedicated("MUXCY", "carry") and not RT._dedicated("LUT3", "carry")
    assert RT._dedicated("LUT2", "ff") and not RT._dedicated("FDRE", "ff")
    assert not RT._dedicated("LUT2", None)
    with pytest.raises(ValueError, match="wire"):
        RT._dedicated("LUT2", "bus")


def test_depth_finds_combinational_loop():
    cells = {"a": _cell("LUT2", {"I0": [10], "I1": [11], "O": [11]}, _L2),
             "b": _cell("LUT2", {"I0": [11], "I1": [10], "O": [12]}, _L2),
             "c": _cell("LUT2", {"I0": [12], "I1": [10], "O": [10]}, _L2)}
    with pytest.raises(ValueError, match="loop"):
        R.logic_depth(_netlist(cells), "xc2v")


def test_depth_counts_input_to_output_paths():
    m = R.DELAY_MODELS["xc7"]
    ports = {"i": {"direction": "input", "bits": [5]}, "o": {"direction": "output", "bits": [6]}}
    cells = {"inv": _cell("INV", {"I": [5], "O": [6]}, {"I": "input", "O": "output"})}
    d = R.logic_depth(_netlist(cells, ports=ports), "xc7")
    assert d.lut_levels == 1
    # inputs and outputs are taken as registered in the host
    assert d.critical_ns == pytest.approx(m.t_cko + m.t_net + m.t_lut + m.t_net + m.t_setup)


# ---- report rendering and CLI logic ------------------------------------------------------

def _fake_result(family, counts):
    depth = R.LogicDepth(lut_levels=7, critical_ns=9.5, critical_lut_levels=6,
                         critical_cells=["FDRE", "LUT4"], critical_from="a", critical_to="b",
                         fmax_mhz=1000 / 9.5, model=R.DELAY_MODELS[family], cells_on_longest=12)
    return R.SynthResult(family=family, device=DEVICES[family], top="interp_unit", counts=counts,
                         depth=depth, seconds=1.0, log="", ports={})


def test_report_outputs_agree():
    c = R.classify_cells({"LUT4": 1000, "FDRE": 500, "RAMB16_S36_S36": 3}, 4)
    report = R.build_report(dict(R.DEFAULT_CONFIG), {"top": "interp_unit"},
                            [_fake_result("xc2v", c)])
    data = json.loads(R.report_json(report))
    fam = data["families"]["xc2v"]
    assert fam["counts"]["luts_total"] == 1000 and fam["counts"]["bram"] == 3
    assert fam["share"]["luts"] == pytest.approx(1000 / 67_584)
    assert data["saarcor"]["fits"] is True and data["saarcor"]["goal_met"] is True
    assert data["paper_n_pe"] == pytest.approx(1024 / 5)
    text = R.format_table(report)
    md = R.format_markdown(report)
    for out in (text, md):
        assert "1.48%" in out                      # 1000 / 67,584
        assert "57.48%" in out                     # 56% + 1.48%
        assert "80.08%" in out                     # 78% + 3/144
        assert "FITS" in out and "105 MHz" in out  # 1000 / 9.5 ns
    assert "| XC2V6000 | 67,584 LUT4" in md        # device table with its source


def test_cli_check_headroom_fails_when_unit_too_big(monkeypatch, tmp_path):
    huge = R.classify_cells({"LUT4": 30_000, "RAMB16_S36_S36": 2}, 4)   # 44.4% of the LUTs
    monkeypatch.setattr(RC, "_generate", lambda config: ("module interp_unit(); endmodule",
                                                        {"top": "interp_unit"}))
    monkeypatch.setattr(RC, "synthesize", lambda *a, **k: _fake_result("xc2v", huge))
    assert RC.main(["--family", "xc2v", "--out", str(tmp_path), "--check-headroom"]) == 1
    assert RC.main(["--family", "xc2v", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "resources.json").read_text())
    assert data["saarcor"]["fits"] is False
    assert "DOES NOT FIT" in (tmp_path / "resources.md").read_text()


def test_cli_takes_the_generator_flags():
    from gen import verilog as genv
    ours = {o for a in RC.build_parser()._actions for o in a.option_strings}
    theirs = {o for a in genv._build_parser()._actions for o in a.option_strings}
    assert theirs <= ours
    assert {"--family", "--out", "--check-headroom"} <= ours


def test_cli_defaults_to_issue_configuration():
    args = RC.build_parser().parse_args([])
    config = RC._resolved_config(RC.config_from_args(args))
    assert (config["width"], config["height"], config["step"]) == (1024, 768, 5)
    assert config["eps"] is None and config["fill"] == "linear"
    args = RC.build_parser().parse_args(["--eps", "12", "--fill", "average", "--lanes", "1"])
    config = RC._resolved_config(RC.config_from_args(args))
    assert (config["eps"], config["fill"], config["lanes"]) == (12, "average", 1)


def test_cli_bad_parameter_names_it(capsys):
    with pytest.raises(SystemExit) as exc:
        RC.main(["--step", "0", "--no-depth"])
    assert exc.value.code == 2
    assert "step" in capsys.readouterr().err


def test_cli_check_needs_xc2v(capsys):
    with pytest.raises(SystemExit):
        RC.main(["--family", "xc7", "--check-headroom"])
    assert "xc2v" in capsys.readouterr().err


# ---- sweep points --------------------------------------------------------------------------

def test_sweep_axes_points():
    pts = sweep_points("axes")
    keys = {point_key(p) for p in pts}
    assert len(keys) == len(pts)                    # no duplicates
    # per fill: 5 widths + 5 steps + 2 lanes, minus the default counted three times
    assert len(pts) == 2 * (5 + 5 + 2 - 2)
    widths = {p["width"] for p in pts if p["step"] == 5 and p["lanes"] == 2}
    assert widths == {256, 512, 1024, 2048, 4096}
    assert {p["step"] for p in pts if p["width"] == 1024} == {2, 3, 4, 5, 8}
    assert len(sweep_points("full")) == 5 * 5 * 2 * 2
    with pytest.raises(ValueError, match="grid"):
        sweep_points("diagonal")


def _sweep_row(width, step, fill, luts, brams):
    c = R.classify_cells({"LUT4": luts, "FDRE": 10, "RAMB16_S36_S36": brams}, 4)
    share = R.device_share(c, DEVICES["xc2v"]).as_dict()
    fit = R.host_fit(c, DEVICES["xc2v"])
    return {"config": dict(R.DEFAULT_CONFIG, width=width, step=step, fill=fill, lanes=2),
            "family": "xc2v", "luts": c.luts_total, "ffs": 10, "brams": brams, "mults": 0,
            "share": share, "lut_levels": 5, "fmax_mhz": 80.0, "synth_seconds": 1.0,
            "fits": fit.fits, "n_pe": R.paper_n_pe(width, step)}


def test_sweep_table_and_plots(tmp_path):
    from gen.resources.resource_sweep import format_sweep_markdown, format_sweep_table, plot_sweep
    rows = [_sweep_row(w, 5, f, 1000 + w, 2 + w // 1024) for w in (256, 1024, 4096)
            for f in ("average", "linear")]
    rows += [_sweep_row(1024, s, "linear", 3000 // s, 4) for s in (2, 8)]
    rows.append({"config": dict(R.DEFAULT_CONFIG, width=512, step=3, fill="average", lanes=1),
                 "family": "xc2v", "error": "yosys failed", "n_pe": R.paper_n_pe(512, 3)})
    text = format_sweep_table(rows)
    lines = text.splitlines()
    assert "N_PE" in lines[0] and len(lines) == 1 + len(rows)
    assert "204.8" in text and "512.0" in text and "170.7" in text     # W / s beside each row
    assert "error" in lines[-1]
    md = format_sweep_markdown(rows, ["xc2v/luts_vs_width.png"])
    assert "![xc2v/luts_vs_width.png](xc2v/luts_vs_width.png)" in md
    written = plot_sweep(rows, tmp_path, "xc2v")
    assert written == ["luts_vs_width.png", "bram_vs_width.png", "luts_vs_step.png",
                       "bram_vs_step.png"]
    for name in written:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
