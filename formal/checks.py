"""The formal checks of the interpolation unit: configurations, jobs and their depths.

A :class:`Check` is one wrapper configuration (:class:`formal.UnitProperties`)
with its ``sby`` tasks. Every property check comes with a ``cover`` task at the
same depth over the covers of the same groups: the covers of each property's
own preconditions must all be reached within the depth of the proof, so that
no property holds only because its precondition never happened.
"""

from dataclasses import dataclass, field

__all__ = ["Check", "SMALL", "TINY", "TINY_IDS", "COLOUR", "COLOUR_FRAME", "COLOUR_IDS",
           "COLOUR_IDS_FRAME", "COLOUR_IDS_WORDS", "TINY_TIDS", "COLOUR_TIDS",
           "COLOUR_TIDS_FRAME", "STAGGER", "STAGGER_FRAME", "CELLS",
           "CELLS_COLOUR", "CELLS_FRAME", "COLUMN", "COLUMN_FRAME", "COLUMN_AVERAGE",
           "CELLS_OUTPUT_SKIP", "CHECKS",
           "LONG_CHECKS", "BMC", "checks_named"]

BMC = "smtbmc yices"


@dataclass(frozen=True)
class Check:
    """One formal job: a wrapper configuration and its ``sby`` tasks.

    Attributes
    ----------
    name : str
        Job name (directory under the output folder).
    unit : dict
        Keyword arguments of :class:`hdl.InterpUnit`.
    strays : bool
        Never-requested returns allowed (see :class:`formal.UnitProperties`).
    data_mask, groups, exclude_known_defects, mutate, colours, ids, resets, start_at_once,
    ray_ready, prompt_returns
        Passed to :class:`formal.UnitProperties`.
    tasks : tuple of (str, str, int, str)
        ``(task, mode, depth, engine)`` with mode ``bmc``, ``prove`` or ``cover``.
    flatten : bool
        Flatten and optimise the design after ``prep`` (``flatten; opt -full``): about a
        quarter less solver time on the ``refine2d`` unit.
    skip : tuple of (str, int)
        ``(task, n)``: the task checks nothing in its first ``n`` steps (``sby``'s
        ``skip``; the steps are still unrolled and assumed). A cover task that starts
        its search just before the earliest cover need not prove every earlier step
        unreachable; it reports the first step at or after ``n`` at which each cover is
        reached.
    """

    name: str
    unit: dict
    strays: bool = False
    data_mask: int = 0xFFFFFF
    groups: tuple = ("reset",)
    exclude_known_defects: bool = False
    mutate: object = None
    colours: object = None
    ids: object = None
    resets: bool = True
    start_at_once: bool = False
    ray_ready: bool = False
    prompt_returns: bool = False
    tasks: tuple = field(default_factory=tuple)
    flatten: bool = False
    skip: tuple = ()

    def wrapper_kwargs(self):
        """Keyword arguments of :class:`formal.UnitProperties` for this check."""
        return dict(strays=self.strays, data_mask=self.data_mask, groups=self.groups,
                    exclude_known_defects=self.exclude_known_defects, mutate=self.mutate,
                    colours=self.colours, ids=self.ids, resets=self.resets,
                    start_at_once=self.start_at_once, ray_ready=self.ray_ready,
                    prompt_returns=self.prompt_returns, **self.unit)


#: The small configuration of issue 7: W=8, H=2, s=3, the tolerance a free input (so
#: every eps 0..511 is covered), two rows in flight, a 2-entry PE array.
SMALL = dict(width=8, height=2, step=3, eps=None, fill="average", rows=2, pending=2,
             lanes=2, fill_fifo=2)

#: The tiny configuration whose frame is done early: W=4, H=1, s=2 (grid 0, 2, 3), eps a
#: free input. The proofs run past ``done`` into the next frame.
TINY = dict(width=4, height=1, step=2, eps=None, fill="average", rows=2, pending=2,
            lanes=2, fill_fifo=2)

#: The colour configuration: W=5, H=1, s=4 (grid 0, 4), linear fill, eps fixed at 16.
COLOUR = dict(width=5, height=1, step=4, eps=16, fill="linear", rows=2, pending=2,
              lanes=2, fill_fifo=2)

