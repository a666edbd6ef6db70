"""The compiled fast paths of ``refine2d`` against slower references.

* :func:`golden.check_kernels.fill_cells` writes a run of pixels at a time and
  divides by a reciprocal; it must equal the per-pixel fill of
  docs/METHODS.md section 2, written here in numpy, on every cell size the
  model makes (and larger ones, which divide).
* From a frame known in advance, ``probe`` / ``recheck`` run to their
  fixpoint with a queue of grid cells
  (:func:`golden.check_fixpoint.checked2d_fixpoint`); repeating full passes
  until one marks nothing new (:func:`golden.refine2d_checks.checked_cells_by_passes`,
  also the on-demand path) is the slow reference. On frames larger than the
  hypothesis tests draw (thin lines, ID bands, discs, noise), both must give
  the same OK cells in the same order, histograms and ray set, and the whole
  run the same frame, rays and accounting as a plain trace callback.
"""

from __future__ import annotations

import numpy as np
import pytest

from golden import FrameSource, Params, interpolate, run
from golden.benchmark import synthetic_frame
from golden.check_kernels import fill_cells
from golden.fill_kernels import MAX_DIV, reciprocal
from golden.refine import depth_levels
from golden.refine2d_checks import checked_cells, checked_cells_by_passes
from golden.trace_state import TraceState
from method_references import Plain


