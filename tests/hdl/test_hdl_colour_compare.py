"""ColourCompare against golden.colour.ok (Amaranth simulation)."""

import random

import numpy as np
import pytest
from amaranth.sim import Simulator

import golden
from hdl.colour_compare import ColourCompare


def _vectors(rng, eps):
    vs = []
    for _ in range(150):
        vs.append((rng.randrange(1 << 24), rng.randrange(1 << 24)))
    # channel differences right at the tolerance, on every channel
    for k in range(3):
        for d in {0, 1, max(0, eps - 1), eps, min(255, eps + 1), 255}:
            if d > 255:
                continue
            lo = rng.randrange(0, 256 - d)
            a = rng.randrange(1 << 24)
            a &= ~(0xFF << (8 * k))
            b = a | ((lo + d) << (8 * k))
            a |= lo << (8 * k)
            vs.append((a, b))
            vs.append((b, a))
    vs += [(0, 0), (0xFFFFFF, 0), (0, 0xFFFFFF), (0x808080, 0x7F7F7F)]
    return vs


def _run(dut, vectors, eps_port_value=None):
    got = []

    async def bench(ctx):
        if eps_port_value is not None:
            ctx.set(dut.eps, eps_port_value)
        for a, b in vectors:
            ctx.set(dut.a, a)
            ctx.set(dut.b, b)
            got.append(ctx.get(dut.ok))

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()
    return got


@pytest.mark.parametrize("eps", [0, 1, 8, 100, 255, 256])
def test_fixed_eps_matches_golden(eps):
    rng = random.Random(eps)
    vs = _vectors(rng, eps)
    got = _run(ColourCompare(eps), vs)
    want = [bool(golden.ok(a, b, eps)) for a, b in vs]
    assert got == want


@pytest.mark.parametrize("eps", [0, 1, 2, 8, 64, 255, 256])
def test_eps_port_matches_golden(eps):
    rng = random.Random(100 + eps)
    vs = _vectors(rng, eps)
    got = _run(ColourCompare(None), vs, eps)
    want = [bool(golden.ok(a, b, eps)) for a, b in vs]
    assert got == want


def test_fixed_eps_has_no_port_and_port_variant_has_one():
    assert "eps" not in ColourCompare(8).signature.members
    assert len(ColourCompare(None).eps) == 9


@pytest.mark.parametrize("bad", [-1, 257, 1000])
def test_bad_eps_rejected(bad):
    with pytest.raises(ValueError, match="eps"):
        ColourCompare(bad)


@pytest.mark.parametrize("eps,port", [(0, True), (1, True), (8, True), (255, True),
                                      (256, True), (8, False), (129, False)])
def test_every_channel_pair_for_a_tolerance(eps, port):
    """All 65,536 (a_k, b_k) pairs of one channel (the green one; the others
    equal, so they pass whenever eps >= 1) against golden.colour.ok."""
    ca, cb = np.meshgrid(np.arange(256, dtype=np.uint32), np.arange(256, dtype=np.uint32))
    a = (0x5A << 16) | (ca.ravel() << 8) | 0x33
    b = (0x5A << 16) | (cb.ravel() << 8) | 0x33
    dut = ColourCompare(None if port else eps)
    got = _run(dut, list(zip(a.tolist(), b.tolist())), eps if port else None)
    want = np.asarray(golden.colour.ok(a, b, eps)).ravel().astype(int).tolist()
    assert got == want


@pytest.mark.parametrize("m,eps", [(1, 8), (8, 256), (11, None), (16, 0), (16, 40)])
def test_id_bits_are_anded_into_the_test(m, eps):
    """With ``id_bits = m`` the inputs are ``{id, rgb}``; ok needs golden.ok and equal IDs
    (docs/METHODS.md section 4); IDs differing in one bit, the top one included."""
    rng = random.Random(m)
    port = 30 if eps is None else None
    tol = port if eps is None else eps
    vs = []
    for a, b in _vectors(rng, tol):
        ia = rng.randrange(1 << m)
        for ib in (ia, ia ^ (1 << (m - 1)), ia ^ 1, rng.randrange(1 << m)):
            vs.append((a | ia << 24, b | ib << 24))
    got = _run(ColourCompare(eps, id_bits=m), vs, eps_port_value=port)
    want = [bool(golden.ok(a & 0xFFFFFF, b & 0xFFFFFF, tol)) and (a >> 24) == (b >> 24)
            for a, b in vs]
    assert got == want
    assert (any(want) or tol == 0) and not all(want)


@pytest.mark.parametrize("bad", [-1, 17, None])
def test_bad_id_bits_rejected(bad):
    with pytest.raises((ValueError, TypeError), match=r"id_bits must be an integer in 0\.\.16"):
        ColourCompare(8, id_bits=bad)
