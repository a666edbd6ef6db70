"""FillEngine: fill jobs -> one interior-pixel write per clock, exact vs golden fills."""

import random

import numpy as np
import pytest

import golden
from conftest import run_sim
from hdl.fill_engine import FillEngine
from hdl.params import UnitParams


def _expected(jobs, fill):
    want = {}
    for slot, x0, n0, n1, c0, c1, c2, en0, en1 in jobs:
        for (xs, n, a, b, en) in ((x0, n0, c0, c1, en0), (x0 + n0, n1, c1, c2, en1)):
            if not en:
                continue
            for i in range(1, n):
                if fill == "average":
                    c = int(np.asarray(golden.fill_average(a, b)).ravel()[0])
                else:
                    c = int(np.asarray(golden.fill_linear(a, b, n, i)).ravel()[0])
                key = (slot, xs + i)
                assert key not in want
                want[key] = c
    return want


@pytest.mark.parametrize("fill,ready_rate", [("average", 1.0), ("linear", 0.6), ("linear", 1.0)])
def test_jobs_become_exact_writes(fill, ready_rate):
    p = UnitParams(200, 8, 9, 8, fill)
    rng = random.Random(7)
    jobs = []
    x = 0
    for k in range(30):
        n0, n1 = rng.randint(2, 9), rng.randint(2, 9)
        en0, en1 = rng.choice([(1, 0), (0, 1), (1, 1)])
        if x + n0 + n1 >= 200:
            break
        jobs.append((k % p.rows, x, n0, n1, rng.randrange(1 << 24), rng.randrange(1 << 24),
                     rng.randrange(1 << 24), en0, en1))
        x += n0 + n1
    want = _expected(jobs, fill)
    dut = FillEngine(p)
    got = {}
    busy_cycles = []

    async def bench(ctx):
        pending = list(jobs)
        cyc = 0
        while (pending or not ctx.get(dut.idle)) and cyc < 3000:
            if pending:
                j = pending[0]
                names = ("slot", "x0", "n0", "n1", "c0", "c1", "c2", "en0", "en1")
                ctx.set(dut.job.payload, dict(zip(names, j)))
                ctx.set(dut.job.valid, 1)
                if ctx.get(dut.job.ready):
                    pending.pop(0)
            else:
                ctx.set(dut.job.valid, 0)
            r = rng.random() < ready_rate
            ctx.set(dut.fill.ready, r)
            if ctx.get(dut.fill.valid) and r:
                wr = dut.fill.payload
                key = (ctx.get(wr.slot), ctx.get(wr.x))
                assert key not in got, f"pixel {key} written twice"
                got[key] = ctx.get(wr.data)
                busy_cycles.append(cyc)
            await ctx.tick()
            cyc += 1

    run_sim(dut, bench)
    assert got == want
    if ready_rate == 1.0:
        # no bubble between halves or jobs once the queue is primed
        assert busy_cycles[-1] - busy_cycles[0] + 1 == len(busy_cycles)
