"""Command line of the image-quality study: ``python -m gen.report`` (``make report``)."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["build_parser", "main"]

#: The files of the report in ``-o`` (beside plots/, strips/ and the reference cache).
_FILES = ("REPORT.md", "points.csv", "points.json", "recommendation.json", "run.json")


def build_parser():
    """The argument parser of ``python -m gen.report``."""
    from cmdline import ArgumentParser, endpoint, int_in, int_list, name_list, real_in, size
    from contract import ENCODINGS, MAX_EPS, MAX_STEP
    from tracer.scenes import ALL_SCENE_NAMES, SCENE_NAMES

    from .recommend import DEFAULT_SHARE_OVER_1PCT, DEFAULT_SHARE_OVER_25PCT

    from .study_points import DEFAULT_EPS, DEFAULT_FILLS, DEFAULT_MODES, DEFAULT_STEPS, MODEL_METHODS

    p = ArgumentParser(prog="python -m gen.report",
                       description="Image error against run time: sweep, tables, plots, "
                                   "recommendation (build/report/).")
    default_scenes = list(SCENE_NAMES) + ["duck", "soccerball"]
    p.add_argument("--scenes", type=name_list(ALL_SCENE_NAMES, "--scenes"), default=default_scenes,
                   help=f"scenes, from {','.join(ALL_SCENE_NAMES)} (the last three are real meshes "
                        f"of pybullet_data; default: {','.join(default_scenes)})")
    p.add_argument("--mesh", type=Path, action="append", default=[],
                   help="a mesh file to add as a scene (repeatable)")
    sizes = p.add_mutually_exclusive_group()
    sizes.add_argument("--size", type=size, default=(512, 512), help="WxH (default 512x512)")
    sizes.add_argument("--hires", action="store_const", dest="size", const=(1024, 1024),
                      help="1024x1024 (about 4x the run time)")
    p.add_argument("--modes", type=name_list(MODEL_METHODS, "--modes"), default=list(DEFAULT_MODES))
    p.add_argument("--fills", type=name_list(DEFAULT_FILLS, "--fills"), default=list(DEFAULT_FILLS))
    p.add_argument("--steps", type=int_list(2, MAX_STEP, "--steps"), default=list(DEFAULT_STEPS),
                   help=f"grid steps, each 2..{MAX_STEP}: e.g. 2-8 (default) or 3,5")
    p.add_argument("--eps", type=int_list(0, MAX_EPS, "--eps"), default=list(DEFAULT_EPS),
                   help=f"tolerances, each 0..{MAX_EPS} (default 1,2,4,8,16,32,64)")
    p.add_argument("--no-baselines", action="store_true", help="leave out naive and Fig. 1 literal")
    p.add_argument("--no-beyond", action="store_true",
                   help="leave out the variants beyond the paper (coherence, stagger, id_bits, "
                        "refine2d step_y, the contrast test; docs/METHODS.md)")
    p.add_argument("--literal-eps", type=int_list(0, MAX_EPS, "--literal-eps"), default=None,
                   help=f"tolerances of the Fig. 1 literal baseline, each 0..{MAX_EPS} (default: "
                        f"the middle --eps)")
    p.add_argument("--repeats", type=int_in(1, 50, "--repeats"), default=3,
                   help="runs per measured tracing time, 1..50, median taken (default 3)")
    p.add_argument("--no-timing", action="store_true",
                   help="measure only the full render per scene (model the rest from it)")
    p.add_argument("--jobs", type=int_in(0, 16, "--jobs"), default=2,
                   help="metric worker processes, 0..16 (default 2; 0 = in this process)")
    p.add_argument("--scheduler", type=endpoint("--scheduler"), default=None, metavar="ADDRESS",
                   help="a Dask scheduler, tcp://HOST:PORT (e.g. tcp://host:8786; tried before "
                        "any work): the point evaluations run on its cluster instead of --jobs "
                        "local processes")
    p.add_argument("--tracer-rate", type=real_in(0.0, 1.0, "--tracer-rate", open_lo=True), default=None,
                   help="rays per clock of the tracer for the hardware estimate, in (0, 1] "
                        "(default 0.05)")
    p.add_argument("--no-hw-sim", action="store_true", help="skip the Amaranth cycle check")
    p.add_argument("--target-share1", type=real_in(0.0, 100.0, "--target-share1"),
                   default=100 * DEFAULT_SHARE_OVER_1PCT,
                   help="largest percentage of pixels off by more than 1%%, in [0, 100] (largest "
                        f"channel error > 2.55; default {100 * DEFAULT_SHARE_OVER_1PCT:g})")
    p.add_argument("--target-share25", type=real_in(0.0, 100.0, "--target-share25"),
                   default=100 * DEFAULT_SHARE_OVER_25PCT,
                   help="largest percentage of pixels off by more than 25%%, in [0, 100] (> 63.75; "
                        "default "
                        f"{100 * DEFAULT_SHARE_OVER_25PCT:g})")
    p.add_argument("--target-flip", type=real_in(0.0, 1.0, "--target-flip"), default=None,
                   help="largest mean FLIP, in [0, 1] (default: no bound; FLIP is reported beside "
                        "the target)")
    p.add_argument("--target-psnr", type=real_in(0.0, 200.0, "--target-psnr"), default=None,
                   help="smallest PSNR in dB, in [0, 200] (default: no bound)")
    p.add_argument("--target-ssim", type=real_in(-1.0, 1.0, "--target-ssim"), default=None,
                   help="smallest SSIM, in [-1, 1] (default: no bound)")
    p.add_argument("--encoding", choices=ENCODINGS, default="srgb")
    p.add_argument("-o", "--out", default="build/report",
                   help="output folder (default build/report); written all at once at the end, "
                        "nothing of it on an error")
    p.add_argument("--cache", default=None,
                   help="a reference cache kept between runs, written as references are rendered "
                        "(default OUT/cache, written with the rest of OUT)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--from-run", default=None, metavar="DIR",
                   help="no sweep: write REPORT.md, recommendation.json, plots and strips again "
                        "from the points.json and run.json of an earlier run in DIR (its scenes, "
                        "--size and grid flags must be given as they were: a grid point the run "
                        "lacks is refused, unless --complete-grid; the references come from "
                        "--cache or DIR/cache)")
    p.add_argument("--complete-grid", action="store_true",
                   help="with --from-run: evaluate the points of the grid the earlier run lacks "
                        "(rays, frames and errors as in a sweep; their tracing time from the "
                        "run's fit) instead of refusing them")
    return p


def _config(args, out, cache, cache_also):
    """The :class:`ReportConfig` of parsed arguments (a bad mesh or setting raises here)."""
    from .config import ReportConfig
    from .recommend import QualityTarget
    from .reference_cache import SceneSpec
    from .study_points import SweepGrid

    specs = [SceneSpec(n) for n in args.scenes] + [SceneSpec.from_mesh(m) for m in args.mesh]
    for s in specs:
        if s.mesh is not None:
            s.build()  # a bad mesh file fails here, with the tracer's message
    grid = SweepGrid(args.modes, args.fills, args.steps, args.eps, not args.no_baselines,
                     args.literal_eps, not args.no_beyond)
    target = QualityTarget(flip_max=args.target_flip,
                           share_over_25pct_max=args.target_share25 / 100.0,
                           share_over_1pct_max=args.target_share1 / 100.0,
                           psnr_min=args.target_psnr, ssim_min=args.target_ssim)
    w, h = args.size
    cfg = ReportConfig(specs, grid, w, h, out, cache, target, args.repeats,
                       not args.no_timing, args.jobs, args.tracer_rate, not args.no_hw_sim,
                       not args.no_progress, args.encoding)
    cfg.cache_also = tuple(cache_also)
    cfg.scheduler = None if args.scheduler is None else args.scheduler[0]
    cfg.complete_grid = args.complete_grid
    return cfg


def _main(argv):
    from cmdline import CommandError, Outputs, check_reachable

    from .rebuild import RebuildError, rebuild_report
    from .run import run_report

    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    source = None if args.from_run is None else Path(args.from_run)
    if source is not None and not source.is_dir():
        raise CommandError(f"--from-run {args.from_run!r} is not a folder (give the -o folder "
                           f"of an earlier python -m gen.report run)")
    if args.complete_grid and source is None:
        raise CommandError("--complete-grid goes with --from-run DIR")
    if args.scheduler is not None:
        check_reachable(args.scheduler[1], args.scheduler[2], f"--scheduler {args.scheduler[0]}")
    with Outputs() as outputs:
        out = outputs.folder(args.out, "-o", _FILES)
        staged = outputs.stage(out, folder=True)
        if args.cache is None:
            cache, also = staged / "cache", [out / "cache"] + ([source / "cache"] if source else [])
        else:
            cache, also = outputs.claim(args.cache, "--cache"), []
        try:
            cfg = _config(args, staged, cache, also)
        except (ValueError, TypeError, OSError) as exc:
            raise CommandError(str(exc)) from None
        cfg.argv = argv
        cfg.shown_out = Path(out)
        if source is None:
            run_report(cfg)
        else:
            try:
                rebuild_report(cfg, source)
            except RebuildError as exc:
                raise CommandError(str(exc)) from None
        outputs.commit()
    return 0


def main(argv: list | None = None) -> int:
    """Entry point; returns the exit code (2 with one ``error:`` line on bad arguments, a bad
    mesh or an unusable output folder)."""
    from cmdline import guarded

    return guarded(_main)(argv)


if __name__ == "__main__":
    sys.exit(main())
