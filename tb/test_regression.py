"""The co-simulation regression: one pytest test per parameter set (``make sim``).

Each test emits the unit's Verilog for its parameter set, builds it in the
simulator chosen by ``SIM`` (Icarus by default, or Verilator), traces the
frames it needs in advance (cached per session), and runs its cocotb tests;
a failing cocotb test fails the pytest test with the reason. The coverage of
every run is merged and reported at the end of the session (``tb/conftest.py``).
"""

from __future__ import annotations

import shutil

import pytest

from tb.frames import scene_frame, scene_ids
from tb.regression_cases import selected_cases, selected_sim
from tb.runner import build_unit, run_tests

__all__ = []

CASES = selected_cases()


def scenario_of(case) -> dict:
    """The cocotb configuration of a case, with scene frames (and, for a unit with
    ``id_bits``, their Embree ID words) traced in advance."""
    frames = []
    id_bits = dict(case.unit.extra).get("id_bits", 0)
    for i, source in enumerate(case.frames):
        spec = {"source": source}
        if source != "random":       # a tracer scene (built-in or a real mesh)
            spec["path"] = str(scene_frame(source, case.unit.width, case.unit.height))
            if id_bits:
                spec["ids_path"] = str(scene_ids(source, case.unit.width, case.unit.height))
        else:
            spec["seed"] = case.seed * 1000 + i
            if id_bits:
                spec["ids_seed"] = case.seed * 1000 + 500 + i
        frames.append(spec)
    return {"frames": frames, "eps_values": list(case.eps_values), "timing": dict(case.timing)}


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_cosim(case, coverage_dir):
    """Build the unit of ``case`` and pass every one of its cocotb tests."""
    sim = selected_sim()
    build = build_unit(case.unit, sim)
    outcomes = run_tests(build, scenario_of(case), testcases=list(case.tests), seed=case.seed,
                         run_name=f"run_{case.name}")
    assert outcomes and all(o.passed for o in outcomes)
    cov = build.build_dir / f"run_{case.name}" / "coverage.json"
    assert cov.exists(), f"the cocotb run of {case.name} wrote no coverage"
    shutil.copy(cov, coverage_dir / f"{sim}_{case.name}.json")
