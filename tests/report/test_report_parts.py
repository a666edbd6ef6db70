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
from gen.recommendation_file import RecommendationError, load_recommendation
from gen.report.recommend import QualityTarget, recommend, write_recommendation
from gen.report.study_points import SweepGrid, SweepPoint, point_of_row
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


def test_default_study_has_every_method_fill_and_step_once():
    from contract import MODES
    from gen.report.methods import REGISTRY

    g = SweepGrid()
    lines = g.lines("x")
    labels = [ln.label for ln in lines]
    assert len(labels) == len(set(labels)) and g.searched
    variants = {ln.point(None if not ln.has_eps else 0).variant for ln in lines}
    # every registry entry, every mode, the baselines
    assert {ln.point(0).variant for ln in (l for l in lines if l.method in REGISTRY)} <= variants
    assert set(MODES) | {"naive", "fig1_literal", "refine+coh+stag+ids11", "refine2d+sy8+ctr",
                         "refine2d+sy16+rchk", "refine2d+sy16+ids11+probe1+rchk"} <= variants
    model = [ln for ln in lines if ln.method.mode in MODES]
    assert {ln.fill for ln in model} == {"average", "linear"}
    assert all(ln.eps is None for ln in model)                   # tolerances searched
    assert {ln.step for ln in lines if ln.method.mode == "refine" and not ln.method.options} == \
        {2, 3, 4, 5, 6, 8, 12, 16}
    paper = SweepGrid(beyond=False, baselines=False).lines("x")
    assert {ln.point(0).variant for ln in paper} == {"refine", "fixed", "variable"}
    fixed = SweepGrid(modes=("refine",), fills=("linear",), steps=(3, 5), eps=(4, 8),
                      beyond=False).lines("x")
    assert [(ln.method.mode, ln.step, ln.eps) for ln in fixed] == [
        ("refine", 3, (4, 8)), ("refine", 5, (4, 8)), ("naive", 3, ()), ("naive", 5, ()),
        ("fig1_literal", 3, (4, 8)), ("fig1_literal", 5, (4, 8))]
    with pytest.raises(ValueError, match="steps"):
        SweepGrid(steps=(1, 2))
    with pytest.raises(ValueError, match="distinct"):
        SweepGrid(eps=(4, 4))


def test_a_new_option_of_the_golden_model_is_one_registry_entry(monkeypatch):
    """An option SweepPoint has no field for (here coherence, as if it were new) is named,
    evaluated and round-trips through a row."""
    from gen.report import methods, study_points

    monkeypatch.setattr(study_points, "_NAMED", ("step_y", "stagger", "id_bits", "test"))
    line = study_points.StudyLine("x", methods.ReportMethod("refine", (("coherence", 1),)),
                                  "linear", 4, None)
    p = line.point(8)
    assert p.extra == (("coherence", 1),) and p.options == {"coherence": 1}
    assert p.variant == "refine+coh" and p.params(9, 2).coherence == 1
    assert point_of_row(p.as_dict()) == p


@pytest.mark.parametrize("limit", [0, 1, 7, 100, 255, 256])
def test_eps_search_finds_the_largest_tolerance_of_a_monotone_error(limit):
    from gen.report.eps_search import search_eps

    calls = []
    found = search_eps(lambda e: calls.append(e) or e <= limit)
    assert found == limit and len(calls) == len(set(calls)) <= 12


def test_eps_search_never_met_and_not_monotone():
    from gen.report.eps_search import search_eps

    assert search_eps(lambda e: False) is None
    assert search_eps(lambda e: e == 2) == 2                 # met only above the start
    # met on 0..9, fails at 10, met again at 11..40: the local check steps over the hole
    assert search_eps(lambda e: e <= 9 or 11 <= e <= 40) == 40
    # a hole wider than the check is not crossed: a tolerance that meets is still returned
    assert search_eps(lambda e: e <= 9 or 100 <= e <= 110) == 9
    with pytest.raises(ValueError, match="lo <= hi"):
        search_eps(lambda e: True, 5, 4)


def test_wrong_regions_count_sizes_and_one_pixel_wide_features(tmp_path):
    from PIL import Image

    from gen.report.misses import error_class_map, save_error_map, wrong_regions

    ref = np.zeros((20, 30), dtype=np.uint32)
    img = ref.copy()
    img[2, 3:15] = 0xFF0000          # a line one pixel wide, 12 px
    img[10:13, 10:13] = 0x00FF00     # a 3x3 blob
    img[18, 28] = 0x0000FF           # a speck
    img[15, 5] = 0x000002            # off by 2 levels: not a region
    g = wrong_regions(ref, img)
    assert g["regions"] == 3 and g["pixels"] == 12 + 9 + 1 and g["largest"] == 12
    assert g["sizes"] == [12, 9, 1] and g["thin_regions"] == 1 and g["thin_pixels"] == 12
    rgb = error_class_map(ref, img)
    assert tuple(rgb[2, 5]) == (255, 255, 0) and tuple(rgb[11, 11]) == (220, 0, 0)
    assert tuple(rgb[15, 5]) == (60, 60, 60) and tuple(rgb[0, 0]) == (0, 0, 0)
    assert wrong_regions(ref, ref)["regions"] == 0
    png = save_error_map(tmp_path / "e" / "m.png", ref, img)
    assert np.array_equal(np.asarray(Image.open(png).convert("RGB")), rgb)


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


