"""InterpUnit with ``id_bits`` (the geometry-aware test) on whole frames against the golden model.

Every run uses random tracer latency, out-of-order returns and random
frame-buffer back-pressure; the harness (:func:`sim.amaranth_frame.simulate_frame`)
puts each pixel's ID bits on ``s_pix_tuser`` above the coordinates and checks
the AXI4-Stream rules. The reference is ``golden.interpolate(frame,
Params(..., mode="refine", id_bits=m), ids=...)``: frame, ray set and the
``stat_*`` counters must match it exactly. The ID maps are chosen so that the
ID test decides: equal colours with different IDs, IDs that differ only above
bit ``m``, and the tracer's Embree IDs.
"""

import numpy as np
import pytest

import golden
from hdl import InterpUnit
from hdl.params import UnitParams

from test_hdl_top import adversarial_frame, check_against_golden


def check_ids_frame(unit, frame, ids, **kw):
    """:func:`test_hdl_top.check_against_golden` with the ID words ``ids``; also no stray
    return counted. Returns ``(run, ref)``."""
    run, ref = check_against_golden(unit, frame, ids=ids, **kw)
    assert run.stats["stat_errors"] == 0 and run.stats["error"] == 0
    return run, ref


def region_ids(width, height, m, seed=0):
    """ID words that change along the rows in runs of 1..9 pixels: from one run to the
    next one random low bit (of the ``m``) flips, plus random bits above bit ``m``."""
    rng = np.random.default_rng(seed)
    ids = np.zeros((height, width), dtype=np.int64)
    for y in range(height):
        x, v = 0, 0
        while x < width:
            run = int(rng.integers(1, 10))
            ids[y, x:x + run] = v
            v ^= 1 << int(rng.integers(0, m))
            x += run
    high = rng.integers(0, 1 << 16, (height, width)) & ~((1 << m) - 1) & 0xFFFF
    return (ids | high).astype(np.uint16)


def test_tuser_width_is_the_coordinates_plus_the_id_bits():
    for w, h in ((24, 6), (1024, 768), (5, 1)):
        base = InterpUnit(w, h, 4, 8, "linear")
        cw = base.params.coord_bytes_width
        assert base.s_pix_tuser.shape().width == cw
        assert base.params.derived()["s_pix_tuser_width"] == cw
        assert "id_bits" not in base.params.as_dict()
        for m in (1, 8, 11, 16):
            unit = InterpUnit(w, h, 4, 8, "linear", id_bits=m)
            assert unit.s_pix_tuser.shape().width == cw + m
            assert unit.params.derived()["s_pix_tuser_width"] == cw + m
            assert unit.params.derived()["grid_store_width"] == 24 + m
            assert unit.params.as_dict()["id_bits"] == m
            assert unit.m_ray_tdata.shape().width == cw            # nothing else changes
            assert unit.s_pix_tdata.shape().width == 24


@pytest.mark.parametrize("bad", [-1, 17, 1.5, True, "8"])
def test_bad_id_bits_rejected_naming_the_range(bad):
    with pytest.raises((ValueError, TypeError), match=r"id_bits must be an integer in 0\.\.16"):
        UnitParams(width=8, height=2, step=4, id_bits=bad)


@pytest.mark.parametrize("m", [1, 8, 11, 16])
def test_equal_colours_different_ids_refine_where_the_ids_differ(m):
    w, h, s = 37, 5, 8
    frame = np.full((h, w), 0x406080, dtype=np.uint32)
    ids = region_ids(w, h, m, seed=m)
    unit = InterpUnit(w, h, s, 8, "linear", id_bits=m)
    run, ref = check_ids_frame(unit, frame, ids, latency=(0, 30), fb_rate=0.7, seed=m)
    paper = golden.interpolate(frame, golden.Params(width=w, height=h, step=s, eps=8,
                                                    fill="linear"))
    assert paper.accounting.failed_tests == 0
    assert ref.accounting.failed_tests > 0          # the IDs alone make tests fail
    assert run.stats["stat_rays"] > paper.accounting.rays


@pytest.mark.parametrize("m", [1, 8, 11])
def test_ids_differing_only_above_bit_m_change_nothing(m):
    w, h, s = 29, 4, 6
    frame = adversarial_frame(w, h, seed=3)
    rng = np.random.default_rng(m)
    ids = ((rng.integers(0, 1 << 16, (h, w)) & ~((1 << m) - 1) & 0xFFFF) | 5 & ((1 << m) - 1))
    ids = ids.astype(np.uint16)
    unit = InterpUnit(w, h, s, 20, "average", id_bits=m)
    run, _ = check_ids_frame(unit, frame, ids, latency=(0, 20), fb_rate=0.8, seed=1)
    paper = golden.interpolate(frame, golden.Params(width=w, height=h, step=s, eps=20,
                                                    fill="average"))
    assert np.array_equal(run.traced, paper.traced)
    assert np.array_equal(run.frame, paper.frame)


@pytest.mark.parametrize("m,kw", [(1, {"lanes": 1}), (8, {"pending": 6}), (11, {"rows": 2}),
                                  (16, {"fill_fifo": 2})])
def test_adversarial_colours_with_region_ids(m, kw):
    w, h, s = 31, 6, 7
    frame = adversarial_frame(w, h, seed=m)
    ids = region_ids(w, h, m, seed=100 + m)
    unit = InterpUnit(w, h, s, None, "linear", id_bits=m, **kw)
    check_ids_frame(unit, frame, ids, eps_value=40, latency=(0, 50), fb_rate=0.6, seed=m)


@pytest.mark.parametrize("scene,m", [("cornell", 8), ("cornell", 11), ("spheres", 11)])
def test_embree_ids_from_the_tracer(scene, m):
    import tracer
    import tracer.scenes
    w, h = 48, 6
    frame, ids = tracer.Tracer(tracer.scenes.build(scene), w, 36).render_ids()
    frame, ids = np.asarray(frame, dtype=np.uint32)[15:15 + h], np.asarray(ids)[15:15 + h]
    assert len(np.unique(ids & ((1 << m) - 1))) > 1
    unit = InterpUnit(w, h, 5, 8, "linear", id_bits=m)
    run, ref = check_ids_frame(unit, frame, ids, latency=(0, 40), fb_rate=0.8, seed=7)
    paper = golden.interpolate(frame, golden.Params(width=w, height=h, step=5, eps=8,
                                                    fill="linear"))
    assert ref.accounting.failed_tests >= paper.accounting.failed_tests


def test_cycle_bench_feeds_ids_and_checks_them_against_the_model(capsys):
    from sim.cycle_bench import main, measure, scene_frame_ids
    frame, ids = scene_frame_ids("synthetic", 40, 3)
    assert len(np.unique(ids)) == 2
    r = measure(40, 3, 5, scene="synthetic", frame=frame, ids=ids, id_bits=2)
    assert r["exact"]
    ref = golden.interpolate(frame, golden.Params(40, 3, 5, 8, "linear", id_bits=2), ids=ids)
    assert r["rays"] == ref.accounting.rays
    with pytest.raises(ValueError, match="ids"):
        measure(40, 3, 0, frame=frame, id_bits=2)
    with pytest.raises(SystemExit):
        main(["--sizes", "8x2", "--latencies", "0", "--id-bits", "17"])
    assert "--id-bits must be in 0..16" in capsys.readouterr().err
