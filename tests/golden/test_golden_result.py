"""Result and Accounting: the pair statistic, summary() and as_dict()."""

from __future__ import annotations

import json

import numpy as np
import pytest

from golden import Params, interpolate

__all__: list[str] = []


def test_pair_statistic_thresholds():
    """Pairs with largest channel difference 2 are below 1% (< 2.55), 3 is
    not; 64 is above 25% (> 63.75), 63 is not. Only traced pixels count."""
    # s = 1 traces every pixel, so every neighbour is a pair
    row = [0x000000, 0x000002, 0x000005, 0x00003D, 0x00007E, 0x40007E, 0x40007E]
    frame = np.array([row], dtype=np.uint32)
    res = interpolate(frame, Params(len(row), 1, 1, 0, mode="refine"))
    diffs = []
    for a, b in zip(row, row[1:]):
        diffs.append(max(abs(((a >> s) & 255) - ((b >> s) & 255)) for s in (16, 8, 0)))
    assert diffs == [2, 3, 56, 65, 64, 0]
    acc = res.accounting
    assert acc.pairs == 6
    assert acc.pairs_below_1pct == 2  # 2 and 0
    assert acc.pairs_above_25pct == 2  # 65 and 64
    assert acc.share_below_1pct == pytest.approx(2 / 6) and acc.share_above_25pct == pytest.approx(2 / 6)
    edge = np.array([[0x000000, 0x00003F, 0x00007E]], dtype=np.uint32)  # diffs 63, 63
    assert interpolate(edge, Params(3, 1, 1, 0)).accounting.pairs_above_25pct == 0


def test_pairs_are_neighbouring_traced_pixels_whatever_their_distance():
    # eps = 256, s = 4: only the grid 0, 4, 8 is traced; pairs (0,4), (4,8)
    frame = np.array([[0x000000, 9, 9, 9, 0x000001, 9, 9, 9, 0x0000FF]] * 2, dtype=np.uint32)
    acc = interpolate(frame, Params(9, 2, 4, 256)).accounting
    assert (acc.rays, acc.pairs, acc.pairs_below_1pct, acc.pairs_above_25pct) == (6, 4, 2, 2)


def test_as_dict_is_json_and_complete():
    rng = np.random.default_rng(5)
    frame = rng.integers(0, 1 << 24, size=(4, 20), dtype=np.uint32)
    for mode in ("refine", "fixed", "variable"):
        res = interpolate(frame, Params(20, 4, 4, 200, "linear", mode))
        d = json.loads(json.dumps(res.as_dict()))
        assert d["params"]["mode"] == mode and d["params"]["width"] == 20
        acc = d["accounting"]
        for key in (
            "pixels", "rays", "ray_fraction", "ok_segments", "failed_tests", "pairs",
            "pairs_below_1pct", "pairs_above_25pct", "share_below_1pct", "share_above_25pct",
            "depth_histogram", "failed_depth_histogram", "steps_per_row",
        ):
            assert key in acc
        a = res.accounting
        assert acc["rays"] == a.rays and acc["ok_segments"] == a.ok_segments
        assert acc["pixels"] == 80 and acc["ray_fraction"] == a.rays / 80
        if mode == "refine":
            assert acc["depth_histogram"] == list(a.depth_histogram) and len(acc["depth_histogram"]) == 2
            assert acc["steps_per_row"] is None
        elif mode == "variable":
            assert acc["steps_per_row"] == list(a.steps_per_row) and len(acc["steps_per_row"]) == 4
            assert acc["depth_histogram"] is None


def test_summary_reports_the_numbers():
    frame = np.array([[0, 0, 0, 0, 0x0000FF, 0x0000FF, 0x0000FF, 0x0000FF, 0x0000FF]], dtype=np.uint32)
    res = interpolate(frame, Params(9, 1, 8, 16, "linear", "refine"))
    acc = res.accounting
    text = res.summary()
    assert text.startswith("mode refine, fill linear, 9x1, step 8, eps 16")
    assert f"rays: {acc.rays} of 9 pixels" in text
    assert f"ok segments: {acc.ok_segments}, failed tests: {acc.failed_tests}" in text
    assert "ok segments by depth: 0: 0, 1: 1, 2: 1" in text
    assert acc.depth_histogram == (0, 1, 1)
    var = interpolate(np.zeros((3, 9), dtype=np.uint32), Params(9, 3, 2, 1, mode="variable"))
    assert "steps per row: min 2, max 4, mean 3.00" in var.summary()
    assert var.accounting.steps_per_row == (2, 3, 4)
    one = interpolate(np.zeros((2, 1), dtype=np.uint32), Params(1, 2, 4, 1))
    assert "below 1%: 0 (n/a)" in one.summary()
