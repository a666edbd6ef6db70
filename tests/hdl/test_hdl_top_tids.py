"""InterpUnit with ``tid_bits`` (request IDs ``m_ray_tid`` echoed on ``s_pix_tid``).

Whole frames in the Amaranth simulator against the golden model, with random
tracer latency, out-of-order returns and frame-buffer back-pressure; the harness
(:func:`sim.amaranth_frame.simulate_frame`) echoes every request's ID and checks
the IDs the unit hands out (every grid ray the grid ID ``2**T - 1``, every centre
ray an entry number ``0..pending-1`` not in flight). Then returns whose ID is not
that of their request in flight -- an ID never handed out, another entry's, the
grid ID on a centre, an entry's ID on a grid pixel, a centre returned twice --
must each be counted as an error and change no pixel.
"""

import numpy as np
import pytest

from hdl import InterpUnit
from hdl.params import UnitParams

from test_hdl_top import adversarial_frame, check_frame

CONFIGS = [
    # (W, H, s, eps, fill, unit kwargs)
    (24, 6, 5, 8, "linear", {"tid_bits": 7}),
    (17, 5, 3, None, "average", {"pending": 4, "tid_bits": 3}),
    (30, 3, 16, 64, "linear", {"rows": 2, "pending": 8, "tid_bits": 5, "stagger": 1}),
    (40, 4, 7, 30, "linear", {"lanes": 1, "pending": 3, "tid_bits": 16, "id_bits": 2}),
    (12, 3, 3, 8, "average", {"pending": 1, "tid_bits": 1}),     # one entry: IDs 0 and grid 1
]


