"""SegmentPipeline: OK segments -> fill jobs; failing ones -> entry writes with their centre;
a returned entry's children tested together (lanes = 2), its entry reused or freed."""

import pytest

from conftest import run_sim
from hdl.params import UnitParams
from hdl.segment_pipeline import SegmentPipeline

GREY, BLACK, WHITE = 0x101010, 0x000000, 0xFFFFFF


def _run(lanes, items):
    p = UnitParams(64, 8, 8, 10, "linear", lanes=lanes, pending=8, rows=4)
    dut = SegmentPipeline(p)
    log = {"job": [], "write": [], "free": [], "alloc": 0, "ok": 0, "fail": 0}

    async def bench(ctx):
        ctx.set(dut.alloc_id, 6)
        ctx.set(dut.job.ready, 1)
        for kind, payload in items:
            port = dut.seg if kind == "seg" else dut.fetch
            ctx.set(port.valid, 1)
            ctx.set(port.payload, payload)
            # taken when ready (lanes = 1: in the second of the entry's two items)
            while not ctx.get(port.ready):
                await _cycle(ctx)
            await _cycle(ctx)
            ctx.set(port.valid, 0)
            for _ in range(4):
                await _cycle(ctx)

    async def _cycle(ctx):
        if ctx.get(dut.job.valid):
            j = dut.job.payload
            slot, x0, n0, n1, c0, c1, c2, en0, en1 = (ctx.get(getattr(j, n)) for n in (
                "slot", "x0", "n0", "n1", "c0", "c1", "c2", "en0", "en1"))
            halves = [h for h, en in (((x0, n0, c0, c1), en0), ((x0 + n0, n1, c1, c2), en1)) if en]
            log["job"].append((slot, halves))
        if ctx.get(dut.write.valid):
            w = dut.write.payload
            log["write"].append((ctx.get(w.id), *(ctx.get(getattr(w.entry, n))
                                                  for n in ("y", "x0", "x1", "m", "a", "b"))))
        if ctx.get(dut.free.valid):
            log["free"].append(ctx.get(dut.free.payload))
        log["alloc"] += ctx.get(dut.alloc)
        log["ok"] += ctx.get(dut.ok_inc)
        log["fail"] += ctx.get(dut.fail_inc)
        await ctx.tick()

    run_sim(dut, bench)
    return log


def _entry(eid, cm, y, x0, x1, a, b):
    return {"id": eid, "cm": cm, "entry": {"y": y, "x0": x0, "x1": x1, "m": (x0 + x1) // 2,
                                           "a": a, "b": b}}


@pytest.mark.parametrize("lanes", [1, 2])
def test_jobs_writes_and_frees(lanes):
    log = _run(lanes, [
        ("seg", {"y": 1, "x0": 0, "x1": 8, "a": GREY, "b": GREY}),          # OK
        ("seg", {"y": 2, "x0": 8, "x1": 15, "a": BLACK, "b": WHITE}),       # fails: new entry
        ("entry", _entry(5, WHITE, 2, 8, 15, BLACK, WHITE)),                # child 0 fails
        ("entry", _entry(3, GREY, 5, 20, 26, GREY, GREY)),                  # both OK: freed
    ])
    jobs = [(1, [(0, 8, GREY, GREY)]), (2, [(11, 4, WHITE, WHITE)])]
    if lanes == 2:      # both children of a returned entry in one job
        jobs.append((1, [(20, 3, GREY, GREY), (23, 3, GREY, GREY)]))
    else:               # one child per item
        jobs += [(1, [(20, 3, GREY, GREY)]), (1, [(23, 3, GREY, GREY)])]
    assert log["job"] == jobs
    assert log["write"] == [(6, 2, 8, 15, 11, BLACK, WHITE), (5, 2, 8, 11, 9, BLACK, WHITE)]
    assert log["alloc"] == 1
    assert log["free"] == [3]
    assert (log["ok"], log["fail"]) == (4, 2)


def test_grid_segments_wait_for_fill_job_room_with_ids():
    """With tid_bits a grid segment is fetched only while the fill engine's queued jobs are
    below grid_job_limit (half the queue); a returned entry is fetched whatever the level."""
    p = UnitParams(64, 8, 8, 10, "linear", pending=8, rows=4, tid_bits=4)
    assert (p.fill_fifo, p.grid_job_limit) == (8, 4)
    dut = SegmentPipeline(p)
    seen = {}

    async def bench(ctx):
        ctx.set(dut.alloc_id, 6)
        ctx.set(dut.job.ready, 1)
        ctx.set(dut.job_level, p.grid_job_limit)        # the grid jobs' half is full
        ctx.set(dut.seg.payload, {"y": 1, "x0": 0, "x1": 8, "a": GREY, "b": GREY})
        ctx.set(dut.seg.valid, 1)
        await ctx.tick().repeat(3)
        taken = 0
        for _ in range(20):
            taken += ctx.get(dut.seg.ready)
            await ctx.tick()
        seen["at_limit"] = taken
        # a returned entry goes in while the grid segment waits
        ctx.set(dut.fetch.payload, _entry(3, GREY, 5, 20, 26, GREY, GREY))
        ctx.set(dut.fetch.valid, 1)
        seen["entry_ready"] = ctx.get(dut.fetch.ready)
        await ctx.tick()
        ctx.set(dut.fetch.valid, 0)
        ctx.set(dut.job_level, p.grid_job_limit - 1)    # room for one more grid job
        for cycle in range(4):
            await ctx.tick()
            if ctx.get(dut.seg.ready):
                seen["taken_after"] = cycle + 1
                break

    run_sim(dut, bench)
    assert seen["at_limit"] == 0
    assert seen["entry_ready"] == 1
    assert seen.get("taken_after") in (1, 2)     # the room register is a cycle behind
