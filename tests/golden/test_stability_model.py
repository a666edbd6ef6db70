"""Extreme and stiff cases of the golden model (issue 7).

What the owners' tests already cover is not repeated here (eps = 0 and 256 on
random small frames, s = 1, W or H = 1..2, alternating rows: see
``tests/golden/test_golden_modes.py``). This file adds the largest frame width, the
step at and beyond the width, the alternating-pixel worst case, saturated
ramps with linear fill, one-pixel spikes and one-pixel lines, with the
expected values derived from CONTRACT 3, never read off the output.
"""

import numpy as np
import pytest

from golden import FrameSource, Params, grid_positions, interpolate, run
from conftest import pack
from contract import FILLS

BLACK, WHITE = 0x000000, 0xFFFFFF


def _chans(frame):
    f = np.asarray(frame, dtype=np.int64)
    return np.stack([(f >> 16) & 255, (f >> 8) & 255, f & 255], axis=-1)


# ------------------------------------------------------------- W = 8192


@pytest.mark.parametrize("fill", FILLS)
def test_widest_rows_8192(fill):
    """W = 8192 (the maximum): ray and segment counts stay consistent, no overflow."""
    W, H, s = 8192, 2, 64
    rng = np.random.default_rng(8192)
    x = np.arange(W)
    smooth = pack((x * 255) // (W - 1), 255 - (x * 255) // (W - 1), np.full(W, 128))
    noise = rng.integers(0, 1 << 24, W).astype(np.uint32)
    frame = np.stack([smooth, noise])
    grid = grid_positions(W, s)
    assert grid.size == W // s + 1 and grid[-1] == W - 1     # 0, 64, ..., 8128, 8191

    res = interpolate(frame, Params(W, H, s, 8, fill))
    acc = res.accounting
    assert (res.traced.sum(axis=1) <= W).all()
    assert acc.rays == H * grid.size + acc.failed_tests
    assert acc.rays == int(res.traced.sum()) and acc.pairs == acc.rays - H
    assert np.array_equal(res.frame[res.traced], frame[res.traced])
    assert int(res.frame.max()) <= 0xFFFFFF
    assert res.traced[1].all()              # noise: every segment fails down to n = 1
    assert res.traced[0].sum() < W // 4     # the smooth ramp needs few refinements

    full = interpolate(frame, Params(W, H, s, 0, fill))
    assert np.array_equal(full.frame, frame) and full.accounting.rays == W * H
    grid_only = interpolate(frame, Params(W, H, s, 256, fill))
    assert grid_only.accounting.rays == H * grid.size
    assert grid_only.accounting.ok_segments == H * (grid.size - 1)


def test_largest_frame_parameters_accepted_and_one_more_refused():
    p = Params(8192, 8192, 64, 256)
    assert p.pixels == 8192 * 8192
    for name in ("width", "height"):
        with pytest.raises(ValueError, match=r"1\.\.8192"):
            Params(**{"width": 8192, "height": 8192, "step": 64, "eps": 0, name: 8193})


# ------------------------------------------------------------- s >= W


@pytest.mark.parametrize("fill", FILLS)
@pytest.mark.parametrize("W", [3, 9, 40])
def test_step_at_and_beyond_the_width_is_the_same_run(W, fill):
    """For every s >= W - 1 the grid is {0, W-1}: the run cannot depend on s."""
    rng = np.random.default_rng(W)
    frame = rng.integers(0, 1 << 24, (3, W)).astype(np.uint32)
    frame[1] = 0x336699                           # one flat row: a single OK segment
    runs = [interpolate(frame, Params(W, 3, s, 20, fill)) for s in (W - 1, W, W + 1, 64)]
    for r in runs[1:]:
        assert np.array_equal(r.frame, runs[0].frame)
        assert np.array_equal(r.traced, runs[0].traced)
        assert r.accounting.failed_tests == runs[0].accounting.failed_tests
    assert runs[0].traced[1].tolist() == [True] + [False] * (W - 2) + [True]
    assert np.array_equal(runs[0].frame[1], frame[1])


# ------------------------------------------------------------- alternating pixels


@pytest.mark.parametrize("fill", FILLS)
@pytest.mark.parametrize("s", [1, 2, 3, 4, 5, 7, 8, 16, 63, 64])
def test_alternating_pixels_worst_case(s, fill):
    """Black/white every pixel, eps < 256: at most W rays a row; aliasing is exact.

    W is odd so every grid pixel 0, s, 2s, ..., W-1 of an even step is even,
    hence white: all tests pass, only the grid is traced and every odd pixel
    comes out white (wrong by 255). An odd step's grid mixes both colours.
    """
    W, H = 65, 2
    x = np.arange(W)
    frame = np.tile(np.where(x % 2 == 0, WHITE, BLACK).astype(np.uint32), (H, 1))
    res = interpolate(frame, Params(W, H, s, 128, fill))
    acc = res.accounting
    grid = grid_positions(W, s)
    per_row = res.traced.sum(axis=1)
    assert (per_row <= W).all()
    assert acc.rays == H * grid.size + acc.failed_tests
    assert np.array_equal(res.frame[res.traced], frame[res.traced])
    if s == 1:
        assert res.traced.all() and np.array_equal(res.frame, frame)
    elif s % 2 == 0:
        assert acc.failed_tests == 0 and acc.rays == H * grid.size
        assert (res.frame == WHITE).all()
        wrong = res.frame != frame
        assert np.array_equal(wrong, np.tile(x % 2 == 1, (H, 1)))
    else:
        assert acc.failed_tests > 0
        # a pair of traced pixels an even distance apart has equal colours and passes,
        # so an odd step never traces the whole row
        assert (per_row < W).all()


# ------------------------------------------------------------- saturated ramps


@pytest.mark.parametrize("s", [2, 5, 16, 64])
@pytest.mark.parametrize("eps", [64, 256])
def test_saturated_ramps_linear_fill_never_wraps(s, eps):
    """Ramps clipped at 0 and 255, ramps over the full range and a 0 <-> 255 step:
    every filled channel lies between its segment's end values (no wrap-around)."""
    W, H = 200, 4
    x = np.arange(W)
    up = np.clip(x * 3 - 100, 0, 255)            # 0 ... ramp ... 255, saturated both ends
    down = 255 - up
    frame = np.stack([
        pack(up, down, np.full(W, 255)),
        pack(np.full(W, 255), up, down),
        pack(np.where(x < W // 2, 0, 255), np.where(x < W // 2, 255, 0), up),
        pack((x * 255) // (W - 1), 255 - (x * 255) // (W - 1), np.full(W, 0)),
    ]).astype(np.uint32)
    res = interpolate(frame, Params(W, H, s, eps, "linear"))
    out, ref = _chans(res.frame), _chans(frame)
    for y in range(H):
        xs = np.flatnonzero(res.traced[y])
        for x0, x1 in zip(xs[:-1], xs[1:]):
            lo = np.minimum(ref[y, x0], ref[y, x1])
            hi = np.maximum(ref[y, x0], ref[y, x1])
            seg = out[y, x0 + 1:x1]
            assert (seg >= lo).all() and (seg <= hi).all(), (y, x0, x1)
            # linear fill is monotone between the ends
            d = np.diff(out[y, x0:x1 + 1], axis=0)
            rising = ref[y, x1] >= ref[y, x0]
            assert ((d >= 0) | ~rising).all() and ((d <= 0) | rising).all()
    # a saturated channel (255 at both ends of every segment) stays 255
    assert (out[0, :, 2] == 255).all() and (out[1, :, 0] == 255).all()


# ------------------------------------------------------------- spikes and thin lines


@pytest.mark.parametrize("s", [2, 3, 5, 8, 16, 64])
def test_one_pixel_spike_survives_only_on_the_grid(s):
    """A one-pixel spike on a flat row: the grid ends around it are equal, so the
    segment passes and the spike is filled over, unless the spike is a grid pixel
    (then the refinement recovers the row exactly). Endpoint-only tests cannot see
    a feature between two traced pixels: the known limit of the algorithm."""
    W = 70
    grid = set(grid_positions(W, s).tolist())
    frame = np.full((W, W), 0x404040, dtype=np.uint32)
    frame[np.arange(W), np.arange(W)] = 0xFFFFFF          # row y has its spike at x = y
    res = interpolate(frame, Params(W, W, s, 16, "linear"))
    for y in range(W):
        exact = np.array_equal(res.frame[y], frame[y])
        assert exact == (y in grid), y
        if y not in grid:
            assert (res.frame[y] == 0x404040).all()        # lost without a trace
            assert res.traced[y].sum() == len(grid)


def line_survival(width, step):
    """Share of the positions of a one-pixel vertical line that survive (CONTRACT 3:
    exactly the grid positions), the figure documented in ``docs/STABILITY.md``."""
    return grid_positions(width, step).size / width


@pytest.mark.parametrize("s", [1, 2, 3, 4, 5, 8, 16, 32, 64])
def test_one_pixel_line_survival_at_each_step(s):
    """A one-pixel vertical line at every position x of a 256-wide frame (one row
    per position): survives exactly at the grid positions, a share ~ 1/s."""
    W = 256
    frame = np.full((W, W), 0x202020, dtype=np.uint32)
    frame[np.arange(W), np.arange(W)] = 0xE0E0E0
    res = interpolate(frame, Params(W, W, s, 8, "average"))
    survived = res.frame[np.arange(W), np.arange(W)] == 0xE0E0E0
    assert survived.mean() == pytest.approx(line_survival(W, s))
    assert np.array_equal(np.flatnonzero(survived), grid_positions(W, s))


@pytest.mark.parametrize("s", [2, 3, 5, 8])
def test_lines_as_wide_as_the_step_always_survive(s):
    """A line of width w >= s always holds a grid pixel, so it is always seen (and,
    with an exact-colour tolerance, recovered exactly); narrower ones can vanish."""
    W = 64
    grid = grid_positions(W, s)
    for w in range(1, s + 1):
        lost = 0
        for x0 in range(0, W - w):
            row = np.full((1, W), 0x101010, dtype=np.uint32)
            row[0, x0:x0 + w] = 0xF0F0F0
            res = run(FrameSource(row), Params(W, 1, s, 1, "average"))
            hit = bool(((grid >= x0) & (grid < x0 + w)).any())
            assert np.array_equal(res.frame, row) == hit, (w, x0)
            lost += not hit
        assert (lost == 0) == (w >= s)
