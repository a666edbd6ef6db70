"""Formal property wrapper of :class:`hdl.InterpUnit` (stream, frame-buffer, ray and colour rules).

:class:`UnitProperties` instantiates the unit, drives every input from the
solver (``AnySeq``), models the tracer and the frame-buffer sink with
assumptions and checks the unit with ``Assert`` / ``Cover`` cells that Yosys'
``sby`` flow proves (BMC, k-induction) or covers. It uses only the unit's
top-level ports (docs/CONTRACT.md, section 4).

Environment (assumptions)
-------------------------
- ``rst`` is high in the first cycle; after that ``rst``, ``start``,
  ``m_ray_tready``, ``m_fb_tready`` and ``eps`` are free in every cycle (a
  reset can hit any state, ``start`` can come while busy).
- ``resets=False``: ``rst`` is high in the first cycle only (a check of one
  frame's output that leaves resets to the ``reset`` group of other checks);
  ``start_at_once``: ``start`` is high in the cycle after the reset (the frame
  begins at step 1; later ``start`` pulses stay free, so a start while busy and
  a start right after ``done`` are still in the environment); ``ray_ready``:
  ``m_ray_tready`` is high in every cycle (the tracer takes every ray at once;
  its returns stay free in time and order); ``prompt_returns``: the tracer
  returns each ray in the cycle after its transfer, and only then (with
  ``ray_ready``, a tracer of latency 0 and rate 1: everything up to the frame
  buffer is one run, ``m_fb_tready`` and later starts stay free).
- The tracer holds ``s_pix_tvalid``/payload while ``s_pix_tready`` is low.
- ``strays=False``: every return carries the tag of a ray that was
  transferred on ``m_ray`` in this frame and has not returned yet (so each
  requested pixel returns once, at least one cycle later, in any order).
- ``strays=True``: in addition a return may carry a tag that was *never
  requested* in this frame (not transferred, not on offer on ``m_ray`` at
  the time), a tag outside the frame or non-zero ``tuser`` padding.
  Duplicates of a tag already returned are excluded. ``exclude_known_defects``
  also leaves out a return in the cycle a ``start`` is accepted and a stray
  whose tag goes on offer in the next cycle (defects D1, D2, fixed in d4bb6e4).
  On a ``refine2d`` unit (``step_y > 0``) it instead lets a stray name a pixel
  of the frame only if the golden model never traces it (with ``colours``; no
  pixel of the frame without) and leaves out a stray in the first idle cycle
  after one in the last busy cycle (limit L1, defects D9, D10 of
  ``docs/STABILITY.md``).
- ``colours`` given: a legal return of pixel ``p`` carries ``colours[p]`` (a
  fixed traced frame known to the wrapper).
- A unit with ``id_bits = m > 0`` (docs/CONTRACT.md "Generation options"): the
  ``m`` ID bits of ``s_pix_tuser`` above the coordinates are free in every cycle
  (held with the rest of the payload while stalled), so every property above is
  shown whatever IDs come back; with ``ids`` given (and ``colours``), a legal
  return of pixel ``p`` carries the low ``m`` bits of ``ids[p]`` and the
  ``colour`` group expects the golden frame of ``id_bits = m`` on those IDs.
- A unit with ``tid_bits = T > 0``: the wrapper records the ``m_ray_tid`` of every
  pixel's request; a legal return echoes it on ``s_pix_tid`` (free otherwise).
  With ``strays`` a stray may also be a return of a requested pixel with another
  ID (while its request is in flight or after it returned) or the pixel's second
  return with its own ID: each must be counted and change no pixel.

Properties (assertions), by group
---------------------------------
``reset``: in every cycle after a cycle with ``rst`` high, ``m_ray_tvalid``,
``m_fb_tvalid``, ``busy``, ``done``, ``error`` and ``stat_errors`` are 0.

``stable``: on ``m_ray`` and ``m_fb``, once ``tvalid`` is high without
``tready`` (and no reset), ``tvalid`` and the whole payload (``tdata``,
``tuser``, ``tlast``, ``m_fb_addr``) hold in the next cycle.

``fb_order``: every ``m_fb`` transfer happens while ``busy``, is write
number ``n < W*H`` of the frame with ``m_fb_addr == base + n``,
``tuser == (n == 0)`` and ``tlast == (n % W == W - 1)``; ``done`` pulses only
when ``n == W*H``: so every address is written once per frame, in order.

``rays``: every ``m_ray`` transfer happens while ``busy``, names a pixel
inside the frame (zero padding) that was not requested before in this frame;
when ``done`` pulses no request is still unanswered.

``idle``: no output valid while idle. ``done``: ``busy`` is low with ``done``.

``colour`` (needs ``colours``): write ``n`` of a frame carries the golden
model's colour of pixel ``n`` (computed in Python by :func:`golden.interpolate`
when the wrapper is built, never from the hardware, for the algorithm the unit
runs: ``UnitParams.golden_kwargs``); on a ``refine2d`` unit also every ray
transfer names a pixel the golden model traces, and at ``done`` every pixel it
traces was requested (the ray set is golden's).

``errors`` (``strays=True``): ``stat_errors`` equals the number of stray
returns of this frame (three cycles later; on a ``refine2d`` unit three cycles
later while busy, one while idle) and ``error`` is high exactly when a stray
has been seen since reset.

Covers
------
Every group has covers of its own preconditions (the cycles in which its
assertions constrain something): a reset of a busy unit, a stall of each
stream, a ray transfer of the probed pixel, the first and the last
frame-buffer write, ``done``, a ``start`` in the cycle after ``done``, a
counted stray. A cover task at the depth of the proof shows that the proof is
not vacuous at that depth.

Mutants
-------
``mutate`` perturbs what the properties see, never the unit: ``"rays"``
expects no ray transfer; ``"errors"`` expects strays not to be counted;
``"fb_addr"`` shows the properties ``m_fb_addr + 1``; ``"colour"`` flips the
lowest bit of ``m_fb_tdata`` on the first interpolated pixel; ``"ids"``
expects the golden frame computed without the IDs (``id_bits = 0``);
``"row_model"`` (a ``step_y`` unit) expects the frame and ray set of the row
algorithm (``refine``) instead of ``refine2d``'s; ``"tid"`` (a ``tid_bits`` unit)
is the one mutant of the unit's inputs: it shows the unit the right request ID of
the returned pixel, whatever the tracer echoed (a unit that ignores ``s_pix_tid``).
Each must be found false.
"""

