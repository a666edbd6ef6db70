"""The fixed-step walk of every row at once, from a frame known in advance.

When the trace callback is a :class:`~golden.trace_source.FrameSource`
(:attr:`golden.trace_state.TraceState.oracle`), every colour is known before
the walk, so the outcome of every possible test is known too. For a row
walked with step ``s`` the loop of SPEC section 3 (``fixed``) moves from
``x`` to::

    next(x) = x + s   if x + s <= W-1 and s > 1 and test(x, x + s)
              x + 1   otherwise                     (next(W-1) = W-1)

:func:`table_walk` builds that table for all rows with one vectorised test
per distinct step, then follows the cursors of all rows in lockstep (one
gather per loop iteration for the whole frame). The ray set is the walk's
cursors, the ``x + s`` of every cursor with room (traced for its test, or as
the next cursor when ``s = 1``) and ``W - 1``; it is then traced in one
call, so the source is asked for exactly the pseudo-code's ray set. The
result equals :func:`golden.fixed.walk_rows` (tested against it and against
the scalar reference).
"""

from __future__ import annotations

import numpy as np

from .fixed import RowWalk
from .trace_state import TraceState

__all__ = ["row_tests", "jump_tables", "table_walk", "RowCounter"]


def _byte_view(colours: np.ndarray) -> np.ndarray:
    """Packed colours ``(..., W)`` seen as bytes ``(..., W, 4)`` (B, G, R, 0)."""
    c = np.ascontiguousarray(colours, dtype="<u4")
    return c.view(np.uint8).reshape(c.shape + (4,))


def row_tests(colours: np.ndarray, ids: np.ndarray | None, id_mask: int, step: int,
              eps: int) -> np.ndarray:
    """``test(x, x + s)`` for every ``x <= W-1-s`` of rows of known colours.

    Works on the bytes of the packed colours: per byte ``max - min`` is the
    channel difference, and all four bytes (the top one is zero in both)
    are below ``eps`` exactly when the four comparison bytes, read as one
    little-endian word, are ``0x01010101``.

    Parameters
    ----------
    colours : numpy.ndarray of uint32, shape (..., W)
        Colours of whole rows.
    ids : numpy.ndarray of uint16 or None
        ID words of the same rows (``None`` without the geometry-aware test).
    id_mask, step, eps : int
        ``2**id_bits - 1``, the step ``s >= 2`` and the tolerance.

    Returns
    -------
    numpy.ndarray of bool, shape (..., W - s)
    """
    W = colours.shape[-1]
    if eps <= 0:
        good = np.zeros(colours.shape[:-1] + (W - step,), dtype=bool)
    elif eps > 255:
        good = np.ones(colours.shape[:-1] + (W - step,), dtype=bool)
    else:
        b = _byte_view(colours)
        lo, hi = b[..., :-step, :], b[..., step:, :]
        d = np.maximum(lo, hi)
        d -= np.minimum(lo, hi)
        below = d < np.uint8(eps)
        good = below.view("<u4")[..., 0] == 0x01010101
    if ids is not None:
        good &= ((ids[..., :-step] ^ ids[..., step:]) & id_mask) == 0
    return good


