"""InterpDatapath against golden.fill_average / golden.fill_linear (Amaranth simulation)."""

import random

import numpy as np
import pytest
from amaranth.sim import Simulator

import golden
from conftest import pack
from hdl.interp_datapath import InterpDatapath, linear_reciprocals


def _run(dut, vectors, seed=0):
    """vectors: (a, b, n, i); returns the fill colours.

    A pipelined datapath (``latency=2``) gets one vector per enabled cycle, with
    random cycles of ``en`` low in between (its registers must hold then)."""
    got = []
    linear = "n" in dut.signature.members
    lat = dut.latency
    rng = random.Random(seed)

    async def bench(ctx):
        if not lat:
            for a, b, n, i in vectors:
                ctx.set(dut.a, a)
                ctx.set(dut.b, b)
                if linear:
                    ctx.set(dut.n, n)
                    ctx.set(dut.i, i)
                got.append(ctx.get(dut.c))
            return
        k = 0
        fed = 0
        while len(got) < len(vectors):
            en = rng.random() < 0.8
            if fed < len(vectors):
                a, b, n, i = vectors[fed]
            else:
                a, b, n, i = 0, 0, 2, 1
            ctx.set(dut.a, a)
            ctx.set(dut.b, b)
            if linear:
                ctx.set(dut.n, n)
                ctx.set(dut.i, i)
            ctx.set(dut.en, en)
            if en:
                if k >= lat:
                    got.append(ctx.get(dut.c))
                k += 1
                fed += 1
            await ctx.tick()

    sim = Simulator(dut)
    if lat:
        sim.add_clock(1e-8)
    sim.add_testbench(bench)
    sim.run()
    return got


def _golden_linear(vectors):
    a, b, n, i = (np.array(v, dtype=np.uint32) for v in zip(*vectors))
    return [int(v) for v in np.asarray(golden.fill_linear(a, b, n, i)).ravel()]


EDGE = [0, 1, 127, 128, 254, 255]


def test_reciprocal_table_exact_for_every_n_and_numerator():
    table, k = linear_reciprocals(64)
    for n in range(1, 65):
        t = np.arange(255 * (n - 1) + n // 2 + 1, dtype=np.int64)
        assert np.array_equal((t * table[n]) >> k, t // n), n


@pytest.mark.parametrize("latency", [0, 2])
def test_linear_every_n_up_to_64_edge_and_random(latency):
    rng = random.Random(1)
    vs = []
    for n in range(2, 65):
        for i in sorted({1, n // 2, n - 1, rng.randrange(1, n)}):
            for ea, eb in [(0, 255), (255, 0), (255, 255), (0, 0), (1, 254), (128, 127)]:
                vs.append((pack(ea, eb, rng.choice(EDGE)), pack(eb, ea, rng.choice(EDGE)), n, i))
            for _ in range(2):
                vs.append((rng.randrange(1 << 24), rng.randrange(1 << 24), n, i))
    got = _run(InterpDatapath("linear", 64, latency=latency), vs)
    assert got == _golden_linear(vs)


@pytest.mark.parametrize("latency", [0, 2])
def test_linear_every_position_for_every_n_up_to_64(latency):
    rng = random.Random(2)
    vs = [(rng.randrange(1 << 24), rng.randrange(1 << 24), n, i)
          for n in range(2, 65) for i in range(1, n)]
    got = _run(InterpDatapath("linear", 64, latency=latency), vs)
    assert got == _golden_linear(vs)


@pytest.mark.parametrize("s", [2, 3])
def test_linear_exhaustive_small_step(s):
    """Every channel pair (a, b) for every n <= s and position i (3 channels per vector)."""
    vals = np.arange(256 * 256, dtype=np.uint32)
    ca, cb = vals >> 8, vals & 0xFF
    vs = []
    for n in range(2, s + 1):
        for i in range(1, n):
            # channel k of vector j tests pair j*3+k (rotated so every pair is used)
            for j in range(0, len(vals), 3):
                idx = [(j + k) % len(vals) for k in range(3)]
                a = pack(int(ca[idx[0]]), int(ca[idx[1]]), int(ca[idx[2]]))
                b = pack(int(cb[idx[0]]), int(cb[idx[1]]), int(cb[idx[2]]))
                vs.append((a, b, n, i))
    got = _run(InterpDatapath("linear", s), vs)
    assert got == _golden_linear(vs)


@pytest.mark.parametrize("latency", [0, 2])
def test_average_edges_and_random(latency):
    rng = random.Random(3)
    vs = [(pack(x, y, z), pack(z, x, y), 0, 0) for x in EDGE for y in EDGE for z in (0, 255)]
    vs += [(rng.randrange(1 << 24), rng.randrange(1 << 24), 0, 0) for _ in range(300)]
    dut = InterpDatapath("average", 5, latency=latency)
    assert "n" not in dut.signature.members and "i" not in dut.signature.members
    got = _run(dut, vs)
    a = np.array([v[0] for v in vs], dtype=np.uint32)
    b = np.array([v[1] for v in vs], dtype=np.uint32)
    assert got == [int(v) for v in np.asarray(golden.fill_average(a, b)).ravel()]


def test_bad_parameters():
    with pytest.raises(ValueError, match="fill"):
        InterpDatapath("cubic", 5)
    with pytest.raises(ValueError, match="max_n"):
        InterpDatapath("linear", 65)
    with pytest.raises(ValueError, match="latency"):
        InterpDatapath("linear", 5, latency=1)