def test_recommend_weighs_the_hardware_frame_time():
    """With modelled frame times, the hardware and paper entries are the fastest frames that
    meet the target (the 2D unit's fewer rays lose to the row unit's shorter frame); overall
    stays the fewest rays; the entries carry their frame time."""
    from gen.report.phases import add_hw_times
    rows = [_row("cells", "refine2d", 300, 0.001, 0.0, step=8, step_y=8),
            _row("row", "refine", 700, 0.001, 0.0),
            _row("row2", "refine", 640, 0.001, 0.0, step=4)]
    add_hw_times(rows, 64, 32, 1.0)          # at r = 1 the frame-buffer side binds
    by_key = {r["key"]: r for r in rows}
    assert by_key["sc/cells"]["hw_cycles"] > by_key["sc/row"]["hw_cycles"]
    recs = recommend(rows, QualityTarget())["sc"]
    assert recs["overall"]["key"] == "sc/cells"
    assert recs["hardware"]["key"] == recs["paper"]["key"] == "sc/row2"   # same frame, fewer rays
    assert recs["hardware"]["hw_cycles"] == by_key["sc/row2"]["hw_cycles"]
    add_hw_times(rows, 64, 32, 0.05)         # tracer-bound: far fewer rays win
    assert by_key["sc/cells"]["hw_cycles"] < by_key["sc/row2"]["hw_cycles"]
    assert recommend(rows, QualityTarget())["sc"]["hardware"]["key"] == "sc/cells"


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
def test_cycle_model_is_the_frame_time_model_of_each_rows_unit():
    """A report row's hardware cycles are sim.frame_time's, on the row unit or (refine2d) on
    the 2D unit with the row's cell height, at the report's latency, a frame of a stream."""
    from sim.frame_time import frame_cycles
    m = CycleModel()
    assert m.latency == 128 and m.clock_hz == 90e6
    row = {"method": "refine", "step": 5, "rays": 419}
    cells = {"method": "refine2d", "step": 8, "step_y": 4, "rays": 419}
    assert m.row_cycles(row, 64, 16, 0.25) == frame_cycles(64, 16, 419, 0.25, 128, step=5)
    assert m.row_cycles(cells, 64, 16, 0.25) == frame_cycles(
        64, 16, 419, 0.25, 128, step=8, step_y=4, after_reset=False)
    assert m.row_cycles(cells, 64, 16, 1.0) > m.row_cycles(row, 64, 16, 1.0)
    assert m.seconds(512, 512, 0, 1.0) == pytest.approx(m.cycles(512, 512, 0, 1.0) / 90e6)
    with pytest.raises(ValueError, match="rate"):
        m.cycles(64, 16, 10, 0.0)
    with pytest.raises(ValueError, match="rays"):
        m.cycles(64, 16, 64 * 16 + 1, 1.0)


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
    assert g["spheres"]["under_bound"] is False       # 900 / 2048 = 44% of the rays > 30%
    assert g["thin"]["paper"] is None and g["thin"]["half"] is None
    assert g["thin"]["best"] is rows[6] and g["thin"]["under_bound"] is True  # 400 / 2048 = 20%
    assert g["spheres"]["relaxed"] is None and g["thin"]["relaxed"] is None   # a method met it


def test_goal_check_ranks_at_the_relaxed_target_where_no_method_meets_the_default():
    from gen.report.goal_tables import RELAXED_FACTOR, goal_check, relaxed_target

    t = QualityTarget()
    x = relaxed_target(t)
    assert (x.share_over_1pct_max, x.share_over_25pct_max) == pytest.approx(
        (RELAXED_FACTOR * 0.001, RELAXED_FACTOR * 0.0001)) and x.flip_max is None
    rows = [_row("p1", "refine", 1000, 0.01, 0.0, scene="mesh", share1=0.004),   # 4x the bound
            _row("p2", "refine", 700, 0.01, 0.0, scene="mesh", share1=0.006),    # 6x: misses 5x
            _row("b1", "refine2d", 450, 0.01, 0.0003, scene="mesh", step_y=8),   # 3x the > 25% one
            _row("b2", "refine2d", 300, 0.01, 0.0006, scene="mesh", step_y=8)]   # 6x: misses 5x
    (g,) = goal_check(rows, t, ["mesh"])
    assert g["best"] is None and g["paper"] is None and g["half"] is None
    r = g["relaxed"]
    assert r["paper"] is rows[0] and r["best"] is rows[2]
    assert r["ratio"] == pytest.approx(0.45) and r["half"] is True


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



def test_the_recommendation_log_names_a_missing_flip():
    """FLIP is computed for some points only (at 1024x768 not for every one): a recommended
    point without it is logged as n/a, not a crash after every file was written."""
    from types import SimpleNamespace

    from gen.report.run import _log_recommendations

    entry = {"key": "sc/refine/linear/s5/e8", "ray_fraction": 0.25,
             "metrics": {"share_over_1pct": 0.0005, "share_over_25pct": 0.0, "flip_mean": None}}
    cfg = SimpleNamespace(target=QualityTarget(), scenes=[SimpleNamespace(name="sc")])
    lines = []
    _log_recommendations(cfg, {"sc": {"paper": entry, "hardware": None, "overall": entry}},
                         lines.append)
    assert any("refine/linear/s5/e8" in ln and "FLIP n/a" in ln for ln in lines)
    assert any("hardware" in ln and "no setting meets the target" in ln for ln in lines)
