"""The methods beyond the paper (docs/METHODS.md) against plain scalar references.

The references below are written from docs/METHODS.md in plain Python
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

SHIFTS = (16, 8, 0)


def chans(c):
    return [(c >> s) & 0xFF for s in SHIFTS]


#: Mitchell's thresholds R 0.4, G 0.3, B 0.6 as weights, and the test's scale and floor
#: (docs/METHODS.md section 5).
CONTRAST_W, CONTRAST_D, CONTRAST_F = (4, 3, 6), 320, 1


def contrast_pair_ok(a, b, eps):
    """docs/METHODS.md section 5 on one pair: 320 (M - m) < w eps (M + m + 1) per channel."""
    for w, u, v in zip(CONTRAST_W, chans(a), chans(b)):
        hi, lo = max(u, v), min(u, v)
        if not CONTRAST_D * (hi - lo) < w * eps * (hi + lo + CONTRAST_F):
            return False
    return True


class Pix:
    """Traced colours and IDs of a frame, read only after tracing."""

    def __init__(self, frame, ids, id_bits, eps, test="abs"):
        self.frame, self.ids, self.eps = frame, ids, eps
        self.mask = (1 << id_bits) - 1
        self.contrast = test == "contrast"
        self.cache = {}

    def trace(self, x, y):
        if (x, y) not in self.cache:
            self.cache[(x, y)] = self.frame[y][x]

    def c(self, x, y):
        assert (x, y) in self.cache, f"reference read ({x}, {y}) before tracing it"
        return self.cache[(x, y)]

    def ok(self, p, q):
        a, b = self.c(*p), self.c(*q)
        if self.contrast:
            if not contrast_pair_ok(a, b, self.eps):
                return False
        elif not all(abs(u - v) < self.eps for u, v in zip(chans(a), chans(b))):
            return False
        return self.mask == 0 or (self.ids[p[1]][p[0]] ^ self.ids[q[1]][q[0]]) & self.mask == 0


def fill1(a, b, n, i, fill):
    out = 0
    for s, ka, kb in zip(SHIFTS, chans(a), chans(b)):
        k = (ka + kb) >> 1 if fill == "average" else (ka * (n - i) + kb * i + n // 2) // n
        out |= k << s
    return out


def fill2(a, b, c, d, nx, ny, i, j, fill):
    out = 0
    for s, ka, kb, kc, kd in zip(SHIFTS, chans(a), chans(b), chans(c), chans(d)):
        if fill == "average":
            k = (ka + kb + kc + kd) >> 2
        else:
            n = nx * ny
            k = (ka * (nx - i) * (ny - j) + kb * i * (ny - j) + kc * (nx - i) * j
                 + kd * i * j + n // 2) // n
        out |= k << s
    return out


def grid(n, s, offset=0):
    g = [0] + [x for x in range(offset, n, s) if x > 0] if offset else list(range(0, n, s))
    if g[-1] != n - 1:
        g.append(n - 1)
    return g


def ref_rows(frame, ids, p):
    """refine / fixed / variable (with the ID test), coherence and stagger."""
    H, W = len(frame), len(frame[0])
    px = Pix(frame, ids, p.id_bits, p.eps, p.test)
    out = {}
    acc = {"ok": 0, "failed": 0, "steps": [], "okd": {}, "fd": {}}

    def put(x0, x1, y):
        for x in range(x0 + 1, x1):
            out[(x, y)] = fill1(px.c(x0, y), px.c(x1, y), x1 - x0, x - x0, p.fill)

    inherited, s = set(), p.step
    for y in range(H):
        if p.mode == "refine":
            off = ((s // 2 + 1) * y) % s if p.stagger else 0
            pos = sorted(set(grid(W, s, off)) | (inherited if p.coherence else set()))
            failed = set()
            for x in pos:
                px.trace(x, y)

            def process(x0, x1, d):
                if x1 - x0 <= 1:
                    return
                if px.ok((x0, y), (x1, y)):
                    acc["ok"] += 1
                    acc["okd"][d] = acc["okd"].get(d, 0) + 1
                    put(x0, x1, y)
                    return
                acc["failed"] += 1
                acc["fd"][d] = acc["fd"].get(d, 0) + 1
                failed.update((x0, x1))
                m = (x0 + x1) // 2
                assert (m, y) not in px.cache
                px.trace(m, y)
                process(x0, m, d + 1)
                process(m, x1, d + 1)

            for a, b in zip(pos, pos[1:]):
                process(a, b, 0)
            inherited = failed
            continue
        acc["steps"].append(s)
        x, eff = 0, 0
        px.trace(0, y)
        while x < W - 1:
            xt = x + s
            if xt <= W - 1:
                px.trace(xt, y)
                if xt - x > 1:
                    if px.ok((x, y), (xt, y)):
                        acc["ok"] += 1
                        eff += 1
                        put(x, xt, y)
                        x = xt
                        continue
                    acc["failed"] += 1
            x += 1
            px.trace(x, y)
        if p.mode == "variable":
            pct = eff / max(1, (W - 1) // s)
            s = min(s + 1, p.s_max) if pct >= p.p_hi else max(s - 1, p.s_min) if pct < p.p_lo else s
    return px, out, acc


def cell_value(c, fill, x0, x1, y0, y1, x, y):
    """docs/METHODS.md section 2: the fill of cell (x0..x1, y0..y1) at (x, y), not a corner."""
    nx, ny, i, j = x1 - x0, y1 - y0, x - x0, y - y0
    if j in (0, ny):
        yy = y0 if j == 0 else y1
        return fill1(c(x0, yy), c(x1, yy), nx, i, fill)
    if i in (0, nx):
        xx = x0 if i == 0 else x1
        return fill1(c(xx, y0), c(xx, y1), ny, j, fill)
    return fill2(c(x0, y0), c(x1, y0), c(x0, y1), c(x1, y1), nx, ny, i, j, fill)


def traced_grid(frame, ids, p):
    """The traced pixels after the grid of ``refine2d`` (section 2), the grids and the size."""
    H, W = len(frame), len(frame[0])
    px = Pix(frame, ids, p.id_bits, p.eps, p.test)
    gx, gy = grid(W, p.step), grid(H, p.cell_height)
    for y in gy:
        for x in gx:
            px.trace(x, y)
    return px, gx, gy, W, H


def grid_cells(gx, gy, W, H):
    """The grid cells (x0, x1, y0, y1) of section 2 (one degenerate cell per one-pixel side)."""
    return [(c, e, a, b) for a, b in (zip(gy, gy[1:]) if H > 1 else [(0, 0)])
            for c, e in (zip(gx, gx[1:]) if W > 1 else [(0, 0)])]


def fail_and_cut(px, acc, x0, x1, y0, y1, d):
    """Section 2 on a failed cell at depth ``d``: count it, trace its cut points, and
    return its children (two or four) as ``(x0, x1, y0, y1)``."""
    acc["failed"] += 1
    acc["fd"][d] = acc["fd"].get(d, 0) + 1
    xs = [(x0, (x0 + x1) // 2), ((x0 + x1) // 2, x1)] if x1 - x0 > 1 else [(x0, x1)]
    ys = [(y0, (y0 + y1) // 2), ((y0 + y1) // 2, y1)] if y1 - y0 > 1 else [(y0, y1)]
    for a, b in ys:
        for c, e in xs:
            for q in ((c, a), (e, a), (c, b), (e, b)):
                px.trace(*q)
    return [(c, e, a, b) for a, b in ys for c, e in xs]


def ref_2d(frame, ids, p):
    px, gx, gy, W, H = traced_grid(frame, ids, p)
    best = {}
    acc = {"ok": 0, "failed": 0, "okd": {}, "fd": {}}

    def value(x0, x1, y0, y1, x, y):
        return cell_value(px.c, p.fill, x0, x1, y0, y1, x, y)

    def process(x0, x1, y0, y1, d):
        if x1 - x0 <= 1 and y1 - y0 <= 1:
            return
        corners = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
        if all(px.ok(corners[a], corners[b]) for a in range(4) for b in range(a + 1, 4)):
            acc["ok"] += 1
            acc["okd"][d] = acc["okd"].get(d, 0) + 1
            for y in range(y0, y1 + 1):
                for x in range(x0, x1 + 1):
                    if (x, y) in px.cache:
                        continue
                    v = value(x0, x1, y0, y1, x, y)
                    if (x, y) in best and best[(x, y)][0] == d:
                        assert best[(x, y)][1] == v, "cells of one depth disagree on an edge"
                    if (x, y) not in best or best[(x, y)][0] < d:
                        best[(x, y)] = (d, v)
            return
        for child in fail_and_cut(px, acc, x0, x1, y0, y1, d):
            process(*child, d + 1)

    for c, e, a, b in grid_cells(gx, gy, W, H):
        process(c, e, a, b, 0)
    return px, {k: v for k, (_, v) in best.items()}, acc


@st.composite
def scenes(draw, max_w=24, max_h=10):
    W, H = draw(st.integers(1, max_w)), draw(st.integers(1, max_h))
    kind = draw(st.sampled_from(["palette", "walk", "random"]))
    if kind == "random":
        vals = draw(st.lists(st.integers(0, 0xFFFFFF), min_size=W * H, max_size=W * H))
        frame = np.array(vals, dtype=np.uint32).reshape(H, W)
    elif kind == "palette":
        pal = [0x000000, 0xFFFFFF, 0x808080, 0x7F7F7F, 0x010101, 0x030303]
        vals = draw(st.lists(st.sampled_from(pal), min_size=W * H, max_size=W * H))
        frame = np.array(vals, dtype=np.uint32).reshape(H, W)
    else:
        k = draw(st.sampled_from([0, 1, 3, 16]))
        d = draw(st.lists(st.integers(-k, k), min_size=W * H * 3, max_size=W * H * 3))
        rgb = np.clip(128 + np.cumsum(np.array(d).reshape(H, W, 3), axis=1), 0, 255).astype(np.uint32)
        frame = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    idv = draw(st.lists(st.sampled_from([0, 1, 2, 0x101, 0xFFFF]), min_size=W * H, max_size=W * H))
    return frame, np.array(idv, dtype=np.uint16).reshape(H, W)


class Plain:
    """A trace callback that is not a FrameSource (the on-demand path)."""

    def __init__(self, frame, ids):
        self.frame, self.ids, self.asked = frame, ids, np.zeros(frame.shape, dtype=bool)

    def __call__(self, xs, ys):
        assert not self.asked[ys, xs].any()
        self.asked[ys, xs] = True
        return self.frame[ys, xs]

    def trace_ids(self, xs, ys):
        return self(xs, ys), self.ids[ys, xs]


def check(frame, ids, p, reference=None):
    """The model on both paths equals ``reference`` (by default the mode's reference above)."""
    reference = reference or (ref_2d if p.mode == "refine2d" else ref_rows)
    px, filled, acc = reference(frame.tolist(), ids.tolist(), p)[:3]
    H, W = frame.shape
    want = [[px.cache.get((x, y), filled.get((x, y))) for x in range(W)] for y in range(H)]
    assert all(v is not None for row in want for v in row), "reference left a pixel unwritten"
    for res in (interpolate(frame, p, ids=ids), run(Plain(frame, ids), p)):
        a = res.accounting
        assert res.frame.tolist() == want
        assert {(int(x), int(y)) for y, x in zip(*np.nonzero(res.traced))} == set(px.cache)
        assert (a.rays, a.ok_segments, a.failed_tests) == (len(px.cache), acc["ok"], acc["failed"])
        if p.mode in ("refine", "refine2d"):
            n = len(a.depth_histogram)
            assert a.depth_histogram == tuple(acc["okd"].get(d, 0) for d in range(n))
            assert a.failed_depth_histogram == tuple(acc["fd"].get(d, 0) for d in range(n))
        if p.mode == "variable":
            assert a.steps_per_row == tuple(acc["steps"])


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
