"""PE array: the per-segment state of the rows in flight (Fig. 3-4).

Each entry is a virtual processing element holding one *failing* segment
``(y, x0, x1)`` whose end colours ``a, b`` are Fig. 3's Input Data Regs and
whose ``(y, m)`` tag, ``m = (x0 + x1) // 2``, is its Index Reg. An entry
is allocated when a segment fails its test, waits in the *need* queue until
its centre ray is loaded on ``m_ray``, waits (a ``wait`` bit) for the centre
colour ``cm``, goes through the *return* queue and is then split into its two
children ``(x0, m, a, cm)`` and ``(m, x1, cm, b)``; a failing child reuses the
entry, a second failing child takes a new one, and an entry with no failing
child goes back to the free list.

Three parts, each its own component, connected here: the entry store
(:class:`~hdl.entry_store.EntryStore`), the tag match
(:class:`~hdl.tag_match.TagMatch`) and the segment pipeline
(:class:`~hdl.segment_pipeline.SegmentPipeline`). Storage, chosen so that
nothing grows with the number of entries ``P`` but memory depth and one
comparator per entry:

- entry payloads ``(y, x0, x1, m, a, b)``: one LUT-RAM of ``P`` words (one
  write port, one asynchronous read port);
- need, return and free queues: LUT-RAM FIFOs of entry numbers (the need queue
  carries the request tag, the return queue the centre colour), and a counter
  handing out the numbers ``0..P-1`` once after a start;
- the centre tags ``(slot, m)`` of waiting entries in registers, compared with
  every return (``P`` comparators of ``SW + XW`` bits; the row is identified by
  its line-buffer slot, since the rows in flight ``y_drain .. y_drain + R - 1``
  have distinct slots, and the return's ``y`` is checked to be in that window).

With ``tid_bits`` the payloads, the need, return and free queues and the centre tags are
in block RAM instead (``UnitParams.block_ram_entries``; ``hdl/ARCHITECTURE.md``, "Entries
in block RAM"), and the match is :class:`~hdl.id_match.IdMatch`.

The segment processor is a three-stage pipeline: *fetch* (a returned entry, or
a grid segment from the row launcher, with returned entries first; payload
read), *test* (``lanes`` comparators; 2 test both children of a returned entry
at once, 1 tests them in two consecutive items) and *act* (fill job, entry
write, need-queue push, free). One entry write per cycle: when both children
fail, the second is written in the next cycle.

Deadlock freedom: returns are always accepted (matching never waits, the
return queue holds every entry). The array keeps ``reserved`` = sum over live
entries of ``n_e >> 1`` plus ``s >> 1`` for every grid segment in the pipeline.
A failing segment of length ``n`` has at most ``n >> 1`` simultaneously failing
descendants (``(a >> 1) + (b >> 1) <= (a + b) >> 1``), so splitting an entry never
raises ``reserved``, and a grid segment is fetched only when
``reserved + (s >> 1) <= P`` (released at *act*, down to ``n >> 1`` if it fails).
Every live entry has ``n_e >> 1 >= 1``, hence live entries ``<= reserved <= P``
and a free entry always exists when a child needs one; a grid segment waiting
for room never blocks returned entries (they are fetched first, and the *act*
stage only waits on the fill queue). Requires ``P >= s // 2``.
"""

from amaranth import Module
from amaranth.lib import wiring, stream
from amaranth.lib.wiring import In, Out

from .entry_store import EntryStore
from .tag_match import TagMatch
from .id_match import IdMatch
from .segment_pipeline import SegmentPipeline
from .payloads import segment_layout, ray_layout, return_layout, fill_job_layout

__all__ = ["PEArray"]


class PEArray(wiring.Component):
    """Pending-segment table, centre-ray requests, return matching and segment processor.

    Parameters
    ----------
    params : UnitParams
        Generation parameters (uses ``pending``, ``lanes``, ``eps``, ``rows``, widths).

    Attributes
    ----------
    seg : In(stream.Signature(segment_layout))
        Grid segments from the row launcher.
    y_drain : in
        Lowest row still in flight (the frame-buffer writer's drain row); a
        return's ``y`` must be in ``y_drain .. y_drain + rows - 1`` to match.
    pre : In(ray_layout)
        The tag of a return one cycle before it is offered on ``ret`` (the
        tags are compared with it then and the match registered).
    ret : In(stream.Signature(return_layout))
        A returned colour offered for one cycle; ``ready`` (out) tells whether
        it was the centre of a waiting entry (then it is taken here).
    ref : Out(stream.Signature(ray_layout))
        Centre-ray requests.
    job : Out(stream.Signature(fill_job_layout))
        Fill jobs: half 0 is ``(x0, x0+n0, c0, c1)``, half 1 is
        ``(x0+n0, x0+n0+n1, c1, c2)``; a half is filled when its ``en``.
    ok_inc, fail_inc : out
        OK / failed ``ok()`` tests performed this cycle.
    eps : in
        Tolerance (only with an eps port).
    arrive : in
        With ``tid_bits``: the ID of the return arriving now, one cycle before ``pre``
        (the ID match's tag memory is read at it).
    job_level : in
        With ``tid_bits``: the fill engine's queued jobs (the segment pipeline admits a grid
        segment only below :attr:`~hdl.params.UnitParams.grid_job_limit`).
    idle : out
        No entry is live and the processor is empty.
    """

    def __init__(self, params):
        p = self.p = params
        sig = {
            "seg": In(stream.Signature(segment_layout(p))),
            "y_drain": In(p.yw + 1),
            "pre": In(ray_layout(p)),
            "ret": In(stream.Signature(return_layout(p))),
            "ref": Out(stream.Signature(ray_layout(p))),
            "job": Out(stream.Signature(fill_job_layout(p))),
            "ok_inc": Out(2), "fail_inc": Out(2), "idle": Out(1),
        }
        if p.eps is None:
            sig["eps"] = In(9)
        if p.tid_bits:
            sig["arrive"] = In(p.tid_bits)
            sig["job_level"] = In(range(p.fill_fifo + 1))
        super().__init__(sig)

    def elaborate(self, platform):
        m = Module()
        p = self.p
        m.submodules.store = store = EntryStore(p)
        # with request IDs a return addresses its entry: no associative tag match
        m.submodules.match = match = (IdMatch if p.tid_bits else TagMatch)(p)
        m.submodules.pipe = pipe = SegmentPipeline(p)
        if p.eps is None:
            m.d.comb += pipe.eps.eq(self.eps)
        if p.tid_bits:
            m.d.comb += [match.arrive.eq(self.arrive), pipe.job_level.eq(self.job_level)]
        m.d.comb += [
            match.y_drain.eq(self.y_drain), match.pre.eq(self.pre),
            store.alloc.eq(pipe.alloc), pipe.alloc_id.eq(store.alloc_id),
            self.ok_inc.eq(pipe.ok_inc), self.fail_inc.eq(pipe.fail_inc),
            self.idle.eq(store.empty & ~pipe.busy),
        ]
        wiring.connect(m, store.need, match.need)
        wiring.connect(m, match.ref, wiring.flipped(self.ref))
        wiring.connect(m, wiring.flipped(self.ret), match.ret)
        wiring.connect(m, match.centre, store.centre)
        wiring.connect(m, store.fetch, pipe.fetch)
        wiring.connect(m, wiring.flipped(self.seg), pipe.seg)
        wiring.connect(m, pipe.job, wiring.flipped(self.job))
        wiring.connect(m, pipe.write, store.write)
        wiring.connect(m, pipe.free, store.free)
        return m
