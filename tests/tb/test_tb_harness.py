"""Tests of the pure-Python parts of the co-simulation harness (no simulator)."""

import random

import numpy as np
import pytest

import golden
from hdl.params import UnitParams
from tb import coverage
from tb.frames import random_rows_frame
from tb.band_monitor import BandMonitor
from tb.scoreboard import (FbBeat, cell_outcomes, check_frame_buffer, check_rays, check_returns,
                           check_stats, golden_result, grid_of_row, segment_outcomes)
from tb.tracer_model import TracerTiming, decode_coord, encode_coord, pause_pattern, rate_pattern


def _beats(frame, base=0):
    h, w = frame.shape
    return [FbBeat(int(frame[y, x]), base + y * w + x, int(x == 0 and y == 0), int(x == w - 1))
            for y in range(h) for x in range(w)]


def test_frame_buffer_check_accepts_the_right_writes_and_names_each_fault():
    frame = random_rows_frame(5, 3, seed=4)
    good = _beats(frame, base=100)
    assert check_frame_buffer(good, frame, base=100) == []
    # wrong colour
    bad = list(good)
    bad[7] = FbBeat(bad[7].data ^ 1, bad[7].addr, bad[7].sof, bad[7].eol)
    assert any("write 7" in e for e in check_frame_buffer(bad, frame, 100))
    # two pixels swapped (raster order broken)
    bad = list(good)
    bad[3], bad[4] = bad[4], bad[3]
    assert len(check_frame_buffer(bad, frame, 100)) == 2
    # end of line missing, start of frame repeated
    bad = list(good)
    bad[4] = FbBeat(bad[4].data, bad[4].addr, 0, 0)
    bad[5] = FbBeat(bad[5].data, bad[5].addr, 1, 0)
    assert len(check_frame_buffer(bad, frame, 100)) == 2
    # a pixel missing, a pixel written twice
    assert any("14 frame-buffer writes" in e for e in check_frame_buffer(good[:-1], frame, 100))
    assert any("16 frame-buffer writes" in e for e in check_frame_buffer(good + good[-1:], frame, 100))
    # wrong base
    assert check_frame_buffer(good, frame, base=0)


def test_ray_check_wants_the_model_set_once_each():
    traced = np.zeros((2, 4), dtype=bool)
    traced[0, [0, 3]] = traced[1, [0, 1, 3]] = True
    want = [(0, 0), (3, 0), (0, 1), (1, 1), (3, 1)]
    assert check_rays(want, traced) == []
    assert check_rays(list(reversed(want)), traced) == []  # order is free
    assert any("more than once" in e for e in check_rays(want + [(3, 1)], traced))
    assert any("not requested" in e for e in check_rays(want[:-1], traced))
    assert any("does not trace" in e for e in check_rays(want + [(2, 0)], traced))


def test_returns_check():
    req = [(0, 0), (1, 0)]
    assert check_returns([(1, 0, 5), (0, 0, 7)], req) == []
    assert check_returns([(1, 0, 5)], req)
    assert check_returns([(1, 0, 5), (0, 0, 7), (0, 0, 7)], req)


def test_stats_check_against_model_accounting():
    frame = random_rows_frame(9, 4, seed=2)
    result = golden.interpolate(frame, golden.Params(width=9, height=4, step=4, eps=32))
    acc = result.accounting
    stats = {"stat_rays": acc.rays, "stat_ok_segments": acc.ok_segments,
             "stat_failed_tests": acc.failed_tests, "stat_cycles": 50, "stat_errors": 0,
             "stat_unknown": 3}
    errors, unchecked = check_stats(stats, acc, measured_cycles=51)
    assert errors == [] and unchecked == ["stat_unknown"]
    errors, _ = check_stats({**stats, "stat_rays": acc.rays + 1}, acc, measured_cycles=50)
    assert len(errors) == 1 and "stat_rays" in errors[0]
    errors, _ = check_stats(stats, acc, measured_cycles=80)
    assert len(errors) == 1 and "stat_cycles" in errors[0]
    errors, _ = check_stats({**stats, "stat_errors": 2}, acc, measured_cycles=50)
    assert len(errors) == 1 and "stat_errors" in errors[0]


def test_grid_of_row_matches_spec():
    assert grid_of_row(9, 4) == [0, 4, 8]
    assert grid_of_row(10, 4) == [0, 4, 8, 9]
    assert grid_of_row(5, 8) == [0, 4]
    assert grid_of_row(1, 3) == [0]
    assert grid_of_row(4, 1) == [0, 1, 2, 3]


