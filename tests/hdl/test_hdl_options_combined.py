"""InterpUnit with both generation options, ``stagger = 1`` and ``id_bits = m``, on whole frames.

The report's hardware recommendation may combine the two options
(``gen.report`` ``unit_kwargs``), so the unit must build them together. The
reference is ``golden.interpolate(frame, Params(..., mode="refine", stagger=1,
id_bits=m), ids=...)``: frame, ray set and the ``stat_*`` counters must match it
exactly, under random tracer latency, out-of-order returns and frame-buffer
back-pressure.
"""

import numpy as np
import pytest

import golden
from hdl import InterpUnit
from sim.amaranth_frame import simulate_frame

from test_hdl_top import adversarial_frame
from test_hdl_top_ids import region_ids


def _check(unit, frame, ids, *, eps_value=None, **sim_kw):
    p = unit.params
    eps = p.eps if p.eps is not None else eps_value
    run = simulate_frame(unit, frame, eps=eps_value, ids=ids, **sim_kw)
    ref = golden.interpolate(frame, golden.Params(width=p.width, height=p.height, step=p.step,
                                                  eps=eps, fill=p.fill, mode="refine",
                                                  stagger=p.stagger, id_bits=p.id_bits),
                             ids=ids)
    assert run.fb_writes == p.width * p.height
    assert np.array_equal(run.traced, ref.traced), "ray set differs from the model's"
    bad = np.argwhere(run.frame != ref.frame)
    assert bad.size == 0, f"frame differs at (y, x) {bad[:5].tolist()}"
    acc = ref.accounting
    assert (run.stats["stat_rays"], run.stats["stat_ok_segments"],
            run.stats["stat_failed_tests"]) == (acc.rays, acc.ok_segments, acc.failed_tests)
    assert run.stats["stat_errors"] == 0 and run.stats["error"] == 0
    return run, ref


@pytest.mark.parametrize("w,h,s,eps,fill,m,kw", [
    (24, 6, 5, 8, "linear", 8, {}),
    (23, 7, 5, None, "average", 3, {"rows": 2, "lanes": 1}),   # eps port, W-1 off every grid
    (37, 9, 8, 16, "linear", 11, {"pending": 4}),            # offsets 0, 5, 2, 7, 4, 1, 6, 3
])
def test_stagger_with_ids_matches_golden(w, h, s, eps, fill, m, kw):
    unit = InterpUnit(w, h, s, eps, fill, stagger=1, id_bits=m, **kw)
    assert unit.params.staggered
    assert unit.s_pix_tuser.shape().width == unit.params.coord_bytes_width + m
    frame = adversarial_frame(w, h, seed=w)
    _check(unit, frame, region_ids(w, h, m, seed=h), eps_value=None if eps is not None else 24,
           latency=(0, 40), fb_rate=0.7, seed=w + m)


def test_both_options_change_the_result_against_each_alone():
    """Equal colours with region IDs: the ID test decides, on the staggered grid."""
    w, h, s, m = 30, 6, 5, 4
    frame = np.full((h, w), 0x405060, dtype=np.uint32)
    ids = region_ids(w, h, m, seed=1)
    run, ref = _check(InterpUnit(w, h, s, 8, "linear", stagger=1, id_bits=m), frame, ids,
                      latency=(0, 16), seed=5)
    for alone in ({"stagger": 1}, {"id_bits": m}):
        other = golden.interpolate(frame, golden.Params(width=w, height=h, step=s, eps=8,
                                                        fill="linear", mode="refine", **alone),
                                   ids=ids if "id_bits" in alone else None)
        assert not np.array_equal(run.traced, other.traced), alone
