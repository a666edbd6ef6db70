"""The formal flow (``python -m formal``, ``make formal``): wrapper, runner, mutants, interrupts.

The full checks (BMC past ``done`` with covers of every precondition) run in
``make formal``; here every property group is model-checked to a shallow depth
so a broken wrapper, runner or tool set-up fails CI, each mutant of the
wrapper is shown to be caught, an unreached cover is shown to fail its task,
and an interrupted run is shown to leave no process behind.
"""

import dataclasses
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from formal import GROUPS, UnitProperties, expected_frame
from formal.checks import (BMC, CELLS, CELLS_COLOUR, CELLS_FRAME, CELLS_OUTPUT_SKIP, CHECKS,
                           COLOUR, COLOUR_FRAME,
                           COLOUR_IDS, COLOUR_IDS_FRAME, COLOUR_IDS_WORDS, COLUMN, COLUMN_FRAME,
                           LONG_CHECKS, TINY, TINY_IDS, TINY_TIDS, Check)
from formal.processes import session_members
from formal.runner import cover_steps, run_check, write_check
from hdl import UnitParams

#: A failing assertion of the property wrapper (not of the unit or a library) in a log.
WRAPPER_FILE = re.compile(r"formal/(unit_properties|stray_count)\.py:\d+")

REPO = Path(__file__).resolve().parents[2]


def _run(tmp_path, name, unit, depth, mode="bmc", **kw):
    check = Check(name, unit, tasks=((mode, mode, depth, BMC),), **kw)
    job = write_check(check, str(tmp_path))
    return run_check(job, mode, timeout=600)


def _failed_groups(log):
    """The groups of the assertions a BMC log names as failed (read from the wrapper's source)."""
    import importlib
    import inspect
    groups = set()
    for module, n in re.findall(r"Assert failed in top: \S*formal/(unit_properties|stray_count)\.py:(\d+)", log):
        lines = inspect.getsource(importlib.import_module(f"formal.{module}")).splitlines()
        # the message is on the line of the call or on the next
        groups.add(re.search(r'"([a-z_]+): ', lines[int(n) - 1] + lines[int(n)]).group(1))
    return groups


def test_every_property_holds_to_a_shallow_depth(tmp_path):
    groups = tuple(g for g in GROUPS if g not in ("colour", "errors"))
    status, _, log = _run(tmp_path, "shallow", TINY, 10, groups=groups)
    assert status == "PASS", log


def test_stray_properties_hold_to_a_shallow_depth(tmp_path):
    status, _, log = _run(tmp_path, "shallow_strays", TINY, 10, strays=True,
                          groups=("errors", "fb_order", "reset"))
    assert status == "PASS", log


@pytest.mark.parametrize("mutate, strays, group, unit, depth, colours", [
    ("rays", False, "rays", TINY, 8, None),
    ("errors", True, "errors", TINY, 8, None),
    ("fb_addr", False, "fb_order", TINY, 28, None),
    ("colour", False, "colour", COLOUR, 30, COLOUR_FRAME),
])
def test_mutants_are_caught(tmp_path, mutate, strays, group, unit, depth, colours):
    """Each perturbation of what the properties see (no ray ever; strays not counted;
    ``m_fb_addr + 1``; one wrong colour bit on an interpolated pixel) must make the
    check fail, with the failing assertion in the wrapper."""
    status, _, log = _run(tmp_path, f"mutant_{mutate}", unit, depth, strays=strays,
                          groups=(group,), mutate=mutate, colours=colours)
    assert status == "FAIL", log
    assert "Assert failed" in log and WRAPPER_FILE.search(log)


def test_properties_hold_with_free_id_bits_to_a_shallow_depth(tmp_path):
    groups = tuple(g for g in GROUPS if g not in ("colour", "errors"))
    status, _, log = _run(tmp_path, "shallow_ids", TINY_IDS, 10, groups=groups)
    assert status == "PASS", log


