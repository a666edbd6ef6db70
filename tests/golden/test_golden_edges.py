"""``refine2d`` with ``edges`` (docs/METHODS.md section 7) against a plain reference.

The reference is section 7 written again in plain Python, cell by cell and depth first,
with exact rationals for the plane: the model (vectorised over the cells of one depth,
integer arithmetic) must give the same frame, ray set and accounting on both paths
(``interpolate`` and an on-demand callback). Properties: a frame cut by one straight edge
between two flat colours comes back exact, and the rule pays on it.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from contract import FILLS
from golden import Params, interpolate
from method_references import (cell_value, chans, check, fail_and_cut, grid_cells, scenes,
                                 traced_grid)

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _plane_values(samples, cells):
    """Section 7's plane through ``samples`` [(u, v, colour)] at ``cells`` [(u, v)], exact."""
    n = len(samples)
    su = sum(u for u, _, _ in samples)
    sv = sum(v for _, v, _ in samples)
    suu = sum(u * u for u, _, _ in samples)
    suv = sum(u * v for u, v, _ in samples)
    svv = sum(v * v for _, v, _ in samples)
    m = [[n, su, sv], [su, suu, suv], [sv, suv, svv]]
    det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
           - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    out = {q: 0 for q in cells}
    for k, shift in enumerate((16, 8, 0)):
        cs = [chans(c)[k] for _, _, c in samples]
        lo, hi = min(cs), max(cs)
        if det == 0:
            coef = (Fraction(sum(cs), n), 0, 0)
        else:
            r = [sum(cs), sum(c * u for (u, _, _), c in zip(samples, cs)),
                 sum(c * v for (_, v, _), c in zip(samples, cs))]
            coef = []
            for col in range(3):          # Cramer's rule
                mm = [[r[i] if j == col else m[i][j] for j in range(3)] for i in range(3)]
                d = (mm[0][0] * (mm[1][1] * mm[2][2] - mm[1][2] * mm[2][1])
                     - mm[0][1] * (mm[1][0] * mm[2][2] - mm[1][2] * mm[2][0])
                     + mm[0][2] * (mm[1][0] * mm[2][1] - mm[1][1] * mm[2][0]))
                coef.append(Fraction(d, det))
        for (u, v) in cells:
            value = math.floor(coef[0] + coef[1] * u + coef[2] * v + Fraction(1, 2))
            out[(u, v)] |= min(max(value, lo), hi) << shift
    return out


def edge_rule(px, x0, x1, y0, y1):
    """Section 7 on one failed cell: ``None``, or the fill of its pixels (its edge cell)."""
    if x1 - x0 < 4 or y1 - y0 < 4:
        return None
    ring = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    side_ok = [px.ok(ring[k], ring[(k + 1) % 4]) for k in range(4)]
    if side_ok.count(False) != 2:
        return None
    cls = [0]
    for k in range(1, 4):
        cls.append(cls[-1] ^ (0 if side_ok[k - 1] else 1))
    if any(px.ok(ring[a], ring[b]) != (cls[a] == cls[b]) for a in range(4) for b in range(a + 1, 4)):
        return None

    def class_of(q):
        hits = {cls[k] for k in range(4) if px.ok(q, ring[k])}
        return hits.pop() if len(hits) == 1 else None

    crossings, found = [], True
    for k in range(4):                    # each failing side, bisected to its end
        if side_ok[k]:
            continue
        (ax, ay), (bx, by) = ring[k], ring[(k + 1) % 4]
        dx, dy = (bx > ax) - (bx < ax), (by > ay) - (by < ay)
        lo, hi = 0, abs(bx - ax) + abs(by - ay)
        while hi - lo > 1:
            m = (lo + hi) // 2
            q = (ax + dx * m, ay + dy * m)
            px.trace(*q)
            c = class_of(q)
            if c is None:
                found = False
                break
            lo, hi = (m, hi) if c == cls[k] else (lo, m)
        if found and px.ok((ax + dx * lo, ay + dy * lo), (ax + dx * hi, ay + dy * hi)):
            found = False                 # a ramp, not a step
        crossings.append((2 * (ax + dx * lo) + dx, 2 * (ay + dy * lo) + dy))
    if not found:
        return None
    (qx0, qy0), (qx1, qy1) = crossings
    nx, ny = qy0 - qy1, qx1 - qx0
    nn = nx * nx + ny * ny

    def dist(x, y):                       # 2 |n| times the signed distance from the line
        return (2 * x - qx0) * nx + (2 * y - qy0) * ny

    one = next(k for k in range(4) if cls[k] == 1)
    if nn == 0 or dist(*ring[0]) * dist(*ring[one]) >= 0:
        return None
    pixels = [(x, y) for y in range(y0, y1 + 1) for x in range(x0, x1 + 1)]
    band = [q for q in pixels if 4 * dist(*q) ** 2 < 9 * nn]
    for q in band:
        px.trace(*q)

    def predicted(q):
        return 0 if (dist(*q) > 0) == (dist(*ring[0]) > 0) and dist(*q) != 0 else 1

    for q in band:
        c = class_of(q)
        if c is None or (dist(*q) ** 2 >= nn and c != predicted(q)):
            return None
    samples = {0: [], 1: []}
    for q in set(band) | set(ring):
        samples[class_of(q)].append((q[0] - x0, q[1] - y0, px.c(*q)))
    fill = {}
    for j in (0, 1):
        mine = [q for q in pixels if predicted(q) == j]
        values = _plane_values(samples[j], [(x - x0, y - y0) for x, y in mine])
        fill.update({(x, y): values[(x - x0, y - y0)] for x, y in mine})
    return fill


