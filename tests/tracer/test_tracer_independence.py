"""A pixel's colour depends only on the scene and the pixel (CONTRACT section 5)."""

import numpy as np
import pytest

from tracer import Tracer, scenes

W, H = 40, 32


@pytest.fixture(scope="module", params=["cornell", "spheres", "thin", "gradient"])
def case(request):
    scene = scenes.build(request.param)
    return scene, Tracer(scene, W, H).render()


def test_random_subsets_match_the_full_frame(case):
    scene, full = case
    rng = np.random.default_rng(7)
    tr = Tracer(scene, W, H)
    for size in (1, 2, 7, 100, 333):
        xs = rng.integers(0, W, size)
        ys = rng.integers(0, H, size)
        assert np.array_equal(tr.trace(xs, ys), full[ys, xs])


def test_single_pixels_match_the_full_frame(case):
    scene, full = case
    tr = Tracer(scene, W, H)
    for x, y in ((0, 0), (W - 1, H - 1), (W // 2, H // 2), (3, H - 2), (W - 5, 1)):
        assert tr.trace(np.array([x]), np.array([y]))[0] == full[y, x]


def test_rows_columns_and_shuffled_order_match(case):
    scene, full = case
    tr = Tracer(scene, W, H)
    y = H // 3
    assert np.array_equal(tr.trace(np.arange(W), np.full(W, y)), full[y])
    x = W // 4
    assert np.array_equal(tr.trace(np.full(H, x), np.arange(H)), full[:, x])
    ys, xs = np.indices((H, W))
    perm = np.random.default_rng(3).permutation(W * H)
    out = tr.trace(xs.ravel()[perm], ys.ravel()[perm])
    assert np.array_equal(out, full.ravel()[perm])


def test_repeats_and_2d_shapes():
    scene = scenes.build("spheres")
    tr = Tracer(scene, W, H)
    full = tr.render()
    xs = np.array([[5, 5, 5], [6, 39, 0]])
    ys = np.array([[9, 9, 9], [31, 0, 17]])
    out = tr.trace(xs, ys)
    assert out.shape == (2, 3) and out.dtype == np.uint32
    assert np.array_equal(out, full[ys, xs])
    assert tr.trace(np.array([], dtype=int), np.array([], dtype=int)).shape == (0,)


def test_counters_count_exactly_the_traced_pixels():
    tr = Tracer(scenes.build("gradient"), W, H)
    tr.trace(np.array([1, 2, 3]), np.array([0, 0, 0]))
    assert tr.counters.primary == 3
    tr.render()
    assert tr.counters.primary == 3 + W * H
    tr.counters.reset()
    assert tr.counters.primary == tr.counters.shadow == tr.counters.reflection == 0
