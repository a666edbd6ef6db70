"""RayRequests (:mod:`hdl.cells.ray_requests`) on its own, in the Amaranth simulator,
with the request-flag memory modelled in the testbench (synchronous read).

Documented behaviour checked: a candidate is requested once (its flag read in the
cycle it is taken, registered in the next, checked and written in the one after, the
flags of the two decisions before compared by address), also when it comes twice
back to back, two or three apart or while ``stall`` holds the decision; the flag write goes with the request;
``outstanding`` counts requests minus ``ret``; ``idle``; the AXI rule on ``ray``.
"""

import random

import pytest

from cells_bench import SyncMemory, StableCheck, build, phys_addr, run_bench
from hdl.cells.ray_requests import RayRequests

W, H, S, SY = 13, 11, 4, 4


def _geo():
    return build(W, H, S, SY, eps=10)[2]


def _drive(cands, flags0, top=2, ptop=3, stall=lambda n: False, ready=lambda n: True,
           valid=lambda n: True, ret=lambda n, out: False, limit=4000):
    """Run a candidate list through a RayRequests; return the log.

    ``cands`` is a list of ``(x, dy)`` offered in order (each while ``valid(n)``);
    ``flags0`` the request flags at the start. ``ret(n, model)`` says whether a
    return comes in cycle ``n`` (``model`` = requests minus returns so far).
    """
    geo = _geo()
    dut = RayRequests(geo)
    log = {"rays": [], "writes": [], "taken": [], "cycles": []}

    async def bench(ctx):
        mem = SyncMemory(flags0)
        ctx.set(dut.top, top)
        ctx.set(dut.ptop, ptop)
        todo, model, axi = list(cands), 0, StableCheck("ray")
        for n in range(limit):
            st, rd = stall(n), ready(n)
            rt = ret(n, model)
            cv = bool(todo) and valid(n)
            ctx.set(dut.f_req, mem.out)
            ctx.set(dut.stall, st)
            ctx.set(dut.ray.ready, rd)
            ctx.set(dut.ret, rt)
            ctx.set(dut.cand.valid, cv)
            if todo:
                ctx.set(dut.cand.payload, {"x": todo[0][0], "dy": todo[0][1]})
            assert ctx.get(dut.outstanding) == model, f"outstanding at cycle {n}"
            rv = ctx.get(dut.ray.valid)
            ray = (ctx.get(dut.ray.payload.x), ctx.get(dut.ray.payload.y))
            axi.cycle(n, rv, rd, ray)
            fw, fa = ctx.get(dut.fw_en), ctx.get(dut.fw_addr)
            cr = ctx.get(dut.cand.ready)
            idle = ctx.get(dut.idle)
            log["cycles"].append(dict(stall=st, fw=fw, cand_ready=cr, cand_valid=cv,
                                      idle=idle, ray_valid=rv))
            if st:
                assert not fw, f"flag written while stall is high (cycle {n})"
            if rv and rd:
                log["rays"].append(ray)
            if fw:
                log["writes"].append(fa)
            model += fw - rt
            if cv and cr:
                log["taken"].append(todo.pop(0))
            mem.edge(ctx.get(dut.f_addr), [(fa, 1)] if fw else [], en=ctx.get(dut.f_en))
            await ctx.tick()
            if not todo and idle and n > 2:
                break
        else:
            raise AssertionError("candidates not drained")
        log["flags"] = mem.words
        log["outstanding"] = ctx.get(dut.outstanding)

    run_bench(dut, bench)
    log["geo"] = geo
    return log


def _check_set(log, cands, flags0, top, ptop):
    """Requested set = distinct candidates whose flag was clear, each once; the flag
    write of each request goes to that pixel's address, in request order."""
    geo = log["geo"]
    want = {(x, top + dy) for x, dy in cands if not flags0[phys_addr(geo, x, dy, ptop)]}
    assert len(log["rays"]) == len(set(log["rays"])), "a pixel requested twice"
    assert set(log["rays"]) == want
    assert log["writes"] == [phys_addr(geo, x, y - top, ptop) for x, y in log["rays"]]


def _empty(geo):
    return [0] * geo.depth


A, B, C = (5, 1), (6, 1), (5, 2)


@pytest.mark.parametrize("order", [[A, A], [A, B, A], [A, B, C, A, B, C], [A, A, A, A]],
                         ids=["back-to-back", "two-apart", "three-apart", "four-times"])
