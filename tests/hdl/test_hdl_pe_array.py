"""PEArray alone: grid segments in, centre requests answered late and out of order,
fill jobs out; rows rebuilt from the jobs must equal the golden model's."""

import random

import numpy as np
import pytest

import golden
from conftest import run_sim
from hdl.params import UnitParams
from hdl.pe_array import PEArray


# W = 33, s = 8: every segment length is a power of two (8, 4, 2); the others
# have odd lengths (5 -> 2 + 3, 6 -> 3 + 3, 7 -> 3 + 4), where the centre
# m = (x0 + x1) // 2 rounds down
@pytest.mark.parametrize("W,s,lanes,pending,eps,fill", [
    (33, 8, 2, 4, 10, "linear"), (33, 8, 1, 4, 10, "average"),
    (33, 8, 2, 32, 40, "average"), (33, 8, 1, 8, 0, "linear"),
    (29, 5, 2, 4, 10, "linear"), (31, 7, 1, 6, 10, "average"), (32, 6, 2, 8, 0, "linear"),
])
def test_rows_rebuilt_from_fill_jobs_match_golden(W, s, lanes, pending, eps, fill):
    check_rows(W, s, lanes, pending, eps, fill)


# id_bits: runs of equal IDs along the rows (a flip of one random low bit between runs),
# so tests that pass on colour fail on ID; random bits above bit m change nothing
@pytest.mark.parametrize("m,W,s,lanes,pending,eps,fill", [
    (1, 33, 8, 2, 4, 40, "linear"), (8, 33, 8, 1, 8, 40, "average"),
    (11, 29, 5, 2, 4, 256, "linear"), (16, 31, 7, 1, 6, 10, "average"),
])
def test_rows_with_id_bits_match_golden(m, W, s, lanes, pending, eps, fill):
    check_rows(W, s, lanes, pending, eps, fill, m)


def _run_ids(H, W, m, rng):
    ids = np.zeros((H, W), dtype=np.int64)
    for y in range(H):
        x, v = 0, 0
        while x < W:
            n = int(rng.integers(1, 8))
            ids[y, x:x + n] = v
            v ^= 1 << int(rng.integers(0, m))
            x += n
    return (ids | (rng.integers(0, 1 << 16, (H, W)) & ~((1 << m) - 1) & 0xFFFF)).astype(np.uint16)


def _fill_job(ctx, jb, p, H, fill, got, counts):
    """Apply one fill job of the PE array to ``got`` with the model's fill; count its halves."""
    slot, x0 = ctx.get(jb.slot), ctx.get(jb.x0)
    n0, n1 = ctx.get(jb.n0), ctx.get(jb.n1)
    c = [ctx.get(jb.c0), ctx.get(jb.c1), ctx.get(jb.c2)]
    y = [yy for yy in range(H) if yy % p.rows == slot][0]
    halves = [(x0, n0, c[0], c[1], ctx.get(jb.en0)),
              (x0 + n0, n1, c[1], c[2], ctx.get(jb.en1))]
    counts["jobs_ok"] = counts.get("jobs_ok", 0) + halves[0][4] + halves[1][4]
    for xs, n, a, b, en in halves:
        if en:
            for i in range(1, n):
                got[y, xs + i] = (golden.fill_average(a, b) if fill == "average"
                                  else golden.fill_linear(a, b, n, i))


