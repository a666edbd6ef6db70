"""The report on a Dask cluster (``--scheduler``): the same points as in this process, and the
run record names the scheduler and its workers."""

import json

import pytest

from gen import report
from gen.report.recommend import QualityTarget
from gen.report.reference_cache import SceneSpec
from gen.report.study_points import SweepGrid
from gen.report.task_pool import connect

W, H = 24, 16


def _run(tmp_path, name, scheduler):
    grid = SweepGrid(modes=("refine",), fills=("linear",), steps=(3,), beyond=False)
    cfg = report.ReportConfig([SceneSpec("thin")], grid, W, H, tmp_path / name,
                              cache=tmp_path / "cache", target=QualityTarget(), repeats=1,
                              timing=False, jobs=0, hw_sim=False, progress=False)
    cfg.scheduler = scheduler
    report.run_report(cfg, log=lambda line: None)
    rows = json.loads((tmp_path / name / "points.json").read_text())
    drop = ("model_seconds", "wall_seconds", "trace_seconds")  # wall times, measured afresh
    return [{k: v for k, v in r.items() if k not in drop} for r in rows], \
        (tmp_path / name / "REPORT.md").read_text()


def test_a_dask_cluster_gives_the_same_points_and_is_in_the_run_record(tmp_path):
    distributed = pytest.importorskip("distributed")
    local, md_local = _run(tmp_path, "local", None)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask, md = _run(tmp_path, "dask", cluster.scheduler_address)
        address = cluster.scheduler_address
    assert on_dask == local and len(local) > 10
    assert f"**Where the points were evaluated:** the Dask scheduler {address} (1 worker)." in md
    assert "**Where the points were evaluated:** the main process" in md_local


def test_an_address_without_a_scheduler_is_a_clear_error():
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match="no Dask scheduler answers"):
        connect("tcp://127.0.0.1:9")
