"""The sweep on a Dask cluster (``--scheduler``) gives the same points as the local run."""

import pytest

from gen import report
from gen.report.metric_pool import connect
from gen.report.phases import run_sweep
from gen.report.recommend import QualityTarget
from gen.report.reference_cache import ReferenceCache, SceneSpec
from gen.report.study_points import SweepGrid

W, H = 24, 16


def _sweep(tmp_path, scheduler, jobs):
    specs = [SceneSpec("thin"), SceneSpec("gradient")]
    grid = SweepGrid(modes=("refine", "variable"), fills=("linear",), steps=(3, 5), eps=(8,),
                     beyond=False)
    cfg = report.ReportConfig(specs, grid, W, H, tmp_path / "out", target=QualityTarget(),
                              repeats=1, jobs=jobs, hw_sim=False, progress=False)
    cfg.scheduler = scheduler
    cache = ReferenceCache(tmp_path / "cache", W, H)
    refs = {s.name: cache.get(s)[0] for s in specs}
    ids = {s.name: cache.ids(s) for s in specs}
    rows, _, stats = run_sweep(cfg, refs, lambda line: None, ids)
    return rows, stats


def test_dask_cluster_gives_the_same_points_as_local_processes(tmp_path):
    distributed = pytest.importorskip("distributed")
    local, _ = _sweep(tmp_path, None, 0)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            on_dask, stats = _sweep(tmp_path, client, 0)
            assert len(client.scheduler_info()["workers"]) == 1
    assert stats["distinct_frames"] > 0
    drop = ("model_seconds",)  # wall time of the model, measured afresh
    assert [{k: v for k, v in r.items() if k not in drop} for r in on_dask] == \
        [{k: v for k, v in r.items() if k not in drop} for r in local]


def test_an_address_without_a_scheduler_is_a_clear_error():
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match="no Dask scheduler answers"):
        connect("tcp://127.0.0.1:9")
