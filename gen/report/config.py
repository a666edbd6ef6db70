"""What one run of the image-quality study needs: :class:`ReportConfig`, and the CSV columns."""

from __future__ import annotations

from pathlib import Path

__all__ = ["CSV_COLUMNS", "ReportConfig"]

#: Columns of ``points.csv``, in order.
CSV_COLUMNS = (
    "key", "scene", "method", "variant", "fill", "step", "eps", "step_y", "coherence",
    "stagger", "id_bits", "test", "probe", "recheck", "edges", "width", "height", "rays",
    "ray_fraction",
    "ok_segments", "failed_tests", "trace_calls", "off_grid_rays", "psnr_db", "ssim", "flip_mean",
    "max_channel_error", "mean_abs_error", "share_over_1pct", "share_over_25pct",
    "trace_seconds", "model_seconds", "wall_seconds", "time_source", "hw_cycles",
    "hw_frame_ms", "hw_frame_ms_r1", "pairs_share_below_1pct", "pairs_share_above_25pct",
    "frame_hash", "same_frame_as",
)


class ReportConfig:
    """Everything one report run needs (validated by the CLI parser or here).

    Parameters
    ----------
    scenes : list of gen.reference_cache.SceneSpec
    grid : gen.report.study_points.SweepGrid
    width, height : int
    out : pathlib.Path
    cache : pathlib.Path
    target : gen.recommend.QualityTarget
    repeats : int
        Runs per tracing-time measurement (median taken), 1..50.
    timing : bool
        Measure the tracing subset (else every wall time is modelled from a
        single measured full render per scene).
    jobs : int
        Metric worker processes, 0..16 (0: in this process).
    tracer_rate : float
        Rays per clock for the hardware estimate, ``(0, 1]``.
    hw_sim : bool
        Re-run the Amaranth cycle check.
    progress : bool
        Show a progress bar.
    encoding : str

    Attributes
    ----------
    cache_also : tuple of pathlib.Path
        Folders searched for a cached reference before ``cache`` (read only;
        the command line stages ``OUT`` and reads the last run's ``OUT/cache``).
    shown_out : pathlib.Path
        The output folder as messages name it (``out`` unless staged).
    argv : list
        The command line, for the report's *Reproduce* section.
    rebuilt_from : list or None
        The command line of a rebuild from stored results (``--from-run``;
        :mod:`gen.report.rebuild`), which *Reproduce* gives too; None for a run.
    scheduler : str or None
        Address of a Dask scheduler (``--scheduler``): the sweep's point
        evaluations run on its cluster; ``None`` (default): ``jobs`` local
        processes.
    """

    def __init__(self, scenes, grid, width=512, height=512, out=Path("build/report"),
                 cache=None, target=None, repeats=3, timing=True, jobs=2,
                 tracer_rate=None, hw_sim=True, progress=True, encoding="srgb") -> None:
        from .hw_cycles import DEFAULT_TRACER_RATE
        from .recommend import QualityTarget

        if not scenes:
            raise ValueError("scenes must name at least one scene")
        names = [s.name for s in scenes]
        if len(set(names)) != len(names):
            raise ValueError(f"scene names must be distinct, got {names}")
        self.scenes = list(scenes)
        self.grid = grid
        self.width, self.height = int(width), int(height)
        self.out = Path(out)
        self.cache = Path(cache) if cache is not None else self.out / "cache"
        self.target = target if target is not None else QualityTarget()
        if not isinstance(repeats, int) or not 1 <= repeats <= 50:
            raise ValueError(f"repeats must be an integer in 1..50, got {repeats!r}")
        self.repeats = repeats
        self.timing = bool(timing)
        if not isinstance(jobs, int) or not 0 <= jobs <= 16:
            raise ValueError(f"jobs must be an integer in 0..16, got {jobs!r}")
        self.jobs = jobs
        self.tracer_rate = DEFAULT_TRACER_RATE if tracer_rate is None else float(tracer_rate)
        if not 0 < self.tracer_rate <= 1:
            raise ValueError(f"tracer_rate must be in (0, 1] rays per clock, got {tracer_rate!r}")
        self.hw_sim = bool(hw_sim)
        self.progress = bool(progress)
        self.encoding = encoding
        self.argv: list = []
        self.rebuilt_from: list | None = None
        self.scheduler: str | None = None
        self.cache_also: tuple = ()
        self.shown_out = self.out