def test_segment_outcomes_classify_model_traced_rows():
    # Row of 17 pixels, step 16: one segment 0..16.
    flat = np.full((1, 17), 0x404040, dtype=np.uint32)
    edge = flat.copy()
    edge[0, 15:] = 0xFFFFFF  # an edge near the right end: refined down to it
    noise = np.asarray([[(i * 0x9E3779B1) & 0xFFFFFF for i in range(17)]], dtype=np.uint32)
    p = golden.Params(width=17, height=1, step=16, eps=8)
    outcome = lambda f: segment_outcomes(golden.interpolate(f, p).traced[0], 16)
    assert outcome(flat) == [(0, 16, "ok_first", 0)]
    kind, depth = outcome(edge)[0][2:]
    assert kind == "refined" and depth >= 3
    assert outcome(noise)[0][2] == "traced_fully"
    assert segment_outcomes(np.ones(4, dtype=bool), 1) == [(0, 1, "no_interior", 0), (1, 2, "no_interior", 0),
                                                          (2, 3, "no_interior", 0)]


def test_cell_outcomes_follow_the_golden_walk_of_each_cell():
    unit = UnitParams(9, 9, 8, 16, "linear", step_y=8)
    flat = np.full((9, 9), 0x404040, dtype=np.uint32)
    edge = flat.copy()
    edge[7:, 7:] = 0xFFFFFF            # a corner that differs: refined down to it
    noise = np.asarray([(i * 0x9E3779B1) & 0xFFFFFF for i in range(81)],
                       dtype=np.uint32).reshape(9, 9)

    def outcome(frame):
        return cell_outcomes(frame, unit, 16, golden_result(frame, unit, 16).traced)

    assert outcome(flat) == [(0, 8, 0, 8, "ok_first", 0)]
    assert outcome(edge) == [(0, 8, 0, 8, "refined", 3)]
    assert outcome(noise) == [(0, 8, 0, 8, "traced_fully", 3)]
    # W = 11, s = 3: the last cell column 9..10; H = 8, s_y = 2: the last band 6..7
    small = UnitParams(11, 8, 3, 16, "linear", step_y=2)
    flat_small = np.full((8, 11), 0x404040, dtype=np.uint32)
    cells = cell_outcomes(flat_small, small, 16, golden_result(flat_small, small, 16).traced)
    assert len(cells) == 4 * 4 and cells[-1] == (9, 10, 6, 7, "no_interior", 0)
    assert {c[4] for c in cells[:-1]} == {"ok_first"}
    wrong = golden_result(edge, unit, 16).traced.copy()
    wrong[4, 4] = not wrong[4, 4]      # the unit would have traced the centre differently
    with pytest.raises(AssertionError, match="x 0..8, y 0..8"):
        cell_outcomes(edge, unit, 16, wrong)


def _band_run(monitor, stall_at=()):
    """A frame of a 3x7 unit with s_y = 3 (bands 0..3, 3..6) as the current unit runs it:
    band 0's rays, its rows 0..2 written, band 1's rays, its rows 3..6 written."""
    cycle = 0
    events = [("ray", 0), ("ray", 3)] + [("fb", a) for a in range(9)] + [("ray", 6)] \
        + [("fb", a) for a in range(9, 21)]
    for n, (kind, value) in enumerate(events):
        stall = n in stall_at
        monitor.cycle(cycle, n == 0, value if kind == "ray" else None, stall and kind == "ray",
                      100 + value if kind == "fb" else None, stall and kind == "fb")
        cycle += 1


def test_band_monitor_follows_the_rows_written_and_the_band_switch():
    m = BandMonitor(3, 7, 2, 3, 100)
    assert m.bands == [(0, 3), (3, 6)]
    assert [list(r) for r in m.rows_written] == [[0, 1, 2], [3, 4, 5, 6]]
    assert m.position(0) == ["first"] and m.position(1) == ["last_full"]
    assert m.last_column() == "full" and BandMonitor(4, 7, 2, 3, 0).last_column() == "partial"
    assert BandMonitor(3, 11, 2, 4, 0).position(2) == ["last_partial"]
    assert BandMonitor(3, 11, 2, 4, 0).position(1) == ["middle"]
    assert BandMonitor(3, 3, 2, 4, 0).position(0) == ["first", "last_partial"]
    _band_run(m)
    m.done()
    seen = m.pop_frame()
    assert seen.written == [0, 1] and seen.switch_stalls == set()
    # stalls inside the switch (the last row of band 0: events 8..10, the ray of row 6: 11)
    _band_run(m, stall_at=(9, 11))
    m.done()
    assert m.pop_frame().switch_stalls == {"fb_stall", "ray_stall"}
    # a stall before the switch (the first write) counts for nothing
    _band_run(m, stall_at=(2,))
    m.done()
    assert m.pop_frame().switch_stalls == set()
    with pytest.raises(AssertionError, match="done"):
        m.pop_frame()


