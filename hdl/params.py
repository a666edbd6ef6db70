"""Generation parameters of the interpolation unit and every width derived from them.

One frozen object, :class:`UnitParams`, is shared by all components of ``hdl/`` and
by ``gen/verilog.py``; it validates every parameter once (CONTRACT sections 1 and 4)
and derives the coordinate, address, counter and memory geometry.
"""

from dataclasses import dataclass, field

from contract import FILLS, MAX_SIDE, MAX_STEP, MAX_EPS, MAX_BASE, check_int
from contract.limits import MAX_BAND_BITS, MAX_ID_BITS, MAX_STEP_Y, MAX_TID_BITS

from .widths import bits_for, column_bits, grid_points, slot_of

__all__ = ["UnitParams", "FILLS", "bits_for", "grid_points", "slot_of"]


#: Line-buffer pixels the default ``rows`` may spend: 4096 x 24 bits is 6 RAMB16
#: (4k x 4 each), so with the grid store the default 1024-wide unit takes 8.
LINE_BUFFER_BUDGET = 4096


def _default_rows(width, height):
    """Default rows in flight (see :class:`UnitParams`).

    Little's law: a row holds its slot from its first grid ray until it is
    drained, about ``W + d * L`` cycles at one pixel per clock for tracer latency
    ``L`` and ``d`` refinement round trips (``d <= log2(s)``, 3 at ``s = 5``); so
    one pixel per clock needs ``rows >= 2 + d * L / W`` slots: 4 covers ``L <= 256``
    at ``W = 1024`` (measured table in ARCHITECTURE.md). The budget caps it at
    :data:`LINE_BUFFER_BUDGET` pixels of line buffer, and 16.
    """
    xw = max(1, (width - 1).bit_length())
    yw = max(1, (height - 1).bit_length())
    r = max(2, min(16, LINE_BUFFER_BUDGET // (1 << xw), 1 << yw))
    return 1 << (r.bit_length() - 1)


#: Design point of the request-ID unit's default ``pending``: the tracer latency it hides
#: (the largest of the benches), the unit's own round trip besides it (return registers, ID
#: match, return queue and payload read, segment pipeline, need queue, ``m_ray``), and the
#: reserved entries per pixel it sustains (measured on spheres at one pixel per clock).
TID_DESIGN_LATENCY = 256
TID_LOOP_CYCLES = 12
TID_ENTRIES_PER_PIXEL = 0.6

#: Fill-job queue depth without and with request IDs. With IDs the queue is LUT-RAM of 16
#: words anyway (``StreamQueue(distributed=True)`` pads it to one ``RAM16X1D``); 8 of them
#: are used, half kept for the fill jobs of returned entries
#: (:attr:`UnitParams.grid_job_limit`): a grid segment's fill waits, a refinement's does
#: not (``hdl/ARCHITECTURE.md``, "One pixel per clock with request IDs": 16 gave slightly
#: fewer cycles but 2,131 LUT4 on the XC2V6000, 8 gives 2,011, 4 gives 2,009 and more cycles).
FILL_FIFO = 4
TID_FILL_FIFO = 8


def default_fill_fifo(tid_bits=0):
    """Default fill-job queue depth: :data:`FILL_FIFO`, with ``tid_bits`` :data:`TID_FILL_FIFO`."""
    return TID_FILL_FIFO if tid_bits else FILL_FIFO


def default_pending(step, tid_bits=0):
    """Default PE-array entries (see :class:`UnitParams`).

    Without request IDs ``max(64, s // 2)`` (entries in LUT-RAM with a tag comparator each).
    With ``tid_bits`` the entries are in block RAM and Little's law sizes them: entries held
    = reserved entries per pixel (:data:`TID_ENTRIES_PER_PIXEL`, at one pixel per clock) x
    the cycles each is held (:data:`TID_DESIGN_LATENCY` + :data:`TID_LOOP_CYCLES`), 0.6 x
    268 = 161 -> 160 (a multiple of 32), limited to the IDs ``2**tid_bits - 1`` below the
    grid ID and to 256.
    """
    lo = max(1, step // 2)
    if not tid_bits:
        return max(64, lo)
    held = TID_ENTRIES_PER_PIXEL * (TID_DESIGN_LATENCY + TID_LOOP_CYCLES)
    little = int(held) // 32 * 32
    return max(lo, min(little, (1 << tid_bits) - 1, 256))


@dataclass(frozen=True)
class UnitParams:
    """Parameters of one generated interpolation unit.

    Parameters
    ----------
    width, height : int
        Frame size ``W`` x ``H``, each 1..8192.
    step : int
        Grid step ``s``, 1..64.
    eps : int or None
        Fixed tolerance 0..256, or ``None`` for a 9-bit ``eps`` input port.
    fill : str
        ``"average"`` or ``"linear"``.
    base : int
        Frame-buffer base address, 0..2**32 - 1.
    rows : int or None
        Rows in flight (line-buffer slots), a power of two 2..64.
        Default ``clamp(min(4096 // 2**XW, 2**YW), 2, 16)`` rounded down to a power of two
        (4 at ``W = 1024``: 8 RAMB16 with the grid store).
    pending : int or None
        Pending-segment entries of the PE array, ``max(1, s // 2)``..256.
        Default ``max(64, s // 2)``: enough to hide a 128-cycle tracer latency at one ray per clock on the measured scenes (entries sit in LUT-RAM; see ARCHITECTURE.md).
        With ``tid_bits`` (entries in block RAM) :func:`default_pending`: Little's law for
        latency 256, ``min(160, 2**tid_bits - 1)``.
    lanes : int
        Segments compared in parallel (comparators), 1 or 2.
    fill_fifo : int or None
        Depth of the fill-job queue, 2..64. Default :func:`default_fill_fifo`: 4, with
        ``tid_bits`` 8 (of which :attr:`grid_job_limit` for grid segments' jobs).
    stagger : int
        0 (default) or 1: the staggered grid of ``docs/METHODS.md`` section 3, row ``y``'s
        grid shifted by ``o_y = ((s // 2 + 1) * y) mod s`` (:mod:`hdl.stagger`). A
        configuration in which no row's grid differs from the contract's (``s <= 2``,
        ``H = 1``, ``W <= 2``) builds the plain unit (:attr:`staggered` is False).
    id_bits : int
        Geometry-aware test (``docs/METHODS.md`` section 4), 0..16: with ``m > 0``,
        ``s_pix_tuser`` carries the ``m`` low bits of the tracer's ID word above the
        coordinates, they are kept with every end colour, and a test also fails where
        they differ. 0 (default): no ID bit and no ID logic at all.
    step_y : int
        The 2D adaptive step ``refine2d`` (``docs/METHODS.md`` section 2), 0..16: with
        ``s_y > 0`` the unit tests cells of ``step x s_y`` pixels on their four corners
        and refines them as a quadtree (:mod:`hdl.cells`), with a band buffer of
        ``s_y + 1`` rows. 0 (default): the paper's row unit, no 2D logic at all. Not with
        ``stagger``; ``rows``, ``pending``, ``lanes`` and ``fill_fifo`` belong to the row
        unit and must stay at their defaults.
    tid_bits : int
        Ray-request IDs (CONTRACT 8, ``tid_bits``), 0..16: with ``T > 0`` every request
        carries a ``T``-bit ID on ``m_ray_tid`` that the tracer echoes on ``s_pix_tid``; a
        centre ray's ID is its PE entry's number ``0..pending-1`` (a return addresses its
        entry directly, no associative tag match), every grid ray's the reserved
        :attr:`grid_tid` ``2**T - 1``; so ``2**T > pending``. 0 (default): no ID port and no
        ID logic. Row unit only (``step_y = 0``).
    """

    width: int
    height: int
    step: int
    eps: object = None
    fill: str = "average"
    base: int = 0
    rows: object = None
    pending: object = None
    lanes: int = 2
    fill_fifo: object = None
    stagger: int = 0
    id_bits: int = 0
    step_y: int = 0
    tid_bits: int = 0
    # derived (filled in __post_init__)
    xw: int = field(init=False)
    yw: int = field(init=False)

    def __post_init__(self):
        check_int("width", self.width, 1, MAX_SIDE)
        check_int("height", self.height, 1, MAX_SIDE)
        check_int("step", self.step, 1, MAX_STEP)
        if self.eps is not None:
            check_int("eps (fixed tolerance; None for an eps port)", self.eps, 0, MAX_EPS)
        if not isinstance(self.fill, str) or self.fill not in FILLS:
            raise ValueError(f"fill must be one of {', '.join(FILLS)}, got {self.fill!r}")
        check_int("base", self.base, 0, MAX_BASE)
        if self.rows is None:
            object.__setattr__(self, "rows", _default_rows(self.width, self.height))
        check_int("rows", self.rows, 2, 64)
        if self.rows & (self.rows - 1):
            raise ValueError(f"rows must be a power of two in 2..64 (2, 4, 8, 16, 32, 64), "
                             f"got {self.rows}")
        lo_p = max(1, self.step // 2)
        if self.pending is None:
            object.__setattr__(self, "pending", default_pending(self.step, self._valid_tid_bits))
        if self.fill_fifo is None:
            object.__setattr__(self, "fill_fifo", default_fill_fifo(self._valid_tid_bits))
        check_int("pending", self.pending, lo_p, 256)
        check_int("lanes", self.lanes, 1, 2)
        check_int("fill_fifo", self.fill_fifo, 2, 64)
        if not isinstance(self.stagger, int) or isinstance(self.stagger, bool) \
                or self.stagger not in (0, 1):
            raise ValueError(f"stagger must be 0 or 1 (allowed values 0, 1), got {self.stagger!r}")
        check_int("id_bits", self.id_bits, 0, MAX_ID_BITS)
        self._check_step_y()
        self._check_tid_bits()
        object.__setattr__(self, "xw", column_bits(self.width))
        object.__setattr__(self, "yw", max(1, (self.height - 1).bit_length()))

    @property
    def _valid_tid_bits(self):
        """``tid_bits`` when it is valid for the row unit, else 0: the IDs' defaults only for
        a valid ``tid_bits`` (the checks name a bad one)."""
        t = self.tid_bits
        ok = isinstance(t, int) and not isinstance(t, bool) and 0 < t <= MAX_TID_BITS
        return t if ok and self.step_y == 0 else 0

    def _check_step_y(self):
        check_int("step_y", self.step_y, 0, MAX_STEP_Y)
        if not self.step_y:
            return
        if self.stagger:
            raise ValueError(f"stagger applies to the row unit only (step_y = 0), got stagger="
                             f"{self.stagger} with step_y={self.step_y}")
        for name, default in (("pending", default_pending(self.step)), ("lanes", 2),
                              ("fill_fifo", default_fill_fifo()),
                              ("rows", _default_rows(self.width, self.height))):
            if getattr(self, name) != default:
                raise ValueError(f"{name} belongs to the row unit (step_y = 0) and must stay at "
                                 f"its default {default} with step_y={self.step_y}, got "
                                 f"{getattr(self, name)}")
        bits = self.band_storage_bits
        if bits > MAX_BAND_BITS:
            rows = min(self.step_y + 1, self.height)
            raise ValueError(
                f"the band storage of step_y={self.step_y} at width={self.width} (band buffer "
                f"and flags of {rows} rows x {1 << column_bits(self.width)} words, cell queue) must be at "
                f"most {MAX_BAND_BITS:,} bits (the XC2V6000's 144 RAMB16), got {bits:,}: lower "
                f"step_y or the width")

    @property
    def band_storage_bits(self):
        """Block-RAM bits of the ``refine2d`` memories (0 without :attr:`step_y`): the band
        buffer (``R x 2**XW`` pixels), its 2 flag bits per word in three copies (one per
        read port) and the cell queue (``hdl.cells``)."""
        if not self.step_y:
            return 0
        from .cells.geometry import CellGeometry
        g = CellGeometry(self.width, self.height, self.step, self.step_y)
        xw = column_bits(self.width)
        words = g.rows << xw
        cell_bits = 2 * xw + 2 * bits_for(self.step_y)
        return words * (24 + self.id_bits) + 3 * 2 * words + g.queue_depth * cell_bits

    def _check_tid_bits(self):
        check_int("tid_bits", self.tid_bits, 0, MAX_TID_BITS)
        if not self.tid_bits:
            return
        if self.step_y:
            raise ValueError(f"tid_bits applies to the row unit only (step_y = 0), got "
                             f"tid_bits={self.tid_bits} with step_y={self.step_y}")
        if self.pending >= 1 << self.tid_bits:
            need = self.pending.bit_length()
            raise ValueError(f"tid_bits={self.tid_bits} is too small for pending={self.pending}: "
                             f"the IDs 0..pending-1 of the PE entries and the grid rays' ID "
                             f"2**tid_bits-1 need 2**tid_bits > pending, i.e. tid_bits >= {need} "
                             f"(allowed {need}..{MAX_TID_BITS})")

    @property
    def grid_job_limit(self):
        """With ``tid_bits``: the most fill jobs of grid segments the fill-job queue and the
        segment pipeline may hold, ``fill_fifo - fill_fifo // 2`` (4 of 8); the rest of the
        queue is for the jobs of returned entries, so a refinement is never held behind a
        full queue of grid fills. 0 (no limit) without ``tid_bits``."""
        return self.fill_fifo - self.fill_fifo // 2 if self.tid_bits else 0

    @property
    def grid_tid(self):
        """The ID every grid ray carries with ``tid_bits``: ``2**tid_bits - 1`` (above every
        PE entry's number)."""
        return (1 << self.tid_bits) - 1

    @property
    def block_ram_entries(self):
        """The PE entries, their need and return queues, the centre tags and the returned-grid
        bitmaps are in block RAM (read synchronously): with ``tid_bits`` only (the unit
        without IDs keeps its LUT-RAM and its cycles)."""
        return bool(self.tid_bits)

    # ---- derived geometry -------------------------------------------------
    @property
    def grid(self):
        """Grid x positions of every row (of row 0 when :attr:`staggered`)."""
        return grid_points(self.width, self.step)

    @property
    def staggered(self):
        """``stagger = 1`` and some row's grid differs from the contract's."""
        if not self.stagger:
            return False
        from .stagger import row_offsets, stagger_grid_points
        return any(stagger_grid_points(self.width, self.step, o) != self.grid
                   for o in row_offsets(self.step, self.height))

    @property
    def ngrid(self):
        """Number of grid pixels per row (``NG``; the most of any row when :attr:`staggered`)."""
        if self.staggered:
            from .stagger import row_offsets, stagger_grid_points
            return max(len(stagger_grid_points(self.width, self.step, o))
                       for o in row_offsets(self.step, self.height))
        return len(self.grid)

    @property
    def kw(self):
        """Bits of a grid index ``k`` (0..NG-1)."""
        return max(1, (self.ngrid - 1).bit_length())

    @property
    def sw(self):
        """Bits of a line-buffer slot number."""
        return (self.rows - 1).bit_length()

    @property
    def coord_width(self):
        """Bits of a packed ``{y, x}`` coordinate."""
        return self.xw + self.yw

    @property
    def coord_bytes_width(self):
        """``coord_width`` padded to whole bytes (AXI4-Stream tdata/tuser)."""
        return 8 * ((self.coord_width + 7) // 8)

    @property
    def pixel_width(self):
        """Bits of a traced pixel as the unit keeps it: RGB888 in bits 0-23, the
        ``id_bits`` low ID bits above (24 without IDs)."""
        return 24 + self.id_bits

    @property
    def tuser_width(self):
        """Bits of ``s_pix_tuser``: the byte-padded ``{y, x}``, the ID bits above it."""
        return self.coord_bytes_width + self.id_bits

    @property
    def addr_width(self):
        """Bits of ``m_fb_addr`` (holds ``base + W*H - 1``)."""
        return bits_for(self.base + self.width * self.height - 1)

    @property
    def nw(self):
        """Bits of a segment length ``n`` (at most ``s``)."""
        return bits_for(self.step)

    @property
    def count_width(self):
        """Bits of the ray / segment statistics counters (hold ``W*H``)."""
        return bits_for(self.width * self.height)

    @property
    def cycle_width(self):
        """Bits of the cycle counter ``stat_cycles``."""
        return 40

    @property
    def lb_depth(self):
        """Line-buffer entries: ``rows * 2**XW`` (address ``{slot, x}``)."""
        return self.rows << self.xw

    @property
    def grid_store_depth(self):
        """Grid colour store entries: ``rows * 2**KW`` (address ``{slot, k}``)."""
        return self.rows << self.kw

    def derived(self):
        """Every derived width and size as a plain dict (for the JSON beside the Verilog);
        with :attr:`step_y` the band buffer and cell queue of :mod:`hdl.cells` in place of
        the row unit's line buffer and grid store."""
        if self.step_y:
            return self._derived_cells()
        return {
            "xw": self.xw, "yw": self.yw, "coord_width": self.coord_width,
            "m_ray_tdata_width": self.coord_bytes_width,
            "s_pix_tuser_width": self.tuser_width,
            "s_pix_tdata_width": 24, "m_fb_tdata_width": 24,
            "m_fb_addr_width": self.addr_width,
            "ngrid": self.ngrid, "kw": self.kw, "slot_width": self.sw,
            "segment_length_width": self.nw,
            "stat_count_width": self.count_width, "stat_cycles_width": self.cycle_width,
            "line_buffer_depth": self.lb_depth, "line_buffer_width": 24,
            "grid_store_depth": self.grid_store_depth, "grid_store_width": self.pixel_width,
            "eps_port": self.eps is None,
            **({"tid_width": self.tid_bits, "grid_tid": self.grid_tid} if self.tid_bits else {}),
        }

    def _derived_cells(self):
        from .cells.geometry import CellGeometry
        g = CellGeometry(self.width, self.height, self.step, self.step_y)
        return {
            "xw": self.xw, "yw": self.yw, "coord_width": self.coord_width,
            "m_ray_tdata_width": self.coord_bytes_width,
            "s_pix_tuser_width": self.tuser_width,
            "s_pix_tdata_width": 24, "m_fb_tdata_width": 24,
            "m_fb_addr_width": self.addr_width,
            "stat_count_width": self.count_width, "stat_cycles_width": self.cycle_width,
            "band_rows": g.rows, "band_buffer_depth": g.rows << self.xw,
            "band_buffer_width": self.pixel_width, "cell_queue_depth": g.queue_depth,
            "cell_levels": g.levels, "cell_widths": g.sizes_x, "cell_heights": g.sizes_y,
            "eps_port": self.eps is None,
        }

    def golden_kwargs(self, eps=None):
        """Keyword arguments of ``golden.Params`` for the algorithm this unit runs.

        ``mode`` is ``"refine2d"`` (with ``step_y``) when :attr:`step_y` is set, else
        ``"refine"``; ``stagger`` and ``id_bits`` as generated. ``eps`` is the unit's
        fixed tolerance, or the given port value when the unit has an ``eps`` port.
        """
        e = self.eps if self.eps is not None else eps
        if e is None:
            raise ValueError("this unit has an eps port: give the eps value (0..256)")
        kw = {"width": self.width, "height": self.height, "step": self.step, "eps": e,
              "fill": self.fill, "id_bits": self.id_bits}
        if self.step_y:
            kw.update(mode="refine2d", step_y=self.step_y)
        else:
            kw.update(mode="refine", stagger=self.stagger)
        return kw

    def as_dict(self):
        """Generation parameters (not derived) as a plain dict (``stagger``, ``id_bits``,
        ``step_y`` and ``tid_bits`` only when set, so a unit without the options describes itself exactly as before
        they existed)."""
        d = {
            "width": self.width, "height": self.height, "step": self.step,
            "eps": self.eps, "fill": self.fill, "base": self.base,
            "rows": self.rows, "pending": self.pending, "lanes": self.lanes,
            "fill_fifo": self.fill_fifo,
        }
        if self.stagger:
            d["stagger"] = self.stagger
        if self.id_bits:
            d["id_bits"] = self.id_bits
        if self.step_y:
            d["step_y"] = self.step_y
        if self.tid_bits:
            d["tid_bits"] = self.tid_bits
        return d
