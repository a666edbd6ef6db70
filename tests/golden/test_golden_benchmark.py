"""The golden model's benchmark reports each mode against ``refine`` (figures are printed only)."""

from __future__ import annotations

from golden.benchmark import MIN_RATIO, main, slowest_ratios


def test_slowest_ratio_is_the_smallest_over_cases_and_fills():
    speeds = {("refine", "a", "linear"): 10.0, ("refine", "b", "linear"): 20.0,
              ("ids", "a", "linear"): 9.0, ("ids", "b", "linear"): 8.0,
              ("fixed", "a", "linear"): 4.0, ("fixed", "b", "linear"): 19.0}
    out = slowest_ratios(speeds)
    assert set(out) == {"ids", "fixed"}
    assert out["ids"] == (0.4, "b", "linear")
    assert out["fixed"] == (0.4, "a", "linear")


def test_every_line_has_its_ratio_and_the_summary_flags_below_half(capsys):
    assert main(["--size", "16", "--repeat", "1", "--modes", "ids,refine2d",
                 "--cases", "noise-s8-e0"]) == 0
    lines = capsys.readouterr().out.splitlines()
    figures = [ln for ln in lines if "Mpixel/s" in ln]
    assert len(figures) == 3 * 2                  # refine always, both fills
    assert all(ln.endswith("x refine") for ln in figures)
    summary = lines[lines.index(next(ln for ln in lines if ln.startswith("slowest"))) + 1:]
    assert [ln.split()[0] for ln in summary] == ["ids", "refine2d"]
    for ln in summary:                            # (a ratio printed as 0.50 may be either)
        ratio = float(ln.split()[1])
        if abs(ratio - MIN_RATIO) > 0.005:
            assert ("BELOW HALF" in ln) == (ratio < MIN_RATIO)
