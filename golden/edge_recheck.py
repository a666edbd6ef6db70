"""``refine2d`` with ``edges = 1`` and ``recheck = 1`` together (``docs/METHODS.md`` section 7).

A plain cell is OK only if its corners pass and every traced pixel of its closed area
agrees with its fill (``recheck``, section 6); a cell whose corners fail may be an edge
cell (section 7), judged by what it traces itself, so the other cells' pixels do not
change that verdict. The run is the least fixpoint: the traced set only grows, a plain
cell that fails stays failed and an edge cell stays one, so it does not depend on the
order the cells are visited in.

It is reached by walks of the level walk (:func:`golden.refine2d._levels_numpy`, which
tests the corners, the recheck and the edge rule), each judging against the pixels
traced before it: first every grid cell, then only the grid cells whose closed area holds
a pixel the walk before traced and one of whose plain OK cells that pixel now contradicts,
until none does. The verdicts in a grid cell depend on the pixels of its closed area only,
and a grid cell whose OK cells all agree with what is traced would walk the same again, so
each grid cell's last walk is what a walk of the whole frame at the fixpoint gives: its OK
cells, edge fills and failed cells are kept per grid cell and replaced when it is walked
again.
"""

from __future__ import annotations

import numpy as np

from .edge_kernels import cells_agree
from .params import Params
from .refine import grid_positions
from .refine2d_checks import _cells_holding
from .trace_state import TraceState

__all__ = ["edge_recheck_cells"]

#: Larger than every walk's number: ``traced_at < _EVERY_WALK`` is every traced pixel.
_EVERY_WALK = np.iinfo(np.int64).max


class _GridCellResults:
    """Per depth, the OK cells, edge fills and failed cells of each grid cell's last walk.

    Every walk's results are kept with its number; :meth:`collect` keeps, for each grid
    cell, those of the last walk that walked it.
    """

    def __init__(self, params, gx, gy, levels, n_grid_cells):
        self.step, self.step_y = params.step, params.cell_height
        self.width, self.levels = params.width, levels
        self.cols, self.rows = max(gx.size - 1, 1), max(gy.size - 1, 1)
        self.last_walk = np.zeros(n_grid_cells, dtype=np.int64)
        self.plain = [[] for _ in range(levels)]      # (walk, owner, x0, x1, y0, y1)
        self.edges = [[] for _ in range(levels)]      # (walk, owner, flat, values, key)
        self.failed = [[] for _ in range(levels)]     # (walk, owner)

    def owner(self, x0, y0):
        """The grid cell (row-major index) holding each cell with top-left corner (x0, y0):
        the grid is ``0, s, 2s, ...`` and ``W - 1`` (:func:`golden.grid.grid_positions`)."""
        i = np.minimum(x0 // self.step, self.cols - 1)
        j = np.minimum(y0 // self.step_y, self.rows - 1)
        return j * self.cols + i

    def add(self, walk, walked, ok_cells, edge_fills, failed):
        """The results of walk number ``walk`` over the grid cells ``walked`` (indices)."""
        self.last_walk[walked] = walk
        for d, (x0, x1, y0, y1) in enumerate(ok_cells):
            self.plain[d].append((walk, self.owner(x0, y0), x0, x1, y0, y1))
        for d, (flat, values, key) in enumerate(edge_fills):
            owner = self.owner(key % self.width, key // self.width)
            self.edges[d].append((walk, owner, flat, values, key))
        for d, (x0, y0) in enumerate(failed):
            self.failed[d].append((walk, self.owner(x0, y0)))

    def _current(self, parts, width, dtypes):
        """The columns of ``parts`` (after walk and owner) of each grid cell's last walk."""
        kept = [tuple(a[self.last_walk[owner] == walk] for a in rest)
                for walk, owner, *rest in parts]
        return [np.concatenate([k[c] for k in kept]) if kept else np.zeros(0, dtypes[c])
                for c in range(width)]

    def plain_cells_of(self, grid_cells):
        """Owner, ``x0, x1, y0, y1`` of the plain OK cells (every depth) of each grid cell in
        the mask ``grid_cells``, from its last walk."""
        parts = [(w, o, o, *cell) for d in range(self.levels) for w, o, *cell in self.plain[d]]
        owner, *cell = self._current(parts, 5, [np.int64] * 5)
        keep = grid_cells[owner]
        return [owner[keep]] + [c[keep] for c in cell]

    def collect(self):
        """OK cells per depth, OK / failed histograms, edge fills per depth."""
        ok_cells = [tuple(self._current(self.plain[d], 4, [np.int64] * 4))
                    for d in range(self.levels)]
        edge_fills = [tuple(self._current(self.edges[d], 3, [np.int64, np.uint32, np.int64]))
                      for d in range(self.levels)]
        fail_owners = [self._current([(w, o, o) for w, o in self.failed[d]], 1, [np.int64])[0]
                       for d in range(self.levels)]
        ok_hist = [int(ok_cells[d][0].size + np.unique(edge_fills[d][2]).size)
                   for d in range(self.levels)]
        return ok_cells, ok_hist, [int(f.size) for f in fail_owners], edge_fills


def edge_recheck_cells(state: TraceState, params: Params, levels: int, walk_levels, grid_cells):
    """OK cells per depth, the OK / failed histograms and the edge fills per depth.

    ``walk_levels`` and ``grid_cells`` are :func:`golden.refine2d._levels_numpy` and
    :func:`golden.refine2d.grid_cells` (passed in: this module is below ``refine2d``).
    The first walk judges against the grid alone, whose pixels in a cell's closed area are
    its corners, so it needs no recheck; each later one against ``traced_at < walk``.
    """
    W, H = params.width, params.height
    gx, gy = grid_positions(W, params.step), grid_positions(H, params.cell_height)
    state.request(np.repeat(gy, gx.size), np.tile(gx, gy.size))
    cells = grid_cells(params)
    shape = (max(gy.size - 1, 1), max(gx.size - 1, 1))
    colours = state.colours.reshape(H, W)
    eps, linear = np.int64(params.eps), params.fill == "linear"
    traced_at = np.where(state.traced, 0, _EVERY_WALK).reshape(H, W)
    results = _GridCellResults(params, gx, gy, levels, cells[0].size)
    picked, walk = np.arange(cells[0].size), 1
    while True:
        agree = None if walk == 1 else (
            lambda x0, x1, y0, y1: cells_agree(colours, traced_at, walk, x0, x1, y0, y1, eps,
                                               linear))
        edge_fills, failed, state.log = [], [], []
        ok_cells, _, _ = walk_levels(state, params, levels, edge_fills,
                                     cells=tuple(c[picked] for c in cells), agree=agree,
                                     failed=failed)
        new, state.log = state.log, None
        results.add(walk, picked, ok_cells, edge_fills, failed)
        if not new:
            return results.collect()
        new = np.concatenate(new)
        traced_at.ravel()[new] = walk
        # A grid cell holding a new pixel is walked again only if one of its plain OK cells
        # now disagrees with a traced pixel: otherwise a walk would give the same cells and
        # trace nothing (its failed cells stay failed, its edge cells stay edge cells).
        dirty = _cells_holding(new % W, new // W, gx, gy, shape).ravel()
        owner, x0, x1, y0, y1 = results.plain_cells_of(dirty)
        wrong = ~cells_agree(colours, traced_at, _EVERY_WALK, x0, x1, y0, y1, eps, linear)
        if not wrong.any():
            return results.collect()
        picked = np.unique(owner[wrong])
        walk += 1
