"""pytest hooks of the co-simulation regression: the merged functional-coverage report.

Every ``test_cosim`` run copies its coverage hits into a folder of this
session; at the end the controller merges them, prints the report, and fails
the session when the whole default set ran and some bin was never hit.
"""

from __future__ import annotations

import os
import shutil
import uuid
from pathlib import Path

import pytest

from tb import coverage as tb_coverage
from tb.runner import BUILD_ROOT

__all__ = []

_SESSION_VAR = "TB_COVERAGE_SESSION"


def pytest_configure(config):
    if not hasattr(config, "workerinput"):  # the controller (or a run without xdist)
        os.environ[_SESSION_VAR] = uuid.uuid4().hex[:12]
        config._tb_coverage_dir = BUILD_ROOT / "coverage" / os.environ[_SESSION_VAR]


@pytest.fixture(scope="session")
def coverage_dir() -> Path:
    """The folder the cocotb runs of this session put their coverage into."""
    folder = BUILD_ROOT / "coverage" / os.environ.get(_SESSION_VAR, "nosession")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.hookimpl(tryfirst=True)
def pytest_sessionfinish(session, exitstatus):
    config = session.config
    folder = getattr(config, "_tb_coverage_dir", None)
    if folder is None or not folder.exists():
        return
    files = sorted(folder.glob("*.json"))
    if not files:
        return
    hits = tb_coverage.merge(files)
    missing = tb_coverage.missing_bins(hits)
    from tb.regression_cases import selected_cases
    complete = len(files) >= len(selected_cases())
    lines = [tb_coverage.report(hits), f"merged from {len(files)} cocotb runs"]
    if missing:
        lines.append(f"bins never hit: {missing}")
        if complete and session.exitstatus == 0:
            lines.append("FAIL: the complete regression ran and left bins unhit")
            session.exitstatus = pytest.ExitCode.TESTS_FAILED
    elif complete:
        lines.append("every bin hit")
    config._tb_coverage_report = "\n".join(lines)
    shutil.rmtree(folder, ignore_errors=True)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    report = getattr(config, "_tb_coverage_report", None)
    if report:
        terminalreporter.section("functional coverage (cocotb-coverage)")
        terminalreporter.write_line(report)