def _edge_walk(px, p, gx, gy, W, H, known):
    """One walk of sections 2 and 7 over every grid cell; with ``known`` (a set of pixels),
    a plain cell also needs every pixel of ``known`` in its closed area to agree with its
    fill (``recheck``, section 6). Returns the fills ``(key, {pixel: value})`` and counts."""
    acc = {"ok": 0, "failed": 0, "okd": {}, "fd": {}}
    fills = []

    def ok_at(d):
        acc["ok"] += 1
        acc["okd"][d] = acc["okd"].get(d, 0) + 1

    def agrees(x0, x1, y0, y1, x, y):
        want = cell_value(px.c, p.fill, x0, x1, y0, y1, x, y)
        return all(abs(u - v) < p.eps for u, v in zip(chans(px.c(x, y)), chans(want)))

    def process(x0, x1, y0, y1, d):
        if x1 - x0 <= 1 and y1 - y0 <= 1:
            return
        corners = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
        good = p.eps > 0 and all(px.ok(corners[a], corners[b])
                                 for a in range(4) for b in range(a + 1, 4))
        if good and known is not None:
            good = all(agrees(x0, x1, y0, y1, x, y) for (x, y) in known
                       if x0 <= x <= x1 and y0 <= y <= y1 and (x, y) not in corners)
        if good:
            ok_at(d)
            fills.append(((d, 0, 0, 0), {(x, y): cell_value(px.c, p.fill, x0, x1, y0, y1, x, y)
                                         for y in range(y0, y1 + 1) for x in range(x0, x1 + 1)
                                         if (x, y) not in corners}))
            return
        edge = edge_rule(px, x0, x1, y0, y1) if p.eps > 0 else None
        if edge is not None:
            ok_at(d)
            fills.append(((d, 1, y0, x0), edge))
            return
        for child in fail_and_cut(px, acc, x0, x1, y0, y1, d):
            process(*child, d + 1)

    for c, e, a, b in grid_cells(gx, gy, W, H):
        process(c, e, a, b, 0)
    return fills, acc


def ref_edges(frame, ids, p):
    """docs/METHODS.md sections 2 and 7 (and 6 with ``recheck``: walks, each judging against
    the pixels traced before it, until one traces nothing), then the fill by (depth, kind,
    raster)."""
    px, gx, gy, W, H = traced_grid(frame, ids, p)
    while True:
        known = set(px.cache) if p.recheck else None
        fills, acc = _edge_walk(px, p, gx, gy, W, H, known)
        if known is None or set(px.cache) == known:
            break
    out = {}
    for _, values in sorted(fills, key=lambda f: f[0]):
        out.update(values)
    return px, {q: v for q, v in out.items() if q not in px.cache}, acc


@st.composite
def edge_scenes(draw, max_w=48, max_h=36):
    """Frames cut by straight edges: one to three half-planes over a base, each region flat,
    graded (a plane, steep enough to make ramps between classes) and with some noise."""
    W, H = draw(st.integers(5, max_w)), draw(st.integers(5, max_h))
    yy, xx = np.mgrid[0:H, 0:W]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    noise = draw(st.sampled_from([0, 0, 1, 3]))

    def region():
        colour = np.array(draw(st.lists(st.integers(0, 255), min_size=3, max_size=3)))
        gx, gy = (np.array(draw(st.lists(st.integers(-12, 12), min_size=3, max_size=3)))
                  * draw(st.sampled_from([0, 1])) for _ in range(2))
        return colour + (xx[..., None] * gx + yy[..., None] * gy) // 4

    rgb = region()
    for _ in range(draw(st.integers(1, 3))):
        a, b = draw(st.integers(-9, 9)), draw(st.integers(-9, 9))
        c = draw(st.integers(-9 * (W + H), 9 * (W + H)))
        side = a * xx + b * yy > c
        rgb[side] = region()[side]
    rgb = np.clip(rgb + rng.integers(-noise, noise + 1, rgb.shape), 0, 255).astype(np.uint32)
    frame = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    return frame, np.zeros((H, W), dtype=np.uint16)


