"""Plain scalar references of the methods beyond the paper (``docs/METHODS.md``).

Written from docs/METHODS.md in plain Python (recursion, loops, ints, dicts), sharing no
code with ``golden``; a pixel's colour and ID are read only once it is traced. The
hypothesis strategy :func:`scenes` draws small frames and ID maps, and :func:`check`
asserts that the model's frame, ray set and accounting equal the reference's, from a
frame and through a plain trace callback. Used by ``test_golden_methods.py``,
``test_golden_checks.py``, ``test_golden_edges.py`` and ``test_golden_fast_walks.py``.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from golden import interpolate, run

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
