"""Formal property wrapper of :class:`hdl.InterpUnit` (stream, frame-buffer and ray rules).

:class:`UnitProperties` instantiates the unit, drives every input from the
solver (``AnySeq``), models the tracer and the frame-buffer sink with
assumptions and checks the unit with ``Assert`` / ``Cover`` cells that Yosys'
``sby`` flow proves (BMC, k-induction) or covers.

Environment (assumptions)
-------------------------
- ``rst`` is high in the first cycle; after that ``rst``, ``start``,
  ``m_ray_tready``, ``m_fb_tready`` and ``eps`` are free in every cycle (a
  reset can hit any state, ``start`` can come while busy).
- The tracer holds ``s_pix_tvalid``/payload while ``s_pix_tready`` is low.
- ``strays=False``: every return carries the tag of a ray that was
  transferred on ``m_ray`` in this frame and has not returned yet (so each
  requested pixel returns once, at least one cycle later, in any order).
- ``strays=True``: in addition a return may carry a tag that was *never
  requested* in this frame (not transferred, not on offer on ``m_ray`` at
  the time, nor put on offer in the next cycle), a tag outside the frame or
  non-zero ``tuser`` padding.
  Duplicates of a tag already returned are excluded. ``exclude_known_defects``
  also leaves out a return in the cycle a ``start`` is accepted and a stray
  whose tag goes on offer in the next cycle (defects D1, D2, fixed in d4bb6e4).

Properties (assertions)
-----------------------
``reset``: in every cycle after a cycle with ``rst`` high, ``m_ray_tvalid``,
``m_fb_tvalid``, ``busy``, ``done``, ``error`` and ``stat_errors`` are 0.

``stable``: on ``m_ray`` and ``m_fb``, once ``tvalid`` is high without
``tready`` (and no reset), ``tvalid`` and the whole payload (``tdata``,
``tuser``, ``tlast``, ``m_fb_addr``) hold in the next cycle.

``fb_order``: every ``m_fb`` transfer happens while ``busy``, is write
number ``n < W*H`` of the frame with ``m_fb_addr == base + n``,
``tuser == (n == 0)`` and ``tlast == (n % W == W - 1)``; ``done`` pulses only
when ``n == W*H``: so every address is written once per frame, in order,
none lost or duplicated.

``rays``: every ``m_ray`` transfer happens while ``busy``, names a pixel
inside the frame (zero padding) that was not requested before in this frame;
when ``done`` pulses no request is still unanswered.

``errors`` (``strays=True``): ``stat_errors`` equals the number of stray
returns of this frame (three cycles later, as the unit registers the return
twice, classifies and then counts it; a stray in the cycle before an accepted
``start`` is cleared with the abandoned frame) and ``error`` is high exactly when a stray has been seen
since reset; the legal returns' properties above still hold.

Covers: a whole frame completes (``done``); with ``strays=True`` a frame
completes after at least one stray return.
"""

from amaranth import Elaboratable, Module, Signal, Cat, C, Mux, ResetSignal, ClockDomain
from amaranth.hdl import Assume, Cover
from amaranth.hdl import Assert as _Assert
from amaranth.asserts import AnyConst, AnySeq, Initial

from hdl import InterpUnit

__all__ = ["UnitProperties", "GROUPS", "MUTATIONS"]

#: Property groups (the prefix of every assertion's message); ``cover`` holds the covers.
GROUPS = ("reset", "stable", "rays", "fb_order", "idle", "done", "errors", "cover")

#: Deliberately wrong expectations (vacuity checks: the solver must find them false):
#: ``"rays"`` asserts that no ray is ever transferred, ``"errors"`` that strays are not
#: counted. ``None`` (the default) is the real property set.
MUTATIONS = (None, "rays", "errors")


