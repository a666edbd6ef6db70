"""gen.verilog with the staggered grid: left out entirely at ``stagger = 0``, lint-clean at 1."""

import json

import pytest

from gen.verilog import generate, port_list
from hdl.grid_issuer import GridIssuer
from hdl.params import UnitParams
from hdl.return_router import ReturnRouter
from test_gen_verilog import _cli

BASE = dict(width=23, height=7, step=5, eps=None, fill="linear")
#: Registers that only the staggered grid has (issuer's slot table, launcher's count-down
#: grid sizes and the offset of row y + R).
STAGGER_NETS = ("rowctl.issuer.off0", "rowctl.launcher.gleft0", "rowctl.launcher.lo_next")


def test_stagger_zero_has_no_stagger_logic_and_the_same_ports():
    v0, info0 = generate(UnitParams(**BASE))
    v1, info1 = generate(UnitParams(**BASE, stagger=1))
    assert port_list(v0) == port_list(v1)            # nothing changes at the ports
    for net in STAGGER_NETS:
        assert net in v1 and net not in v0, net
    assert "stagger" not in info0["params"] and info1["params"]["stagger"] == 1
    # the parts: no offset table between issuer and router at stagger 0
    for stagger in (0, 1):
        p = UnitParams(**BASE, stagger=stagger)
        parts = [GridIssuer(p), ReturnRouter(p)]
        assert [("offsets" in part.signature.members) for part in parts] == [bool(stagger)] * 2
        for part in parts:
            part._MustUse__silence = True        # built only to read the signature


def test_stagger_where_no_row_grid_moves_builds_the_plain_unit():
    # s = 2: (s//2 + 1) * y mod 2 == 0 for every row
    assert generate(UnitParams(**{**BASE, "step": 2}, stagger=1))[0] \
        == generate(UnitParams(**{**BASE, "step": 2}))[0]


def test_cli_stagger_flag(tmp_path):
    args = ["--width", "23", "--height", "7", "--step", "5", "--eps", "8", "--fill", "linear"]
    r = _cli(*args, "--stagger", "1", "-o", str(tmp_path / "a.v"))
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "a.json").read_text())["params"]["stagger"] == 1
    assert STAGGER_NETS[0] in (tmp_path / "a.v").read_text()
    r = _cli(*args, "--stagger", "2", "-o", str(tmp_path / "b.v"))
    assert r.returncode == 2 and "--stagger" in r.stderr and "0, 1" in r.stderr
    assert not (tmp_path / "b.v").exists()


