"""Image error against run time: ``python -m gen.report`` (``make report``).

Sweeps the built-in scenes (and any mesh file given) over mode, fill, step
and tolerance, with the baselines (full tracing, naive subsampling, the
paper's literal Fig. 1 fill), and writes to ``build/report/``:

* ``REPORT.md`` -- the tables: the paper's own figures per scene, the
  recommendation, the Pareto front, the baselines, the timing measurements
  and fits, the hardware cycle model and its check;
* ``points.csv`` and ``points.json`` -- every point;
* ``recommendation.json`` -- per scene the setting with the fewest rays
  meeting the quality target (``overall``), the best setting the hardware
  builds (``hardware``: refine with the paper's test and the options
  ``stagger``, ``id_bits`` of :data:`contract.HW_OPTIONS`, or refine2d with the
  paper's test, its cell height ``step_y`` and ``id_bits``) and the paper's
  refine (``paper``); ``python -m gen.verilog --from-report FILE --scene NAME``
  reads it, see :func:`gen.report.recommend.load_recommendation`, and ``make
  demo`` shows the hardware entry beside the paper's;
* ``plots/<scene>.png`` -- FLIP and PSNR against rays and wall time;
* ``strips/<scene>.png`` -- reference, interpolated, error map, traced mask
  of the recommended setting.

What is measured and what is modelled: rays, frames and every error metric
are exact for every point (the golden model run on the cached reference
frame; a pixel's colour does not depend on which others are traced). The
tracing wall time is measured (golden model with the real tracer answering
on demand, median of ``--repeats`` runs) on a documented subset per scene,
and modelled for the rest from a per-scene fit
``a * rays + c * off_grid + b * calls`` of those measurements. The hardware frame time is the cycle model of
:mod:`gen.report.hw_cycles`, checked against Amaranth simulations of small frames.

The package, by job: :mod:`~gen.report.config` (what a run needs),
:mod:`~gen.report.study_points` (the study's points and grid),
:mod:`~gen.report.point_eval` and :mod:`~gen.report.baselines` (frames of each
point), :mod:`~gen.report.metrics` and :mod:`~gen.report.metric_pool` (image
errors), :mod:`~gen.report.trace_timing` (tracing-time measurements and fit),
:mod:`~gen.report.hw_cycles` (the hardware cycle model),
:mod:`~gen.report.pareto`, :mod:`~gen.report.hw_builds` (what the hardware
builds) and :mod:`~gen.report.recommend` (the choice),
:mod:`~gen.report.side_by_side` (two settings compared, for ``make demo``),
:mod:`~gen.report.reference_cache` (fully traced frames),
:mod:`~gen.report.phases`, :mod:`~gen.report.run`, :mod:`~gen.report.markdown`,
:mod:`~gen.report.goal_tables`, :mod:`~gen.report.hw_tables` and
:mod:`~gen.report.plots` (one run and its files), :mod:`~gen.report.rebuild`
(the files again from an earlier run's stored results, ``--from-run``), and
:mod:`~gen.report.cli`, the command line (which the package does not import).
"""

from .config import CSV_COLUMNS, ReportConfig
from .run import run_report

__all__ = ["CSV_COLUMNS", "ReportConfig", "run_report"]
