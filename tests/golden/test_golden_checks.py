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
from golden import Params, interpolate
from method_references import (cell_value, chans, check, grid, grid_cells, scenes,
                                 traced_grid)


def ref_checked(frame, ids, p):
    """docs/METHODS.md section 6, synchronous passes to the fixpoint."""
    px, gx, gy, W, H = traced_grid(frame, ids, p)

    def value(x0, x1, y0, y1, x, y):
        return cell_value(px.c, p.fill, x0, x1, y0, y1, x, y)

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

        for c, e, a, b in grid_cells(gx, gy, W, H):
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
    check(frame, ids, p, reference=ref_checked)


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
    probes = {((c + e) // 2 if e - c > 1 else c, (a + b) // 2 if b - a > 1 else a)
              for c, e, a, b in grid_cells(gx, gy, W, H) if probe and (e - c > 1 or b - a > 1)}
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
        at = frame.tolist()

        def c(x, y):
            return at[y][x]

        for _, (x0, x1, y0, y1) in ok_cells:
            for y, x in zip(*np.nonzero(checked.traced[y0:y1 + 1, x0:x1 + 1])):
                x, y = x0 + int(x), y0 + int(y)
                if x in (x0, x1) and y in (y0, y1):
                    continue
                v = cell_value(c, fill, x0, x1, y0, y1, x, y)
                assert all(abs(a - b) < eps for a, b in zip(chans(c(x, y)), chans(v)))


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
