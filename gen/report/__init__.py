"""Image error against run time: ``python -m gen.report`` (``make report``).

For every scene (the built-in ones and any mesh file given), every method of
:mod:`gen.report.methods` (the paper's modes, the methods beyond the paper, the
baselines: full tracing, naive subsampling, the paper's literal Fig. 1 fill), both
fills and each method's steps -- a *line* -- the largest tolerance that meets the
quality target is searched (:mod:`gen.report.eps_search`) on a cached reference frame
(1024x768 by default), and writes to ``build/report/``:

* ``REPORT.md`` -- the tables: the recommendation, the goal, per scene the paper's own
  figures, the rays at the target per step, what each method leaves wrong (regions off
  by more than 25%, :mod:`gen.report.misses`), the Pareto front, the baselines, the
  timing measurements and fits, the hardware cycle model and its check, and where the
  points were evaluated;
* ``points.csv`` and ``points.json`` -- every point evaluated;
* ``recommendation.json`` -- per scene the setting with the fewest rays meeting the
  target (``overall``), the best setting the hardware builds (``hardware``) and the
  paper's refine (``paper``); ``python -m gen.verilog --from-report FILE --scene NAME``
  reads it (:func:`gen.report.recommend.load_recommendation`);
* ``plots/<scene>_fronts.png`` -- the visible-error shares against rays, hardware frame
  time and wall time;
* ``strips/<scene>.png`` -- reference, interpolated, error map, traced mask of the
  recommended setting; ``errors/<scene>/<method>.png`` -- each method's error classes.

What is measured and what is modelled: rays, frames and every error metric are exact
for every point (the golden model run on the cached reference frame; a pixel's colour
does not depend on which others are traced); FLIP and SSIM are computed for the points
the tables show. The tracing wall time is measured on a documented subset per scene
and modelled for the rest from a per-scene fit ``a * rays + c * off_grid + b * calls``.
The hardware frame time is the cycle model of :mod:`gen.report.hw_cycles`, checked
against Amaranth simulations of small frames.

The package, by job: :mod:`~gen.report.config` (what a run needs),
:mod:`~gen.report.methods` (the method registry), :mod:`~gen.report.study_points` (points
and lines), :mod:`~gen.report.eps_search`, :mod:`~gen.report.line_tasks` and
:mod:`~gen.report.task_pool` (the work and where it runs), :mod:`~gen.report.point_eval`
and :mod:`~gen.report.baselines` (frames of each point), :mod:`~gen.report.metrics` and
:mod:`~gen.report.misses` (image errors), :mod:`~gen.report.trace_timing`,
:mod:`~gen.report.hw_cycles`, :mod:`~gen.report.pareto`, :mod:`~gen.hw_builds` (outside the package: the generator reads it),
:mod:`~gen.report.recommend`, :mod:`~gen.report.side_by_side` (for ``make demo``),
:mod:`~gen.report.reference_cache`, :mod:`~gen.report.phases`, :mod:`~gen.report.run`,
:mod:`~gen.report.markdown`, :mod:`~gen.report.goal_tables`, :mod:`~gen.report.hw_tables`,
:mod:`~gen.report.pareto_plots` and :mod:`~gen.report.plots` (one run and its files),
:mod:`~gen.report.rebuild` (``--from-run``), and :mod:`~gen.report.cli`.
"""

from .config import CSV_COLUMNS, ReportConfig
from .run import run_report

__all__ = ["CSV_COLUMNS", "ReportConfig", "run_report"]