def test_wrong_and_repeated_request_ids_are_counted_to_a_shallow_depth(tmp_path):
    """``tid_bits``: a return of a requested pixel with another ID than its request's (in
    flight or already returned), or a second return with its own, is a stray: counted, the
    error flag set, and no pixel changed (the frame-buffer order holds). The full check
    (``tid_stray_errors``, depth 20, past the first centre returned by its entry's ID) runs
    in ``make formal``."""
    status, _, log = _run(tmp_path, "shallow_tids", TINY_TIDS, 10, strays=True,
                          groups=("errors", "fb_order"))
    assert status == "PASS", log


def test_a_unit_that_ignores_s_pix_tid_is_caught(tmp_path):
    """The ``tid`` mutant shows the unit the right ID of every returned pixel, whatever the
    tracer echoed: a stray with a wrong ID is then taken, and the count is found false."""
    status, _, log = _run(tmp_path, "mutant_tid", TINY_TIDS, 10, strays=True,
                          groups=("errors",), mutate="tid")
    assert status == "FAIL", log
    assert "Assert failed" in log and WRAPPER_FILE.search(log)
    with pytest.raises(ValueError, match="tid_bits"):
        UnitProperties(mutate="tid", **TINY)


def test_the_tid_colour_frame_sends_two_centres():
    """:data:`COLOUR_TIDS_FRAME` refines twice (golden): pixels 0, 2, 3, 4 traced, 1 filled."""
    from formal.checks import COLOUR_TIDS, COLOUR_TIDS_FRAME
    _, traced = expected_frame(COLOUR_TIDS_FRAME, UnitParams(**COLOUR_TIDS))
    assert traced == [True, False, True, True, True]


def test_the_ids_mutant_is_caught(tmp_path):
    """The expected frame computed without the IDs (the paper's test) must be found false:
    the unit traces the centre whose ends' IDs differ although their colours pass."""
    status, _, log = _run(tmp_path, "mutant_ids", COLOUR_IDS, 24, groups=("colour",),
                          mutate="ids", colours=COLOUR_IDS_FRAME, ids=COLOUR_IDS_WORDS)
    assert status == "FAIL", log
    assert "Assert failed" in log and WRAPPER_FILE.search(log)


def test_id_expectation_comes_from_the_golden_model_with_ids():
    import golden
    import numpy as np
    p = UnitParams(**COLOUR_IDS)
    expected, traced = expected_frame(COLOUR_IDS_FRAME, p, COLOUR_IDS_WORDS)
    ref = golden.interpolate(np.array(COLOUR_IDS_FRAME, dtype=np.uint32).reshape(1, -1),
                             golden.Params(width=3, height=1, step=2, eps=16, fill="linear",
                                           id_bits=2),
                             ids=np.array(COLOUR_IDS_WORDS, dtype=np.uint16).reshape(1, -1))
    assert expected == [int(v) for v in ref.frame.reshape(-1)]
    assert traced == [True, True, True]             # the IDs decide: the centre is traced
    paper, paper_traced = expected_frame(COLOUR_IDS_FRAME, p)
    assert paper_traced == [True, False, True] and paper != expected
    with pytest.raises(ValueError, match="id_bits"):
        UnitProperties(colours=COLOUR_FRAME, ids=(0,) * 5, **COLOUR)
    with pytest.raises(ValueError, match="needs ids"):
        UnitProperties(colours=COLOUR_IDS_FRAME, mutate="ids", **COLOUR_IDS)


def test_refine2d_stray_properties_hold_to_a_shallow_depth(tmp_path):
    """The ``refine2d`` count model (three cycles while busy, one while idle) with strays on
    the pixels the frame never traces and outside it, from reset through the flag clear."""
    status, _, log = _run(tmp_path, "shallow_cells_strays", CELLS_COLOUR, 12, strays=True,
                          exclude_known_defects=True, colours=CELLS_FRAME, groups=("errors",))
    assert status == "PASS", log