@pytest.mark.parametrize("cfg", CONFIGS, ids=lambda c: f"{c[0]}x{c[1]}s{c[2]}t{c[5]['tid_bits']}")
def test_frames_bit_exact_with_echoed_ids(cfg):
    w, h, s, eps, fill, kw = cfg
    unit = InterpUnit(w, h, s, eps, fill, **kw)
    frame = adversarial_frame(w, h, seed=w)
    ids = (np.arange(w * h).reshape(h, w) // 3).astype(np.uint16) if kw.get("id_bits") else None
    run = check_frame(unit, frame, eps_value=None if eps is not None else 20, ids=ids,
                      latency=(0, 40), fb_rate=0.7, seed=w)
    assert (run.stats["stat_errors"], run.stats["error"]) == (0, 0)
    grid_tid = unit.params.grid_tid
    centres = [t for t in run.request_tids if t != grid_tid]
    assert centres and max(centres) < unit.params.pending      # entry numbers, checked live


def _unit(*args, **kw):
    """An InterpUnit built only to read its ports (never elaborated)."""
    unit = InterpUnit(*args, **kw)
    unit._MustUse__silence = True
    return unit


def test_ports_exist_only_with_the_option():
    plain = _unit(24, 6, 5, 8, "linear")
    assert not hasattr(plain, "m_ray_tid") and not hasattr(plain, "s_pix_tid")
    assert "tid_bits" not in plain.params.as_dict() and "tid_width" not in plain.params.derived()
    unit = _unit(24, 6, 5, 8, "linear", tid_bits=9)
    assert unit.m_ray_tid.shape().width == unit.s_pix_tid.shape().width == 9
    assert unit.params.derived()["grid_tid"] == 511 == unit.params.grid_tid
    assert unit.params.as_dict()["tid_bits"] == 9


@pytest.mark.parametrize("pending,tid_bits,need", [(64, 6, 7), (63, 5, 6), (8, 3, 4), (1, 0, 0)])
def test_too_few_id_bits_for_the_entries_is_a_generation_error(pending, tid_bits, need):
    if tid_bits == 0:       # off: any pending is fine
        assert UnitParams(24, 6, 2, 8, pending=pending).tid_bits == 0
        return
    with pytest.raises(ValueError, match=rf"tid_bits={tid_bits} is too small for "
                                         rf"pending={pending}.*2\*\*tid_bits > pending, i\.e\. "
                                         rf"tid_bits >= {need}"):
        UnitParams(24, 6, 5, 8, pending=pending, tid_bits=tid_bits)
    assert UnitParams(24, 6, 5, 8, pending=pending, tid_bits=need).grid_tid == (1 << need) - 1


@pytest.mark.parametrize("bad", [-1, 17, 1.5, True])
def test_bad_tid_bits_rejected_naming_the_range(bad):
    with pytest.raises((ValueError, TypeError), match=r"tid_bits must be an integer in 0\.\.16"):
        UnitParams(width=8, height=2, step=4, tid_bits=bad)


def test_tid_bits_is_for_the_row_unit_only():
    with pytest.raises(ValueError, match=r"tid_bits applies to the row unit only"):
        UnitParams(width=8, height=5, step=4, step_y=2, tid_bits=8)


# ------------------------------------------------------------- returns that must be errors

W, H, S = 24, 4, 5
LATENCY = 12


def _first_run():
    """A frame returned in order after a fixed latency: requests, their cycles and IDs."""
    unit = InterpUnit(W, H, S, 8, "linear", pending=8, tid_bits=4)
    frame = adversarial_frame(W, H, seed=2)
    run = check_frame(unit, frame, latency=LATENCY, reorder=False, seed=0)
    return unit, frame, run


def _errors_of(inject):
    unit, frame, _ = _first_run()
    run = check_frame(InterpUnit(W, H, S, 8, "linear", pending=8, tid_bits=4), frame,
                      latency=LATENCY, reorder=False, seed=0, inject=inject)
    return run.stats["stat_errors"], run.stats["error"]


def test_returns_with_an_id_not_that_of_their_request_are_errors():
    """While each request is in flight (transferred, not yet returned), a return with its
    coordinates but another ID arrives: an ID never handed out (between the entries and the
    grid ID), another centre's entry number, the grid ID on a centre, an entry number on a
    grid pixel. Each is counted and dropped; the real return later still counts."""
    unit, _, run = _first_run()
    p = unit.params
    grid_tid = p.grid_tid
    centres = [(c, yx, t) for yx, c, t in zip(run.requests, run.request_cycles, run.request_tids)
               if t != grid_tid]
    grids = [(c, yx, t) for yx, c, t in zip(run.requests, run.request_cycles, run.request_tids)
             if t == grid_tid]
    assert len(centres) >= 6
    inject = []
    for k, (c, (y, x), t) in enumerate(centres[:6]):
        wrong = [p.pending + 1, (t + 1) % p.pending, grid_tid][k % 3]
        inject.append((c + 2, y, x, 0x777777, wrong))
    for c, (y, x), _ in grids[:4]:
        inject.append((c + 2, y, x, 0x777777, 0))
    assert _errors_of(inject) == (len(inject), 1)


def test_a_centre_returned_twice_is_an_error():
    """Every centre ray's return comes a second time with its ID, right behind the first
    (the next cycle) or much later (after its entry may have been reused for another
    centre): each duplicate is counted and dropped, the frame stays exact."""
    unit, _, run = _first_run()
    grid_tid = unit.params.grid_tid
    back = LATENCY + 1
    dups = sorted((c + back + d, y, x, 0x777777, t)
                  for (y, x), c, t in zip(run.requests, run.request_cycles, run.request_tids)
                  if t != grid_tid for d in (1, 30))
    assert _errors_of(dups) == (len(dups), 1)


def test_an_id_that_is_in_flight_with_other_coordinates_writes_nothing():
    """A return with an in-flight entry's ID but a pixel never requested (not traced by the
    model): an error, its colour nowhere in the frame."""
    unit, frame, run = _first_run()
    traced = run.traced
    free = [(y, x) for y in range(H) for x in range(W) if not traced[y, x]]
    grid_tid = unit.params.grid_tid
    inject = []
    for (y, x), c, t in zip(run.requests, run.request_cycles, run.request_tids):
        if t != grid_tid and free:
            fy, fx = free.pop()
            inject.append((c + 2, fy, fx, 0x777777, t))
    assert inject
    assert _errors_of(inject) == (len(inject), 1)
