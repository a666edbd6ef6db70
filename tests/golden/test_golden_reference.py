"""The vectorised golden model against a slow scalar reference of CONTRACT 3.

The reference below is written straight from CONTRACT section 3's pseudo-code in
plain Python (recursion, loops, ints, sets), shares no code with the
``golden`` package, and reads a pixel's colour only once it has been traced.
Hypothesis draws small frames (smooth walks, hard palettes, saturated and
random colours) and every mode / fill / parameter combination; the model's
frame, ray set and accounting must equal the reference's exactly.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from golden import FrameSource, Params, interpolate, refine_row, run
from contract import FILLS

__all__: list[str] = []

SHIFTS = (16, 8, 0)


# --------------------------------------------------------------------------
# The scalar reference (CONTRACT section 3), one row at a time.
# --------------------------------------------------------------------------


def ref_channels(c: int) -> list[int]:
    return [(c >> sh) & 0xFF for sh in SHIFTS]


def ref_ok(a: int, b: int, eps: int) -> bool:
    """ok(a, b): every channel differs by strictly less than eps."""
    return all(abs(ka - kb) < eps for ka, kb in zip(ref_channels(a), ref_channels(b)))


def ref_fill(a: int, b: int, n: int, i: int, fill: str) -> int:
    """Contract fill of interior pixel i of a segment of length n."""
    out = 0
    for sh, ka, kb in zip(SHIFTS, ref_channels(a), ref_channels(b)):
        if fill == "average":
            k = (ka + kb) >> 1
        else:
            k = (ka * (n - i) + kb * i + n // 2) // n
        out |= k << sh
    return out


class RefRow:
    """One row being processed: traced colours, output, counters."""

    def __init__(self, colours: list[int]) -> None:
        self.src = colours
        self.W = len(colours)
        self.cache: dict[int, int] = {}
        self.out: list[int | None] = [None] * self.W
        self.ok = 0
        self.failed = 0
        self.ok_depth: dict[int, int] = {}
        self.failed_depth: dict[int, int] = {}

    def trace(self, x: int) -> None:
        if x not in self.cache:
            self.cache[x] = self.src[x]

    def c(self, x: int) -> int:
        assert x in self.cache, f"reference read pixel {x} before tracing it"
        return self.cache[x]

    def fill(self, x0: int, x1: int, fill: str) -> None:
        for x in range(x0 + 1, x1):
            self.out[x] = ref_fill(self.c(x0), self.c(x1), x1 - x0, x - x0, fill)

    def finish(self) -> list[int]:
        for x, col in self.cache.items():  # traced pixels keep their colour
            self.out[x] = col
        assert all(v is not None for v in self.out), "reference left a pixel unwritten"
        return self.out  # type: ignore[return-value]


def ref_refine_row(colours: list[int], s: int, eps: int, fill: str) -> RefRow:
    row = RefRow(colours)
    W = row.W
    grid = list(range(0, W, s))
    if grid[-1] != W - 1:
        grid.append(W - 1)
    for x in grid:
        row.trace(x)

    def process(x0: int, x1: int, depth: int) -> None:
        if x1 - x0 <= 1:
            return
        if ref_ok(row.c(x0), row.c(x1), eps):
            row.ok += 1
            row.ok_depth[depth] = row.ok_depth.get(depth, 0) + 1
            row.fill(x0, x1, fill)
            return
        row.failed += 1
        row.failed_depth[depth] = row.failed_depth.get(depth, 0) + 1
        m = (x0 + x1) // 2
        assert m not in row.cache, "refine traced a pixel twice"
        row.trace(m)
        process(x0, m, depth + 1)
        process(m, x1, depth + 1)

    for x0, x1 in zip(grid, grid[1:]):
        process(x0, x1, 0)
    return row


def ref_fixed_row(colours: list[int], s: int, eps: int, fill: str) -> RefRow:
    row = RefRow(colours)
    W = row.W
    x = 0
    row.trace(x)
    while x < W - 1:
        xt = x + s
        if xt <= W - 1:
            row.trace(xt)
            if xt - x <= 1:  # no interior: never tested, both branches give x + 1
                x = xt
                continue
            if ref_ok(row.c(x), row.c(xt), eps):
                row.ok += 1
                row.fill(x, xt, fill)
                x = xt
                continue
            row.failed += 1
        x = x + 1
        row.trace(x)
    return row


def ref_run(frame: list[list[int]], p: Params) -> dict:
    """Run the reference on a frame; returns frame, ray set and accounting."""
    rows, steps = [], []
    s = p.step
    for colours in frame:
        if p.mode == "refine":
            rows.append(ref_refine_row(colours, s, p.eps, p.fill))
        else:
            steps.append(s)
            rows.append(ref_fixed_row(colours, s, p.eps, p.fill))
            if p.mode == "variable":
                eff = rows[-1].ok
                mx = max(1, (p.width - 1) // s)
                pct = eff / mx
                if pct >= p.p_hi:
                    s = min(s + 1, p.s_max)
                elif pct < p.p_lo:
                    s = max(s - 1, p.s_min)
    pairs = below = above = 0
    for row in rows:
        xs = sorted(row.cache)
        for xa, xb in zip(xs, xs[1:]):
            d = max(abs(u - v) for u, v in zip(ref_channels(row.cache[xa]), ref_channels(row.cache[xb])))
            pairs += 1
            below += d < 2.55
            above += d > 63.75
    out = {
        "frame": [row.finish() for row in rows],
        "traced": {(x, y) for y, row in enumerate(rows) for x in row.cache},
        "rays": sum(len(row.cache) for row in rows),
        "ok_segments": sum(row.ok for row in rows),
        "failed_tests": sum(row.failed for row in rows),
        "pairs": pairs,
        "below": below,
        "above": above,
        "steps": steps,
    }
    if p.mode == "refine":
        ok_d: dict[int, int] = {}
        failed_d: dict[int, int] = {}
        for row in rows:
            for d, k in row.ok_depth.items():
                ok_d[d] = ok_d.get(d, 0) + k
            for d, k in row.failed_depth.items():
                failed_d[d] = failed_d.get(d, 0) + k
        out["ok_depth"] = ok_d
        out["failed_depth"] = failed_d
    return out


# --------------------------------------------------------------------------
# Frames.
# --------------------------------------------------------------------------


@st.composite
def frames(draw, max_w: int = 40, max_h: int = 4) -> np.ndarray:
    """Small frames of packed colours with a mix of smooth and hard content."""
    W = draw(st.integers(1, max_w))
    H = draw(st.integers(1, max_h))
    kind = draw(st.sampled_from(["walk", "palette", "random"]))
    if kind == "random":
        vals = draw(st.lists(st.integers(0, 0xFFFFFF), min_size=W * H, max_size=W * H))
        return np.array(vals, dtype=np.uint32).reshape(H, W)
    if kind == "palette":
        pal = [0x000000, 0xFFFFFF, 0x808080, 0x7F7F7F, 0xFF0000, 0x00FF00, 0x0000FF, 0x010101]
        vals = draw(st.lists(st.sampled_from(pal), min_size=W * H, max_size=W * H))
        return np.array(vals, dtype=np.uint32).reshape(H, W)
    # A per-row random walk per channel with bounded steps, clipped (so it
    # saturates at 0 and 255 now and then).
    k = draw(st.sampled_from([0, 1, 2, 4, 16, 64]))
    start = draw(st.lists(st.integers(0, 255), min_size=3 * H, max_size=3 * H))
    steps = draw(st.lists(st.integers(-k, k), min_size=3 * H * W, max_size=3 * H * W))
    walk = np.array(start).reshape(H, 1, 3) + np.cumsum(np.array(steps).reshape(H, W, 3), axis=1)
    rgb = np.clip(walk, 0, 255).astype(np.uint32)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]


def params_for(draw, frame: np.ndarray, mode: str) -> Params:
    H, W = frame.shape
    extra = {}
    if mode == "variable":
        s_min = draw(st.integers(1, 8))
        s_max = draw(st.integers(s_min, 12))
        p_lo = draw(st.sampled_from([0.0, 0.25, 0.5, 0.75, 1.0]))
        p_hi = draw(st.sampled_from([p for p in (0.0, 0.5, 0.75, 0.9, 1.0) if p >= p_lo]))
        extra = dict(s_min=s_min, s_max=s_max, p_lo=p_lo, p_hi=p_hi)
    return Params(
        width=W,
        height=H,
        step=draw(st.integers(1, 12)),
        eps=draw(st.sampled_from([0, 1, 2, 3, 8, 17, 64, 128, 255, 256])),
        fill=draw(st.sampled_from(FILLS)),
        mode=mode,
        **extra,
    )


def assert_matches_reference(frame: np.ndarray, p: Params) -> None:
    src = FrameSource(frame)
    res = run(src, p)
    ref = ref_run(frame.tolist(), p)
    acc = res.accounting
    assert res.frame.dtype == np.uint32
    assert res.frame.tolist() == ref["frame"]
    traced = {(int(x), int(y)) for y, x in zip(*np.nonzero(res.traced))}
    assert traced == ref["traced"]
    assert np.array_equal(src.requested, res.traced)
    assert src.pixels == acc.rays == ref["rays"]
    assert acc.ok_segments == ref["ok_segments"]
    assert acc.failed_tests == ref["failed_tests"]
    assert acc.pairs == ref["pairs"]
    assert acc.pairs_below_1pct == ref["below"]
    assert acc.pairs_above_25pct == ref["above"]
    assert acc.ray_fraction == ref["rays"] / (p.width * p.height)
    if p.mode == "refine":
        levels = (p.step - 1).bit_length()
        assert acc.depth_histogram == tuple(ref["ok_depth"].get(d, 0) for d in range(levels))
        assert acc.failed_depth_histogram == tuple(ref["failed_depth"].get(d, 0) for d in range(levels))
        assert set(ref["ok_depth"]) | set(ref["failed_depth"]) <= set(range(levels))
    else:
        assert acc.depth_histogram is None
    if p.mode == "variable":
        assert acc.steps_per_row == tuple(ref["steps"])
    else:
        assert acc.steps_per_row is None


SETTINGS = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(st.data())
def test_refine_matches_reference(data):
    frame = data.draw(frames())
    assert_matches_reference(frame, params_for(data.draw, frame, "refine"))


@SETTINGS
@given(st.data())
def test_fixed_matches_reference(data):
    frame = data.draw(frames())
    assert_matches_reference(frame, params_for(data.draw, frame, "fixed"))


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_variable_matches_reference(data):
    frame = data.draw(frames(max_w=48, max_h=8))
    assert_matches_reference(frame, params_for(data.draw, frame, "variable"))


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_refine_row_matches_reference(data):
    frame = data.draw(frames(max_h=1))
    row = frame[0]
    step = data.draw(st.integers(1, 64))
    eps = data.draw(st.integers(0, 256))
    fill = data.draw(st.sampled_from(FILLS))
    out, traced, stats = refine_row(row, step, eps, fill)
    ref = ref_refine_row(row.tolist(), step, eps, fill)
    assert out.tolist() == ref.finish()
    assert set(np.flatnonzero(traced).tolist()) == set(ref.cache)
    assert stats.rays == len(ref.cache)
    assert stats.ok_segments == ref.ok
    assert stats.failed_tests == ref.failed


def test_reference_agrees_on_a_larger_frame():
    """One 200 x 12 frame with real structure, every mode and fill."""
    rng = np.random.default_rng(7)
    W, H = 200, 12
    xx = np.arange(W)
    rgb = np.zeros((H, W, 3), dtype=np.int64)
    rgb[..., 0] = xx * 255 // (W - 1)
    rgb[..., 1] = 90 + 40 * (xx // 37 % 2)
    rgb[..., 2] = np.arange(H)[:, None] * 20
    rgb[:, 120:126] = 255  # a thin bright feature
    rgb += rng.integers(-1, 2, size=rgb.shape)
    rgb = np.clip(rgb, 0, 255).astype(np.uint32)
    frame = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    for mode in ("refine", "fixed", "variable"):
        for fill in FILLS:
            for step, eps in ((5, 4), (16, 12), (64, 3)):
                assert_matches_reference(frame, Params(W, H, step, eps, fill, mode))


def test_interpolate_is_run_on_a_frame_source():
    frame = np.arange(3 * 17, dtype=np.uint32).reshape(3, 17) * 0x010101
    p = Params(17, 3, 4, 5, "linear", "fixed")
    a = interpolate(frame, p)
    ref = ref_run(frame.tolist(), p)
    assert a.frame.tolist() == ref["frame"]