def test_repeats_requested_once(order):
    geo = _geo()
    log = _drive(order, _empty(geo))
    _check_set(log, order, _empty(geo), 2, 3)
    assert len(log["taken"]) == len(order)


def test_repeat_while_stall_holds_the_decision():
    """A is taken, its decision held by a stall for 5 cycles, A comes again right
    behind it (and once more after B): one request. The copy behind it is taken into
    the read stage while A moves to the decision stage; then nothing more is taken."""
    geo = _geo()
    order = [A, A, B, A]
    log = _drive(order, _empty(geo), stall=lambda n: 1 <= n <= 5)
    _check_set(log, order, _empty(geo), 2, 3)
    cyc = log["cycles"]
    # while the stall holds the decision, no further candidate is taken
    assert cyc[1]["cand_ready"] and not any(c["cand_ready"] for c in cyc[2:6])
    assert cyc[6]["fw"]                      # the decision in the first cycle after


def test_set_flag_drops_candidate_and_stall_rereads():
    """A candidate whose flag is already set is dropped; a different candidate
    behind a stalled one with a set flag is not confused with it."""
    geo = _geo()
    flags = _empty(geo)
    flags[phys_addr(geo, *A, 3)] = 1
    order = [A, B, A, C]
    for stall in (lambda n: False, lambda n: n % 3 != 0):
        log = _drive(order, flags, stall=stall)
        _check_set(log, order, flags, 2, 3)
        assert set(log["rays"]) == {(B[0], 2 + B[1]), (C[0], 2 + C[1])}


def test_physical_rows_wrap():
    """Band rows map to physical rows ``(ptop + dy) mod R``: with ``ptop = R - 1``
    the band's rows wrap to physical row 0 onwards."""
    geo = _geo()
    order = [(x, dy) for dy in range(SY + 1) for x in (0, W - 1)]
    log = _drive(order, _empty(geo), top=6, ptop=geo.rows - 1)
    _check_set(log, order, _empty(geo), 6, geo.rows - 1)
    assert sorted({a >> geo.xw for a in log["writes"]}) == list(range(geo.rows))


def test_outstanding_and_idle():
    """``outstanding`` counts requests up and ``ret`` down (checked every cycle by the
    driver); ``idle`` only with no candidate held and the ray queue empty."""
    geo = _geo()
    order = [(x, 0) for x in range(6)]
    log = _drive(order, _empty(geo), ready=lambda n: n >= 12,
                 ret=lambda n, out: n >= 30 and out > 0)
    cyc = log["cycles"]
    assert cyc[0]["idle"]                    # nothing held at reset
    # rays queued but not taken (ready low until cycle 12): not idle
    assert not any(c["idle"] for c in cyc[1:12])
    assert len(log["rays"]) == 6 and log["outstanding"] == 6
    assert cyc[-1]["idle"] and not cyc[-1]["ray_valid"]
    log = _drive(order, _empty(geo), ret=lambda n, out: out > 0, limit=40)
    assert log["outstanding"] == 0


@pytest.mark.parametrize("seed", range(4))
def test_random_scoreboard(seed):
    """Random candidate streams with many repeats (a few pixels, some flags set at
    the start), random gaps, stall, ray back-pressure and returns."""
    rng = random.Random(seed)
    geo = _geo()
    top, ptop = rng.randrange(H - SY), rng.randrange(geo.rows)
    pool = [(rng.randrange(W), rng.randrange(SY + 1)) for _ in range(12)]
    cands = []
    while len(cands) < 150:          # runs of the same candidate and near repeats
        c = rng.choice(pool)
        cands += [c] * rng.choice([1, 1, 2, 3])
        if rng.random() < 0.3:
            cands += [rng.choice(pool), c]
    flags = [int(rng.random() < 0.3) for _ in range(geo.depth)]
    r = [random.Random(seed * 10 + k) for k in range(4)]
    log = _drive(cands, flags, top=top, ptop=ptop,
                 stall=lambda n: r[0].random() < 0.3, ready=lambda n: r[1].random() < 0.6,
                 valid=lambda n: r[2].random() < 0.85,
                 ret=lambda n, out: out > 0 and r[3].random() < 0.3)
    _check_set(log, cands, flags, top, ptop)
    assert len(log["taken"]) == len(cands)
