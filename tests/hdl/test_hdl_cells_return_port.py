"""ReturnPort (:mod:`hdl.cells.return_port`) on its own, in the Amaranth simulator,
with the flag memory (requested, returned) modelled in the testbench (synchronous
read; an accepted return sets both flags at the clock edge, as the band control
writes them).

Documented behaviour checked against a sequential reference: a return is accepted
in its third cycle when ``run``, zero padding, ``x < W``, ``top <= y <= bot``, it
was requested and not yet returned (the returns accepted in the two cycles before are
compared by address); every other return is an error; ``busy_next`` is the registered
``valid`` and ``busy`` the registered ``busy_next``; an accepted return writes its
data to ``{(ptop + y - top) mod R, x}``.
"""

import random

import pytest

from cells_bench import SyncMemory, build, phys_addr, run_bench
from hdl.cells.return_port import ReturnPort

W, H, S, SY, IDB = 13, 20, 4, 4, 2
TOP, BOT, PTOP = 5, 9, 3


def _geo():
    return build(W, H, S, SY, eps=10, id_bits=IDB)[2]


def _drive(rets, flags0, run=lambda n: True, band=(TOP, BOT, PTOP)):
    """Present ``rets`` (one per cycle: ``None`` or ``(x, y, data, pad_ok)``); check
    every cycle against the reference; return ``(accepted, errors, flags)``."""
    geo = _geo()
    dut = ReturnPort(geo)
    top, bot, ptop = band
    out = {"acc": [], "err": []}

    async def bench(ctx):
        mem = SyncMemory(flags0, junk=1)   # out-of-band reads: anything
        model = list(flags0)
        ctx.set(dut.top, top)
        ctx.set(dut.bot, bot)
        ctx.set(dut.ptop, ptop)
        prevs = [None, None]               # the returns presented one and two cycles before
        for n, r in enumerate(list(rets) + [None, None, None]):
            rn = run(n)
            ctx.set(dut.run, rn)
            ctx.set(dut.valid, r is not None)
            if r is not None:
                x, y, data, pad = r
                ctx.set(dut.x, x)
                ctx.set(dut.y, y)
                ctx.set(dut.data, data)
                ctx.set(dut.pad_ok, pad)
            ctx.set(dut.f_req, mem.out & 1)
            ctx.set(dut.f_ret, mem.out >> 1)
            prev = prevs[1]
            assert ctx.get(dut.busy_next) == (prevs[0] is not None), f"busy_next at cycle {n}"
            assert ctx.get(dut.busy) == (prev is not None), f"busy at cycle {n}"
            acc, err, wen = ctx.get(dut.accept), ctx.get(dut.err), ctx.get(dut.w_en)
            want = False
            if prev is not None:
                (x, y, data, pad), prun = prev
                a = phys_addr(geo, x, y - top, ptop) if top <= y <= bot else None
                want = bool(prun and pad and x < W and a is not None and model[a] == 1)
                if want:
                    model[a] = 3
                    assert (ctx.get(dut.w_addr), ctx.get(dut.w_data)) == (a, data), n
                (out["acc"] if want else out["err"]).append(prev[0])
            assert (acc, err, wen) == (want, prev is not None and not want, want), \
                f"cycle {n}: return {prev}"
            prevs = [(r, rn) if r is not None else None, prevs[0]]
            mem.edge(ctx.get(dut.f_addr), [(ctx.get(dut.w_addr), 3)] if wen else [])
            await ctx.tick()
        out["flags"] = mem.words

    run_bench(dut, bench)
    return out["acc"], out["err"], out["flags"]


def _requested(geo, pixels):
    """Flags with ``pixels`` (x, y) of the band requested, not returned."""
    f = [0] * geo.depth
    for x, y in pixels:
        f[phys_addr(geo, x, y - TOP, PTOP)] = 1
    return f


P, Q = (3, 6), (4, 9)


def _ret(pix, data=0x3ABCDEF, pad=1):
    return (pix[0], pix[1], data, pad)


