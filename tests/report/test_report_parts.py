"""The parts of gen.report: sweep points, baselines, the point evaluator's
shortcuts against golden.run, the Pareto front, the recommendation file,
the cycle model and the tracing-time fit."""

import json
import math

import numpy as np
import pytest

import golden
from gen.report.baselines import fig1_literal_frame, naive_params
from gen.report.hw_cycles import CycleModel
from gen.report.pareto import pareto_mask
from gen.report.point_eval import SceneEvaluator
from gen.report.recommend import (QualityTarget, RecommendationError, load_recommendation, recommend,
                           write_recommendation)
from gen.report.study_points import (BEYOND_STEPS, HARDWARE_EPS, HARDWARE_STEPS, SweepGrid,
                                     SweepPoint, point_of_row)
from gen.report.trace_timing import Measurement, TraceTimeModel, off_grid_rays
from golden.colour import pack, unpack


def _frame(h=20, w=41, seed=0):
    """Rows of smooth ramps with steps, a few noisy rows, so tests pass and fail."""
    rng = np.random.default_rng(seed)
    xx = np.arange(w)
    rows = []
    for y in range(h):
        base = (xx * (3 + y % 5)) % 256
        edges = np.where((xx // (4 + y % 7)) % 3 == 0, 90, 0)
        r = (base + edges) % 256
        g = np.clip(128 + (y % 3) * rng.integers(-20, 21, w), 0, 255)
        b = np.full(w, 40 + 7 * y)
        rows.append(np.stack([r, g, b], axis=-1))
    return pack(np.array(rows, dtype=np.int64))


# ------------------------------------------------------------------ points
def test_sweep_point_validation_names_the_field():
    with pytest.raises(ValueError, match="step"):
        SweepPoint("cornell", "refine", "linear", 0, 8)
    with pytest.raises(ValueError, match="method"):
        SweepPoint("cornell", "magic", "linear", 3, 8)
    with pytest.raises(ValueError, match="eps"):
        SweepPoint("cornell", "naive", "linear", 3, 8)       # naive makes no test
    with pytest.raises(TypeError, match="eps"):
        SweepPoint("cornell", "fixed", "linear", 3, None)
    with pytest.raises(ValueError, match="fill"):
        SweepPoint("cornell", "fig1_literal", "linear", 3, 8)
    with pytest.raises(ValueError, match="eps must be in 0..256"):
        SweepPoint("cornell", "refine", "average", 3, 300)


def test_default_grid_is_the_issue_sweep():
    g = SweepGrid()
    pts = g.points("x")
    assert len(pts) == g.size() == len({p.key for p in pts})
    model = [p for p in pts if not p.is_baseline]
    # the settings the hardware builds: the paper's refine, stag, ids8, ids11, stag+ids8,
    # stag+ids11 at s in 3..16, eps 1, 2, 4, both fills (a setting another grid has is one point)
    hw_variants = {"refine", "refine+stag", "refine+ids8", "refine+ids11", "refine+stag+ids8",
                   "refine+stag+ids11"}
    hw = {(p.variant, p.fill, p.step, p.eps) for p in model
          if p.variant in hw_variants and p.step in HARDWARE_STEPS and p.eps in HARDWARE_EPS}
    assert hw == {(v, f, s, e) for v in hw_variants for f in ("average", "linear")
                  for s in (3, 4, 6, 8, 12, 16) for e in (1, 2, 4)}
    hw_only = {p.key for p in model if p.variant in hw_variants and p.step in HARDWARE_STEPS
               and p.eps in HARDWARE_EPS
               and not (p.variant == "refine" and p.step <= 8)                    # paper grid
               and not (p.variant in ("refine+stag", "refine+ids8", "refine+ids11")
                        and p.fill == "linear" and p.step in BEYOND_STEPS and p.eps == 4)}
    assert len(hw_only) == 6 * 2 * 6 * 3 - 2 * 4 * 3 - 3 * 5
    # the paper's refine on the variants' grid too (linear, s in 4..16, eps 4..32)
    on_beyond = {(p.step, p.eps) for p in model
                 if p.variant == "refine" and p.fill == "linear" and p.step in BEYOND_STEPS}
    assert {(s, e) for s in BEYOND_STEPS for e in (4, 8, 16, 32)} <= on_beyond
    cmp = {p.key for p in model if p.variant == "refine" and p.step > 8 and p.eps > 4}
    assert len(cmp) == 2 * 3
    hw_only |= cmp
    paper = [p for p in model if not p.options and p.key not in hw_only]
    beyond = [p for p in model if p.options and p.key not in hw_only]
    # the four modes (refine2d at its default s_y) x fills x steps x tolerances
    assert len(paper) == 4 * 2 * 7 * 7
    assert {p.step for p in paper} == set(range(2, 9))
    assert {p.eps for p in paper} == {1, 2, 4, 8, 16, 32, 64}
    # twelve variants beyond the paper, linear fill, s in 4..16, eps 4..32, and three with
    # Mitchell's contrast test at s in 2..16, eps 4..64
    low = [p for p in beyond if p.eps in (1, 2)]
    contrast = [p for p in beyond if p.test == "contrast" and p not in low]
    assert len(beyond) == 12 * 5 * 4 + 3 * 4 * 5 + 7 * 2 * 5 * 2 and len(contrast) == 3 * 4 * 5
    assert {p.variant for p in beyond} == {
        "refine+stag", "refine+coh", "refine+coh+stag", "refine+ids8", "refine+ids11",
        "refine+coh+stag+ids11", "refine2d+sy4", "refine2d+sy8", "refine2d+sy8+ids11",
        "refine2d+sy16+rchk", "refine2d+sy16+probe1+rchk", "refine2d+sy16+ids11+probe1+rchk",
        "refine+ctr", "refine+coh+stag+ctr", "refine2d+sy8+ctr"}
    assert {p.step for p in contrast} == {2, 4, 8, 16} and {p.eps for p in contrast} == {4, 8, 16, 32, 64}
    # the contrast variants grow the default sweep by at most 15%
    assert len(contrast) <= 0.15 * (g.size() - len(contrast))
    assert {p.fill for p in beyond if p not in low} == {"linear"}
    # the leading variants again at eps 1 and 2 with both fills, where the paper's refine
    # meets the target on the meshes
    assert {p.variant for p in low} == {
        "refine+coh", "refine+coh+stag", "refine2d+sy4", "refine2d+sy8",
        "refine+ctr", "refine+coh+stag+ctr", "refine2d+sy8+ctr"}
    assert {p.fill for p in low} == {"average", "linear"} and {p.eps for p in low} == {1, 2}
    assert {p.step for p in low} == {2, 4, 8, 12, 16}
    assert len(SweepGrid(beyond=False).points("x")) == g.size() - len(beyond) - len(hw_only)
    assert sum(p.method == "naive" for p in pts) == 7
    assert sum(p.method == "full" for p in pts) == 1
    assert {p.eps for p in pts if p.method == "fig1_literal"} == {8}
    with pytest.raises(ValueError, match="steps"):
        SweepGrid(steps=(1, 2))
    with pytest.raises(ValueError, match="distinct"):
        SweepGrid(eps=(4, 4))


# --------------------------------------------------------------- baselines
def _fig1_flowchart_row(row, s, eps):
    """The paper's Fig. 1 flow chart, literally, on one fully known row.

    Returns the written row and the set of pixels FireRay was called on."""
    rgb = unpack(row).astype(np.int64)
    w = row.size
    out = np.zeros((w, 3), dtype=np.int64)
    fired = set()
    x = 0
    while x < w:
        col = rgb[x]
        fired.add(x)
        xt = x + s
        skipflag = xt < w
        if skipflag:
            fired.add(xt)
        if skipflag and np.all(np.abs(col - rgb[xt]) < eps):
            out[x:xt + 1] = (col + rgb[xt]) // 2          # num_to_write = skipmult + 1
            x = xt
        else:
            out[x] = col                                   # num_to_write = 1
            x += 1
    return pack(out), fired


@pytest.mark.parametrize("s,eps", [(2, 8), (3, 30), (5, 60), (7, 256), (4, 1)])
def test_fig1_literal_matches_the_flow_chart(s, eps):
    frame = _frame()
    h, w = frame.shape
    ev = SceneEvaluator(frame)
    pts = [SweepPoint("t", "fig1_literal", "colavrg", s, eps), SweepPoint("t", "fixed", "average", s, eps)]
    outs = {o.point.method: o for o in ev.evaluate(pts)}
    for y in range(h):
        row, fired = _fig1_flowchart_row(frame[y], s, eps)
        assert np.array_equal(outs["fig1_literal"].frame[y], row), f"row {y}"
        assert set(np.flatnonzero(outs["fig1_literal"].traced[y])) == fired
    # Same rays as the golden fixed mode; the fixed frame keeps traced pixels.
    assert np.array_equal(outs["fig1_literal"].traced, outs["fixed"].traced)
    traced = outs["fixed"].traced
    assert np.array_equal(outs["fixed"].frame[traced], frame[traced])


def test_fig1_literal_frame_rejects_overlapping_segments():
    frame = np.zeros((1, 10), dtype=np.uint32)
    with pytest.raises(ValueError, match="overlap"):
        fig1_literal_frame(frame, frame.ravel(), np.array([0, 0]), np.array([0, 2]), np.array([4, 6]))


@pytest.mark.parametrize("s", [2, 3, 5, 8])
def test_naive_subsampling_traces_the_grid_and_fills_linearly(s):
    frame = _frame(seed=2)
    h, w = frame.shape
    res = golden.interpolate(frame, naive_params(w, h, s))
    grid = sorted(set(range(0, w, s)) | {w - 1})
    assert np.array_equal(np.flatnonzero(res.traced[0]), grid)
    assert res.traced.sum() == h * len(grid)
    rgb = unpack(frame).astype(np.int64)
    want = rgb.copy()
    for x0, x1 in zip(grid[:-1], grid[1:]):
        n = x1 - x0
        for x in range(x0 + 1, x1):
            i = x - x0
            want[:, x] = (rgb[:, x0] * (n - i) + rgb[:, x1] * i + n // 2) // n
    assert np.array_equal(res.frame, pack(want))


# -------------------------------------------------------- evaluator shortcuts
@pytest.mark.parametrize("eps", [1, 10, 40, 256])
def test_evaluator_shortcuts_equal_golden_run(eps):
    frame = _frame(h=24, w=45, seed=5)
    h, w = frame.shape
    ev = SceneEvaluator(frame)
    pts = [SweepPoint("t", m, f, s, eps) for m in ("refine", "fixed", "variable")
           for f in ("average", "linear") for s in (2, 3, 6)]
    outs = list(ev.evaluate(pts))
    assert sorted(o.point.key for o in outs) == sorted(p.key for p in pts)
    for o in outs:
        p = o.point
        want = golden.interpolate(frame, golden.Params(width=w, height=h, step=p.step, eps=eps,
                                                       fill=p.fill, mode=p.method))
        assert np.array_equal(o.frame, want.frame), p.key
        assert np.array_equal(o.traced, want.traced), p.key
        assert o.accounting == want.accounting.as_dict(), p.key


def test_variable_steps_move_within_bounds_and_match_golden():
    frame = _frame(h=30, w=60, seed=9)
    ev = SceneEvaluator(frame)
    params = golden.Params(width=60, height=30, step=8, eps=30, mode="variable", s_max=9)
    steps = ev.variable_steps(params)
    want = golden.interpolate(frame, params).accounting.steps_per_row
    assert tuple(steps.tolist()) == want
    assert len(set(want)) > 1  # the frame makes the step move


def test_full_point_traces_everything_and_is_exact():
    frame = _frame()
    out = next(iter(SceneEvaluator(frame).evaluate([SweepPoint("t", "full", "none", 1, None)])))
    assert out.traced.all() and np.array_equal(out.frame, frame)
    assert out.rays == frame.size


# ------------------------------------------------------------------ pareto
def test_pareto_mask_known_case():
    cost = [1, 2, 2, 3, 4, 5, np.nan]
    err = [5, 4, 3, 3, 1, 1, 0]
    # (2,4) is beaten by (2,3); (3,3) by (2,3); (5,1) by (4,1); NaN never.
    assert pareto_mask(cost, err).tolist() == [True, False, True, False, True, False, False]
    assert pareto_mask([1, 1], [2, 2]).tolist() == [True, True]
    with pytest.raises(ValueError, match="equal length"):
        pareto_mask([1, 2], [1])


# ---------------------------------------------------------- recommendation
def _row(key, method, rays, flip, share25, step=3, eps=8, fill="linear", scene="sc",
         share1=0.0, **options):
    variant = "+".join([method] + [{"coherence": "coh", "stagger": "stag"}.get(k, k)
                                   for k in options])
    return {"key": f"{scene}/{key}", "scene": scene, "method": method, "variant": variant,
            "fill": fill, "step": step, "eps": eps, "width": 64, "height": 32, "rays": rays,
            "ray_fraction": rays / 2048, "psnr_db": 40.0, "ssim": 0.99, "flip_mean": flip,
            "max_channel_error": 9, "mean_abs_error": 0.1, "share_over_1pct": share1,
            "share_over_25pct": share25, **options}


def test_default_target_bounds_visible_error_not_flip():
    t = QualityTarget()
    assert (t.share_over_1pct_max, t.share_over_25pct_max, t.flip_max) == (0.001, 0.0001, None)
    # a high FLIP alone (every pixel off by one level) passes; visible error does not
    assert t.met_by({"share_over_1pct": 0.0, "share_over_25pct": 0.0, "flip_mean": 0.0155})
    assert t.met_by({"share_over_1pct": 0.001, "share_over_25pct": 0.0001})
    assert not t.met_by({"share_over_1pct": 0.0011, "share_over_25pct": 0.0})
    assert not t.met_by({"share_over_1pct": 0.0, "share_over_25pct": 0.00011})
    assert "0.1%" in t.describe() and "0.01%" in t.describe() and "FLIP" not in t.describe()


def test_recommend_picks_fewest_rays_meeting_the_target(tmp_path):
    rows = [
        _row("a", "refine", 900, 0.004, 0.0),
        _row("b", "refine", 800, 0.001, 0.0, share1=0.002),   # too many pixels off by > 1%
        _row("c", "refine", 700, 0.001, 0.001),               # too many pixels off by > 25%
        _row("d", "naive", 850, 0.03, 0.0, eps=None),         # naive = refine at eps 256
        _row("e", "variable", 600, 0.002, 0.0),
        _row("h", "refine", 500, 0.002, 0.0, coherence=1, stagger=1),  # best overall, not hardware
        _row("f", "fig1_literal", 100, 0.0, 0.0, fill="colavrg"),  # baselines never recommended
        _row("g", "refine", 900, 0.001, 0.0, step=4, share1=0.0),  # ties a; FLIP decides
    ]
    recs = recommend(rows, QualityTarget())
    assert recs["sc"]["hardware"]["key"] == "sc/d"
    assert recs["sc"]["hardware"]["params"] == {"width": 64, "height": 32, "step": 3, "eps": 256,
                                                "fill": "linear", "mode": "refine"}
    assert recs["sc"]["overall"]["key"] == "sc/h"
    assert recs["sc"]["overall"]["params"] == {"width": 64, "height": 32, "step": 3, "eps": 8,
                                               "fill": "linear", "mode": "refine",
                                               "coherence": 1, "stagger": 1}
    assert recs["sc"]["overall"]["hardware_builds"] is False
    path = write_recommendation(tmp_path / "rec.json", recs, QualityTarget(), (64, 32))
    assert load_recommendation(path, "sc/hardware") == {"width": 64, "height": 32, "step": 3,
                                                        "eps": 256, "fill": "linear"}
    with pytest.raises(RecommendationError) as exc:
        load_recommendation(path, "sc")
    msg = str(exc.value)
    assert "refine+coh+stag" in msg and "does not build coherence=1" in msg and "refine" in msg
    assert "--scene sc/hardware" in msg
    rows2 = [r for r in rows if r["key"] not in ("sc/d", "sc/h", "sc/e")]
    recs2 = recommend(rows2, QualityTarget())
    assert recs2["sc"]["hardware"]["key"] == "sc/g" == recs2["sc"]["overall"]["key"]
    path2 = write_recommendation(tmp_path / "rec2.json", recs2, QualityTarget(), (64, 32))
    assert load_recommendation(path2, "sc")["step"] == 4   # a refine recommendation is built


@pytest.mark.parametrize("mode, options, needle", [
    ("refine2d", {"step_y": 8, "test": "contrast"}, "mode 'refine2d', step_y=8, test=contrast"),
    ("fixed", {}, "mode 'fixed'"),
    ("refine", {"coherence": 1}, "mode 'refine', coherence=1"),
    ("refine", {"coherence": 1, "id_bits": 11}, "mode 'refine', coherence=1, id_bits=11"),
    ("refine", {"test": "contrast"}, "mode 'refine', test=contrast"),
])
def test_load_recommendation_refuses_what_the_hardware_lacks(tmp_path, mode, options, needle):
    rows = [_row("x", mode, 100, 0.001, 0.0, **options)]
    recs = recommend(rows, QualityTarget())
    path = write_recommendation(tmp_path / "rec.json", recs, QualityTarget(), (64, 32))
    with pytest.raises(RecommendationError) as exc:
        load_recommendation(path, "sc")
    msg = str(exc.value)
    assert needle in msg and "it builds mode refine with the paper's test" in msg
    assert "no setting the hardware builds met the target" in msg


def test_load_recommendation_errors_are_clear(tmp_path):
    with pytest.raises(RecommendationError, match="does not exist"):
        load_recommendation(tmp_path / "missing.json", "sc")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(RecommendationError, match="not valid JSON"):
        load_recommendation(bad, "sc")
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(RecommendationError, match="not an interpix recommendation"):
        load_recommendation(other, "sc")
    recs = recommend([_row("a", "refine", 900, 0.5, 0.0, share1=0.5)], QualityTarget())
    path = write_recommendation(tmp_path / "rec.json", recs, QualityTarget(), (64, 32))
    with pytest.raises(RecommendationError, match="it has: sc"):
        load_recommendation(path, "cornell")
    with pytest.raises(RecommendationError, match="met the target"):
        load_recommendation(path, "sc")
    with pytest.raises(RecommendationError, match="NAME, NAME/hardware or NAME/paper"):
        load_recommendation(path, "sc/other")
    doc = json.loads(path.read_text())
    doc["scenes"]["sc"]["overall"] = {"params": {"width": 64, "height": 32, "step": 99, "eps": 8,
                                                 "fill": "linear", "mode": "refine"}}
    path.write_text(json.dumps(doc))
    with pytest.raises(RecommendationError, match="step must be an integer in 1..64"):
        load_recommendation(path, "sc")


def test_quality_target_validation_and_bounds():
    with pytest.raises(ValueError, match="flip_max"):
        QualityTarget(flip_max=2.0)
    with pytest.raises(ValueError, match="at least one bound"):
        QualityTarget(flip_max=None, share_over_25pct_max=None, share_over_1pct_max=None)
    t = QualityTarget(flip_max=None, share_over_25pct_max=None, share_over_1pct_max=None,
                      psnr_min=30.0)
    assert t.met_by({"psnr_db": math.inf}) and not t.met_by({"psnr_db": 29.9})
    assert not QualityTarget().met_by({"share_over_1pct": None, "share_over_25pct": 0.0})
    assert not QualityTarget(flip_max=0.01).met_by({"share_over_1pct": 0.0,
                                                     "share_over_25pct": 0.0, "flip_mean": None})


# ------------------------------------------------------------- cycle model
def test_cycle_model_is_the_larger_of_the_two_bounds_plus_startup():
    m = CycleModel(c0=0.0, c1=0.0)
    assert m.cycles(64, 16, 419, 1.0) == 1024            # one frame-buffer write per clock
    assert m.cycles(64, 16, 419, 0.25) == 1676           # tracer-bound: 419 / 0.25
    assert CycleModel(c0=10.0, c1=2.0).cycles(64, 16, 419, 1.0) == 1024 + 10 + 128
    assert m.seconds(512, 512, 512 * 512, 1.0) == pytest.approx(512 * 512 / 90e6)
    with pytest.raises(ValueError, match="rate"):
        m.cycles(64, 16, 10, 0.0)
    with pytest.raises(ValueError, match="rays"):
        m.cycles(64, 16, 64 * 16 + 1, 1.0)
    fitted = CycleModel.fit([{"width": 64, "height": 16, "rays": 400, "rate": 1.0, "cycles": 1024 + 300},
                             {"width": 128, "height": 16, "rays": 600, "rate": 1.0, "cycles": 2048 + 556}])
    assert fitted.c1 == pytest.approx(4.0) and fitted.c0 == pytest.approx(44.0)


# ------------------------------------------------------------- timing fit
def test_trace_time_model_recovers_known_coefficients():
    a, c, b = 3e-6, 2e-5, 1e-3
    runs = [(262144, 0, 1), (80000, 12000, 4), (50000, 3000, 200), (30000, 9000, 90), (60000, 0, 1)]
    ms = [Measurement(f"p{i}", r, n, a * r + c * o + b * n, 0.0, 1, off_grid=o)
          for i, (r, o, n) in enumerate(runs)]
    fit = TraceTimeModel(ms)
    assert fit.seconds_per_ray == pytest.approx(a, rel=1e-6)
    assert fit.seconds_per_off_grid_ray == pytest.approx(c, rel=1e-6)
    assert fit.seconds_per_call == pytest.approx(b, rel=1e-6)
    assert fit.max_rel_error < 1e-6
    assert fit.predict(1000, 10, 100) == pytest.approx(a * 1000 + b * 10 + c * 100)


def test_off_grid_rays_counts_pixels_off_the_column_grid():
    traced = np.zeros((3, 10), dtype=bool)
    traced[:, [0, 3, 6, 9]] = True   # the s = 3 grid (9 = W - 1 is on it too)
    traced[1, 4] = traced[2, 8] = True
    assert off_grid_rays(traced, 3) == 2
    assert off_grid_rays(traced, 1) == 0
    assert off_grid_rays(traced, 5) == traced.sum() - traced[:, [0, 5, 9]].sum()
    with pytest.raises(ValueError, match="at least one"):
        TraceTimeModel([])


# ----------------------------------------------------------------- goal tables
def test_goal_check_compares_the_best_method_with_the_paper_refine():
    from gen.report.goal_tables import fewest_rays, goal_check

    t = QualityTarget()
    rows = [_row("p1", "refine", 1200, 0.01, 0.0, scene="spheres"),
            _row("p2", "refine", 1000, 0.01, 0.0002, scene="spheres"),          # misses > 25%
            _row("c1", "refine", 900, 0.01, 0.0, scene="spheres", coherence=1),
            _row("c2", "refine", 600, 0.01, 0.0, scene="spheres", coherence=1, share1=0.01),
            _row("n1", "naive", 300, 0.2, 0.1, scene="spheres", eps=None),
            _row("q1", "refine", 900, 0.01, 0.01, scene="thin"),                # never met
            _row("q2", "refine2d", 400, 0.01, 0.0, scene="thin", step_y=8)]
    table = fewest_rays(rows, "spheres", t)
    assert table["refine"] == (True, rows[0])
    assert table["refine+coh"] == (True, rows[2])
    assert table["naive"] == (False, rows[4])
    g = {x["scene"]: x for x in goal_check(rows, t, ["spheres", "thin"])}
    assert g["spheres"]["ratio"] == pytest.approx(900 / 1200) and g["spheres"]["half"] is False
    assert g["spheres"]["under_40"] is False          # 900 / 2048 = 44% of the rays
    assert g["thin"]["paper"] is None and g["thin"]["half"] is None
    assert g["thin"]["best"] is rows[6] and g["thin"]["under_40"] is True   # 400 / 2048


def test_contrast_points_are_named_and_round_trip():
    p = SweepPoint("x", "refine2d", "linear", 8, 16, step_y=8, test="contrast")
    assert p.variant == "refine2d+sy8+ctr" and not p.is_paper and p.options["test"] == "contrast"
    assert p.params(32, 16).test == "contrast"
    assert point_of_row(dict(p.as_dict(), key=p.key)) == p
    assert point_of_row({k: v for k, v in SweepPoint("x", "refine", "linear", 4, 8).as_dict().items()
                         if k != "test"}).test == "abs"
    with pytest.raises(ValueError, match="test='contrast' applies to mode"):
        SweepPoint("x", "fixed", "linear", 4, 8, test="contrast")
    with pytest.raises(ValueError, match="takes no option beyond the paper"):
        SweepPoint("x", "naive", "linear", 4, None, test="contrast")


def test_cycle_model_of_the_refine2d_unit():
    """A refine2d row is bound by the refine2d unit's cycles per pixel where its rays
    are few, and by the tracer where they are many; the row unit by one per pixel."""
    import math
    from gen.report.hw_cycles import CycleModel, CELLS_CYCLES_PER_PIXEL, pixel_cycles_of
    m = CycleModel()
    start = m.c0 + m.c1 * 64
    assert pixel_cycles_of("refine") == 1.0
    assert pixel_cycles_of("refine2d") == CELLS_CYCLES_PER_PIXEL > 1
    few = m.cycles(64, 16, 10, 1.0, pixel_cycles_of("refine2d"))
    assert few == int(round(math.ceil(CELLS_CYCLES_PER_PIXEL * 1024) + start))
    assert m.cycles(64, 16, 10, 1.0) == int(round(1024 + start))
    many = m.cycles(64, 16, 900, 0.05, pixel_cycles_of("refine2d"))
    assert many == m.cycles(64, 16, 900, 0.05) == int(round(900 / 0.05 + start))
    import pytest
    with pytest.raises(ValueError, match="pixel_cycles"):
        m.cycles(64, 16, 10, 1.0, 0.5)