#: The traced frame the tracer answers from in the colour check. With eps = 16 the
#: segment (0, 4) passes (the channels differ by 15, 1 and 10), so pixels 1..3 are filled
#: linearly over n = 4 with weights 3/4, 1/2 and 1/4 and the rounding of a half (red of
#: pixel 2: (0x10 + 0x1F) / 2 = 23.5 -> 24). Pixels 1..3 are never traced; their values
#: here are never returned.
COLOUR_FRAME = (0x10F000, 0x000000, 0x000000, 0x000000, 0x1FEF0A)

#: The geometry-aware test (``id_bits = 2``) in a configuration smaller than the tiny
#: one (W=3, H=1, s=2: grid 0, 2, one segment; eps a free input): the two ID bits of
#: ``s_pix_tuser`` are free, so the properties hold whatever IDs come back. ``done`` is
#: reached at step 24 and the next ``start`` at 25 (a third of the tiny check's cost).
TINY_IDS = dict(width=3, height=1, step=2, eps=None, fill="average", rows=2, pending=2,
                lanes=2, fill_fifo=2, id_bits=2)

#: The ID-decided colour configuration: W=3, H=1, s=2 (grid 0, 2), linear fill, eps
#: fixed at 16, ``id_bits = 2``. The colours of the segment (0, 2) pass (they differ by
#: 15, 1 and 10) but the low ID bits of its ends differ (1 and 3; the bits above bit 2
#: differ too, and count for nothing): the centre, pixel 1, is traced and written with
#: its own colour, where the paper's test would fill it (the ``ids`` mutant).
COLOUR_IDS = dict(width=3, height=1, step=2, eps=16, fill="linear", rows=2, pending=2,
                  lanes=2, fill_fifo=2, id_bits=2)
COLOUR_IDS_FRAME = (0x10F000, 0x405060, 0x1FEF0A)
COLOUR_IDS_WORDS = (0xF001, 0x0002, 0x0A03)


#: Request IDs (``tid_bits = 2``: the two entries' IDs 0, 1 and the grid ID 3) on the tiny
#: configuration: a return addresses its entry by the ID it echoes (:data:`TINY`'s
#: frame, eps a free input, so centres are requested and returned in any order).
TINY_TIDS = dict(TINY, tid_bits=2)

#: The ID colour configuration: W=5, H=1, s=4, linear fill, eps fixed at 16, ``tid_bits
#: = 2``. Its frame refines twice: (0, 4) fails (red differs by 32), the centre 2 is
#: traced; (0, 2) passes (15, pixel 1 filled), (2, 4) fails (17): the centre 3 is
#: traced, so both entries' IDs go out and come back. Pixel 1 is never traced.
COLOUR_TIDS = dict(COLOUR, tid_bits=2)
COLOUR_TIDS_FRAME = (0x100000, 0x000000, 0x1F0000, 0x280000, 0x300000)

#: The staggered configuration: W=4, H=2, s=3 with ``stagger = 1``: row 0's grid is 0, 3,
#: row 1's (offset 2) is 0, 2, 3; linear fill, eps fixed at 16.
STAGGER = dict(width=4, height=2, step=3, eps=16, fill="linear", rows=2, pending=2,
               lanes=2, fill_fifo=2, stagger=1)

#: Its traced frame: row 0's segment (0, 3) passes (channels differ by 12, 3 and 15:
#: pixels 1, 2 filled over n = 3); row 1's (0, 2) passes (pixel 1 filled over n = 2) and
#: (2, 3) has no interior. Row 0's pixel 2 and row 1's pixel 1 are never traced.
STAGGER_FRAME = (0x204010, 0x000000, 0x000000, 0x2C431F,
                 0x0A0A0A, 0x000000, 0x121409, 0x7F7F7F)


#: The tiny ``refine2d`` configuration (``step_y = 2``): W=3, H=3, s_x = s_y = 2 (grid
#: x 0, 2 and y 0, 2: one band, one 3x3 cell), eps a free input, average fill. The unit
#: clears its flag memory for R * 2**XW = 3 * 4 = 12 cycles at every start.
CELLS = dict(width=3, height=3, step=2, step_y=2, eps=None, fill="average")

#: The ``refine2d`` colour configuration: CELLS with eps fixed at 16 and the linear
#: (bilinear) fill.
CELLS_COLOUR = dict(width=3, height=3, step=2, step_y=2, eps=16, fill="linear")

