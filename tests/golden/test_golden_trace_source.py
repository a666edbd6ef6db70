"""FrameSource and the trace callback contract."""

from __future__ import annotations

import numpy as np
import pytest

from golden import DuplicateTraceError, FrameSource, Params, run
from golden.trace_source import call_trace

__all__: list[str] = []


def frame(h: int = 3, w: int = 5) -> np.ndarray:
    return (np.arange(h * w, dtype=np.uint32) * 0x010203).reshape(h, w)


def test_answers_counts_and_records():
    f = frame()
    src = FrameSource(f)
    got = src(np.array([0, 4, 2]), np.array([0, 2, 1]))
    assert got.dtype == np.uint32
    assert got.tolist() == [f[0, 0], f[2, 4], f[1, 2]]
    assert (src.calls, src.pixels) == (1, 3)
    got2 = src(np.array([[1], [3]]), np.array([[0], [0]]))  # any equal shapes
    assert got2.shape == (2, 1) and got2.ravel().tolist() == [f[0, 1], f[0, 3]]
    assert (src.calls, src.pixels) == (2, 5)
    expect = np.zeros_like(f, dtype=bool)
    expect[[0, 2, 1, 0, 0], [0, 4, 2, 1, 3]] = True
    assert np.array_equal(src.requested, expect)
    src(np.array([], dtype=np.int64), np.array([], dtype=np.int64))
    assert (src.calls, src.pixels) == (3, 5)


def test_frame_is_copied_and_read_only():
    f = frame()
    src = FrameSource(f)
    f[0, 0] = 0xABCDEF
    assert src(np.array([0]), np.array([0]))[0] == 0
    with pytest.raises(ValueError):
        src.frame[0, 0] = 1


@pytest.mark.parametrize("extra", [0, 20])  # the few-pixel and the numpy paths
def test_second_request_of_a_pixel_raises_and_changes_nothing(extra):
    src = FrameSource(np.zeros((10, 10), dtype=np.uint32))
    src(np.array([1, 2]), np.array([1, 1]))
    xs = np.array([0, 2] + list(range(extra)), dtype=np.int64) % 10
    ys = np.array([0, 1] + [5 + k // 10 for k in range(extra)])
    with pytest.raises(DuplicateTraceError, match=r"pixel \(x=2, y=1\) requested again"):
        src(xs, ys)
    assert (src.calls, src.pixels) == (1, 2)
    assert src.requested.sum() == 2  # (0, 0) of the failed call was not recorded
    src(np.array([0]), np.array([0]))


@pytest.mark.parametrize("size", [3, 100, 2000])  # tiny, small and large batch paths
def test_duplicate_inside_one_batch_raises_and_changes_nothing(size):
    src = FrameSource(np.zeros((100, 100), dtype=np.uint32))  # 1/64 of it: 156
    flat = np.arange(size, dtype=np.int64) + 7
    flat[-1] = flat[size // 2]
    with pytest.raises(DuplicateTraceError, match="twice in one batch"):
        src(flat % 100, flat // 100)
    assert (src.calls, src.pixels, int(src.requested.sum())) == (0, 0, 0)
    src(flat[:-1] % 100, flat[:-1] // 100)  # the same batch without the duplicate is fine
    assert src.pixels == size - 1


@pytest.mark.parametrize("size", [1, 12])  # the few-pixel and the numpy paths
def test_bad_requests_raise(size):
    src = FrameSource(frame())
    zeros = np.zeros(size, dtype=np.int64)
    with pytest.raises(ValueError, match="equal shapes"):
        src(zeros, np.zeros(size + 1, dtype=np.int64))
    with pytest.raises(ValueError, match=r"xs must be in 0\.\.4"):
        src(zeros + 5, zeros)
    with pytest.raises(ValueError, match=r"ys must be in 0\.\.2"):
        src(zeros, zeros - 1)
    with pytest.raises(TypeError, match="integer dtype"):
        src(zeros.astype(float), zeros)
    assert src.calls == 0 and src.pixels == 0


def test_bad_frames_raise():
    with pytest.raises(ValueError, match="2-D"):
        FrameSource(np.zeros(4, dtype=np.uint32))
    with pytest.raises(ValueError, match="2-D"):
        FrameSource(np.zeros((0, 4), dtype=np.uint32))
    with pytest.raises(ValueError, match="0..0xFFFFFF"):
        FrameSource(np.full((2, 2), 0x1000000, dtype=np.uint32))
    with pytest.raises(TypeError, match="integer dtype"):
        FrameSource(np.zeros((2, 2), dtype=np.float64))


@pytest.mark.parametrize("size", [2, 30])  # the few-pixel and the numpy paths
def test_call_trace_validates_the_answer(size):
    xs = np.arange(size, dtype=np.int64)
    ys = np.zeros(size, dtype=np.int64)
    got = call_trace(lambda x, y: x + 10 * y, xs, ys)
    assert got.dtype == np.uint32 and got.tolist() == list(range(size))
    with pytest.raises(ValueError, match="shape"):
        call_trace(lambda x, y: np.zeros(size + 1, dtype=np.uint32), xs, ys)
    with pytest.raises(TypeError, match="integer dtype"):
        call_trace(lambda x, y: np.zeros(size), xs, ys)
    with pytest.raises(ValueError, match="outside 0..0xFFFFFF"):
        call_trace(lambda x, y: np.full(size, 1 << 24), xs, ys)
    with pytest.raises(ValueError, match="outside 0..0xFFFFFF"):
        call_trace(lambda x, y: np.full(size, -1), xs, ys)


@pytest.mark.parametrize("mode", ["refine", "fixed", "variable"])
def test_model_calls_any_trace_callback_with_the_contract(mode):
    """A plain function as callback: int64 1-D arrays of equal shape, never
    empty, each pixel once, colours depending only on the pixel."""
    W, H = 23, 4
    seen: set[tuple[int, int]] = set()

    def trace(xs, ys):
        assert xs.dtype == np.int64 and ys.dtype == np.int64
        assert xs.shape == ys.shape and xs.ndim == 1 and xs.size > 0
        for x, y in zip(xs.tolist(), ys.tolist()):
            assert 0 <= x < W and 0 <= y < H and (x, y) not in seen
            seen.add((x, y))
        return ((xs * 37 + ys * 11) % 256) * 0x010101

    res = run(trace, Params(W, H, 5, 40, "linear", mode))
    assert {(int(x), int(y)) for y, x in zip(*np.nonzero(res.traced))} == seen
    assert res.accounting.rays == len(seen)


def test_bad_callback_answer_surfaces_from_run():
    with pytest.raises(ValueError, match="outside 0..0xFFFFFF"):
        run(lambda xs, ys: np.full(xs.shape, 0x1000000), Params(8, 2, 4, 3))
