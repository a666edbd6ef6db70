"""Properties and edge cases of the three algorithms (CONTRACT section 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from golden import (
    FrameSource,
    Params,
    depth_levels,
    grid_positions,
    interpolate,
    next_step,
    refine_row,
    run,
)

__all__: list[str] = []

MODES = ["refine", "fixed", "variable"]
FILLS = ["average", "linear"]
B, Wh = 0x000000, 0xFFFFFF


def chans(c: int) -> tuple[int, int, int]:
    return (c >> 16) & 255, (c >> 8) & 255, c & 255


def scalar_fill(a: int, b: int, n: int, i: int, fill: str) -> int:
    out = 0
    for sh, x, y in zip((16, 8, 0), chans(a), chans(b)):
        k = (x + y) >> 1 if fill == "average" else (x * (n - i) + y * i + n // 2) // n
        out |= k << sh
    return out


def scalar_ok(a: int, b: int, eps: int) -> bool:
    return all(abs(x - y) < eps for x, y in zip(chans(a), chans(b)))


def small_frames(max_w: int = 70, max_h: int = 5):
    shapes = st.tuples(st.integers(1, max_h), st.integers(1, max_w))
    smooth = shapes.flatmap(
        lambda hw: hnp.arrays(np.int64, hw + (3,), elements=st.integers(-3, 3)).map(
            lambda d: np.clip(128 + np.cumsum(d, axis=1) * 9, 0, 255)
        )
    ).map(lambda rgb: ((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]).astype(np.uint32))
    rough = shapes.flatmap(lambda hw: hnp.arrays(np.uint32, hw, elements=st.integers(0, 0xFFFFFF)))
    return st.one_of(smooth, rough)


def all_params(frame: np.ndarray, **kw) -> list[Params]:
    H, W = frame.shape
    out = []
    for mode in MODES:
        for fill in FILLS:
            args = dict(width=W, height=H, step=kw.get("step", 4), eps=kw.get("eps", 8), fill=fill, mode=mode)
            args.update({k: v for k, v in kw.items() if k not in ("step", "eps")})
            out.append(Params(**args))
    return out


# ---------------------------------------------------------------- the extremes


@settings(max_examples=60, deadline=None)
@given(small_frames(), st.integers(1, 64))
def test_eps_zero_gives_the_reference_frame_and_traces_everything(frame, step):
    for p in all_params(frame, step=step, eps=0):
        res = interpolate(frame, p)
        assert np.array_equal(res.frame, frame), p
        assert res.traced.all() and res.accounting.rays == frame.size
        assert res.accounting.ok_segments == 0


@settings(max_examples=60, deadline=None)
@given(small_frames(), st.integers(1, 64), st.sampled_from(FILLS))
def test_eps_256_refine_traces_only_the_grid(frame, step, fill):
    H, W = frame.shape
    grid = grid_positions(W, step)
    res = interpolate(frame, Params(W, H, step, 256, fill, "refine"))
    expect = np.zeros((H, W), dtype=bool)
    expect[:, grid] = True
    assert np.array_equal(res.traced, expect)
    acc = res.accounting
    tested = int((np.diff(grid) > 1).sum()) * H
    assert acc.rays == H * grid.size
    assert (acc.ok_segments, acc.failed_tests) == (tested, 0)
    assert acc.depth_histogram[:1] == ((tested,) if step > 1 else ())
    assert sum(acc.depth_histogram[1:]) == 0
    for y in range(H):  # every interior pixel is the fill of its grid segment
        for x0, x1 in zip(grid.tolist(), grid[1:].tolist()):
            a, b = int(frame[y, x0]), int(frame[y, x1])
            for x in range(x0 + 1, x1):
                assert res.frame[y, x] == scalar_fill(a, b, x1 - x0, x - x0, fill)


@settings(max_examples=40, deadline=None)
@given(small_frames(), st.sampled_from([0, 5, 100, 256]))
def test_step_one_traces_everything(frame, eps):
    for p in all_params(frame, step=1, eps=eps, s_min=1, s_max=1):
        res = interpolate(frame, p)
        assert res.traced.all() and np.array_equal(res.frame, frame)
        assert (res.accounting.ok_segments, res.accounting.failed_tests) == (0, 0)  # no interior, no test


# ---------------------------------------------------------------- invariants


@settings(max_examples=100, deadline=None)
@given(small_frames(), st.integers(1, 64), st.sampled_from([1, 4, 16, 64, 200]), st.sampled_from(FILLS))
def test_refine_structure(frame, step, eps, fill):
    """Independent of the reference: the refine frame is fully determined by
    its ray set. Between two neighbouring traced pixels with a gap there is
    an OK segment filled by the rule; neighbours that fail ok() are adjacent."""
    H, W = frame.shape
    src = FrameSource(frame)
    res = run(src, Params(W, H, step, eps, fill, "refine"))
    acc = res.accounting
    grid = grid_positions(W, step)
    assert res.traced[:, grid].all()
    assert acc.rays == H * grid.size + acc.failed_tests  # one centre pixel per failed test
    assert acc.pairs == acc.rays - H
    assert sum(acc.depth_histogram) == acc.ok_segments
    assert sum(acc.failed_depth_histogram) == acc.failed_tests
    assert len(acc.depth_histogram) == depth_levels(step)
    assert src.calls <= 1 + depth_levels(step)  # one trace batch per level, whole frame
    assert np.array_equal(res.frame[res.traced], frame[res.traced])
    ok_count = 0
    for y in range(H):
        xs = np.flatnonzero(res.traced[y]).tolist()
        for x0, x1 in zip(xs, xs[1:]):
            a, b = int(frame[y, x0]), int(frame[y, x1])
            if x1 - x0 > 1:
                assert scalar_ok(a, b, eps)
                ok_count += 1
                for x in range(x0 + 1, x1):
                    assert res.frame[y, x] == scalar_fill(a, b, x1 - x0, x - x0, fill)
    assert ok_count == acc.ok_segments  # every OK segment is one such gap


@settings(max_examples=60, deadline=None)
@given(small_frames(), st.integers(1, 20), st.sampled_from([0, 3, 30, 256]))
def test_every_pixel_written_and_accounting_consistent(frame, step, eps):
    H, W = frame.shape
    for p in all_params(frame, step=step, eps=eps):
        src = FrameSource(frame)
        res = run(src, p)
        acc = res.accounting
        assert res.frame.shape == (H, W) and res.frame.dtype == np.uint32
        assert int(res.frame.max()) <= 0xFFFFFF  # no pixel left at the unwritten marker
        assert np.array_equal(res.frame[res.traced], frame[res.traced])
        assert np.array_equal(src.requested, res.traced) and src.pixels == acc.rays
        assert res.traced[:, 0].all() and res.traced[:, W - 1].all()
        assert (res.traced.sum(axis=1) <= W).all()
        assert acc.pairs == acc.rays - H
        assert acc.pairs_below_1pct + acc.pairs_above_25pct <= acc.pairs
        assert acc.ray_fraction == acc.rays / (W * H)
        if p.mode == "fixed":
            assert src.calls <= W + 1


@settings(max_examples=40, deadline=None)
@given(small_frames(max_h=6), st.integers(1, 20), st.sampled_from([2, 9, 40]), st.randoms(use_true_random=False))
def test_rows_are_independent(frame, step, eps, rnd):
    H, W = frame.shape
    order = list(range(H))
    rnd.shuffle(order)
    for mode in ("refine", "fixed"):
        p = Params(W, H, step, eps, "linear", mode)
        whole = interpolate(frame, p)
        shuffled = interpolate(frame[order], p)
        assert np.array_equal(shuffled.frame, whole.frame[order])
        assert np.array_equal(shuffled.traced, whole.traced[order])
        for y in range(H):
            one = interpolate(frame[y : y + 1], Params(W, 1, step, eps, "linear", mode))
            assert np.array_equal(one.frame[0], whole.frame[y])
            if mode == "refine":
                out, traced, stats = refine_row(frame[y], step, eps, "linear")
                assert np.array_equal(out, whole.frame[y]) and np.array_equal(traced, whole.traced[y])
                assert stats.rays == int(whole.traced[y].sum())


# ---------------------------------------------------------------- hand-worked rows


def test_refine_worked_example():
    F = Wh
    row = np.array([B, B, B, B, B, B, F, F, F], dtype=np.uint32)
    out, traced, stats = refine_row(row, 8, 10, "average")
    # grid 0, 8 fails -> 4; (0,4) OK; (4,8) fails -> 6; (4,6) fails -> 5; (6,8) OK
    assert np.flatnonzero(traced).tolist() == [0, 4, 5, 6, 8]
    assert np.array_equal(out, row)
    assert stats.depth_histogram == (0, 1, 1) and stats.failed_depth_histogram == (1, 1, 1)
    assert (stats.ok_segments, stats.failed_tests, stats.rays) == (2, 3, 5)


def test_refine_grid_aliasing_example():
    # alternating pixels, even step: the grid sees only black, so it is all OK
    row = np.array([B, Wh] * 4 + [B], dtype=np.uint32)
    out, traced, stats = refine_row(row, 4, 1, "linear")
    assert np.flatnonzero(traced).tolist() == [0, 4, 8]
    assert (out == B).all() and stats.ok_segments == 2
    # odd step, grid 0 3 6 8: (0,3) fails -> 1, (1,3) white-white OK;
    # (3,6) fails -> 4, (4,6) black-black OK; (6,8) OK. Aliasing again.
    out, traced, stats = refine_row(row, 3, 255, "linear")
    assert np.flatnonzero(traced).tolist() == [0, 1, 3, 4, 6, 8]
    assert out.tolist() == [B, Wh, Wh, Wh, B, B, B, B, B]
    assert (stats.ok_segments, stats.failed_tests) == (3, 2)


def test_linear_and_average_fill_values():
    row = np.array([0x000000, 1, 2, 3, 0x0000FF], dtype=np.uint32)
    out, traced, _ = refine_row(row, 4, 256, "linear")
    assert out.tolist() == [0, 64, 128, 191, 255] and traced.tolist() == [1, 0, 0, 0, 1]
    out, _, _ = refine_row(row, 4, 256, "average")
    assert out.tolist() == [0, 127, 127, 127, 255]
    sat = np.array([B, 0, 0, Wh], dtype=np.uint32)
    assert refine_row(sat, 3, 256, "average")[0].tolist() == [B, 0x7F7F7F, 0x7F7F7F, Wh]
    assert refine_row(sat, 3, 256, "linear")[0].tolist() == [B, 0x555555, 0xAAAAAA, Wh]
    assert refine_row(sat, 3, 255, "linear")[1].all()  # 255 is not < 255


def test_fixed_worked_examples():
    F = Wh
    row = np.array([B, B, B, B, F, F, F], dtype=np.uint32)
    res = interpolate(row[None, :], Params(7, 1, 3, 10, "average", "fixed"))
    # (0,3) OK; (3,6) fails -> 4; no room from 4 on: 5, 6 traced one by one
    assert np.flatnonzero(res.traced[0]).tolist() == [0, 3, 4, 5, 6]
    assert (res.accounting.ok_segments, res.accounting.failed_tests) == (1, 1)
    assert np.array_equal(res.frame[0], row)
    const = np.full((1, 10), 0x123456, dtype=np.uint32)
    res = interpolate(const, Params(10, 1, 4, 1, "linear", "fixed"))
    assert np.flatnonzero(res.traced[0]).tolist() == [0, 4, 8, 9]
    assert (res.frame == 0x123456).all()


def test_fixed_keeps_traced_pixels_inside_a_filled_segment():
    # (0,2) fails: 1 traced; (1,3) OK: its interior is pixel 2, which was the
    # failed test's xt, traced, so it keeps its colour instead of the fill.
    row = np.array([0x000000, 0x101010, 0x808080, 0x101010, 0x101010], dtype=np.uint32)
    res = interpolate(row[None, :], Params(5, 1, 2, 0x21, "average", "fixed"))
    assert np.flatnonzero(res.traced[0]).tolist() == [0, 1, 2, 3, 4]
    assert res.frame[0].tolist() == row.tolist()
    assert (res.accounting.ok_segments, res.accounting.failed_tests) == (1, 1)


# ---------------------------------------------------------------- edge sizes


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("fill", FILLS)
@pytest.mark.parametrize("W, H, step", [(1, 3, 4), (2, 3, 4), (61, 2, 8), (31, 3, 5), (5, 2, 5), (5, 2, 64), (40, 1, 7)])
def test_edge_sizes(mode, fill, W, H, step):
    rng = np.random.default_rng(W * 100 + H)
    frame = np.clip(100 + np.cumsum(rng.integers(-2, 3, size=(H, W)), axis=1), 0, 255).astype(np.uint32) * 0x010101
    p = Params(W, H, step, 6, fill, mode)
    src = FrameSource(frame)
    res = run(src, p)
    acc = res.accounting
    assert res.traced[:, 0].all() and res.traced[:, -1].all()
    assert int(res.frame.max()) <= 0xFFFFFF
    assert acc.pairs == acc.rays - H
    if W == 1:
        assert acc.rays == H and acc.pairs == 0
        assert acc.share_below_1pct is None and acc.share_above_25pct is None
    if W <= 2 or (mode == "fixed" and step >= W):
        # W <= 2: no segment has an interior. fixed with s >= W: never room
        # for xt, the walk steps pixel by pixel.
        assert res.traced.all() and acc.ok_segments == acc.failed_tests == 0
    if mode == "refine" and step >= W - 1:
        assert grid_positions(W, step).tolist() == ([0, W - 1] if W > 1 else [0])


def test_saturated_and_alternating_rows():
    W, H = 33, 6
    rows = np.array([B if y % 2 == 0 else Wh for y in range(H)], dtype=np.uint32)
    frame = np.repeat(rows[:, None], W, axis=1)  # alternating black / white rows
    for p in all_params(frame, step=8, eps=1):
        res = interpolate(frame, p)
        assert np.array_equal(res.frame, frame)  # constant rows are reproduced exactly
        per_row = res.traced.sum(axis=1)
        assert (per_row <= W).all()
        if p.mode != "variable":
            assert per_row.tolist() == [res.traced[0].sum()] * H
        if p.mode == "refine":
            assert res.accounting.rays == H * grid_positions(W, 8).size
    # alternating saturated pixels inside rows: the worst case, rays <= W per row
    checker = np.array([[B, Wh][(x + y) % 2] for y in range(H) for x in range(W)], dtype=np.uint32).reshape(H, W)
    for p in all_params(checker, step=5, eps=255):
        res = interpolate(checker, p)
        acc = res.accounting
        assert (res.traced.sum(axis=1) <= W).all()
        assert np.array_equal(res.frame[res.traced], checker[res.traced])
        assert acc.pairs_above_25pct + acc.pairs_below_1pct == acc.pairs  # diffs are 0 or 255
        if p.mode == "fixed":  # odd step: every test compares black with white
            assert res.traced.all() and np.array_equal(res.frame, checker)
            assert acc.failed_tests > 0 and acc.ok_segments == 0
            assert acc.pairs_above_25pct == acc.pairs == (W - 1) * H
            assert acc.share_above_25pct == 1.0 and acc.share_below_1pct == 0.0


# ---------------------------------------------------------------- variable mode


def test_next_step_rule():
    p = Params(101, 1, 4, 8, mode="variable", p_hi=0.9, p_lo=0.5, s_min=2, s_max=6)
    # mx = (101 - 1) // 4 = 25
    assert next_step(4, 25, p) == 5
    assert next_step(4, 23, p) == 5  # 0.92 >= 0.9
    assert next_step(4, 22, p) == 4  # 0.88
    assert next_step(4, 13, p) == 4  # 0.52
    assert next_step(4, 12, p) == 3  # 0.48 < 0.5
    assert next_step(6, 100, p) == 6  # capped at s_max
    assert next_step(2, 0, p) == 2  # floored at s_min
    assert next_step(10, 10, Params(101, 1, 4, 8, mode="variable", p_hi=1.0, p_lo=1.0)) == 11  # 10/10 >= 1
    q = Params(11, 1, 1, 8, mode="variable", p_hi=0.9, p_lo=0.5, s_min=1, s_max=64)
    assert next_step(1, 9, q) == 2  # mx = 10, 9 / 10 >= 0.9 in doubles
    assert next_step(20, 0, q) == 19  # s > W - 1: mx = max(1, 0) = 1


def test_next_step_ninety_percent_boundary():
    p = Params(11, 1, 1, 8, mode="variable")  # mx = 10 at step 1
    assert next_step(1, 9, p) == 2
    assert next_step(1, 8, p) == 1


def test_variable_steps_climb_on_a_flat_frame_and_fall_on_noise():
    W, H = 100, 20
    flat = np.full((H, W), 0x445566, dtype=np.uint32)
    res = interpolate(flat, Params(W, H, 4, 1, "linear", "variable", s_min=2, s_max=9))
    assert res.accounting.steps_per_row == (4, 5, 6, 7, 8, 9) + (9,) * 14
    assert (res.frame == 0x445566).all()
    noise = np.random.default_rng(3).integers(0, 1 << 24, size=(H, W), dtype=np.uint32)
    res = interpolate(noise, Params(W, H, 8, 0, "average", "variable", s_min=3, s_max=9))
    assert res.accounting.steps_per_row == (8, 7, 6, 5, 4, 3) + (3,) * 14
    assert res.traced.all()


def test_variable_with_a_constant_step_equals_fixed():
    rng = np.random.default_rng(11)
    frame = np.clip(120 + np.cumsum(rng.integers(-6, 7, size=(7, 90)), axis=1), 0, 255).astype(np.uint32) * 0x010101
    for eps in (0, 4, 12, 256):
        var = interpolate(frame, Params(90, 7, 6, eps, "linear", "variable", s_min=6, s_max=6))
        fix = interpolate(frame, Params(90, 7, 6, eps, "linear", "fixed"))
        assert np.array_equal(var.frame, fix.frame) and np.array_equal(var.traced, fix.traced)
        assert var.accounting.steps_per_row == (6,) * 7
        assert (var.accounting.ok_segments, var.accounting.failed_tests) == (
            fix.accounting.ok_segments,
            fix.accounting.failed_tests,
        )


# ---------------------------------------------------------------- entry points


def test_interpolate_checks_its_arguments():
    frame = np.zeros((3, 4), dtype=np.uint32)
    with pytest.raises(ValueError, match=r"frame shape \(3, 4\) does not match"):
        interpolate(frame, Params(5, 3, 2, 2))
    with pytest.raises(TypeError, match="golden.Params"):
        interpolate(frame, {"width": 4})
    with pytest.raises(TypeError, match="golden.Params"):
        run(FrameSource(frame), None)
    with pytest.raises(ValueError, match=r"width must be an integer in 1\.\.8192"):
        refine_row(np.zeros(0, dtype=np.uint32), 4, 4, "linear")
    with pytest.raises(ValueError, match="1-D"):
        refine_row(frame, 4, 4, "linear")