#: Its traced frame: the corners 0x10F000, 0x1FEF0A, 0x14E80C, 0x1AF20F differ by at
#: most 15, 10 and 15 per channel, so the one cell passes with eps = 16: only the four
#: corners are traced, the edges (1, 0), (0, 1), (2, 1), (1, 2) are filled 1D over n = 2
#: and the centre (1, 1) bilinearly. The five other entries are never returned (0); the
#: row algorithm would trace (0, 1) and (2, 1) and so write 0 there (the ``row_model``
#: mutant).
CELLS_FRAME = (0x10F000, 0x000000, 0x1FEF0A,
               0x000000, 0x000000, 0x000000,
               0x14E80C, 0x000000, 0x1AF20F)

#: The smallest ``refine2d`` configuration with a cell: W=1, H=3, s=1, s_y=2 (one band,
#: one cell x 0..0, y 0..2 with the corners (0, 0) and (0, 2)), eps fixed at 16, linear
#: fill; the flag memory is cleared for 3 * 2 = 6 cycles at every start.
COLUMN = dict(width=1, height=3, step=1, step_y=2, eps=16, fill="linear")

#: Its traced frame: the corners differ by 15, 1 and 10, so the cell passes and (0, 1),
#: on its left edge, is filled 1D over n = 2 (0x18F005, a rounding tie in red and blue);
#: its entry here is never returned.
COLUMN_FRAME = (0x10F000, 0x000000, 0x1FEF0A)


#: The ``refine2d`` output configuration of ``make formal``: COLUMN with the average fill
#: (the bilinear fill's multipliers, which a one-pixel-wide cell never uses, cost the solver
#: about half its time), answered from ``COLUMN_FRAME``: the cell passes and (0, 1) is
#: filled with the floor of the mean of its corners.
COLUMN_AVERAGE = dict(COLUMN, fill="average")

#: The first step the cover task of ``cells_output`` searches (and the mutant test's BMC
#: checks). COLUMN_AVERAGE writes first at step 50 at the earliest, last at 52, is done at
#: 54 (5 steps later than before the 90 MHz pipeline of the 2D unit: the fill engine a
#: stage longer, the band buffer's read two stages deep, so a corner is tested a cycle
#: later, each row pass's decision a cycle later and the output two cycles later; 45, 47
#: and 49 before, 5 steps later again than before the 2D unit's block-RAM reads were
#: registered); stalls on ``m_fb`` delay the writes to any later step, so at step 54
#: every cover is reached (searched from step 49: 50, 52, 52, 54, 54, 54).
CELLS_OUTPUT_SKIP = 54


def _pair(name, unit, groups, depth, *, mode="bmc", engine=BMC, strays=False, cover_skip=0,
          **kw):
    """A property task and the cover task of the same groups at the same depth (the cover
    task skipping its first ``cover_skip`` steps)."""
    return Check(name, unit, strays=strays, groups=groups,
                 tasks=((mode, mode, depth, engine), ("cover", "cover", depth, BMC)),
                 skip=(("cover", cover_skip),) if cover_skip else (), **kw)