class UnitProperties(Elaboratable):
    """Top-level formal wrapper of one :class:`~hdl.InterpUnit` configuration.

    Parameters
    ----------
    strays : bool
        Let the tracer also return never-requested tags (robustness check).
    groups : tuple of str
        Property groups to include (:data:`GROUPS`; default all); the
        assumptions are always included.
    exclude_known_defects : bool
        With ``strays``, leave out the two stray-return timings the unit used to
        mishandle before d4bb6e4 (D1, D2 of ``docs/STABILITY.md``); default
        ``False``: the solver may try them.
    mutate : None or str
        A deliberately wrong expectation (:data:`MUTATIONS`) for vacuity checks.
    data_mask : int
        Returned colours only have bits of this mask set (an assumption that
        shrinks the search; ``0xFFFFFF``, the default, leaves them free).
    **unit_kwargs
        Passed to :class:`hdl.InterpUnit` (``width``, ``height``, ``step``,
        ``eps``, ``fill``, ``rows``, ``pending``, ...). The frame must be
        small (``W*H`` bits of scoreboard state are added per table).

    Raises
    ------
    ValueError
        If ``width * height`` exceeds 256 (scoreboard too large for a proof).
    """

    def __init__(self, *, strays=False, data_mask=0xFFFFFF, groups=GROUPS,
                 exclude_known_defects=False, mutate=None, **unit_kwargs):
        self.unit = InterpUnit(**unit_kwargs)
        p = self.unit.params
        if p.width * p.height > 256:
            raise ValueError(f"width * height = {p.width * p.height} is too large for the formal "
                             "wrapper; allowed 1..256")
        if not isinstance(strays, bool):
            raise TypeError(f"strays must be a bool, not {strays!r}")
        self.strays = strays
        if isinstance(data_mask, bool) or not isinstance(data_mask, int) \
                or not 0 <= data_mask <= 0xFFFFFF:
            raise ValueError(f"data_mask = {data_mask!r} is out of range; allowed 0..0xFFFFFF")
        self.data_mask = data_mask
        bad = [g for g in groups if g not in GROUPS]
        if bad or not groups:
            raise ValueError(f"groups = {groups!r} is not allowed; allowed: a non-empty subset of "
                             f"{', '.join(GROUPS)}")
        self.groups = tuple(groups)
        if not isinstance(exclude_known_defects, bool):
            raise TypeError(f"exclude_known_defects must be a bool, not {exclude_known_defects!r}")
        self.exclude_known_defects = exclude_known_defects
        if mutate not in MUTATIONS:
            raise ValueError(f"mutate = {mutate!r} is not allowed; allowed: "
                             f"{', '.join(map(repr, MUTATIONS))}")
        self.mutate = mutate
        #: The clock domain; its ``clk`` and ``rst`` are the wrapper's only ports.
        self.domain = ClockDomain("sync")

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        groups = self.groups

        def Assert(test, message):  # noqa: N802 -- an Assert of one property group
            group = message.split(":")[0]
            return _Assert(test, message, src_loc_at=1) if group in groups else []

        u = m.submodules.dut = self.unit
        p = u.params
        W, H, NPIX = p.width, p.height, p.width * p.height
        xw, yw, cw = p.xw, p.yw, p.coord_bytes_width
        rst = ResetSignal()

        # ---- free inputs ------------------------------------------------------
        m.d.comb += [
            u.start.eq(AnySeq(1)), u.m_ray_tready.eq(AnySeq(1)), u.m_fb_tready.eq(AnySeq(1)),
            u.s_pix_tvalid.eq(AnySeq(1)), u.s_pix_tdata.eq(AnySeq(24)),
            u.s_pix_tuser.eq(AnySeq(cw)),
        ]
        if p.eps is None:
            m.d.comb += u.eps.eq(AnySeq(9))
        m.d.comb += Assume(~Initial() | rst)
        if self.data_mask != 0xFFFFFF:
            m.d.comb += Assume((u.s_pix_tdata & ~self.data_mask & 0xFFFFFF) == 0)

        # ---- one-cycle history (never reset) ----------------------------------
        def past(value, name):
            reg = Signal(len(value), name=f"past_{name}", reset_less=True)
            m.d.sync += reg.eq(value)
            return reg

        p_rst = Signal(name="past_rst", reset_less=True, init=1)
        m.d.sync += p_rst.eq(rst)
        p_ray_stall = past(u.m_ray_tvalid & ~u.m_ray_tready, "ray_stall")
        p_ray_data = past(u.m_ray_tdata, "ray_data")
        fb_payload = Cat(u.m_fb_tdata, u.m_fb_tuser, u.m_fb_tlast, u.m_fb_addr)
        p_fb_stall = past(u.m_fb_tvalid & ~u.m_fb_tready, "fb_stall")
        p_fb_payload = past(fb_payload, "fb_payload")
        p_pix_stall = past(u.s_pix_tvalid & ~u.s_pix_tready, "pix_stall")
        p_pix_payload = past(Cat(u.s_pix_tdata, u.s_pix_tuser), "pix_payload")

        accept = Signal()
        m.d.comb += accept.eq(u.start & ~u.busy)

        # ---- tracer: the AXI master rule on s_pix ------------------------------
        m.d.comb += Assume(~(p_pix_stall & ~p_rst)
                           | (u.s_pix_tvalid & (Cat(u.s_pix_tdata, u.s_pix_tuser) == p_pix_payload)))

        # ---- reset ---------------------------------------------------------------
        with m.If(p_rst):
            m.d.comb += [
                Assert(~u.m_ray_tvalid, "reset: m_ray_tvalid low after reset"),
                Assert(~u.m_fb_tvalid, "reset: m_fb_tvalid low after reset"),
                Assert(~u.busy & ~u.done, "reset: idle after reset"),
                Assert(~u.error & (u.stat_errors == 0), "reset: no error after reset"),
            ]

        # ---- stability while stalled --------------------------------------------
        with m.If(p_ray_stall & ~p_rst):
            m.d.comb += Assert(u.m_ray_tvalid & (u.m_ray_tdata == p_ray_data),
                               "stable: m_ray tvalid/tdata hold while stalled")
        with m.If(p_fb_stall & ~p_rst):
            m.d.comb += Assert(u.m_fb_tvalid & (fb_payload == p_fb_payload),
                               "stable: m_fb tvalid/payload hold while stalled")

        # ---- ray requests: inside the frame, once per frame --------------------
        def pixel(tag):
            """(index y*W+x, inside the frame with zero padding) of a packed tag."""
            x, y = tag[:xw], tag[xw:xw + yw]
            inside = (x < W) & (y < H)
            if cw > xw + yw:
                inside = inside & (tag[xw + yw:] == 0)
            idx = Signal(range(NPIX + 1) if NPIX > 1 else 1)
            m.d.comb += idx.eq(Mux(inside, y * W + x, 0))
            return idx, inside

        seen = Signal(NPIX, name="seen")       # transferred this frame
        req = Signal(NPIX, name="outstanding")  # transferred, not yet returned
        ray_fire = u.m_ray_tvalid & u.m_ray_tready
        r_idx, r_inside = pixel(u.m_ray_tdata)
        # the repeat check watches one pixel the solver picks (AnyConst): proving it for
        # an arbitrary pixel proves it for all, with one bit of state instead of W*H
        probe = Signal(range(NPIX) if NPIX > 1 else 1, name="probe")
        probe_seen = Signal(name="probe_seen")
        m.d.comb += probe.eq(AnyConst(len(probe)))
        m.d.comb += Assume(probe < NPIX)
        with m.If(accept):
            m.d.sync += probe_seen.eq(0)
        with m.Elif(ray_fire & r_inside & (r_idx == probe)):
            m.d.sync += probe_seen.eq(1)
        with m.If(ray_fire):
            m.d.comb += [
                Assert(u.busy & (self.mutate != "rays"), "rays: request only while busy"),
                Assert(r_inside, "rays: request inside the frame"),
                Assert(~((r_idx == probe) & probe_seen),
                       "rays: no pixel requested twice in a frame"),
            ]

        pix_fire = u.s_pix_tvalid & u.s_pix_tready
        q_idx, q_inside = pixel(u.s_pix_tuser)
        legit = Signal()
        m.d.comb += legit.eq(q_inside & req.bit_select(q_idx, 1))
        offered = u.m_ray_tvalid & (u.m_ray_tdata == u.s_pix_tuser)
        never = Signal()
        m.d.comb += never.eq(~q_inside | (~seen.bit_select(q_idx, 1) & ~offered))
        if not self.strays:
            m.d.comb += Assume(~u.s_pix_tvalid | legit)
        else:
            m.d.comb += Assume(~u.s_pix_tvalid | legit | never)
        if self.strays and self.exclude_known_defects:
            # D1 (docs/STABILITY.md, fixed in d4bb6e4): a return in the very cycle a start
            # was accepted was lost by the unit's ResetInserter, neither counted nor flagged.
            m.d.comb += Assume(~(accept & u.s_pix_tvalid))
            # D2 (fixed in d4bb6e4): the unit classified a return one cycle after it
            # arrived, against request state that advanced when a tag was *loaded* into
            # m_ray; so a stray whose tag went on offer in the next cycle was taken as
            # the real return.
            p_stray = past(pix_fire & ~legit & q_inside, "stray_inside")
            p_stray_tag = past(u.s_pix_tuser, "stray_tag")
            m.d.comb += Assume(~(p_stray & ~p_rst & u.m_ray_tvalid
                                 & (u.m_ray_tdata == p_stray_tag)))

        ray_hot = Signal(NPIX)
        pix_hot = Signal(NPIX)
        m.d.comb += [
            ray_hot.eq(Mux(ray_fire & r_inside, C(1, NPIX) << r_idx, 0)),
            pix_hot.eq(Mux(pix_fire & legit, C(1, NPIX) << q_idx, 0)),
        ]
        with m.If(accept):
            m.d.sync += [seen.eq(0), req.eq(0)]
        with m.Else():
            m.d.sync += [seen.eq(seen | ray_hot), req.eq((req | ray_hot) & ~pix_hot)]

        # ---- frame-buffer writes: each address once, in order ------------------
        fbn = Signal(range(NPIX + 1), name="fb_written")
        fb_fire = u.m_fb_tvalid & u.m_fb_tready
        col = Signal(range(W), name="fb_col")
        with m.If(fb_fire):
            m.d.comb += [
                Assert(u.busy, "fb_order: write only while busy"),
                Assert(fbn < NPIX, "fb_order: no write beyond the frame"),
                Assert(u.m_fb_addr == p.base + fbn, "fb_order: address base + n"),
                Assert(u.m_fb_tuser == (fbn == 0), "fb_order: tuser on the first pixel"),
                Assert(u.m_fb_tlast == (col == W - 1), "fb_order: tlast on the last pixel of a row"),
            ]
        with m.If(accept):
            m.d.sync += [fbn.eq(0), col.eq(0)]
        with m.Elif(fb_fire):
            m.d.sync += [fbn.eq(fbn + 1), col.eq(Mux(col == W - 1, 0, col + 1))]
        with m.If(u.done):
            m.d.comb += [
                Assert(fbn == NPIX, "fb_order: done only after every pixel was written"),
                Assert(req == 0, "rays: every request answered at done"),
                Assert(~u.busy, "done: busy low with done"),
            ]
        with m.If(~u.busy & ~p_rst):
            m.d.comb += Assert(~u.m_ray_tvalid & ~u.m_fb_tvalid, "idle: no output while idle")

        # ---- stray returns: counted and flagged ----------------------------------
        stray_d1 = Signal(name="stray_d1")
        stray_d2 = Signal(name="stray_d2")
        exp_errors = Signal(len(u.stat_errors), name="exp_errors")
        exp_flag = Signal(name="exp_error_flag")
        stray_now = pix_fire & ~legit
        # a stray is counted three cycles after it arrives (the unit registers it
        # twice, classifies it, then counts it); one in the cycle a start is accepted
        # counts for the new frame, from the next cycle on (the unit cannot register
        # it: its reset clears that); one in the cycle before an accepted start is
        # still in the return registers, which the start clears: it belongs to the
        # abandoned frame and is neither flagged nor counted
        m.d.sync += [stray_d1.eq(stray_now & ~accept), stray_d2.eq(stray_d1 & ~accept)]
        with m.If(stray_d2 | (accept & stray_now)):
            m.d.sync += exp_flag.eq(1)
        with m.If(accept):
            m.d.sync += exp_errors.eq(Mux(self.mutate != "errors", stray_now, 0))
        with m.Elif(stray_d2 & (self.mutate != "errors")):
            m.d.sync += exp_errors.eq(exp_errors + 1)
        m.d.comb += [
            Assert(u.stat_errors == exp_errors, "errors: stat_errors counts the stray returns"),
            Assert(u.error == exp_flag, "errors: error is high exactly after a stray return"),
        ]

        # ---- covers ----------------------------------------------------------------
        if "cover" in groups:
            m.d.comb += Cover(u.done, "cover: a whole frame completes")
            if self.strays:
                m.d.comb += Cover(u.done & (exp_errors != 0),
                                  "cover: a frame completes after a stray")
        return m

