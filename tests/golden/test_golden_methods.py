"""The methods beyond the paper (docs/METHODS.md) against plain scalar references.

The references (``method_references.py``) are written from docs/METHODS.md in plain Python
(recursion, loops, ints, dicts), share no code with ``golden``, and read a
pixel's colour and ID only once it is traced. Hypothesis draws small frames
and ID maps; the model's frame, ray set and accounting must equal the
reference's exactly, both from a frame (``interpolate``, the fast walks) and
through a plain trace callback (on demand).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from golden import FrameSource, Params, interpolate, run
from golden.colour import ok
from golden.contrast import contrast_ok
from contract import FILLS
from method_references import SHIFTS, Plain, check, contrast_pair_ok, scenes


SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
EPS = st.sampled_from([0, 1, 2, 3, 8, 64, 255, 256])
FILL = st.sampled_from(FILLS)


@SETTINGS
@given(scenes(), st.integers(1, 12), st.integers(1, 9), EPS, FILL, st.sampled_from([0, 0, 1, 8, 16]))
def test_refine2d_matches_reference(scene, sx, sy, eps, fill, id_bits):
    frame, ids = scene
    H, W = frame.shape
    check(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, id_bits=id_bits))


@SETTINGS
@given(scenes(max_w=40), st.integers(1, 12), EPS, FILL, st.integers(0, 1), st.integers(0, 1),
       st.sampled_from([0, 1, 16]))
def test_coherent_refine_matches_reference(scene, s, eps, fill, coherence, stagger, id_bits):
    frame, ids = scene
    H, W = frame.shape
    check(frame, ids, Params(W, H, s, eps, fill, "refine", coherence=coherence, stagger=stagger,
                             id_bits=id_bits))


@SETTINGS
@given(scenes(max_w=40), st.integers(1, 12), EPS, FILL, st.sampled_from(["fixed", "variable"]),
       st.sampled_from([0, 1, 9, 16]), st.integers(1, 6))
def test_walks_with_ids_match_reference(scene, s, eps, fill, mode, id_bits, s_min):
    frame, ids = scene
    H, W = frame.shape
    check(frame, ids, Params(W, H, s, eps, fill, mode, id_bits=id_bits, s_min=s_min,
                             s_max=s_min + 5, p_lo=0.3, p_hi=0.6))


@SETTINGS
@given(scenes(), st.integers(1, 12), st.integers(1, 9), EPS, FILL, st.sampled_from([0, 0, 8]))
def test_refine2d_contrast_matches_reference(scene, sx, sy, eps, fill, id_bits):
    """The corner test on the four corners' extremes equals all six pairs passing (section 5)."""
    frame, ids = scene
    H, W = frame.shape
    check(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, id_bits=id_bits,
                             test="contrast"))


@SETTINGS
@given(scenes(max_w=40), st.integers(1, 12), EPS, FILL, st.integers(0, 1), st.integers(0, 1),
       st.sampled_from([0, 0, 16]))
def test_contrast_refine_matches_reference(scene, s, eps, fill, coherence, stagger, id_bits):
    frame, ids = scene
    H, W = frame.shape
    check(frame, ids, Params(W, H, s, eps, fill, "refine", coherence=coherence, stagger=stagger,
                             id_bits=id_bits, test="contrast"))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 0xFFFFFF), st.integers(0, 0xFFFFFF)), min_size=1,
                max_size=20), st.integers(0, 256))
def test_contrast_test_matches_its_formula(pairs, eps):
    a = np.array([p[0] for p in pairs], dtype=np.uint32)
    b = np.array([p[1] for p in pairs], dtype=np.uint32)
    got = contrast_ok(a, b, eps).tolist()
    assert got == [contrast_pair_ok(int(u), int(v), eps) for u, v in pairs]
    assert got == contrast_ok(b, a, eps).tolist()
    if eps == 0:
        assert not any(got)
    if eps == 256:
        assert all(got)


def test_contrast_test_is_mitchells_at_eps_32():
    """eps = 32 gives Mitchell's thresholds: contrast 0.29 passes, 0.31 fails, per channel."""
    def pair(chan, hi, lo):
        sh = SHIFTS[chan]
        return np.uint32(0x808080 & ~(0xFF << sh) | hi << sh), np.uint32(0x808080 & ~(0xFF << sh) | lo << sh)

    for chan, t in enumerate((0.4, 0.3, 0.6)):
        for c, want in ((t - 0.01, True), (t + 0.01, False)):
            lo = 60
            hi = round(lo * (1 + c) / (1 - c))   # (hi - lo) / (hi + lo) = c
            assert abs((hi - lo) / (hi + lo) - c) < 0.006
            assert bool(contrast_ok(*pair(chan, hi, lo), 32)) is want, (chan, c)
    # Black and equal colours have no contrast; one level above black is a contrast of 1.
    assert contrast_ok(0, 0, 1) and contrast_ok(0x101010, 0x101010, 1)
    assert not contrast_ok(0x000000, 0x000100, 53) and contrast_ok(0x000000, 0x000100, 54)
    # Bright pairs pass where the paper's test fails, dark ones fail where it passes.
    assert contrast_ok(0xC8C8C8, 0xB4B4B4, 32) and not ok(0xC8C8C8, 0xB4B4B4, 16)
    assert not contrast_ok(0x0A0A0A, 0x050505, 16) and ok(0x0A0A0A, 0x050505, 16)