@pytest.mark.parametrize("rets,n_acc", [
    ([_ret(P)], 1),
    ([_ret(P), _ret(P, 7)], 1),                    # back to back: the last-address compare
    ([_ret(P), None, _ret(P, 7)], 1),              # two apart: the older compare
    ([_ret(P), _ret(Q), _ret(P, 7)], 2),           # two apart with another in between
    ([_ret(P), None, None, _ret(P, 7)], 1),        # three apart: the flag is visible
    ([_ret(P), None, None, None, _ret(P, 7)], 1),
    ([_ret(P), _ret(Q), _ret(Q), _ret(P)], 2),
], ids=["once", "back-to-back", "gap", "two-apart", "three-apart", "late", "mixed"])
def test_duplicates_are_errors(rets, n_acc):
    geo = _geo()
    acc, err, flags = _drive(rets, _requested(geo, [P, Q]))
    assert len(acc) == n_acc and len(err) == len(rets) - rets.count(None) - n_acc
    assert acc[0] == _ret(P)                       # the first one wins, with its data
    assert flags[phys_addr(geo, *P[:1], P[1] - TOP, PTOP)] == 3


@pytest.mark.parametrize("bad", [
    (3, TOP - 1), (3, BOT + 1), (3, 0), (3, H - 1),   # outside the band
    (W, 7), (15, 7),                                   # x >= W (x fits in 4 bits)
], ids=["above", "below", "row0", "lastrow", "x=W", "x=15"])
def test_out_of_band_and_range(bad):
    geo = _geo()
    flags = [1] * geo.depth                          # every address looks requested
    acc, err, flags1 = _drive([_ret(bad), _ret(P)], flags)
    assert acc == [_ret(P)] and err == [_ret(bad)]
    assert flags1.count(3) == 1


def test_padding_run_and_never_requested():
    geo = _geo()
    f = _requested(geo, [P, Q])
    acc, err, _ = _drive([_ret(P, pad=0), _ret(Q)], f, run=lambda n: True)
    assert acc == [_ret(Q)] and err == [_ret(P, pad=0)]
    acc, err, _ = _drive([_ret(P), _ret(Q)], f, run=lambda n: n != 0)
    assert acc == [_ret(Q)] and err == [_ret(P)]     # no frame running
    acc, err, _ = _drive([_ret((5, 7)), _ret(P)], f)
    assert acc == [_ret(P)] and err == [_ret((5, 7))]  # never requested
    f[phys_addr(geo, P[0], P[1] - TOP, PTOP)] = 3
    acc, err, _ = _drive([_ret(P)], f)
    assert acc == [] and err == [_ret(P)]            # returned already


def test_band_wraps_physical_rows():
    """A band whose rows wrap in the band buffer (``ptop = R - 1``)."""
    geo = _geo()
    band = (10, 14, geo.rows - 1)
    f = [0] * geo.depth
    pix = [(x, 10 + dy) for dy in range(5) for x in (0, W - 1)]
    for x, y in pix:
        f[phys_addr(geo, x, y - 10, geo.rows - 1)] = 1
    acc, err, flags = _drive([_ret(p, data=k) for k, p in enumerate(pix)], f, band=band)
    assert len(acc) == len(pix) and not err and flags.count(3) == len(pix)


@pytest.mark.parametrize("seed", range(3))
def test_random_scoreboard(seed):
    """Random returns (many repeats of a few pixels, strays, bad padding, gaps)
    against the sequential reference, cycle by cycle."""
    rng = random.Random(seed)
    geo = _geo()
    pool = [(rng.randrange(W), rng.randrange(TOP, BOT + 1)) for _ in range(10)]
    f = _requested(geo, pool[:7])
    rets = []
    for _ in range(300):
        k = rng.random()
        if k < 0.15:
            rets.append(None)
        elif k < 0.25:
            rets.append((rng.randrange(16), rng.randrange(H), rng.randrange(1 << 26),
                         int(rng.random() < 0.8)))
        else:
            pix = rng.choice(pool)
            rets += [_ret(pix, rng.randrange(1 << 26))] * rng.choice([1, 1, 2])
    acc, err, _ = _drive(rets, f, run=lambda n: rng.random() < 0.95)
    assert len({(x, y) for x, y, _, _ in acc}) == len(acc)
    assert len(acc) <= 7 and err
