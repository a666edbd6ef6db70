"""What a ``refine2d`` unit (``step_y > 0``) does band by band, seen on its ports.

:class:`BandMonitor` is fed every cycle of a busy unit by the protocol monitor of
:class:`tb.env.TB` (ray and frame-buffer transfers and stalls) and told of every
reset. From the rows the unit requests and writes, and the band grid of the frame
(``golden.refine.grid_positions(H, s_y)``), it records per frame which bands the unit
wrote out and whether a frame-buffer or ray stall fell into a band switch, and per
reset where in the frame it hit. Nothing is taken from the stimulus: a band counts as
written when the unit has transferred every pixel of the rows it writes for it.

A band ``k`` with rows ``top..bot`` writes rows ``top..bot - 1`` (all of them, for the
last band: the row it shares with the next band is written with the next one). The
switch from band ``k`` to ``k + 1`` spans the cycles between the first transfer of a
write in band ``k``'s last written row and the first transfer of a ray in a row below
``bot`` (either may come first).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from golden.refine import grid_positions

__all__ = ["BandMonitor", "FrameBands"]


@dataclass
class FrameBands:
    """One frame as the unit went through it.

    Attributes
    ----------
    written : list of int
        The bands whose rows the unit wrote out completely, in the order it finished them.
    switch_stalls : set of str
        ``"fb_stall"`` (a write offered and refused) and ``"ray_stall"`` (a ray offered
        and refused by the tracer) when one fell into a band switch.
    """

    written: list = field(default_factory=list)
    switch_stalls: set = field(default_factory=set)


class BandMonitor:
    """Bands and band switches of a ``refine2d`` unit from its port activity.

    Parameters
    ----------
    width, height, step, step_y : int
        The unit's frame, cell width and band height.
    base : int
        The frame-buffer base address.
    """

    def __init__(self, width: int, height: int, step: int, step_y: int, base: int):
        self.width, self.base, self.step, self.step_y = width, base, step, step_y
        grid = grid_positions(height, step_y).tolist()
        self.bands = list(zip(grid[:-1], grid[1:])) if len(grid) > 1 else [(0, 0)]
        last = len(self.bands) - 1
        #: the rows each band writes out
        self.rows_written = [range(top, bot + 1 if k == last else bot)
                             for k, (top, bot) in enumerate(self.bands)]
        self._band_of_row = {}
        for k, rows in enumerate(self.rows_written):
            for row in rows:
                self._band_of_row[row] = k
        self.finished: list[FrameBands] = []
        self._begin()

    def position(self, band: int) -> list[str]:
        """The coverage bins of a band's place in the frame: ``first``, ``middle``, and
        ``last_full`` or ``last_partial`` (shorter than ``s_y``: ``(H - 1) % s_y != 0``);
        a frame of one band is first and last."""
        out = ["first"] if band == 0 else []
        if band == len(self.bands) - 1:
            top, bot = self.bands[band]
            out.append("last_partial" if bot - top < self.step_y else "last_full")
        elif band:
            out.append("middle")
        return out

    def last_column(self) -> str:
        """``partial`` when the last cell column is narrower than ``s`` (``(W - 1) % s != 0``)."""
        grid = grid_positions(self.width, self.step).tolist()
        return "partial" if len(grid) > 1 and grid[-1] - grid[-2] < self.step else "full"

    def _begin(self) -> None:
        self.frame = FrameBands()
        self._row_writes = [0] * len(self._band_of_row)
        self._band_writes_left = [len(rows) * self.width for rows in self.rows_written]
        self._rays_seen = False
        self._ray_band = 0                # the band of the deepest row requested so far
        self._last_row_write = {}         # band -> cycle of the first write in its last row
        self._first_ray_below = {}        # band -> cycle of the first ray below its bottom row
        self._stalls = {"fb_stall": [], "ray_stall": []}

    def _band_of_ray_row(self, row: int) -> int:
        for k, (_, bot) in enumerate(self.bands):
            if row <= bot:
                return k
        return len(self.bands) - 1

    def cycle(self, cycle: int, rose: bool, ray_row: int | None, ray_stall: bool,
              fb_addr: int | None, fb_stall: bool) -> None:
        """One cycle of a busy unit.

        Parameters
        ----------
        cycle : int
        rose : bool
            ``busy`` rose in this cycle (a frame started).
        ray_row : int or None
            The row of the ray transferred in this cycle (None: no transfer).
        ray_stall, fb_stall : bool
            A ray / a write offered and not taken.
        fb_addr : int or None
            The address of the write transferred in this cycle (None: no transfer).
        """
        if rose:
            self._begin()
        if ray_stall:
            self._stalls["ray_stall"].append(cycle)
        if fb_stall:
            self._stalls["fb_stall"].append(cycle)
        if ray_row is not None:
            self._rays_seen = True
            band = self._band_of_ray_row(ray_row)
            self._ray_band = max(self._ray_band, band)
            for k in range(band):
                self._first_ray_below.setdefault(k, cycle)
        if fb_addr is not None:
            row = (fb_addr - self.base) // self.width
            band = self._band_of_row.get(row)
            if band is not None:
                if row == self.rows_written[band][-1]:
                    self._last_row_write.setdefault(band, cycle)
                self._band_writes_left[band] -= 1
                if self._band_writes_left[band] == 0:
                    self.frame.written.append(band)

    def done(self) -> None:
        """The frame's ``done``: find the stalls inside its band switches and keep the frame."""
        for k in range(len(self.bands) - 1):
            a, b = self._last_row_write.get(k), self._first_ray_below.get(k)
            if a is None or b is None:
                continue
            lo, hi = min(a, b), max(a, b)
            for name, cycles in self._stalls.items():
                if any(lo <= c <= hi for c in cycles):
                    self.frame.switch_stalls.add(name)
        self.finished.append(self.frame)
        self._begin()

    def reset(self, busy: bool) -> str | None:
        """A reset: where it hit the frame (``"before_rays"``: busy, no ray requested yet;
        ``"mid_band"``: the band of the deepest ray requested not yet written out;
        ``"between_bands"``; ``None`` when idle). The frame is dropped."""
        where = None
        if busy:
            if not self._rays_seen:
                where = "before_rays"
            elif self._band_writes_left[self._ray_band] > 0:
                where = "mid_band"
            else:
                where = "between_bands"
        self._begin()
        return where

    def pop_frame(self) -> FrameBands:
        """The oldest frame that reached ``done`` (the frames are checked in order)."""
        if not self.finished:
            raise AssertionError("no frame of the band monitor reached done")
        return self.finished.pop(0)
