"""golden.colour against the scalar formulas of CONTRACT sections 2-3."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from golden import fill_average, fill_linear, max_channel_diff, ok, pack, unpack
from golden.colour import _ok_int

__all__: list[str] = []

EDGE = [0, 1, 2, 3, 63, 64, 127, 128, 191, 252, 253, 254, 255]


def chans(c: int) -> tuple[int, int, int]:
    return (c >> 16) & 255, (c >> 8) & 255, c & 255


def join(r: int, g: int, b: int) -> int:
    return (r << 16) | (g << 8) | b


def scalar_average(a: int, b: int) -> int:
    return join(*[(x + y) >> 1 for x, y in zip(chans(a), chans(b))])


def scalar_linear(a: int, b: int, n: int, i: int) -> int:
    return join(*[(x * (n - i) + y * i + n // 2) // n for x, y in zip(chans(a), chans(b))])


def all_channel_pairs() -> tuple[np.ndarray, np.ndarray]:
    """Packed colours whose R channels run over all 256 x 256 pairs; G and B
    run over other (shuffled) pairs so every channel sees every value."""
    u = np.repeat(np.arange(256), 256)
    v = np.tile(np.arange(256), 256)
    a = (u << 16) | (v << 8) | ((u * 7 + 3) % 256)
    b = (v << 16) | ((255 - u) << 8) | ((v * 13 + 5) % 256)
    return a.astype(np.uint32), b.astype(np.uint32)


# ---------------------------------------------------------------- pack


def test_pack_layout_and_unpack_roundtrip():
    rgb = np.array([[0x12, 0x34, 0x56], [255, 0, 0], [0, 255, 0], [0, 0, 255], [0, 0, 0]], dtype=np.uint8)
    packed = pack(rgb)
    assert packed.dtype == np.uint32
    assert packed.tolist() == [0x123456, 0xFF0000, 0x00FF00, 0x0000FF, 0]
    assert np.array_equal(unpack(packed), rgb)
    assert unpack(packed).dtype == np.uint8


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(0, 0xFFFFFF), min_size=1, max_size=50))
def test_unpack_pack_roundtrip(values):
    arr = np.array(values, dtype=np.uint32).reshape(-1, 1)
    assert np.array_equal(pack(unpack(arr)), arr)
    assert unpack(arr).shape == (len(values), 1, 3)


def test_pack_rejects_bad_input():
    with pytest.raises(ValueError, match="last axis of length 3"):
        pack(np.zeros((4, 2), dtype=np.uint8))
    with pytest.raises(ValueError, match=r"0\.\.255"):
        pack(np.array([[0, 256, 0]]))
    with pytest.raises(ValueError, match=r"0\.\.255"):
        pack(np.array([[0, -1, 0]]))
    with pytest.raises(TypeError, match="integer dtype"):
        pack(np.zeros((1, 3), dtype=np.float32))
    with pytest.raises(ValueError, match="0..0xFFFFFF"):
        unpack(np.array([0x1000000]))
    with pytest.raises(ValueError, match="0..0xFFFFFF"):
        ok(np.array([-1]), 0, 5)


# ---------------------------------------------------------------- ok / diff


def test_max_channel_diff_and_ok_exhaustive_channel_pairs():
    a, b = all_channel_pairs()
    expect_diff = np.array(
        [max(abs(x - y) for x, y in zip(chans(p), chans(q))) for p, q in zip(a.tolist(), b.tolist())]
    )
    diff = max_channel_diff(a, b)
    assert np.array_equal(diff, expect_diff)
    assert np.array_equal(max_channel_diff(b, a), expect_diff)
    for eps in (0, 1, 2, 3, 64, 128, 255, 256):
        assert np.array_equal(ok(a, b, eps), expect_diff < eps)


def test_ok_is_strict_and_per_channel():
    assert not ok(0x000000, 0x000000, 0)  # eps = 0: nothing is OK
    assert ok(0x000000, 0xFFFFFF, 256)  # eps = 256: everything is OK
    assert not ok(0x000000, 0xFFFFFF, 255)
    assert ok(0x000000, 0x000004, 5) and not ok(0x000000, 0x000005, 5)  # strictly less
    assert not ok(0x000000, 0x050000, 5) and not ok(0x000000, 0x000500, 5)  # any channel
    assert ok(0x040404, 0x000000, 5)
    # no borrow between channels: 0x010000 - 0x00FFFF is 1 as an integer
    assert not ok(0x010000, 0x00FFFF, 200)
    assert ok(0x010000, 0x00FFFF, 256)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 0xFFFFFF), st.integers(0, 0xFFFFFF), st.integers(0, 256))
def test_scalar_ok_matches_vector_ok(a, b, eps):
    expect = all(abs(x - y) < eps for x, y in zip(chans(a), chans(b)))
    assert _ok_int(a, b, eps) == expect
    assert bool(ok(a, b, eps)) == expect


def test_ok_rejects_bad_eps():
    with pytest.raises(ValueError, match=r"eps must be in 0\.\.256"):
        ok(0, 0, 257)
    with pytest.raises(TypeError, match="eps"):
        ok(0, 0, 2.5)


# ---------------------------------------------------------------- fills


def test_fill_average_exhaustive_channel_pairs():
    a, b = all_channel_pairs()
    expect = [scalar_average(p, q) for p, q in zip(a.tolist(), b.tolist())]
    got = fill_average(a, b)
    assert got.dtype == np.uint32
    assert got.tolist() == expect
    assert fill_average(0xFFFFFF, 0xFFFFFF) == 0xFFFFFF
    assert fill_average(0xFFFFFF, 0xFEFEFE) == 0xFEFEFE  # floor, no carry
    assert fill_average(0x010101, 0x000000) == 0x000000


@pytest.mark.parametrize("n", [2, 3, 4])
def test_fill_linear_exhaustive_channel_pairs_small_n(n):
    """Every interior pixel of every small segment, every channel pair (the
    endpoints i = 0, n are covered by the edge-value and hypothesis tests)."""
    a, b = all_channel_pairs()
    al, bl = a.tolist(), b.tolist()
    for i in range(1, n):
        got = fill_linear(a, b, n, i)
        assert got.tolist() == [scalar_linear(p, q, n, i) for p, q in zip(al, bl)], (n, i)


def test_fill_linear_edge_values_every_n_up_to_64():
    # R runs over every pair of edge values, G over their complements
    vals = [join(r, 255 - r, r ^ 0x55) for r in EDGE]
    a = np.array([p for p in vals for _ in vals], dtype=np.uint32)
    b = np.array([q for _ in vals for q in vals], dtype=np.uint32)
    pairs = list(zip(a.tolist(), b.tolist()))
    for n in range(1, 65):
        i = np.arange(n + 1)  # every i of this n, broadcast against every pair
        got = fill_linear(a[:, None], b[:, None], n, i[None, :]).tolist()
        assert got == [[scalar_linear(p, q, n, j) for j in range(n + 1)] for p, q in pairs], n


@pytest.mark.parametrize("n", [4095, 4096, 8191, 8192])
def test_fill_linear_exact_for_the_largest_n(n):
    i = np.arange(n + 1)
    for a, b in ((0x000000, 0xFFFFFF), (0xFFFFFF, 0x000000), (0x01FE7F, 0xFE0180), (0x808080, 0x7F7F7F)):
        got = fill_linear(a, b, n, i)
        expect = [scalar_linear(a, b, n, int(j)) for j in i[:: max(1, n // 512)]]
        assert got[:: max(1, n // 512)].tolist() == expect
        ref = 0
        for s in (16, 8, 0):
            x, y = (a >> s) & 255, (b >> s) & 255
            ref = ref | (((x * (n - i) + y * i + n // 2) // n) << s)
        assert np.array_equal(got, ref)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 0xFFFFFF), st.integers(0, 0xFFFFFF), st.integers(1, 8192), st.data())
def test_fill_linear_is_rounded_half_up_interpolation(a, b, n, data):
    i = data.draw(st.integers(0, n))
    got = int(fill_linear(a, b, n, i))
    assert got == scalar_linear(a, b, n, i)
    # independent statement: round half up of the exact value (for odd n the
    # the contract's n // 2 = (n - 1) / 2 changes nothing: V + (n-1)/2 is an integer
    # and no multiple of n lies in (V + (n-1)/2, V + n/2])
    for k, (x, y) in zip(chans(got), zip(chans(a), chans(b))):
        exact = Fraction(x * (n - i) + y * i, n)
        assert k == math.floor(exact + Fraction(1, 2))
    assert fill_linear(a, b, n, 0) == a and fill_linear(a, b, n, n) == b


def test_fill_linear_known_values():
    # n = 4 from 0 to 255: 0, 63.75 -> 64, 127.5 -> 128 (half up), 191.25 -> 191, 255
    assert [int(fill_linear(0, 0xFF, 4, i)) for i in range(5)] == [0, 64, 128, 191, 255]
    # n = 3, odd: n // 2 = 1, 255 * 1 / 3 = 85 exactly, 170 exactly
    assert [int(fill_linear(0, 0xFF, 3, i)) for i in range(4)] == [0, 85, 170, 255]
    # descending, per channel independent
    assert int(fill_linear(0xFF0000, 0x0000FF, 2, 1)) == join(128, 0, 128)


def test_fill_linear_rejects_bad_n_and_i():
    with pytest.raises(ValueError, match=r"n must be in 1\.\.8192"):
        fill_linear(0, 0, 0, 0)
    with pytest.raises(ValueError, match=r"n must be in 1\.\.8192"):
        fill_linear(0, 0, 8193, 1)
    with pytest.raises(ValueError, match=r"i must be in 0\.\.n"):
        fill_linear(0, 0, 4, 5)
    with pytest.raises(ValueError, match=r"i must be in 0\.\.n"):
        fill_linear(0, 0, 4, -1)
    with pytest.raises(TypeError, match="integer dtype"):
        fill_linear(0, 0, 4.0, 1)