@pytest.mark.parametrize("mutate, strays, group, depth", [
    ("errors", True, "errors", 8),
    ("rays", False, "rays", 20),
])
def test_refine2d_mutants_are_caught(tmp_path, mutate, strays, group, depth):
    """On the ``refine2d`` unit (CELLS, ``step_y = 2``): strays not counted (caught at the
    first stray) and no ray transfer expected (caught at the first request, after the
    12-cycle flag clear)."""
    status, _, log = _run(tmp_path, f"cells_mutant_{mutate}", CELLS, depth, strays=strays,
                          exclude_known_defects=strays, groups=(group,), mutate=mutate)
    assert status == "FAIL", log
    assert _failed_groups(log) == {group}, log


def _refine2d_fb_addr_plus_one(monkeypatch):
    """Make every ``Refine2dUnit`` drive ``m_fb_addr`` with its address + 1 (a mutant of
    ``hdl/cells/unit.py``, built in this process only)."""
    from amaranth import Signal
    from hdl.cells import unit as cells_unit
    elaborate = cells_unit.Refine2dUnit.elaborate

    def mutant(self, platform):
        port = self.m_fb_addr
        self.m_fb_addr = Signal.like(port, name="unmutated_fb_addr")
        try:
            m = elaborate(self, platform)
        finally:
            inner, self.m_fb_addr = self.m_fb_addr, port
        m.d.comb += port.eq(inner + 1)
        return m
    monkeypatch.setattr(cells_unit.Refine2dUnit, "elaborate", mutant)


def test_the_refine2d_output_check_fails_on_a_unit_writing_address_plus_one(tmp_path, monkeypatch):
    """The ``make formal`` check of the ``refine2d`` unit's output (``cells_output``) on a
    unit whose ``m_fb_addr`` is one too high: its BMC fails on ``fb_order`` at the first
    write (step 50 at the earliest). The BMC is the check's own (configuration, groups, depth) but checks
    nothing before step ``CELLS_OUTPUT_SKIP`` (``skip``: a failure needs no proof of the
    steps before it)."""
    check = next(c for c in CHECKS if c.name == "cells_output")
    _refine2d_fb_addr_plus_one(monkeypatch)
    bmc = tuple(t for t in check.tasks if t[1] == "bmc")
    mutant = dataclasses.replace(check, name="cells_hw_fb_addr", tasks=bmc,
                                 skip=(("bmc", CELLS_OUTPUT_SKIP),))
    status, _, log = run_check(write_check(mutant, str(tmp_path)), "bmc", timeout=600)
    assert status == "FAIL", log
    assert _failed_groups(log) == {"fb_order"}, log


def test_the_one_frame_environment_is_written_and_refused_where_it_cannot_hold(tmp_path):
    """``cells_output``'s job: the cover task's ``skip``, the flattening script; a
    ``reset`` group without resets and a prompt tracer with strays are refused."""
    check = next(c for c in CHECKS if c.name == "cells_output")
    sby = (Path(write_check(check, str(tmp_path))) / "props.sby").read_text()
    assert f"cover: skip {CELLS_OUTPUT_SKIP}" in sby and "bmc: skip" not in sby
    assert "prep -top top\nflatten\nopt -full" in sby
    assert "skip" not in (Path(write_check(CHECKS[0], str(tmp_path))) / "props.sby").read_text()
    with pytest.raises(ValueError, match="'reset' group needs resets=True"):
        UnitProperties(groups=("reset",), resets=False, **TINY)
    with pytest.raises(ValueError, match="prompt_returns"):
        UnitProperties(strays=True, prompt_returns=True, **TINY)
    with pytest.raises(TypeError, match="ray_ready"):
        UnitProperties(ray_ready=1, **TINY)


def test_refine2d_strays_hold_without_their_exclusion_since_the_fixes(tmp_path):
    """Without ``exclude_known_defects`` a stray may name any pixel of the frame. Before the
    fixes of L1 (a request still queued) and D10 (flags left by a reset) the count check
    failed at step 21; with them it holds to depth 22 (the strays' cover of the default
    check, reached at step 19, is within that depth)."""
    status, _, log = _run(tmp_path, "cells_limits", CELLS, 22, strays=True, groups=("errors",))
    assert status == "PASS", log