def jump_tables(colours: np.ndarray, ids: np.ndarray | None, id_mask: int, step: int,
                eps: int) -> tuple[np.ndarray, np.ndarray]:
    """Jump tables of rows walked with ``step``, from their known colours.

    For a cursor ``x`` of a row: ``run[x]`` is the number of tests passing in
    a row at ``x, x+s, x+2s, ...`` (0 when the test at ``x`` fails or has no
    room: ``x > W-1-s``, or ``s < 2``), so the walk goes from ``x`` to ``x +
    run[x] * s`` filling ``run[x]`` segments; ``nxt_ok[x]`` is the first
    ``x' >= x`` whose test passes, ``W - 1`` when there is none, so a cursor
    whose test fails steps one pixel at a time to ``nxt_ok[x]``.

    Returns
    -------
    run, nxt_ok : numpy.ndarray of int64, shape (..., W)
    """
    W = colours.shape[-1]
    lead = colours.shape[:-1]
    ok = np.zeros(lead + (W,), dtype=bool)
    if 2 <= step <= W - 1:
        ok[..., : W - step] = row_tests(colours, ids, id_mask, step, eps)
    q = -(-W // step) + 1                   # classes x mod s, one False beyond the row
    pad = np.zeros(lead + (q * step,), dtype=bool)
    pad[..., :W] = ok
    pad = pad.reshape(lead + (q, step))
    pos = np.arange(q, dtype=np.int64)[:, None]
    first_fail = np.where(pad, q, pos)[..., ::-1, :]
    first_fail = np.minimum.accumulate(first_fail, axis=-2)[..., ::-1, :]
    run = (first_fail - pos).reshape(lead + (q * step,))[..., :W]
    cand = np.where(ok, np.arange(W, dtype=np.int64), W - 1)[..., ::-1]
    nxt_ok = np.minimum.accumulate(cand, axis=-1)[..., ::-1]
    return run, nxt_ok


def _tables(state: TraceState, rows: np.ndarray, steps: np.ndarray, eps: int):
    """Flat :func:`jump_tables` of ``rows`` (row-major), grouped by step."""
    W = state.width
    n = rows.size
    run = np.zeros((n, W), dtype=np.int64)
    nxt_ok = np.full((n, W), W - 1, dtype=np.int64)
    frame = state.oracle_colours().reshape(-1, W)
    idf = state.oracle_ids()
    idf = None if idf is None else idf.reshape(-1, W)
    for k in np.unique(steps).tolist():
        if k < 2 or k > W - 1:
            continue
        sel = np.flatnonzero(steps == k)
        r = rows[sel] if sel.size < n else rows
        ids = None if idf is None else idf[r]
        run_k, nxt_k = jump_tables(frame[r], ids, state.id_mask, k, eps)
        if sel.size < n:
            run[sel], nxt_ok[sel] = run_k, nxt_k
        else:
            run, nxt_ok = run_k, nxt_k
    return np.ascontiguousarray(run).ravel(), np.ascontiguousarray(nxt_ok).ravel()


def table_walk(state: TraceState, rows: np.ndarray, steps: np.ndarray, eps: int,
               tables: tuple[np.ndarray, np.ndarray] | None = None) -> RowWalk:
    """:func:`golden.fixed.walk_rows` on a state with an :attr:`~TraceState.oracle`.

    All rows advance in lockstep, one *phase* per iteration: a chain of
    passing tests taken at once through ``run``, then the run of failing
    cursors up to ``nxt_ok`` (:func:`jump_tables`). The number of iterations
    is the largest number of runs of failures in a row.

    Parameters
    ----------
    state : TraceState
        The ray cache; ``state.oracle`` must be set, the rows not walked yet.
    rows, steps : numpy.ndarray of int64
        Distinct rows and the step of each.
    eps : int
        Tolerance.
    tables : tuple of numpy.ndarray, optional
        ``(run, nxt_ok)`` of the rows with their steps, flat ``(len(rows) * W,)``,
        if already made.

    Returns
    -------
    RowWalk
    """
    W = state.width
    last = W - 1
    rows = np.asarray(rows, dtype=np.int64)
    steps = np.asarray(steps, dtype=np.int64)
    n = rows.size
    run, nxt_ok = tables if tables is not None else _tables(state, rows, steps, eps)
    base = np.arange(n, dtype=np.int64) * W
    who = np.arange(n, dtype=np.int64)
    x = np.zeros(n, dtype=np.int64)
    ch_w, ch_x, ch_j, run_w, run_a, run_b = [], [], [], [], [], []
    while who.size:
        j = run[base[who] + x]
        got = j > 0
        ch_w.append(who[got])
        ch_x.append(x[got])
        ch_j.append(j[got])
        x = x + j * steps[who]
        go = x < last
        who, x = who[go], x[go]
        p = nxt_ok[base[who] + x]
        run_w.append(who)
        run_a.append(x)
        run_b.append(p)
        go = p < last
        who, x = who[go], p[go]
    ch_w, ch_x, ch_j = np.concatenate(ch_w), np.concatenate(ch_x), np.concatenate(ch_j)
    run_w, run_a, run_b = np.concatenate(run_w), np.concatenate(run_a), np.concatenate(run_b)
    # OK segments: chain (x, j) holds the cursors x, x+s, ..., x+(j-1)s.
    seg_w = np.repeat(ch_w, ch_j)
    first = np.cumsum(ch_j) - ch_j
    seg_x = np.repeat(ch_x, ch_j) + (np.arange(seg_w.size, dtype=np.int64)
                                     - np.repeat(first, ch_j)) * steps[seg_w]
    # Cursors: the OK ones and every pixel of each run of failures [a, b).
    mark = np.zeros(n * W + 1, dtype=np.int32)
    mark[base[run_w] + run_a] += 1   # run starts are distinct failing cursors,
    mark[base[run_w] + run_b] -= 1   # run ends distinct passing cursors or W - 1
    cursor = np.cumsum(mark[:-1]).reshape(n, W) > 0
    cursor[seg_w, seg_x] = True
    cols = np.arange(W, dtype=np.int64)
    room = cursor & (cols[None, :] + steps[:, None] <= last)
    rw, rx = np.nonzero(room)
    traced = cursor.copy()
    traced[rw, rx + steps[rw]] = True
    traced[:, last] = True
    failed = np.count_nonzero(room & (steps[:, None] > 1), axis=1) - np.bincount(seg_w, minlength=n)
    ty, tx = np.nonzero(traced)
    state.request(rows[ty], tx)
    off = rows * W
    return RowWalk(off[seg_w], seg_x, seg_x + steps[seg_w],
                   np.bincount(seg_w, minlength=n).astype(np.int64), failed.astype(np.int64))


class RowCounter:
    """OK segments of a row walked with a step, from the oracle (nothing traced).

    The ``variable`` mode chains the steps of its rows with :meth:`count`,
    then walks all rows with :func:`table_walk`. The tests are made for
    blocks of :attr:`BLOCK` rows per step at once and kept (a row's step
    usually stays the same for many rows).

    Parameters
    ----------
    state : TraceState
        A state with an oracle.
    eps : int
        Tolerance.
    """

    #: Rows whose tests are made together.
    BLOCK = 16

    def __init__(self, state: TraceState, eps: int) -> None:
        self.state = state
        self.eps = eps
        W = state.width
        self.frame = state.oracle_colours().reshape(-1, W)
        ids = state.oracle_ids()
        self.ids = None if ids is None else ids.reshape(-1, W)
        self.blocks: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}

    def _tables(self, y: int, step: int) -> tuple[np.ndarray, np.ndarray]:
        key = (step, y // self.BLOCK)
        block = self.blocks.get(key)
        if block is None:
            lo = key[1] * self.BLOCK
            hi = lo + self.BLOCK
            ids = None if self.ids is None else self.ids[lo:hi]
            block = self.blocks[key] = jump_tables(self.frame[lo:hi], ids, self.state.id_mask,
                                                   step, self.eps)
        r = y % self.BLOCK
        return block[0][r], block[1][r]

    def count(self, y: int, step: int) -> int:
        """Number of OK segments of row ``y`` walked with ``step``."""
        last = self.state.width - 1
        if step < 2 or step > last:
            return 0
        run, nxt_ok = self._tables(y, step)
        lim = last - step
        x = eff = 0
        while x <= lim:
            j = int(run[x])
            if j:
                eff += j
                x += j * step
                continue
            x = int(nxt_ok[x])
            if x == last:
                break
        return eff