def test_refine2d_gradient_needs_few_rays_and_is_exact_on_a_plane():
    """A bilinear ramp is reproduced to within one level by a single cell per 8 x 8."""
    yy, xx = np.mgrid[0:33, 0:65]
    r, g = xx * 255 // 64, yy * 255 // 32
    frame = ((r << 16) | (g << 8)).astype(np.uint32)
    res = interpolate(frame, Params(65, 33, 8, 256, "linear", "refine2d", step_y=8))
    assert res.accounting.rays == 9 * 5
    err = np.abs(res.frame.astype(np.int64) - frame.astype(np.int64))
    assert ((err >> 16) & 0xFF).max() <= 1 and ((err >> 8) & 0xFF).max() <= 1


def test_id_test_refines_where_ids_differ_even_if_colours_agree():
    frame = np.full((1, 17), 0x404040, dtype=np.uint32)
    ids = np.zeros((1, 17), dtype=np.uint16)
    ids[0, 9:] = 3
    plain = interpolate(frame, Params(17, 1, 16, 8))
    aware = interpolate(frame, Params(17, 1, 16, 8, id_bits=2), ids=ids)
    assert plain.accounting.rays == 2
    assert aware.accounting.rays > 2 and aware.traced[0, 8] and aware.traced[0, 9]
    # Only the low id_bits bits count: ID 3 and 0 agree in bit 2 and above.
    high = interpolate(frame, Params(17, 1, 16, 8, id_bits=16), ids=ids << 2)
    assert high.accounting.rays > 2
    masked = interpolate(frame, Params(17, 1, 16, 8, id_bits=2), ids=ids << 2)
    assert masked.accounting.rays == 2


def test_defaults_are_the_papers_run():
    frame = (np.arange(6 * 30, dtype=np.uint32).reshape(6, 30) % 80) * 0x030201
    for mode in ("refine", "fixed", "variable"):
        base = interpolate(frame, Params(30, 6, 5, 9, "linear", mode))
        again = interpolate(frame, Params(30, 6, 5, 9, "linear", mode, id_bits=0, coherence=0,
                                          stagger=0))
        assert base.frame.tolist() == again.frame.tolist()
        assert base.accounting == again.accounting
        assert base.params.as_dict() == again.params.as_dict()
        assert "id_bits" not in base.params.as_dict()
        assert "test" not in base.params.as_dict() and base.params.is_paper
    assert not Params(30, 6, 5, 9, test="contrast").is_paper
    assert Params(30, 6, 5, 9, test="contrast").as_dict()["test"] == "contrast"


@pytest.mark.parametrize("kwargs, text", [
    (dict(mode="fixed", coherence=1), "coherence applies to mode 'refine' only"),
    (dict(mode="refine2d", stagger=1), "stagger applies to mode 'refine' only"),
    (dict(coherence=2), "coherence must be an integer in 0..1"),
    (dict(step_y=4), "step_y applies to mode 'refine2d' only"),
    (dict(mode="refine2d", step_y=17), "step_y must be an integer in 1..16"),
    (dict(id_bits=17), "id_bits must be an integer in 0..16"),
    (dict(test="mitchell"), "test must be one of 'abs', 'contrast'"),
    (dict(mode="fixed", test="contrast"), "test='contrast' applies to mode 'refine', 'refine2d' only"),
    (dict(mode="variable", test="contrast"), "test='contrast' applies to mode"),
])
def test_method_options_are_validated(kwargs, text):
    with pytest.raises(ValueError, match=text):
        Params(8, 8, 4, 4, **kwargs)


def test_id_runs_need_ids():
    frame = np.zeros((2, 5), dtype=np.uint32)
    with pytest.raises(ValueError, match="needs the per-pixel ids"):
        interpolate(frame, Params(5, 2, 2, 4, id_bits=1))
    with pytest.raises(TypeError, match="trace_ids"):
        run(lambda xs, ys: frame[ys, xs], Params(5, 2, 2, 4, id_bits=1))
    with pytest.raises(ValueError, match="ids must be in 0..65535"):
        FrameSource(frame, np.full((2, 5), 70000))


@pytest.mark.parametrize("kind", ["smooth", "noise"])
@pytest.mark.parametrize("sx, sy, eps, test, id_bits", [
    (8, 8, 8, "abs", 0), (16, 4, 16, "abs", 8), (5, 16, 3, "abs", 0), (8, 8, 32, "contrast", 0),
    (12, 6, 8, "contrast", 8), (4, 4, 0, "abs", 0), (7, 3, 256, "contrast", 0),
])
def test_refine2d_compiled_walk_equals_level_walk_on_large_frames(kind, sx, sy, eps, test, id_bits):
    """From a FrameSource refine2d walks each cell depth first (numba); on demand, by levels."""
    from golden.benchmark import synthetic_frame

    frame = synthetic_frame(kind, 203, 150, seed=3)
    ids = (frame >> 21).astype(np.uint16)
    p = Params(203, 150, sx, eps, "linear", "refine2d", step_y=sy, id_bits=id_bits, test=test)
    fast, plain = interpolate(frame, p, ids=ids), run(Plain(frame, ids), p)
    assert np.array_equal(fast.frame, plain.frame) and np.array_equal(fast.traced, plain.traced)
    assert fast.accounting == plain.accounting
    assert 0 < fast.accounting.rays <= frame.size