def test_refine2d_expectation_comes_from_golden_refine2d():
    import golden
    import numpy as np
    for unit, frame, shape in ((CELLS_COLOUR, CELLS_FRAME, (3, 3)), (COLUMN, COLUMN_FRAME, (3, 1))):
        p = UnitParams(**unit)
        expected, traced = expected_frame(frame, p)
        ref = golden.interpolate(np.array(frame, dtype=np.uint32).reshape(shape),
                                 golden.Params(width=shape[1], height=shape[0], step=unit["step"],
                                               eps=16, fill="linear", mode="refine2d",
                                               step_y=2))
        assert expected == [int(v) for v in ref.frame.reshape(-1)]
        assert traced == [bool(t) for t in ref.traced.reshape(-1)]
        row, row_traced = expected_frame(frame, p, row_model=True)
        assert row != expected and row_traced != traced
    # the 3x3 cell passes: only its corners are traced, its edges and centre are filled
    expected, traced = expected_frame(CELLS_FRAME, UnitParams(**CELLS_COLOUR))
    assert traced == [True, False, True, False, False, False, True, False, True]
    assert all(expected[i] != 0 for i in (1, 3, 4, 5, 7))
    with pytest.raises(ValueError, match="step_y"):
        UnitProperties(colours=COLOUR_FRAME, mutate="row_model", **COLOUR)


def test_an_unreached_cover_fails_its_task(tmp_path):
    """The first frame-buffer write needs more than 10 steps: the cover task must FAIL."""
    status, _, log = _run(tmp_path, "short_cover", TINY, 10, mode="cover", groups=("fb_order",))
    assert status == "FAIL", log
    assert "Unreached cover" in log or "unreached cover" in log


def test_a_reached_cover_reports_its_step(tmp_path):
    status, _, log = _run(tmp_path, "ray_cover", TINY, 12, mode="cover", groups=("stable",),
                          )
    # m_ray stalls early; m_fb stalls only after the first write, beyond step 12
    assert status == "FAIL"
    steps = cover_steps(log)
    assert steps and all(1 <= s <= 12 for s in steps)


def test_colour_expectation_comes_from_the_golden_model():
    import golden
    import numpy as np
    p = UnitParams(**COLOUR)
    expected, traced = expected_frame(COLOUR_FRAME, p)
    ref = golden.interpolate(np.array(COLOUR_FRAME, dtype=np.uint32).reshape(1, -1),
                             golden.Params(width=5, height=1, step=4, eps=16, fill="linear"))
    assert expected == [int(v) for v in ref.frame.reshape(-1)]
    assert traced == [True, False, False, False, True]  # the check exercises a linear fill
    assert expected[1:4] != list(COLOUR_FRAME[1:4])


def test_wrapper_refuses_colours_it_cannot_check():
    with pytest.raises(ValueError, match="fixed eps"):
        UnitProperties(colours=(0,) * 4, **TINY)
    with pytest.raises(ValueError, match="5 pixels"):
        UnitProperties(colours=(0,) * 4, **COLOUR)
    with pytest.raises(ValueError, match="needs colours"):
        UnitProperties(mutate="colour", **COLOUR)


def test_every_proof_has_covers_of_its_groups_at_its_depth():
    for c in CHECKS + LONG_CHECKS:
        proofs = [t for t in c.tasks if t[1] in ("bmc", "prove")]
        covers = [t for t in c.tasks if t[1] == "cover"]
        if any(t[1] == "bmc" for t in proofs):
            assert covers, f"{c.name}: a BMC without a cover of its preconditions"
            assert all(cv[2] == pr[2] for cv in covers for pr in proofs)
    groups = {g for c in CHECKS for g in c.groups}
    assert groups == set(GROUPS)