def test_band_monitor_places_a_reset():
    m = BandMonitor(3, 7, 2, 3, 100)
    assert m.reset(busy=False) is None
    m.cycle(0, True, None, False, None, False)
    assert m.reset(busy=True) == "before_rays"
    m.cycle(0, True, 0, False, None, False)
    assert m.reset(busy=True) == "mid_band"
    events = [(0, None), (3, None)] + [(None, a) for a in range(9)]
    for n, (row, addr) in enumerate(events):
        m.cycle(n, n == 0, row, False, None if addr is None else 100 + addr, False)
    assert m.reset(busy=True) == "between_bands"
    m.cycle(0, True, 0, False, None, False)
    m.cycle(1, False, 6, False, None, False)
    assert m.reset(busy=True) == "mid_band"


def test_coverage_bins_merge_and_missing(tmp_path):
    assert coverage.outcome_bin("refined", 1) == "refined_1"
    assert coverage.outcome_bin("refined", 7) == "refined_3plus"
    assert coverage.handshake_bin(1, 0) == "stall" and coverage.handshake_bin(0, 1) == "idle_ready"
    a = tmp_path / "a.json"
    b = tmp_path / "b.json"
    a.write_text('{"interpix.segment.outcome": {"ok_first": 2, "refined_1": 0, "refined_2": 0}}')
    b.write_text('{"interpix.segment.outcome": {"ok_first": 1, "refined_1": 4, "refined_2": 0}}')
    merged = coverage.merge([a, b])
    assert merged == {"interpix.segment.outcome": {"ok_first": 3, "refined_1": 4, "refined_2": 0}}
    missing = coverage.missing_bins(merged)
    assert "interpix.segment.outcome:traced_fully" in missing
    assert "interpix.segment.outcome:ok_first" not in missing
    assert "interpix.backpressure.fb:stall" in missing
    report = coverage.report(merged).splitlines()
    assert any("MISS" in line and "refined_2" in line for line in report)
    assert not any("MISS" in line and "refined_1" in line for line in report)


def test_coverage_export_counts_samples(tmp_path):
    coverage.sample_segment("ok_first", 0)
    coverage.sample_handshake("fb", "stall", 3)
    coverage.sample_last_segment(10, 4)  # (10-1) % 4 != 0: short
    hits = coverage.export(tmp_path / "c.json")
    assert hits["interpix.segment.outcome"]["ok_first"] >= 1
    assert hits["interpix.backpressure.fb"]["stall"] >= 3
    assert hits["interpix.row.last_segment"]["short"] >= 1
    with pytest.raises(ValueError, match="stream"):
        coverage.sample_handshake("nope", "stall")
    coverage.sample_cells("band", "middle")
    coverage.sample_cells("outcome", "traced_fully")
    hits = coverage.export(tmp_path / "c.json")
    assert hits["interpix.cells.band"]["middle"] >= 1
    assert hits["interpix.cells.outcome"]["traced_fully"] >= 1
    assert "interpix.cells.reset:mid_band" in coverage.missing_bins({})
    with pytest.raises(ValueError, match="interpix.cells.band:nope"):
        coverage.sample_cells("band", "nope")


def test_coordinate_packing():
    assert encode_coord(5, 3, 4) == (3 << 4) | 5
    assert decode_coord((3 << 4) | 5, 4, 2) == (5, 3)
    with pytest.raises(ValueError, match="above XW"):
        decode_coord(1 << 6, 4, 2)


def test_tracer_timing_validation_and_rates():
    with pytest.raises(ValueError, match="latency"):
        TracerTiming(latency=-1)
    with pytest.raises(ValueError, match="rate"):
        TracerTiming(rate="1/3")
    rng = random.Random(0)
    assert TracerTiming(latency="random", max_latency=256).draw_latency(rng) in range(257)
    assert rate_pattern("1", rng) is None
    for rate, ready in (("1/2", 0.5), ("1/8", 0.125)):
        gen = rate_pattern(rate, rng)
        pauses = [next(gen) for _ in range(800)]
        assert 1 - sum(pauses) / 800 == ready
    gen = pause_pattern("cycle", rng)
    assert [next(gen) for _ in range(8)] == [1, 1, 1, 0, 1, 1, 1, 0]
    with pytest.raises(ValueError, match="pause pattern"):
        pause_pattern("sometimes", rng)