#: Default checks run by ``make formal`` (about 7 minutes on 2 idle cores): the tiny
#: configuration to a depth past ``done`` (reached at step 26) and the next ``start``
#: (step 27); the stray-return count to depth 16 (each step beyond costs about twice the
#: one before); the colours of a linear fill past ``done`` (step 28); the stray-return
#: count of the staggered grid (``stagger = 1``: the router classifies by each row's own
#: grid) to depth 16; the properties of the tiny check with ``id_bits = 2`` and the ID
#: bits free (:data:`TINY_IDS`, ``done`` at step 24, the next ``start`` at 25); the stray
#: count of the ``refine2d`` unit (:data:`CELLS_COLOUR`, strays on the pixels golden
#: never traces and outside the frame) to depth 24, past its flag clear and its first
#: requests (a stray counted while a ray is outstanding at step 20); the output of the
#: ``refine2d`` unit (:data:`COLUMN_AVERAGE`: frame-buffer order, golden colours and ray
#: set, idle) to depth 55, its ``done`` at step 54, in the environment of one frame (no
#: reset after cycle 0, ``start`` at step 1, a tracer that takes each ray at once and
#: returns it in the next cycle; ``m_fb_tready`` free): 62 s of CPU; the stray count of the
#: request-ID unit (:data:`TINY_TIDS`: strays also a requested pixel with another ID, in
#: flight or returned, or returned twice with its own) to depth 20, past the first centre's
#: return by its entry's ID (step 19).
CHECKS = (
    _pair("tiny", TINY, ("reset", "stable", "idle", "fb_order", "done", "rays"), 28),
    _pair("stray_errors", TINY, ("errors",), 16, strays=True),
    _pair("colour", COLOUR, ("colour", "fb_order", "done"), 30, colours=COLOUR_FRAME),
    _pair("stagger_stray_errors", STAGGER, ("errors",), 16, strays=True),
    _pair("tiny_ids", TINY_IDS, ("reset", "stable", "idle", "fb_order", "done", "rays"), 26),
    _pair("cells_stray_errors", CELLS_COLOUR, ("errors",), 24, strays=True,
          exclude_known_defects=True, colours=CELLS_FRAME),
    _pair("cells_output", COLUMN_AVERAGE, ("fb_order", "colour", "idle"), 55,
          colours=COLUMN_FRAME,
          resets=False, start_at_once=True, ray_ready=True, prompt_returns=True,
          flatten=True, cover_skip=CELLS_OUTPUT_SKIP),
    _pair("tid_stray_errors", TINY_TIDS, ("errors",), 20, strays=True),
)

#: Longer checks behind ``python -m formal --long``: the frame-buffer order with stray
#: returns past ``done`` of the tiny configuration, the small configuration (W=8,
#: H=2, s=3, two rows in flight) to a depth past its first frame; the colours of the
#: staggered configuration past its ``done`` (step 30) and the next ``start`` (31), and
#: the ID-decided colours of :data:`COLOUR_IDS` (its ``ids`` mutant runs in the unit tests);
#: the ``refine2d`` unit: every group with the colours of :data:`COLUMN` past its ``done``,
#: and the 3x3 cell (:data:`CELLS` with every non-stray group, :data:`CELLS_COLOUR` with
#: the bilinear colours) to depth 88, past ``done`` and the next ``start`` (``done`` at
#: cycle 85 after ``start`` with the ideal tracer of
#: ``tests/formal/test_refine2d_stray_defects.py``, so at step 86 at the earliest; 79
#: before the 90 MHz pipeline, 68 when the depth 70 was chosen; not rerun at 88);
#: :data:`COLUMN` to depth 56 (``done`` at step 54 at the earliest, as
#: :data:`COLUMN_AVERAGE`'s; 49 before the 90 MHz pipeline, 41 when the depth 43 was
#: chosen; not rerun at 56).
LONG_CHECKS = (
    _pair("tiny_strays", TINY, ("fb_order", "done"), 28, strays=True),
    _pair("small", SMALL, ("reset", "stable", "idle", "fb_order", "done", "rays"), 44),
    _pair("small_stray_errors", SMALL, ("errors",), 16, strays=True),
    _pair("stagger", STAGGER, ("colour", "fb_order", "done"), 32, colours=STAGGER_FRAME),
    _pair("colour_ids", COLOUR_IDS, ("colour", "fb_order", "done"), 28,
          colours=COLOUR_IDS_FRAME, ids=COLOUR_IDS_WORDS),
    _pair("column", COLUMN, ("colour", "reset", "stable", "idle", "fb_order", "done", "rays"),
          56, colours=COLUMN_FRAME),
    _pair("cells", CELLS, ("reset", "stable", "idle", "fb_order", "done", "rays"), 88),
    _pair("cells_colour", CELLS_COLOUR, ("colour", "fb_order", "done"), 88, colours=CELLS_FRAME),
)


def checks_named(names, long=False):
    """The checks of ``names`` (all of :data:`CHECKS`, plus :data:`LONG_CHECKS` with ``long``).

    Raises
    ------
    ValueError
        A name is not a known check; the message lists the known ones.
    """
    pool = CHECKS + LONG_CHECKS
    known = {c.name: c for c in pool}
    if names is None:
        return list(CHECKS + (LONG_CHECKS if long else ()))
    bad = [n for n in names if n not in known]
    if bad:
        raise ValueError(f"unknown check {bad[0]!r}; known checks: {', '.join(known)}")
    return [known[n] for n in names]