def ref_cell_fill(c, x0, x1, y0, y1, fill):
    """docs/METHODS.md section 2 at every pixel of a closed cell (corners left 0), per channel."""
    nx, ny = x1 - x0, y1 - y0
    jj, ii = np.mgrid[0:ny + 1, 0:nx + 1].astype(np.int64)
    out = np.zeros((ny + 1, nx + 1), dtype=np.int64)
    for sh in (16, 8, 0):
        a, b, cc, d = ((np.int64(c[y, x]) >> sh) & 255 for y, x in
                       ((y0, x0), (y0, x1), (y1, x0), (y1, x1)))

        def one(p, q, n, i):
            if fill == "average":
                return (p + q) >> 1
            return (p * (n - i) + q * i + n // 2) // max(n, 1)

        if fill == "average":
            inside = np.full_like(ii, (a + b + cc + d) >> 2)
        else:
            n = max(nx * ny, 1)
            inside = (a * (nx - ii) * (ny - jj) + b * ii * (ny - jj) + cc * (nx - ii) * jj
                      + d * ii * jj + n // 2) // n
        value = inside
        value = np.where((ii == 0) | (ii == nx), np.where(ii == 0, one(a, cc, ny, jj),
                                                           one(b, d, ny, jj)), value)
        value = np.where((jj == 0) | (jj == ny), np.where(jj == 0, one(a, b, nx, ii),
                                                           one(cc, d, nx, ii)), value)
        out |= value << sh
    corner = ((ii == 0) | (ii == nx)) & ((jj == 0) | (jj == ny))
    return np.where(corner, 0, out)


@pytest.mark.parametrize("fill", ["average", "linear"])
@pytest.mark.parametrize("colours", ["random", "extremes"])
def test_fill_cells_equals_the_per_pixel_fill_on_every_cell_size(fill, colours):
    """Every nx in 0..64 with ny in 0..16 (the model's cells), and cells whose nx ny is just
    below, at and above the largest divisor done by reciprocal (4096), which then divides."""
    rng = np.random.default_rng(7)
    sizes = [(nx, ny) for nx in range(65) for ny in range(17)] + [(64, 64), (63, 65), (65, 64),
                                                                  (100, 41), (1, 90), (90, 1)]
    for nx, ny in sizes:
        if colours == "random":
            c = rng.integers(0, 1 << 24, size=(ny + 1, nx + 1), dtype=np.uint32)
        else:                               # largest steps both ways: 0 against 255 per channel
            c = rng.choice(np.array([0x000000, 0xFFFFFF, 0xFF00FF, 0x00FF00], dtype=np.uint32),
                           size=(ny + 1, nx + 1))
        out = np.zeros((ny + 1, nx + 1), dtype=np.uint32)
        one = np.zeros(1, dtype=np.int64)
        fill_cells(c, one, one + nx, one, one + ny, fill == "linear", out)
        want = ref_cell_fill(c, 0, nx, 0, ny, fill)
        assert np.array_equal(out.astype(np.int64), want), (nx, ny)


def test_division_by_reciprocal_is_exact_up_to_its_bound():
    """``(num * ceil(2**32 / d)) >> 32 == num // d`` for every d <= 4096 and 0 <= num < 256 d
    (the fills' numerators): it rounds down, so checking each quotient's first and last
    numerator checks all of them."""
    k = np.arange(257, dtype=np.int64)
    for d in range(1, MAX_DIV + 1):
        num = np.concatenate([k * d, k * d + d - 1])
        num = num[num < 256 * d]
        assert np.array_equal((num * reciprocal(d)) >> 32, num // d), d


def thin_lines(W, H, seed):
    """Grey with one-pixel lines (rows, columns, diagonals) of other colours and IDs."""
    rng = np.random.default_rng(seed)
    frame = np.full((H, W), 0x808080, dtype=np.uint32)
    ids = np.zeros((H, W), dtype=np.uint16)
    yy, xx = np.mgrid[0:H, 0:W]
    for k in range(8):
        colour = int(rng.integers(0, 1 << 24))
        kind, at = k % 3, int(rng.integers(0, max(W, H)))
        line = [yy == at % H, xx == at % W, (xx - yy) == at % W - H // 2][kind]
        frame[line] = colour
        ids[line] = k + 1
    return frame, ids


def _name(value):
    """The test id of a frame: its name (the arrays get none)."""
    return value if isinstance(value, str) else ""


def frames():
    """(name, frame, ids) of a few structured and random frames, 150 x 113."""
    W, H = 150, 113
    out = []
    for kind in ("smooth", "noise"):
        f = synthetic_frame(kind, W, H, seed=5)
        out.append((kind, f, (f >> 20).astype(np.uint16)))
    f, ids = thin_lines(W, H, 1)
    out.append(("lines", f, ids))
    rng = np.random.default_rng(2)
    blocks = rng.integers(0, 1 << 24, size=(H // 7 + 1, W // 9 + 1)).astype(np.uint32)
    f = np.kron(blocks, np.ones((7, 9), dtype=np.uint32))[:H, :W]
    out.append(("blocks", f, rng.integers(0, 3, size=(H, W)).astype(np.uint16)))
    return out


CASES = [(16, 8, 8, 1, 1, 11), (8, 8, 8, 0, 1, 0), (12, 5, 3, 2, 1, 11), (4, 4, 64, 1, 1, 2),
         (9, 16, 256, 1, 1, 11), (8, 8, 8, 3, 0, 11), (5, 3, 1, 0, 1, 0)]


@pytest.mark.parametrize("name, frame, ids", frames(), ids=_name)
@pytest.mark.parametrize("sx, sy, eps, probe, recheck, id_bits", CASES)
def test_queue_to_the_fixpoint_equals_full_passes(name, frame, ids, sx, sy, eps, probe, recheck,
                                                  id_bits):
    H, W = frame.shape
    p = Params(W, H, sx, eps, "linear", "refine2d", step_y=sy, probe=probe, recheck=recheck,
               id_bits=id_bits)
    levels = max(depth_levels(p.step), depth_levels(p.cell_height))
    got = []
    for walk in (checked_cells, checked_cells_by_passes):
        state = TraceState(FrameSource(frame, ids), W, H, p.id_bits, p.test)
        ok_cells, ok_hist, fail_hist = walk(state, p, levels)
        got.append((ok_cells, ok_hist, fail_hist, state.traced.copy()))
    (fast_cells, *fast), (slow_cells, *slow) = got
    assert fast[0] == slow[0] and fast[1] == slow[1]
    assert np.array_equal(fast[2], slow[2])
    for depth, (a, b) in enumerate(zip(fast_cells, slow_cells)):
        assert all(np.array_equal(u, v) for u, v in zip(a, b)), depth
    whole, plain = interpolate(frame, p, ids=ids), run(Plain(frame, ids), p)
    assert np.array_equal(whole.frame, plain.frame)
    assert np.array_equal(whole.traced, plain.traced)
    assert whole.accounting == plain.accounting


@pytest.mark.parametrize("name, frame, ids", frames(), ids=_name)
@pytest.mark.parametrize("options", [dict(id_bits=8), dict(id_bits=11, stagger=1),
                                     dict(test="contrast"), dict(coherence=1, stagger=1),
                                     dict(coherence=1, id_bits=2, test="contrast")])
@pytest.mark.parametrize("step, eps, fill", [(8, 8, "linear"), (13, 3, "average"),
                                             (64, 256, "linear"), (4, 0, "average")])
def test_compiled_row_walk_equals_the_level_walk(name, frame, ids, options, step, eps, fill):
    """``refine`` with its options from a frame (the compiled row walk, which writes the fill)
    equals the on-demand numpy walks: frame, rays, accounting."""
    H, W = frame.shape
    p = Params(W, H, step, eps, fill, "refine", **options)
    whole, plain = interpolate(frame, p, ids=ids), run(Plain(frame, ids), p)
    assert np.array_equal(whole.frame, plain.frame)
    assert np.array_equal(whole.traced, plain.traced)
    assert whole.accounting == plain.accounting


@pytest.mark.parametrize("name, frame, ids", frames(), ids=_name)
@pytest.mark.parametrize("sx, sy, eps", [(8, 8, 0), (3, 16, 8), (16, 2, 64), (1, 1, 8)])
def test_edges_where_no_cell_can_be_an_edge_cell_is_plain_refine2d(name, frame, ids, sx, sy, eps):
    """With eps = 0 or a grid cell side below 4 the edge rule never applies, so ``edges = 1``
    runs the plain (compiled) walk: the level walk with the rule tried at every depth must
    give the same OK cells, histograms and rays, and no edge cell."""
    from golden.refine2d import _levels_numpy

    H, W = frame.shape
    p = Params(W, H, sx, eps, "linear", "refine2d", step_y=sy, edges=1)
    levels = max(depth_levels(p.step), depth_levels(p.cell_height))
    got = []
    for edge_fills in ([], None):
        state = TraceState(FrameSource(frame, ids), W, H, p.id_bits, p.test)
        if edge_fills is None:
            ok_cells, ok_hist, fail_hist = checked_cells(state, p, levels)
        else:
            ok_cells, ok_hist, fail_hist = _levels_numpy(state, p, levels, edge_fills)
            assert all(flat.size == 0 for flat, _, _ in edge_fills)
        got.append((ok_cells, list(ok_hist), list(fail_hist), state.traced.copy()))
    (a_cells, *a), (b_cells, *b) = got
    assert a[0] == b[0] and a[1] == b[1] and np.array_equal(a[2], b[2])
    for u, v in zip(a_cells, b_cells):               # the same cells, in another order
        assert sorted(zip(*(w.tolist() for w in u))) == sorted(zip(*(w.tolist() for w in v)))
    whole, plain = interpolate(frame, p, ids=ids), run(Plain(frame, ids), p)
    assert np.array_equal(whole.frame, plain.frame) and whole.accounting == plain.accounting