def test_cli_lists_the_checks():
    r = subprocess.run([sys.executable, "-m", "formal", "--list"], cwd=REPO,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0
    assert [line.split()[0] for line in r.stdout.splitlines()] == [c.name for c in CHECKS]


def test_cli_only_without_names_is_an_error_naming_the_checks():
    r = subprocess.run([sys.executable, "-m", "formal", "--only"], cwd=REPO,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert "--only needs at least one check name" in r.stderr
    assert all(c.name in r.stderr for c in CHECKS + LONG_CHECKS)


@pytest.mark.parametrize("strays", [False, True])
def test_wrapper_elaborates_to_rtlil_with_its_properties(tmp_path, strays):
    check = Check("il", TINY, strays=strays, groups=GROUPS[:-1],
                  tasks=(("bmc", "bmc", 20, BMC),))
    job = Path(write_check(check, str(tmp_path)))
    il = (job / "props.il").read_text()
    assert il.count("cell $check") >= 20
    sby = (job / "props.sby").read_text()
    assert "mode bmc" in sby and "depth 20" in sby and "smtbmc yices" in sby


def _procs_in(folder):
    left = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if os.readlink(f"/proc/{pid}/cwd").startswith(str(folder)):
                with open(f"/proc/{pid}/stat") as f:
                    if f.read().rsplit(")", 1)[1].split()[0] != "Z":
                        left.append(pid)
        except OSError:
            pass
    return left


def _wait_until_gone(folder, seconds=20):
    deadline = time.monotonic() + seconds
    while _procs_in(folder) and time.monotonic() < deadline:
        time.sleep(0.3)
    return _procs_in(folder)


def test_a_timeout_ends_sby_and_its_solver(tmp_path):
    check = Check("slow", TINY, groups=("rays",), tasks=(("bmc", "bmc", 60, BMC),))
    job = write_check(check, str(tmp_path))
    status, _, _ = run_check(job, "bmc", timeout=5)
    assert status == "TIMEOUT"
    left = _wait_until_gone(tmp_path)
    assert not left, f"processes left running in the job folder: {left}"


def _solver_running(folder):
    for pid in _procs_in(folder):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                if b"smtbmc" in f.read():
                    return True
        except OSError:
            pass
    return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_run_leaves_no_process(tmp_path, sig):
    """``python -m formal`` interrupted while its solvers run: every child session ends."""
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "formal", "--only", "tiny", "--out", str(out),
                             "--depth", "60"], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 240
    # the run works in a staging folder beside out/ (renamed into place at the end)
    while not _solver_running(tmp_path) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.3)
    assert _solver_running(tmp_path), "the run never started its solver"
    proc.send_signal(sig)
    stdout, _ = proc.communicate(timeout=300)  # sby gets 5 s for its own SIGTERM; slow when loaded
    assert proc.returncode == 128 + sig, stdout
    assert ("interrupted" if sig == signal.SIGINT else "ending every sby run") in stdout
    assert "Traceback" not in stdout and not any(tmp_path.iterdir())
    left = _wait_until_gone(tmp_path, 5)
    assert not left, f"processes left running after {sig.name}: {left}"
    assert not session_members(proc.pid)


def test_tasks_of_one_job_run_side_by_side_with_their_own_status(tmp_path):
    # `python -m formal` runs the bmc and cover tasks of one job at once. sby's default gives
    # the tasks of one .sby file one status database, which a second task starting in the same
    # instant finds locked (an ERROR after 0.4 s in CI); each task must keep its own.
    from concurrent.futures import ThreadPoolExecutor
    check = next(c for c in CHECKS if c.name == "stray_errors")
    job = Path(write_check(check, str(tmp_path)))
    tasks = [t[0] for t in check.tasks]
    assert len(tasks) == 2
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda task: run_check(str(job), task, timeout=600), tasks))
    assert [r[0] for r in results] == ["PASS", "PASS"], results
    assert not (job / "props").exists()
    for task in tasks:
        assert (job / f"props_{task}" / "status.sqlite").exists()