def check_edges(frame, ids, p):
    check(frame, ids, p, reference=ref_edges)


@pytest.mark.parametrize("recheck", [0, 1])
@SETTINGS
@given(edge_scenes(), st.integers(4, 16), st.integers(4, 16),
       st.sampled_from([1, 2, 3, 8, 32, 64]), st.sampled_from(FILLS))
def test_edges_match_reference_on_straight_edges(recheck, scene, sx, sy, eps, fill):
    """Edge cells, alone and with ``recheck`` (the fixpoint of walks), as the reference."""
    frame, ids = scene
    H, W = frame.shape
    check_edges(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, edges=1,
                                   recheck=recheck))


@st.composite
def one_edge_scenes(draw):
    """One straight edge between two regions far apart in colour, each a gentle plane with
    noise of up to 2 levels: most cells it crosses become edge cells, with planes that
    differ from cell to cell."""
    W, H = draw(st.integers(17, 64)), draw(st.integers(17, 40))
    yy, xx = np.mgrid[0:H, 0:W]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    a, b = draw(st.integers(-9, 9)), draw(st.integers(-9, 9))
    side = a * xx + b * yy > draw(st.integers(-3 * (W + H), 9 * (W + H)))
    rgb = np.zeros((H, W, 3), dtype=np.int64)
    for region, base in ((side, 40), (~side, 200)):
        g = np.array(draw(st.lists(st.integers(-3, 3), min_size=6, max_size=6))).reshape(2, 3)
        rgb[region] = (base + (xx[..., None] * g[0] + yy[..., None] * g[1]) // 8)[region]
    rgb = np.clip(rgb + rng.integers(-2, 3, rgb.shape), 0, 255).astype(np.uint32)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2], np.zeros((H, W), np.uint16)


@SETTINGS
@given(one_edge_scenes(), st.sampled_from([8, 16]), st.sampled_from([8, 16]),
       st.sampled_from([8, 12, 24]), st.sampled_from(FILLS))
def test_edges_match_reference_across_one_noisy_edge(scene, sx, sy, eps, fill):
    frame, ids = scene
    H, W = frame.shape
    check_edges(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, edges=1))


def test_a_soft_edge_makes_no_edge_cell():
    """Across a ramp whose neighbouring pixels all pass the pair test (A, A+25, A+40, A+60
    at eps 32) every pixel has a class, but there is no step: the edge attempts fail."""
    W, H = 64, 48
    yy, xx = np.mgrid[0:H, 0:W]
    t = 2 * xx + yy - 70
    level = np.select([t < 0, t < 4, t < 8, t < 12], [0, 25, 40, 60], 60) + 60
    frame = ((level << 16) | (level << 8) | level).astype(np.uint32)
    plain = interpolate(frame, Params(W, H, 16, 32, "linear", "refine2d"))
    edge = interpolate(frame, Params(W, H, 16, 32, "linear", "refine2d", edges=1))
    a, b = plain.accounting, edge.accounting
    assert a.failed_tests > 0
    assert (a.ok_segments, a.failed_tests) == (b.ok_segments, b.failed_tests)


@SETTINGS
@given(scenes(max_w=40, max_h=24), st.integers(1, 16), st.integers(1, 16),
       st.sampled_from([0, 1, 2, 3, 8, 64, 256]), st.sampled_from(FILLS))
def test_edges_match_reference_on_any_frame(scene, sx, sy, eps, fill):
    frame, ids = scene
    H, W = frame.shape
    check_edges(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, edges=1))


@SETTINGS
@given(st.integers(24, 64), st.integers(24, 64), st.integers(-40, 40), st.integers(-40, 40),
       st.integers(-3000, 3000), st.sampled_from([4, 8, 16]), st.sampled_from(FILLS))