from amaranth import Elaboratable, Module, Signal, Cat, C, Mux, Array, ResetSignal, ClockDomain
from amaranth.hdl import Assume
from amaranth.hdl import Assert as _Assert, Cover as _Cover
from amaranth.asserts import AnyConst, AnySeq, Initial

from hdl import InterpUnit

from .expected_frame import expected_frame
from .stray_count import stray_count

__all__ = ["UnitProperties", "GROUPS", "MUTATIONS", "expected_frame"]

#: Property groups (the prefix of every assertion's and cover's message).
GROUPS = ("reset", "stable", "rays", "fb_order", "idle", "done", "errors", "colour")

#: Deliberate perturbations of what the properties see (each must be found false);
#: ``None`` (the default) is the real property set.
MUTATIONS = (None, "rays", "errors", "fb_addr", "colour", "ids", "row_model", "tid")

#: Largest frame the wrapper accepts (``W*H`` bits of scoreboard state per table).
MAX_PIXELS = 256


class _Ctx:
    """Signals shared by the property sections of one elaboration."""


class UnitProperties(Elaboratable):
    """Top-level formal wrapper of one :class:`~hdl.InterpUnit` configuration.

    Parameters
    ----------
    strays : bool
        Let the tracer also return never-requested tags (robustness check).
    groups : tuple of str
        Property groups to include (:data:`GROUPS`; default all but ``colour``
        when ``colours`` is not given); the assumptions are always included.
    exclude_known_defects : bool
        With ``strays``, leave out the two stray-return timings the unit used to
        mishandle before d4bb6e4 (D1, D2 of ``docs/STABILITY.md``).
    mutate : None or str
        A perturbation of what the properties see (:data:`MUTATIONS`).
    data_mask : int
        Returned colours only have bits of this mask set (``0xFFFFFF``, the
        default, leaves them free).
    colours : None or sequence of int
        A traced frame (``W*H`` packed colours, raster order) the tracer
        answers from; needs a fixed ``eps``. Enables the ``colour`` group.
    ids : None or sequence of int
        With ``colours`` and a unit with ``id_bits``: the ID word (0..0xFFFF) of every
        pixel, raster order; returns carry their low ``id_bits`` bits.
    resets : bool
        ``rst`` free after the first cycle (the default); ``False``: high in the first
        cycle only (then the ``reset`` group, whose covers need a later reset, is refused).
    start_at_once : bool
        ``start`` high in the cycle after the reset.
    ray_ready : bool
        ``m_ray_tready`` high in every cycle.
    prompt_returns : bool
        Each ray returned in the cycle after its transfer, and no return otherwise.
    **unit_kwargs
        Passed to :class:`hdl.InterpUnit`.

    Raises
    ------
    ValueError
        ``width * height`` above 256, an unknown group or mutation, ``colours``
        of the wrong length or range, or ``colours`` with an ``eps`` port.
    """

    def __init__(self, *, strays=False, data_mask=0xFFFFFF, groups=None,
                 exclude_known_defects=False, mutate=None, colours=None, ids=None,
                 resets=True, start_at_once=False, ray_ready=False, prompt_returns=False,
                 **unit_kwargs):
        self.unit = InterpUnit(**unit_kwargs)
        p = self.unit.params
        if p.width * p.height > MAX_PIXELS:
            raise ValueError(f"width * height = {p.width * p.height} is too large for the formal "
                             f"wrapper; allowed 1..{MAX_PIXELS}")
        for name, value in (("strays", strays), ("exclude_known_defects", exclude_known_defects),
                            ("resets", resets), ("start_at_once", start_at_once),
                            ("ray_ready", ray_ready), ("prompt_returns", prompt_returns)):
            if not isinstance(value, bool):
                raise TypeError(f"{name} must be a bool, not {value!r}")
        self.strays, self.exclude_known_defects = strays, exclude_known_defects
        self.resets, self.start_at_once, self.ray_ready = resets, start_at_once, ray_ready
        self.prompt_returns = prompt_returns
        if prompt_returns and strays:
            raise ValueError("prompt_returns leaves no room for strays=True")
        if isinstance(data_mask, bool) or not isinstance(data_mask, int) \
                or not 0 <= data_mask <= 0xFFFFFF:
            raise ValueError(f"data_mask = {data_mask!r} is out of range; allowed 0..0xFFFFFF")
        self.data_mask = data_mask
        self.colours = self._check_colours(colours, p)
        if groups is None:
            groups = GROUPS if colours is not None else tuple(g for g in GROUPS if g != "colour")
        bad = [g for g in groups if g not in GROUPS]
        if bad or not groups:
            raise ValueError(f"groups = {groups!r} is not allowed; allowed: a non-empty subset of "
                             f"{', '.join(GROUPS)}")
        if "colour" in groups and colours is None:
            raise ValueError("the 'colour' group needs colours= (a traced frame)")
        if "reset" in groups and not resets:
            raise ValueError("the 'reset' group needs resets=True (its covers reset a busy unit)")
        self.groups = tuple(groups)
        if mutate not in MUTATIONS:
            raise ValueError(f"mutate = {mutate!r} is not allowed; allowed: "
                             f"{', '.join(map(repr, MUTATIONS))}")
        if mutate == "colour" and colours is None:
            raise ValueError("mutate='colour' needs colours= (a traced frame)")
        self.ids = self._check_ids(ids, colours, p)
        if mutate == "ids" and self.ids is None:
            raise ValueError("mutate='ids' needs ids= (and colours=)")
        if mutate == "row_model" and (colours is None or not p.step_y):
            raise ValueError("mutate='row_model' needs colours= and a unit with step_y > 0")
        if mutate == "tid" and not p.tid_bits:
            raise ValueError("mutate='tid' needs a unit with tid_bits > 0")
        self.mutate = mutate
        self.expected, self.traced = (
            expected_frame(self.colours, p, None if mutate == "ids" else self.ids,
                           row_model=mutate == "row_model")
            if colours is not None else (None, None))
        #: The clock domain; its ``clk`` and ``rst`` are the wrapper's only ports.
        self.domain = ClockDomain("sync")

    @staticmethod
    def _check_colours(colours, p):
        if colours is None:
            return None
        colours = tuple(colours)
        if len(colours) != p.width * p.height:
            raise ValueError(f"colours has {len(colours)} entries; the frame has "
                             f"{p.width * p.height} pixels")
        if any(isinstance(c, bool) or not isinstance(c, int) or not 0 <= c <= 0xFFFFFF
               for c in colours):
            raise ValueError("colours must be packed RGB888 ints in 0..0xFFFFFF")
        if p.eps is None:
            raise ValueError("colours needs a fixed eps (the expected frame depends on it)")
        return colours

    @staticmethod
    def _check_ids(ids, colours, p):
        if ids is None:
            return None
        ids = tuple(ids)
        if colours is None or not p.id_bits:
            raise ValueError("ids needs colours= and a unit with id_bits > 0")
        if len(ids) != p.width * p.height or any(
                isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 0xFFFF for v in ids):
            raise ValueError(f"ids must be {p.width * p.height} ID words in 0..0xFFFF")
        return ids

    # ---- helpers --------------------------------------------------------------
    def assertion(self, test, message):
        group = message.split(":")[0]
        return [_Assert(test, message, src_loc_at=1)] if group in self.groups else []

    def cover(self, test, message):
        group = message.split(":")[0]
        return [_Cover(test, message, src_loc_at=1)] if group in self.groups else []

    @staticmethod
    def _past(m, value, name, init=0):
        reg = Signal(len(value), name=f"past_{name}", reset_less=True, init=init)
        m.d.sync += reg.eq(value)
        return reg

    def _pixel(self, m, tag):
        """(index y*W+x, inside the frame with zero padding) of a packed tag (the ID bits
        of a return's ``tuser``, above the padded coordinates, are not looked at)."""
        p = self.unit.params
        x, y = tag[:p.xw], tag[p.xw:p.xw + p.yw]
        inside = (x < p.width) & (y < p.height)
        if p.coord_bytes_width > p.xw + p.yw:
            inside = inside & (tag[p.xw + p.yw:p.coord_bytes_width] == 0)
        npix = p.width * p.height
        idx = Signal(range(npix + 1) if npix > 1 else 1)
        m.d.comb += idx.eq(Mux(inside, y * p.width + x, 0))
        return idx, inside

    # ---- sections ---------------------------------------------------------------
    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = u = self.unit
        c = _Ctx()
        self._environment(m, u, c)
        self._seen_outputs(m, u, c)
        self._reset_and_stable(m, u, c)
        self._rays(m, u, c)
        self._returns(m, u, c)
        self._frame_buffer(m, u, c)
        if self.colours is not None:
            self._colour(m, u, c)
        stray_count(self, m, u, c)
        return m

    def _environment(self, m, u, c):
        p = u.params
        m.d.comb += [
            u.start.eq(AnySeq(1)), u.m_ray_tready.eq(AnySeq(1)), u.m_fb_tready.eq(AnySeq(1)),
            u.s_pix_tvalid.eq(AnySeq(1)), u.s_pix_tdata.eq(AnySeq(24)),
            u.s_pix_tuser.eq(AnySeq(p.tuser_width)),      # with id_bits: the IDs free too
        ]
        if p.eps is None:
            m.d.comb += u.eps.eq(AnySeq(9))
        c.pix_tid = Signal(max(1, p.tid_bits), name="tracer_tid")    # the tracer's echo
        if p.tid_bits:
            m.d.comb += c.pix_tid.eq(AnySeq(p.tid_bits))
            if self.mutate != "tid":
                m.d.comb += u.s_pix_tid.eq(c.pix_tid)
        m.d.comb += Assume(~Initial() | ResetSignal())
        if not self.resets:
            m.d.comb += Assume(Initial() | ~ResetSignal())
        if self.data_mask != 0xFFFFFF:
            m.d.comb += Assume((u.s_pix_tdata & ~self.data_mask & 0xFFFFFF) == 0)
        c.p_rst = self._past(m, ResetSignal(), "rst", init=1)
        c.accept = Signal(name="accept")
        m.d.comb += c.accept.eq(u.start & ~u.busy)
        if self.start_at_once:
            m.d.comb += Assume(~(c.p_rst & ~ResetSignal()) | u.start)
        if self.ray_ready:
            m.d.comb += Assume(u.m_ray_tready)
        p_pix_stall = self._past(m, u.s_pix_tvalid & ~u.s_pix_tready, "pix_stall")
        pix_payload = Cat(u.s_pix_tdata, u.s_pix_tuser, *([c.pix_tid] if p.tid_bits else []))
        p_pix_payload = self._past(m, pix_payload, "pix_payload")
        m.d.comb += Assume(~(p_pix_stall & ~c.p_rst)
                           | (u.s_pix_tvalid & (pix_payload == p_pix_payload)))

    def _seen_outputs(self, m, u, c):
        """The frame-buffer outputs as the properties see them (mutants perturb them)."""
        c.fb_addr = Signal(len(u.m_fb_addr) + 1, name="seen_fb_addr")
        c.fb_data = Signal(24, name="seen_fb_data")
        m.d.comb += c.fb_addr.eq(u.m_fb_addr + (1 if self.mutate == "fb_addr" else 0))
        m.d.comb += c.fb_data.eq(u.m_fb_tdata)
        c.fb_fire = u.m_fb_tvalid & u.m_fb_tready
        c.ray_fire = u.m_ray_tvalid & u.m_ray_tready

    def _reset_and_stable(self, m, u, c):
        A, V = self.assertion, self.cover
        p_busy = self._past(m, u.busy, "busy")
        p_ray_valid = self._past(m, u.m_ray_tvalid, "ray_valid")
        p_fb_valid = self._past(m, u.m_fb_tvalid, "fb_valid")
        with m.If(c.p_rst):
            m.d.comb += A(~u.m_ray_tvalid, "reset: m_ray_tvalid low after reset")
            m.d.comb += A(~u.m_fb_tvalid, "reset: m_fb_tvalid low after reset")
            m.d.comb += A(~u.busy & ~u.done, "reset: idle after reset")
            m.d.comb += A(~u.error & (u.stat_errors == 0), "reset: no error after reset")
        m.d.comb += V(c.p_rst & p_busy & p_ray_valid, "reset: a reset while a ray is on offer")
        m.d.comb += V(c.p_rst & p_busy & p_fb_valid, "reset: a reset while a write is on offer")
        p_ray_stall = self._past(m, u.m_ray_tvalid & ~u.m_ray_tready, "ray_stall")
        ray_data = Cat(u.m_ray_tdata, u.m_ray_tid) if u.params.tid_bits else u.m_ray_tdata
        p_ray_data = self._past(m, ray_data, "ray_data")
        fb_payload = Cat(u.m_fb_tdata, u.m_fb_tuser, u.m_fb_tlast, c.fb_addr)
        p_fb_stall = self._past(m, u.m_fb_tvalid & ~u.m_fb_tready, "fb_stall")
        p_fb_payload = self._past(m, fb_payload, "fb_payload")
        with m.If(p_ray_stall & ~c.p_rst):
            m.d.comb += A(u.m_ray_tvalid & (ray_data == p_ray_data),
                          "stable: m_ray tvalid/tdata hold while stalled")
        with m.If(p_fb_stall & ~c.p_rst):
            m.d.comb += A(u.m_fb_tvalid & (fb_payload == p_fb_payload),
                          "stable: m_fb tvalid/payload hold while stalled")
        m.d.comb += V(p_ray_stall & ~c.p_rst, "stable: m_ray stalled")
        m.d.comb += V(p_fb_stall & ~c.p_rst, "stable: m_fb stalled")
        with m.If(~u.busy & ~c.p_rst):
            m.d.comb += A(~u.m_ray_tvalid & ~u.m_fb_tvalid, "idle: no output while idle")
        m.d.comb += V(~u.busy & p_busy & ~c.p_rst, "idle: idle after a busy cycle")
        c.p_busy = p_busy

    def _rays(self, m, u, c):
        A, V = self.assertion, self.cover
        p = u.params
        npix = p.width * p.height
        r_idx, r_inside = self._pixel(m, u.m_ray_tdata)
        # the repeat check watches one pixel the solver picks (AnyConst): proving it for
        # an arbitrary pixel proves it for all, with one bit of state instead of W*H
        probe = Signal(range(npix) if npix > 1 else 1, name="probe")
        probe_seen = Signal(name="probe_seen")
        m.d.comb += probe.eq(AnyConst(len(probe)))
        m.d.comb += Assume(probe < npix)
        with m.If(c.accept):
            m.d.sync += probe_seen.eq(0)
        with m.Elif(c.ray_fire & r_inside & (r_idx == probe)):
            m.d.sync += probe_seen.eq(1)
        with m.If(c.ray_fire):
            m.d.comb += A(u.busy & (self.mutate != "rays"), "rays: request only while busy")
            m.d.comb += A(r_inside, "rays: request inside the frame")
            m.d.comb += A(~((r_idx == probe) & probe_seen),
                          "rays: no pixel requested twice in a frame")
        m.d.comb += V(c.ray_fire & (r_idx == probe), "rays: the probed pixel is requested")
        c.r_idx, c.r_inside = r_idx, r_inside

    def _returns(self, m, u, c):
        """Scoreboards of the tracer: requested (``seen``) and outstanding (``req``) pixels."""
        p = u.params
        npix = p.width * p.height
        c.seen = seen = Signal(npix, name="seen")       # transferred this frame
        c.req = req = Signal(npix, name="outstanding")  # transferred, not yet returned
        c.pix_fire = u.s_pix_tvalid & u.s_pix_tready
        q_idx, q_inside = self._pixel(m, u.s_pix_tuser)
        c.q_idx, c.q_inside = q_idx, q_inside
        c.legit = legit = Signal(name="legit")
        tid_ok, wrong_tid = self._request_ids(m, u, c, q_idx, q_inside)
        m.d.comb += legit.eq(q_inside & req.bit_select(q_idx, 1) & tid_ok)
        c.pix_tag = pix_tag = u.s_pix_tuser[:p.coord_bytes_width]    # without the ID bits
        offered = u.m_ray_tvalid & (u.m_ray_tdata == pix_tag)
        never = Signal(name="never_requested")
        m.d.comb += never.eq(~q_inside | (~seen.bit_select(q_idx, 1) & ~offered) | wrong_tid)
        m.d.comb += Assume(~u.s_pix_tvalid | legit | (never if self.strays else 0))
        if self.colours is not None:
            table = Array(C(v, 24) for v in self.colours)
            m.d.comb += Assume(~(u.s_pix_tvalid & legit) | (u.s_pix_tdata == table[q_idx]))
        if self.ids is not None:
            mask = (1 << p.id_bits) - 1
            id_table = Array(C(v & mask, p.id_bits) for v in self.ids)
            m.d.comb += Assume(~(u.s_pix_tvalid & legit)
                               | (u.s_pix_tuser[p.coord_bytes_width:] == id_table[q_idx]))
        if self.strays and self.exclude_known_defects and not p.step_y:
            m.d.comb += Assume(~(c.accept & u.s_pix_tvalid))                       # D1
            p_stray = self._past(m, c.pix_fire & ~legit & q_inside, "stray_inside")
            p_stray_tag = self._past(m, pix_tag, "stray_tag")
            m.d.comb += Assume(~(p_stray & ~c.p_rst & u.m_ray_tvalid              # D2
                                 & (u.m_ray_tdata == p_stray_tag)))
        if self.prompt_returns:
            p_ray_fire = self._past(m, c.ray_fire, "ray_fire")
            p_ray_tag = self._past(m, u.m_ray_tdata, "ray_tag")
            m.d.comb += Assume(u.s_pix_tvalid == (p_ray_fire & ~c.p_rst))
            m.d.comb += Assume(~u.s_pix_tvalid | (pix_tag == p_ray_tag))
        ray_hot, pix_hot = Signal(npix), Signal(npix)
        m.d.comb += [
            ray_hot.eq(Mux(c.ray_fire & c.r_inside, C(1, npix) << c.r_idx, 0)),
            pix_hot.eq(Mux(c.pix_fire & legit, C(1, npix) << q_idx, 0)),
        ]
        with m.If(c.accept):
            m.d.sync += [seen.eq(0), req.eq(0)]
        with m.Else():
            m.d.sync += [seen.eq(seen | ray_hot), req.eq((req | ray_hot) & ~pix_hot)]

    def _request_ids(self, m, u, c, q_idx, q_inside):
        """With ``tid_bits``: the ID of every pixel's request (``m_ray_tid`` at its transfer);
        returns ``(tid_ok, wrong_tid)``: the return echoes its request's ID, and (strays) a
        return of a requested pixel -- in flight or already returned -- with another ID,
        or returned a second time with its own. Without the option ``(1, 0)``. With the
        ``tid`` mutant the unit is shown the right ID, whatever the tracer echoed: a unit
        that ignores ``s_pix_tid``."""
        p = u.params
        if not p.tid_bits:
            return C(1, 1), C(0, 1)
        T, npix = p.tid_bits, p.width * p.height
        ids = Signal(npix * T, name="request_tids")
        with m.If(c.ray_fire & c.r_inside):
            m.d.sync += ids.word_select(c.r_idx, T).eq(u.m_ray_tid)
        right = ids.word_select(q_idx, T)
        if self.mutate == "tid":
            m.d.comb += u.s_pix_tid.eq(right)
        tid_ok = Signal(name="tid_ok")
        m.d.comb += tid_ok.eq(c.pix_tid == right)
        seen, req = c.seen.bit_select(q_idx, 1), c.req.bit_select(q_idx, 1)
        wrong = Signal(name="wrong_or_twice")
        m.d.comb += wrong.eq(q_inside & ((req & ~tid_ok) | (seen & ~req)))
        V, live = self.cover, c.pix_fire & ~ResetSignal()
        m.d.comb += V(live & q_inside & req & ~tid_ok,
                      "errors: a ray in flight returned with another ID")
        m.d.comb += V(live & q_inside & seen & ~req & tid_ok,
                      "errors: a pixel returned a second time with its own ID")
        m.d.comb += V(live & q_inside & req & tid_ok & (c.pix_tid != p.grid_tid),
                      "errors: a centre returned with its entry's ID")
        return tid_ok, wrong

    def _frame_buffer(self, m, u, c):
        A, V = self.assertion, self.cover
        p = u.params
        W, npix = p.width, p.width * p.height
        c.fbn = fbn = Signal(range(npix + 1), name="fb_written")
        col = Signal(range(W), name="fb_col")
        with m.If(c.fb_fire):
            m.d.comb += A(u.busy, "fb_order: write only while busy")
            m.d.comb += A(fbn < npix, "fb_order: no write beyond the frame")
            m.d.comb += A(c.fb_addr == p.base + fbn, "fb_order: address base + n")
            m.d.comb += A(u.m_fb_tuser == (fbn == 0), "fb_order: tuser on the first pixel")
            m.d.comb += A(u.m_fb_tlast == (col == W - 1),
                          "fb_order: tlast on the last pixel of a row")
        m.d.comb += V(c.fb_fire & (fbn == 0), "fb_order: the first write")
        m.d.comb += V(c.fb_fire & (fbn == npix - 1), "fb_order: the last write")
        m.d.comb += V(u.done, "fb_order: done")
        with m.If(c.accept):
            m.d.sync += [fbn.eq(0), col.eq(0)]
        with m.Elif(c.fb_fire):
            m.d.sync += [fbn.eq(fbn + 1), col.eq(Mux(col == W - 1, 0, col + 1))]
        with m.If(u.done):
            m.d.comb += A(fbn == npix, "fb_order: done only after every pixel was written")
            m.d.comb += A(c.req == 0, "rays: every request answered at done")
            m.d.comb += A(~u.busy, "done: busy low with done")
        p_done = self._past(m, u.done, "done")
        m.d.comb += V(u.done, "rays: done")
        m.d.comb += V(u.done, "done: done")
        m.d.comb += V(c.accept & p_done, "done: a start in the cycle after done")

    def _colour(self, m, u, c):
        A, V = self.assertion, self.cover
        npix = len(self.expected)
        data = c.fb_data
        if self.mutate == "colour":
            first_fill = self.traced.index(False) if False in self.traced else 0
            data = Signal(24, name="mutant_fb_data")
            m.d.comb += data.eq(c.fb_data ^ Mux(c.fbn == first_fill, 1, 0))
        table = Array(C(v, 24) for v in self.expected)
        with m.If(c.fb_fire & (c.fbn < npix)):
            m.d.comb += A(data == table[c.fbn], "colour: write n carries the golden colour of n")
        m.d.comb += V(c.fb_fire & (c.fbn == npix - 1), "colour: the last pixel is written")
        if not u.params.step_y:      # the row unit's default check keeps its cost
            return
        # the ray set of a refine2d unit: exactly the pixels golden traces on this frame
        traced = C(sum(1 << i for i, t in enumerate(self.traced) if t), npix)
        with m.If(c.ray_fire):
            m.d.comb += A(c.r_inside & traced.bit_select(c.r_idx, 1),
                          "colour: a request names a pixel the golden model traces")
        with m.If(u.done):
            m.d.comb += A(c.seen == traced, "colour: at done every golden-traced pixel was requested")
        m.d.comb += V(u.done, "colour: done")
