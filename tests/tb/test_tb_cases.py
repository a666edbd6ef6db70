"""The default co-simulation regression covers what issue 4 asks for."""

import pytest

from tb.regression_cases import ALL_TESTS, DEFAULT_CASES, LONG_CASES, Case, selected_cases, selected_sim
from tb.runner import UnitConfig


def _eps_values(case):
    return set(case.eps_values) if case.unit.eps is None else {case.unit.eps}


def test_default_set_spans_scenes_eps_steps_and_fills():
    frames = {f for c in DEFAULT_CASES for f in c.frames}
    assert {"cornell", "spheres", "thin", "random"} <= frames
    eps = set().union(*(_eps_values(c) for c in DEFAULT_CASES))
    assert {0, 1, 255, 256} <= eps
    steps = {c.unit.step for c in DEFAULT_CASES}
    assert {1, 2, 5} <= steps
    assert any(c.unit.step >= c.unit.width for c in DEFAULT_CASES)
    assert {c.unit.fill for c in DEFAULT_CASES} == {"average", "linear"}
    assert any(c.unit.eps is None for c in DEFAULT_CASES) and any(c.unit.eps is not None for c in DEFAULT_CASES)
    assert any(c.unit.base for c in DEFAULT_CASES)


def test_every_cocotb_test_runs_somewhere():
    ran = {t for c in DEFAULT_CASES for t in c.tests}
    assert ran == set(ALL_TESTS)


def test_case_names_and_builds_are_unique():
    names = [c.name for c in DEFAULT_CASES + LONG_CASES]
    assert len(names) == len(set(names))
    keys = [c.unit.key for c in DEFAULT_CASES + LONG_CASES]
    assert len(keys) == len(set(keys))


def test_long_cases_are_320x240_and_only_with_sim_long(monkeypatch):
    assert all((c.unit.width, c.unit.height) == (320, 240) for c in LONG_CASES)
    monkeypatch.delenv("SIM_LONG", raising=False)
    assert selected_cases() == list(DEFAULT_CASES)
    monkeypatch.setenv("SIM_LONG", "1")
    assert selected_cases() == list(DEFAULT_CASES) + list(LONG_CASES)


def test_sim_selection(monkeypatch):
    monkeypatch.delenv("SIM", raising=False)
    assert selected_sim() == "icarus"
    monkeypatch.setenv("SIM", "verilator")
    assert selected_sim() == "verilator"
    monkeypatch.setenv("SIM", "questa")
    with pytest.raises(ValueError, match="SIM"):
        selected_sim()


def test_case_rejects_unknown_cocotb_test():
    with pytest.raises(ValueError, match="test_nothing"):
        Case("x", UnitConfig(8, 4, 2), tests=("test_nothing",))