def test_one_straight_edge_between_flat_colours_comes_back_exact(W, H, a, b, c, s, fill):
    yy, xx = np.mgrid[0:H, 0:W]
    frame = np.where(a * xx + b * yy > c, 0x20C040, 0xF01008).astype(np.uint32)
    res = interpolate(frame, Params(W, H, s, 16, fill, "refine2d", step_y=s, edges=1))
    assert np.array_equal(res.frame, frame)


def test_edge_cells_trace_fewer_rays_than_the_quadtree_on_a_long_edge():
    W = H = 256
    yy, xx = np.mgrid[0:H, 0:W]
    frame = np.where(3 * xx + 7 * yy > 1100, 0x20C040, 0xF01008).astype(np.uint32)
    quad = interpolate(frame, Params(W, H, 16, 16, "linear", "refine2d"))
    edge = interpolate(frame, Params(W, H, 16, 16, "linear", "refine2d", edges=1))
    assert np.array_equal(quad.frame, frame) and np.array_equal(edge.frame, frame)
    # the quadtree traces about 4.7 rays per pixel of edge length, the band about 1.5
    assert edge.accounting.rays < 0.6 * quad.accounting.rays, (edge.accounting.rays,
                                                               quad.accounting.rays)


def test_a_ramp_makes_no_edge_cell():
    """A ramp gentler than eps per pixel has no sharp step: every edge attempt fails, so the
    cells are refine2d's (the attempts only add rays)."""
    W, H = 64, 40
    yy, xx = np.mgrid[0:H, 0:W]
    rgb = np.stack([xx * 3, yy * 5, (xx + yy) * 2], axis=-1).clip(0, 255).astype(np.uint32)
    frame = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    for eps in (8, 40):
        plain = interpolate(frame, Params(W, H, 16, eps, "linear", "refine2d"))
        edge = interpolate(frame, Params(W, H, 16, eps, "linear", "refine2d", edges=1))
        a, b = plain.accounting, edge.accounting
        assert (a.ok_segments, a.failed_tests) == (b.ok_segments, b.failed_tests)
        assert (edge.traced | ~plain.traced).all()


@pytest.mark.parametrize("kwargs, text", [
    (dict(mode="refine", edges=1), "edges applies to mode 'refine2d' only"),
    (dict(mode="refine2d", edges=2), "edges"),
    (dict(mode="refine2d", edges=1, probe=2), "probe=2"),
    (dict(mode="refine2d", edges=1, id_bits=8), "id_bits=8"),
    (dict(mode="refine2d", edges=1, test="contrast"), "test='contrast'"),
])
def test_edges_options_are_validated(kwargs, text):
    with pytest.raises(ValueError, match=text.replace("(", r"\(").replace(")", r"\)")):
        Params(32, 32, 8, 8, **kwargs)


def test_edges_is_beyond_the_paper():
    p = Params(32, 32, 8, 8, mode="refine2d", edges=1)
    assert p.as_dict()["edges"] == 1 and not p.is_paper
    assert "edges" not in Params(32, 32, 8, 8, mode="refine2d").as_dict()


@SETTINGS
@given(scenes(max_w=40, max_h=24), st.integers(4, 12), st.integers(4, 12),
       st.sampled_from([1, 2, 8, 64, 256]), st.sampled_from(FILLS))
def test_edges_with_recheck_match_reference_on_any_frame(scene, sx, sy, eps, fill):
    frame, ids = scene
    H, W = frame.shape
    check_edges(frame, ids, Params(W, H, sx, eps, fill, "refine2d", step_y=sy, edges=1,
                                   recheck=1))


def test_recheck_makes_edge_cells_follow_what_a_neighbour_found():
    """On the Cornell box (256x192, s = 16, eps 6) recheck refines the plain cells whose
    traced pixels disagree with their fill: it only adds rays, keeps every traced colour,
    and leaves fewer pixels off by more than 1% and 25%."""
    from golden.compare_methods import error_shares
    from tracer import Tracer, scenes as tracer_scenes

    W, H = 256, 192
    frame = Tracer(tracer_scenes.build("cornell"), W, H).render()
    plain = interpolate(frame, Params(W, H, 16, 6, "linear", "refine2d", edges=1))
    both = interpolate(frame, Params(W, H, 16, 6, "linear", "refine2d", edges=1, recheck=1))
    assert (both.traced | ~plain.traced).all() and both.accounting.rays > plain.accounting.rays
    assert (both.frame.reshape(H, W)[both.traced.reshape(H, W)] == frame[both.traced.reshape(H, W)]).all()
    before, after = (error_shares(frame, r.frame.reshape(H, W)) for r in (plain, both))
    assert after[0] < before[0] and after[1] < before[1], (before, after)
