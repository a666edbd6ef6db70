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

from test_hdl_top import adversarial_frame
from test_hdl_top_ids import check_ids_frame as _check, region_ids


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
