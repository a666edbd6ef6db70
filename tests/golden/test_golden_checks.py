"""``refine2d`` with ``probe`` and ``recheck`` (docs/METHODS.md section 6) against a plain reference.

The reference is written from docs/METHODS.md in plain Python: it iterates the
rule synchronously (every pass reads only pixels traced before it, then traces
what the pass asked for) until a pass asks for nothing new, which is the
least fixpoint; the model visits cells in another order (it reads pixels as
soon as they are traced), so equality also checks that the order does not
matter. Both the frame path (``interpolate``) and the on-demand path (a plain
callback) must equal the reference exactly: frame, ray set, accounting.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from contract import FILLS
from golden import Params, interpolate, run
from test_golden_methods import Pix, Plain, chans, fill1, fill2, grid, scenes


def ref_checked(frame, ids, p):
    """docs/METHODS.md section 6, synchronous passes to the fixpoint."""
    H, W = len(frame), len(frame[0])
    px = Pix(frame, ids, p.id_bits, p.eps)
    gx, gy = grid(W, p.step), grid(H, p.cell_height)
    for y in gy:
        for x in gx:
            px.trace(x, y)

    def value(x0, x1, y0, y1, x, y):
        nx, ny, i, j = x1 - x0, y1 - y0, x - x0, y - y0
        c = px.c
        if j in (0, ny):
            yy = y0 if j == 0 else y1
            return fill1(c(x0, yy), c(x1, yy), nx, i, p.fill)
        if i in (0, nx):
            xx = x0 if i == 0 else x1
            return fill1(c(xx, y0), c(xx, y1), ny, j, p.fill)
        return fill2(c(x0, y0), c(x1, y0), c(x0, y1), c(x1, y1), nx, ny, i, j, p.fill)

    def agrees(cell, x, y):
        x0, x1, y0, y1 = cell
        if px.mask and (ids[y][x] ^ ids[y0][x0]) & px.mask:
            return False
        want = value(x0, x1, y0, y1, x, y)
        return all(abs(u - v) < p.eps for u, v in zip(chans(px.c(x, y)), chans(want)))

    while True:
        asked, ok_cells = set(), []
        acc = {"ok": 0, "failed": 0, "okd": {}, "fd": {}}

        def process(x0, x1, y0, y1, d):
            if x1 - x0 <= 1 and y1 - y0 <= 1:
                return
            cell = (x0, x1, y0, y1)
            corners = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
            xm, ym = (x0 + x1) // 2, (y0 + y1) // 2
            good = all(px.ok(corners[a], corners[b]) for a in range(4) for b in range(a + 1, 4))
            if good and d < p.probe:
                q = (xm if x1 - x0 > 1 else x0, ym if y1 - y0 > 1 else y0)
                if q not in px.cache:
                    asked.add(q)
                    return
                good = agrees(cell, *q)
            if good and p.recheck:
                good = all(agrees(cell, x, y) for (x, y) in px.cache
                           if x0 <= x <= x1 and y0 <= y <= y1 and (x, y) not in corners)
            if good:
                acc["ok"] += 1
                acc["okd"][d] = acc["okd"].get(d, 0) + 1
                ok_cells.append((d, cell))
                return
            acc["failed"] += 1
            acc["fd"][d] = acc["fd"].get(d, 0) + 1
            xs = [(x0, xm), (xm, x1)] if x1 - x0 > 1 else [(x0, x1)]
            ys = [(y0, ym), (ym, y1)] if y1 - y0 > 1 else [(y0, y1)]
            cuts = {q for a, b in ys for c, e in xs for q in ((c, a), (e, a), (c, b), (e, b))}
            missing = cuts - set(px.cache)
            if missing:
                asked.update(missing)
                return
            for a, b in ys:
                for c, e in xs:
                    process(c, e, a, b, d + 1)

        for a, b in (zip(gy, gy[1:]) if H > 1 else [(0, 0)]):
            for c, e in (zip(gx, gx[1:]) if W > 1 else [(0, 0)]):
                process(c, e, a, b, 0)
        if not asked:
            break
        for q in asked:
            px.trace(*q)
    best = {}
    for d, cell in ok_cells:
        x0, x1, y0, y1 = cell
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                if (x, y) not in px.cache and ((x, y) not in best or best[(x, y)][0] < d):
                    best[(x, y)] = (d, value(*cell, x, y))
    return px, {k: v for k, (_, v) in best.items()}, acc, ok_cells


def check_checked(frame, ids, p):
    px, filled, acc, _ = ref_checked(frame.tolist(), ids.tolist(), p)
    H, W = frame.shape
    want = [[px.cache.get((x, y), filled.get((x, y))) for x in range(W)] for y in range(H)]
    assert all(v is not None for row in want for v in row), "reference left a pixel unwritten"
    for res in (interpolate(frame, p, ids=ids), run(Plain(frame, ids), p)):
        a = res.accounting
        assert res.frame.tolist() == want
        assert {(int(x), int(y)) for y, x in zip(*np.nonzero(res.traced))} == set(px.cache)
        assert (a.rays, a.ok_segments, a.failed_tests) == (len(px.cache), acc["ok"], acc["failed"])
        n = len(a.depth_histogram)
        assert a.depth_histogram == tuple(acc["okd"].get(d, 0) for d in range(n))
        assert a.failed_depth_histogram == tuple(acc["fd"].get(d, 0) for d in range(n))


SETTINGS = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
EPS = st.sampled_from([0, 1, 2, 3, 8, 64, 255, 256])


@SETTINGS
@given(scenes(), st.integers(1, 12), st.integers(1, 9), EPS, st.sampled_from(FILLS),
       st.sampled_from([0, 0, 1, 8]), st.integers(0, 3), st.integers(0, 1))
def test_checked_refine2d_matches_reference(scene, sx, sy, eps, fill, id_bits, probe, recheck):
    frame, ids = scene
    H, W = frame.shape
    check_checked(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, id_bits=id_bits,
                                     probe=probe, recheck=recheck))


@SETTINGS
@given(scenes(), st.integers(2, 12), st.integers(2, 9), st.sampled_from(FILLS), st.integers(0, 3),
       st.integers(0, 1))
def test_checks_at_the_ends_of_eps(scene, sx, sy, fill, probe, recheck):
    """eps = 256 traces the grid and one probe per grid cell; eps = 0 traces every pixel."""
    frame, ids = scene
    H, W = frame.shape
    base = dict(step_y=sy, probe=probe, recheck=recheck)
    everything = interpolate(frame, Params(W, H, sx, 256, fill, "refine2d", **base))
    grid_only = interpolate(frame, Params(W, H, sx, 256, fill, "refine2d", step_y=sy))
    gx, gy = grid(W, sx), grid(H, sy)
    probes = set()
    if probe:
        for a, b in (zip(gy, gy[1:]) if H > 1 else [(0, 0)]):
            for c, e in (zip(gx, gx[1:]) if W > 1 else [(0, 0)]):
                if e - c > 1 or b - a > 1:
                    probes.add(((c + e) // 2 if e - c > 1 else c, (a + b) // 2 if b - a > 1 else a))
    want = {(x, y) for x in gx for y in gy} | probes
    assert {(int(x), int(y)) for y, x in zip(*np.nonzero(everything.traced))} == want
    assert grid_only.accounting.rays == len(gx) * len(gy)
    none = interpolate(frame, Params(W, H, sx, 0, fill, "refine2d", **base))
    assert none.traced.all() and np.array_equal(none.frame, frame)


@SETTINGS
@given(scenes(), st.integers(2, 12), st.integers(2, 9), st.sampled_from([1, 2, 3, 8, 64]),
       st.sampled_from(FILLS), st.integers(0, 3), st.integers(0, 1))
def test_checks_only_add_rays_and_keep_traced_colours(scene, sx, sy, eps, fill, probe, recheck):
    """The checks make cells fail, never pass: the ray set contains refine2d's; traced pixels
    keep their colour; with recheck every traced pixel of an OK cell agrees with its fill."""
    frame, ids = scene
    H, W = frame.shape
    plain = interpolate(frame, Params(W, H, sx, eps, fill, "refine2d", step_y=sy))
    p = Params(W, H, sx, eps, fill, "refine2d", step_y=sy, probe=probe, recheck=recheck)
    checked = interpolate(frame, p)
    assert (checked.traced >= plain.traced).all()
    assert np.array_equal(checked.frame[checked.traced], frame[checked.traced])
    if recheck:
        _, _, _, ok_cells = ref_checked(frame.tolist(), ids.tolist(), p)
        c = frame.tolist()
        for _, (x0, x1, y0, y1) in ok_cells:
            nx, ny = x1 - x0, y1 - y0
            for y, x in zip(*np.nonzero(checked.traced[y0:y1 + 1, x0:x1 + 1])):
                i, j = int(x), int(y)
                if i in (0, nx) and j in (0, ny):
                    continue
                if j in (0, ny) and ny:
                    yy = y0 + j
                    v = fill1(c[yy][x0], c[yy][x1], nx, i, fill)
                elif i in (0, nx):
                    xx = x0 + i
                    v = fill1(c[y0][xx], c[y1][xx], ny, j, fill)
                elif j == 0:
                    v = fill1(c[y0][x0], c[y0][x1], nx, i, fill)
                else:
                    v = fill2(c[y0][x0], c[y0][x1], c[y1][x0], c[y1][x1], nx, ny, i, j, fill)
                got = c[y0 + j][x0 + i]
                assert all(abs(a - b) < eps for a, b in zip(chans(got), chans(v)))


def test_probe_finds_a_thin_line_the_grid_misses():
    """A one-pixel line between grid columns: refine2d fills over it, the probes find it."""
    W, H = 65, 33
    frame = np.full((H, W), 0x808080, dtype=np.uint32)
    frame[:, 24] = 0x000000                       # column 24: no grid column (s = 16)
    p = dict(step=16, step_y=8, eps=8, fill="linear", mode="refine2d")
    plain = interpolate(frame, Params(W, H, **p))
    assert not plain.traced[:, 24].any() and (plain.frame[:, 24] != 0).all()
    found = interpolate(frame, Params(W, H, **p, probe=1))
    assert np.array_equal(found.frame, frame)
    assert found.accounting.rays < W * H / 2


@pytest.mark.parametrize("kwargs, text", [
    (dict(mode="refine", probe=1), "probe applies to mode 'refine2d'"),
    (dict(mode="refine2d", recheck=2), "recheck"),
    (dict(mode="refine2d", probe=7), "probe"),
    (dict(mode="refine2d", probe=1, test="contrast"), "paper's test only"),
])
def test_check_options_are_validated(kwargs, text):
    with pytest.raises(ValueError, match=text):
        Params(8, 8, 4, 8, **kwargs)