def check_rows(W, s, lanes, pending, eps, fill, m=0):
    """Grid segments of a random 3-row frame through the PE array (``m`` ID bits)."""
    H = 3
    p = UnitParams(W, H, s, eps, fill, lanes=lanes, pending=pending, rows=4, id_bits=m)
    rng = np.random.default_rng(lanes * 10 + pending)
    frame = rng.integers(0, 1 << 24, (H, W)).astype(np.uint32)
    frame[1] = 0x808080 + (np.arange(W) // 4)        # a smooth row
    # a ramp of 3 per pixel and channel: with eps = 10 a segment of length n passes
    # iff n <= 3, so a failing segment of length 5 or 7 splits into children that
    # both pass and its traced centre is exactly (x0 + x1) // 2 (a centre rounded
    # the other way traces another pixel)
    frame[0] = 0x010101 * (3 * np.arange(W))
    ids = _run_ids(H, W, m, rng) if m else None
    ref = golden.interpolate(frame, golden.Params(**p.golden_kwargs()), ids=ids)
    # the pixels the PE array sees: colour, the m low ID bits above it
    pix = frame.astype(np.int64) | ((ids.astype(np.int64) & ((1 << m) - 1)) << 24 if m else 0)
    if m:
        assert ref.accounting.failed_tests > golden.interpolate(frame, golden.Params(
            width=W, height=H, step=s, eps=eps, fill=fill)).accounting.failed_tests
    grid = p.grid
    segs = [(y, grid[k], grid[k + 1]) for y in range(H) for k in range(len(grid) - 1)]
    dut = PEArray(p)
    prng = random.Random(3)
    got = frame.copy()
    traced = np.zeros((H, W), bool)
    for y in range(H):
        traced[y, grid] = True
    got[~traced] = 0
    counts = {"ok": 0, "fail": 0, "jobs_ok": 0}

    async def bench(ctx):
        pend = []          # (ready_cycle, y, x)
        staged = []        # the return on pre_* this cycle, offered next cycle
        todo = list(segs)
        cyc = 0
        idle_run = 0
        while cyc < 20000 and idle_run < 300:
            if todo:
                y, x0, x1 = todo[0]
                ctx.set(dut.seg.valid, 1)
                ctx.set(dut.seg.payload, {"y": y, "x0": x0, "x1": x1,
                                          "a": int(pix[y, x0]), "b": int(pix[y, x1])})
            else:
                ctx.set(dut.seg.valid, 0)
            rr = prng.random() < 0.8
            ctx.set(dut.ref.ready, rr)
            if ctx.get(dut.ref.valid) and rr:
                y, x = ctx.get(dut.ref.payload.y), ctx.get(dut.ref.payload.x)
                assert not traced[y, x], f"pixel {(y, x)} requested twice"
                traced[y, x] = True
                pend.append((cyc + prng.randint(2, 60), y, x))
            # a return is shown on pre one cycle before it is offered on ret
            if staged:
                e = staged.pop()
                ctx.set(dut.ret.valid, 1)
                ctx.set(dut.ret.payload, {"y": e[1], "x": e[2], "data": int(pix[e[1], e[2]])})
                assert ctx.get(dut.ret.ready)
                got[e[1], e[2]] = frame[e[1], e[2]]
            else:
                ctx.set(dut.ret.valid, 0)
            ready = [e for e in pend if e[0] <= cyc]
            if ready:
                e = prng.choice(ready)
                pend.remove(e)
                staged.append(e)
                ctx.set(dut.pre, {"y": e[1], "x": e[2]})
            else:
                ctx.set(dut.pre, {"y": prng.randrange(H), "x": prng.randrange(W)})
            fr = prng.random() < 0.7
            ctx.set(dut.job.ready, fr)
            took = bool(todo) and ctx.get(dut.seg.ready)
            if ctx.get(dut.job.valid) and fr:
                _fill_job(ctx, dut.job.payload, p, H, fill, got, counts)
            counts["ok"] += ctx.get(dut.ok_inc)
            counts["fail"] += ctx.get(dut.fail_inc)
            if took:
                todo.pop(0)
            busy = todo or pend or staged or not ctx.get(dut.idle)
            idle_run = 0 if busy else idle_run + 1
            await ctx.tick()
            cyc += 1
        assert not todo and not pend and not staged and ctx.get(dut.idle)

    run_sim(dut, bench)
    assert np.array_equal(traced, ref.traced)
    assert np.array_equal(got, ref.frame)
    assert counts["fail"] == ref.accounting.failed_tests
    assert counts["ok"] == ref.accounting.ok_segments, counts
    assert counts["jobs_ok"] == ref.accounting.ok_segments
