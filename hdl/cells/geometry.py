"""Generation-time geometry of ``refine2d``: cell sizes, queue bound, reciprocals.

Pure Python; every figure here is derived from the parameters and checked where it
is used.
"""

import numpy as np

from ..widths import bits_for, grid_points

__all__ = ["CellGeometry"]


def _split_sizes(roots):
    """Every side length reachable from ``roots`` by the quadtree cut (``n > 1`` is
    cut into ``n // 2`` and ``n - n // 2``), the roots included."""
    seen, todo = set(), list(roots)
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        if n > 1:
            todo += [n // 2, n - n // 2]
    return sorted(seen)


def _roots(side, step):
    g = grid_points(side, step)
    if len(g) == 1:
        return [0]
    return sorted({b - a for a, b in zip(g, g[1:])})


def _live(nx, ny):
    return nx > 1 or ny > 1


def _cut(n):
    return [n // 2, n - n // 2] if n > 1 else [n]


class CellGeometry:
    """Sizes and bounds of the cells of one ``refine2d`` unit.

    Parameters
    ----------
    width, height, step, step_y : int
        ``W``, ``H``, ``s_x`` and ``s_y``.

    Attributes
    ----------
    sizes_x, sizes_y : list of int
        Every cell width / height that can occur.
    levels : int
        Depths a cell can be tested at (``0 .. levels - 1``).
    queue_depth : int
        Cells the breadth-first queue of one band can hold at once, worst case.
    rows : int
        Physical rows of the band buffer, ``s_y + 1`` (at most ``H``).
    """

    def __init__(self, width, height, step, step_y):
        self.width, self.height, self.step, self.step_y = width, height, step, step_y
        self.sizes_x = _split_sizes(_roots(width, step))
        self.sizes_y = _split_sizes(_roots(height, step_y))
        self.rows = min(step_y + 1, height)
        self.levels, self.queue_depth = self._worst_band()

    def _worst_band(self):
        """Levels and the most cells queued at once, for the band that holds the most
        (every cell failing)."""
        gx = grid_points(self.width, self.step)
        xs = [b - a for a, b in zip(gx, gx[1:])] or [0]
        levels, depth = 0, 1
        for ny in set(_roots(self.height, self.step_y)):
            level = [(nx, ny) for nx in xs if _live(nx, ny)]
            d = 0
            while level:
                nxt = [(cx, cy) for nx, ny_ in level for cx in _cut(nx) for cy in _cut(ny_)
                       if nx > 1 or ny_ > 1]
                nxt = [c for c in nxt if _live(*c)]
                # popping k cells of this level and pushing their children
                best, pushed = len(level), 0
                for k, (nx, ny_) in enumerate(level, 1):
                    pushed += sum(1 for cx in _cut(nx) for cy in _cut(ny_) if _live(cx, cy))
                    best = max(best, len(level) - k + pushed)
                depth = max(depth, best)
                level, d = nxt, d + 1
            levels = max(levels, d)
        return max(levels, 1), depth

    @property
    def max_n(self):
        """Longest cell side (``linear`` 1D fill length)."""
        return max(1, max(self.sizes_x), max(self.sizes_y))

    @property
    def depth_width(self):
        return bits_for(max(0, self.levels - 1))

    def area_reciprocals(self):
        """``(table, K)``: ``table[(nx, ny)] = R`` with ``(t * R) >> K == t // (nx * ny)``
        for every ``0 <= t <= 255 * nx * ny + nx * ny // 2`` of the cell sizes that have
        an inside (``nx, ny >= 2``); verified exhaustively."""
        areas = sorted({nx * ny for nx in self.sizes_x for ny in self.sizes_y
                        if nx > 1 and ny > 1})
        for k in range(8, 48):
            good = True
            for a in areas:
                r = -(-(1 << k) // a)
                t = np.arange(255 * a + a // 2 + 1, dtype=np.int64)
                if not np.array_equal((t * r) >> k, t // a):
                    good = False
                    break
            if good:
                return {a: -(-(1 << k) // a) for a in areas}, k
        raise ValueError("no reciprocal for the cell areas")  # pragma: no cover
