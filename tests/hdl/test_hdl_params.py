"""Default rows in flight of :class:`hdl.params.UnitParams` (the line-buffer budget)."""

import pytest

from hdl.params import LINE_BUFFER_BUDGET, UnitParams


@pytest.mark.parametrize("width", [64, 256, 512, 1024, 2048, 4096, 8192])
def test_default_rows_fill_the_line_buffer_budget(width):
    p = UnitParams(width, 768, 5)
    assert p.rows & (p.rows - 1) == 0 and 2 <= p.rows <= 16
    # within the budget unless the floor of 2 rows forces more
    assert p.lb_depth <= max(LINE_BUFFER_BUDGET, 2 << p.xw)
    # the largest power of two that fits (or the cap of 16)
    assert p.rows == 16 or p.rows == 2 or (2 * p.rows) << p.xw > LINE_BUFFER_BUDGET


def test_default_rows_at_1024_wide_keep_four_rows_in_flight():
    # one pixel per clock at W = 1024 needs 4 rows for tracer latency up to 256
    assert UnitParams(1024, 768, 5).rows == 4


@pytest.mark.parametrize("height", [1, 2, 3, 5, 9, 17])
def test_default_rows_never_exceed_the_row_numbers(height):
    # no more slots than 2**YW row numbers (at least 2)
    p = UnitParams(64, height, 5)
    assert p.rows == max(2, min(16, 1 << p.yw))


@pytest.mark.parametrize("tid_bits, pending", [(0, 64), (3, 7), (7, 127), (8, 160), (16, 160)])
def test_default_pending_is_littles_law_with_request_ids(tid_bits, pending):
    """With IDs the entries are in block RAM and the default is Little's law for latency 256
    (0.6 reserved entries per pixel x (256 + 12) cycles -> 160), within the IDs below the grid
    ID; without, today's 64."""
    from hdl.params import (TID_DESIGN_LATENCY, TID_ENTRIES_PER_PIXEL, TID_LOOP_CYCLES,
                            default_pending)
    assert UnitParams(1024, 768, 5, None, "linear", tid_bits=tid_bits).pending == pending
    little = TID_ENTRIES_PER_PIXEL * (TID_DESIGN_LATENCY + TID_LOOP_CYCLES)
    assert default_pending(5, 8) <= little < default_pending(5, 8) + 32
    assert default_pending(64, 16) == 160 and default_pending(64, 5) == 32   # never below s // 2


@pytest.mark.parametrize("tid_bits, fill_fifo, limit", [(0, 4, 0), (8, 8, 4)])
def test_default_fill_fifo_and_grid_job_limit(tid_bits, fill_fifo, limit):
    """The fill-job queue is 4 deep without IDs and 8 with them (one RAM16X1D either way),
    half of it for grid segments' jobs; a depth given is kept, and step_y refuses another."""
    p = UnitParams(1024, 768, 5, None, "linear", tid_bits=tid_bits)
    assert (p.fill_fifo, p.grid_job_limit) == (fill_fifo, limit)
    q = UnitParams(1024, 768, 5, None, "linear", tid_bits=tid_bits, fill_fifo=5)
    assert (q.fill_fifo, q.grid_job_limit) == (5, 3 if tid_bits else 0)
    assert UnitParams(64, 8, 5, 8, step_y=4).fill_fifo == 4
    with pytest.raises(ValueError, match="fill_fifo .*default 4"):
        UnitParams(64, 8, 5, 8, step_y=4, fill_fifo=16)