def test_random_rows_frame_is_deterministic_24_bit():
    a = random_rows_frame(13, 8, seed=5)
    assert a.shape == (8, 13) and a.dtype == np.uint32
    assert np.array_equal(a, random_rows_frame(13, 8, seed=5))
    assert not np.array_equal(a, random_rows_frame(13, 8, seed=6))
    assert int(a.max()) <= 0xFFFFFF
    with pytest.raises(ValueError, match="width"):
        random_rows_frame(0, 3, seed=1)


def test_return_user_with_id_bits_packs_the_ids_above_the_padded_coordinates():
    from tb.tracer_model import decode_return_user, encode_return_user
    # W = 40, H = 6: XW = 6, YW = 3, the coordinates padded to 16 bits; 11 ID bits from bit 16
    user = encode_return_user(37, 5, 0xF5A3, 6, 11, 16)
    assert user == (0xF5A3 & 0x7FF) << 16 | (5 << 6) | 37
    assert decode_return_user(user, 6, 3, 16) == (37, 5, 0xF5A3 & 0x7FF)
    assert encode_return_user(37, 5, 0xFFFF, 6, 0, 16) == encode_coord(37, 5, 6)
    with pytest.raises(ValueError, match="above XW"):
        decode_return_user(1 << 12, 6, 3, 16)          # padding bit set


def test_pixel_words_and_the_model_with_ids():
    from tb.frames import pixel_words, random_ids, split_pixel_words
    from tb.scoreboard import golden_result
    frame = np.full((4, 23), 0x305070, dtype=np.uint32)       # equal colours: IDs decide
    ids = random_ids(23, 4, seed=2)
    assert np.array_equal(ids, random_ids(23, 4, seed=2)) and ids.dtype == np.uint16
    words = pixel_words(frame, ids)
    colours, back = split_pixel_words(words)
    assert np.array_equal(colours, frame) and np.array_equal(back, ids)
    for m in (1, 8, 11, 16):
        want = golden.interpolate(frame, golden.Params(23, 4, 5, 8, "linear", id_bits=m), ids=ids)
        got = golden_result(words, UnitParams(23, 4, 5, None, "linear", id_bits=m), 8)
        assert np.array_equal(got.traced, want.traced) and got.accounting == want.accounting
        assert want.accounting.failed_tests > 0
    plain = golden_result(words, UnitParams(23, 4, 5, 8, "linear"), None)   # the paper's test
    assert plain.accounting.failed_tests == 0 and np.array_equal(plain.frame, frame)
    with pytest.raises(ValueError, match="shape"):
        pixel_words(frame, ids[:2])
    with pytest.raises(ValueError, match="24 bits"):
        pixel_words(words, ids)


def test_a_step_y_build_reaches_the_scoreboard_as_refine2d():
    """UnitConfig extra step_y -> generator -> the info's params (the JSON beside the
    Verilog) -> TB's UnitParams -> golden_result runs refine2d with that s_y; without
    step_y the row unit's refine, and the JSON has no step_y."""
    from tb.generator_adapter import generate, unit_params
    from tb.runner import UnitConfig
    from tb.scoreboard import golden_result
    frame = random_rows_frame(13, 7, seed=4)
    _, info = generate(UnitConfig(13, 7, 4, None, "linear", extra={"step_y": 3}))
    assert info["params"]["step_y"] == 3
    unit = unit_params(info)
    assert unit.step_y == 3
    got = golden_result(frame, unit, 9)
    want = golden.interpolate(frame, golden.Params(13, 7, 4, 9, "linear", "refine2d", step_y=3))
    assert np.array_equal(got.frame, want.frame) and np.array_equal(got.traced, want.traced)
    assert got.accounting == want.accounting
    row = golden.interpolate(frame, golden.Params(13, 7, 4, 9, "linear"))
    assert not np.array_equal(row.traced, want.traced)       # the check above can fail
    plain = UnitParams(13, 7, 4, None, "linear")
    assert "step_y" not in plain.as_dict()
    assert unit_params({"params": plain.as_dict()}) == plain
    assert golden_result(frame, plain, 9).accounting == row.accounting
    with pytest.raises(ValueError, match="13x7"):
        golden_result(frame[:, :12], unit, 9)
    with pytest.raises(ValueError, match="eps port"):
        golden_result(frame, unit, None)
    with pytest.raises(ValueError, match="params"):
        unit_params({"top": "interp_unit"})
