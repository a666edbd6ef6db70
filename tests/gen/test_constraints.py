"""The UCF, XDC and FuseSoC core match the generated top level."""

import re
from pathlib import Path

import pytest
import yaml

from gen import fusesoc_generator as fg
from gen import verilog as genv

ROOT = Path(__file__).resolve().parents[2]
UCF = ROOT / "constraints" / "interp_unit_xc2v6000.ucf"
XDC = ROOT / "constraints" / "interp_unit_xc7vx485t.xdc"
CORE = ROOT / "interpix.core"

DEFAULT = {"width": 1024, "height": 768, "step": 5, "eps": None, "fill": "linear"}


@pytest.fixture(scope="module")
def ports():
    text, info = genv.generate(DEFAULT)
    found = genv.port_list(text)
    assert found, "no ports parsed from the generated Verilog"
    return found


def _constraint_lines(text):
    """Lines of a constraint file, placeholder ``#PIN`` lines uncommented, comments dropped."""
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("#PIN "):
            yield line[len("#PIN "):]
        elif not line.startswith("#"):
            yield line


def ucf_nets(text):
    """Port names of every NET statement, placeholder pin lines included, buses stripped."""
    names = set()
    for line in _constraint_lines(text):
        for name in re.findall(r'\bNET\s+"([^"]+)"', line):
            if name != "*":                   # a wildcard over all nets names no port
                names.add(re.sub(r"<[^>]*>$", "", name))
    return names


def xdc_ports(text):
    """Port names inside every ``get_ports``, placeholder lines included, buses stripped."""
    names = set()
    for line in _constraint_lines(text):
        for arg in re.findall(r"\[get_ports\s+(\{[^}]*\}|[^\]\s]+)", line):
            if arg.startswith("-filter") or arg == "*":
                continue
            for name in arg.strip("{}").split():
                names.add(re.sub(r"\[[^\]]*\]$", "", name))
    return names


def test_parsers_read_what_they_should():
    assert ucf_nets('NET "clk" TNM_NET = "x";\n#PIN NET "eps<*>" LOC = "<P>";\n# NET "no"\n'
                    '#PIN NET "*" IOSTANDARD = X;') == {"clk", "eps"}
    assert xdc_ports("create_clock -period 1 [get_ports clk]\n"
                     "#PIN set_property X Y [get_ports {m_fb_addr[*]}]\n# [get_ports no]") == \
        {"clk", "m_fb_addr"}


def test_ucf_ports_exist(ports):
    named = ucf_nets(UCF.read_text())
    assert named - set(ports) == set()
    assert named == set(ports)            # every port has its placeholder pin line


def test_xdc_ports_exist(ports):
    named = xdc_ports(XDC.read_text())
    assert named - set(ports) == set()
    assert named == set(ports)


def test_bus_widths_match(ports):
    # the placeholder comments give each bus's width for the default configuration
    for text, pattern in ((UCF.read_text(), r'NET "(\w+)<\*>".*# (\d+) bits'),
                          (XDC.read_text(), r"get_ports \{(\w+)\[\*\]\}\].*# (\d+) bits")):
        buses = dict(re.findall(pattern, text))
        assert buses
        for name, width in buses.items():
            assert ports[name][1] == int(width), name
        assert {n for n, (_, w) in ports.items() if w > 1} == set(buses)


def test_clock_is_90_mhz():
    ucf = UCF.read_text()
    assert re.search(r'^NET "clk" TNM_NET = "TN_clk";', ucf, re.M)
    period = re.search(r'^TIMESPEC "TS_clk" = PERIOD "TN_clk" ([\d.]+) ns', ucf, re.M)
    assert period and 1000 / float(period.group(1)) == pytest.approx(90, abs=0.01)
    xdc = XDC.read_text()
    clock = re.search(r"^create_clock -name clk -period ([\d.]+) \[get_ports clk\]", xdc, re.M)
    assert clock and 1000 / float(clock.group(1)) == pytest.approx(90, abs=0.01)


def test_no_real_pins():
    # pins are placeholders: no active LOC / PACKAGE_PIN statement
    for line in UCF.read_text().splitlines():
        assert not (re.search(r"\bLOC\b", line) and not line.startswith("#"))
    for line in XDC.read_text().splitlines():
        assert not (re.search(r"PACKAGE_PIN", line) and not line.startswith("#"))


def test_fusesoc_core():
    text = CORE.read_text()
    assert text.startswith("CAPI=2:\n")
    core = yaml.safe_load(text)
    assert re.fullmatch(r"[\w.-]+:[\w.-]+:[\w.-]+:\d+\.\d+\.\d+", core["name"])
    files = {f for fs in core["filesets"].values() for f in fs["files"]}
    for f in files:
        assert (ROOT / f).is_file(), f
    assert {"constraints/" + UCF.name, "constraints/" + XDC.name} <= files
    # the RTL is generated during the build (tests/gen/test_fusesoc.py runs it), never listed
    assert not any(f.endswith(".v") for f in files)
    gen = core["generators"]["interp_unit_gen"]
    assert (ROOT / gen["command"]).is_file() and gen["interpreter"] == "python3"
    for name, inst in core["generate"].items():
        assert inst["generator"] in core["generators"], name
        fg.unit_params(inst["parameters"])            # valid generator parameters
    assert core["generate"]["default_unit"]["parameters"] == {**DEFAULT, "eps": "port"}
    # a dependent core takes the default target: it must not generate a unit of its own
    assert not core["targets"]["default"].get("generate")
    assert not core["targets"]["default"].get("filesets")
    for name, target in core["targets"].items():
        assert target["toplevel"] == genv.TOP_NAME, name
        for fs in target.get("filesets", []):
            assert fs in core["filesets"], (name, fs)
        for g in target.get("generate", []):
            assert g in core["generate"], (name, g)
        if name != "default":
            assert target.get("generate") == ["default_unit"], name
    ise = core["targets"]["synth_xc2v6000"]["tools"]["ise"]
    assert (ise["family"], ise["device"]) == ("Virtex2", "xc2v6000")
    assert core["targets"]["synth_xc7vx485t"]["tools"]["vivado"]["part"].startswith("xc7vx485t")
