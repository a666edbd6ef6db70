"""The formal flow (``python -m formal``, ``make formal``) at a small depth.

The full checks (BMC to depth 20-24, covers of a whole frame) take minutes and
run in ``make formal``; here every property group is model-checked to a
shallow depth so a broken wrapper, runner or tool set-up fails CI, and two
deliberately wrong expectations are shown to fail (the assertions are live).
"""

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
if str(REPO) not in sys.path:               # formal/ is not an installed package
    sys.path.insert(0, str(REPO))

from formal.runner import CHECKS, SMALL, Check, run_check, write_check  # noqa: E402
from formal.unit_properties import GROUPS  # noqa: E402

PROPS = tuple(g for g in GROUPS if g != "cover")


def _bmc(tmp_path, name, depth, **kw):
    check = Check(name, SMALL, tasks=(("bmc", "bmc", depth, "smtbmc yices"),), **kw)
    job = write_check(check, str(tmp_path))
    return run_check(job, "bmc", timeout=300)


def test_every_property_holds_to_a_shallow_depth(tmp_path):
    status, _, log = _bmc(tmp_path, "shallow", 10, groups=PROPS)
    assert status == "PASS", log


def test_stray_properties_hold_to_a_shallow_depth(tmp_path):
    status, _, log = _bmc(tmp_path, "shallow_strays", 10, strays=True,
                          groups=("errors", "fb_order", "reset"))
    assert status == "PASS", log


@pytest.mark.parametrize("mutate, strays, group", [("rays", False, "rays"),
                                                   ("errors", True, "errors")])
def test_wrong_expectations_are_found(tmp_path, mutate, strays, group):
    """Vacuity checks: with a deliberately wrong expectation (no ray is ever requested;
    strays are not counted) the solver must find a counterexample, so the environment
    does drive the unit and the assertions are live."""
    status, _, log = _bmc(tmp_path, f"mutant_{mutate}", 8, strays=strays, groups=(group,),
                          mutate=mutate)
    assert status == "FAIL"
    assert "Assert failed" in log and "unit_properties.py" in log


def test_checks_cover_every_group_and_a_whole_frame():
    groups = {g for c in CHECKS for g in c.groups}
    assert groups == set(GROUPS)
    covers = [c for c in CHECKS if c.tasks[0][1] == "cover"]
    assert covers and all(c.tasks[0][2] >= 40 for c in covers)  # a frame needs >= 36 cycles
    assert all(t[2] >= 20 for c in CHECKS for t in c.tasks if c.name != "stray_errors")
    assert all(t[2] >= 16 for c in CHECKS for t in c.tasks)


def test_cli_lists_the_checks():
    r = subprocess.run([sys.executable, "-m", "formal", "--list"], cwd=REPO,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0
    assert [line.split()[0] for line in r.stdout.splitlines()] == [c.name for c in CHECKS]


@pytest.mark.parametrize("strays", [False, True])
def test_wrapper_elaborates_to_rtlil_with_its_properties(tmp_path, strays):
    check = Check("il", SMALL, strays=strays, tasks=(("bmc", "bmc", 20, "smtbmc yices"),))
    job = Path(write_check(check, str(tmp_path)))
    il = (job / "props.il").read_text()
    assert il.count("cell $check") >= 20
    sby = (job / "props.sby").read_text()
    assert "mode bmc" in sby and "depth 20" in sby and "smtbmc yices" in sby


def test_a_timeout_ends_sby_and_its_solver(tmp_path):
    import os
    check = Check("slow", SMALL, groups=("rays",), tasks=(("bmc", "bmc", 40, "smtbmc yices"),))
    job = write_check(check, str(tmp_path))
    status, _, _ = run_check(job, "bmc", timeout=5)
    assert status == "TIMEOUT"
    import time
    deadline = time.monotonic() + 20        # SIGTERMed solvers may take a moment to exit
    while True:
        left = []
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                if os.readlink(f"/proc/{pid}/cwd").startswith(str(tmp_path)):
                    left.append(pid)
            except OSError:
                pass
        if not left or time.monotonic() > deadline:
            break
        time.sleep(0.5)
    assert not left, f"processes left running in the job folder: {left}"
