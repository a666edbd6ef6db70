"""Rays each method needs at the visible-error target, the paper's refine beside (printed only).

Run ``python -m golden.target_rays [--size 1024x768] [--scenes cornell,thin,...]
[--relax 5] [--cache build/compare]``. Each scene is traced fully once (cached);
for every method and step the largest ``eps`` in 1..64 whose frame meets the
target (at most 0.1% of pixels off by more than 1% and 0.01% off by more than
25%, both times ``--relax``) is found by bisection (the error rises with ``eps``
on these scenes; the search assumes it), and the fewest rays over the steps and
fills is the method's. The table gives the paper's refine, each method, and
the ratio of the best method's rays to the paper's (to full tracing where the
paper's refine never meets the target). The full study is ``gen.report``'s.
"""

from __future__ import annotations


from . import Params, interpolate
from .compare_methods import error_shares, render

__all__ = ["PAPER", "METHODS", "target_rays", "main"]

_ROW_STEPS = (2, 3, 4, 6, 8, 12, 16)
#: The paper's refine: both fills, steps 2..16.
PAPER: list[dict] = [{"step": s, "fill": f} for f in ("average", "linear") for s in _ROW_STEPS]
_CELLS = ((4, 2), (8, 4), (16, 4), (16, 8), (16, 16), (32, 8), (32, 16), (64, 16))
#: Methods beyond the paper: name -> settings tried (linear fill).
METHODS: dict[str, list[dict]] = {
    "refine2d": [{"mode": "refine2d", "step": s, "step_y": sy} for s, sy in _CELLS],
    "refine2d+recheck": [{"mode": "refine2d", "step": s, "step_y": sy, "recheck": 1}
                         for s, sy in _CELLS],
    "refine2d+probe+recheck": [{"mode": "refine2d", "step": s, "step_y": sy, "probe": 1,
                                "recheck": 1} for s, sy in _CELLS],
    "refine2d+edges": [{"mode": "refine2d", "step": s, "step_y": sy, "edges": 1}
                       for s, sy in _CELLS],
    "refine2d+edges+recheck": [{"mode": "refine2d", "step": s, "step_y": sy, "edges": 1,
                                "recheck": 1} for s, sy in _CELLS],
}


def target_rays(frame, ids, settings: list[dict], relax: float = 1.0):
    """Fewest rays (fraction) over ``settings`` at the target, with the setting and its eps.

    Returns
    -------
    tuple (ray_fraction, setting, eps) or None
        ``None`` when no setting meets the target at ``eps = 1``.
    """
    H, W = frame.shape
    best = None
    for setting in settings:
        opts = {"fill": "linear", **setting}
        seen = {}

        def meets(eps):
            if eps not in seen:
                p = Params(width=W, height=H, eps=eps, **opts)
                res = interpolate(frame, p, ids=ids if p.id_bits else None)
                over1, over25 = error_shares(frame, res.frame)
                seen[eps] = (res.accounting.ray_fraction,
                             over1 <= 0.001 * relax and over25 <= 0.0001 * relax)
            return seen[eps][1]

        lo, hi = 1, 64
        if not meets(lo):
            continue
        if meets(hi):
            lo = hi
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if meets(mid) else (lo, mid)
        rays = seen[lo][0]
        if best is None or rays < best[0]:
            best = (rays, opts, lo)
    return best


def main(argv: list[str] | None = None) -> int:
    """Print the table: scene, the paper's refine, the best method, the ratio; exit status 0,
    2 with one ``error:`` line on a bad argument or cache folder, 130 on Ctrl-C."""
    from cmdline import guarded

    return guarded(_main)(argv)


def _main(argv) -> int:
    from cmdline import ArgumentParser, check_path, name_list, real_in, size

    from tracer import scenes

    ap = ArgumentParser(prog="python -m golden.target_rays", description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=size, default=(1024, 768),
                    help="frame WxH, each side 1..8192 (default 1024x768)")
    ap.add_argument("--scenes", type=name_list(scenes.ALL_SCENE_NAMES, "--scenes"),
                    default=["cornell", "thin", "duck", "soccerball", "spheres"],
                    help="comma-separated scenes, built in or pybullet_data meshes "
                         "(default cornell,thin,duck,soccerball,spheres)")
    ap.add_argument("--relax", type=real_in(1.0, 100.0, "--relax"), default=1.0,
                    help="multiply both bounds of the target, 1..100 (default 1)")
    ap.add_argument("--cache", default="build/compare",
                    help="folder of the traced frames, kept between runs (default build/compare)")
    args = ap.parse_args(argv)
    cache = check_path(args.cache, "--cache")
    names = list(METHODS)
    print("| scene | paper's refine | " + " | ".join(names) + " | best / paper |")
    print("|---" * (len(names) + 3) + "|")

    def show(found):
        if found is None:
            return "never"
        rays, opts, eps = found
        keys = ", ".join(f"{k}={v}" for k, v in opts.items()
                         if k not in ("mode", "recheck", "probe", "edges"))
        return f"{100 * rays:.2f}% ({keys}, eps={eps})"

    for scene in args.scenes:
        frame, ids = render(scene, args.size[0], cache, args.size[1])
        paper = target_rays(frame, ids, PAPER, args.relax)
        found = [target_rays(frame, ids, METHODS[name], args.relax) for name in names]
        rays = [f[0] for f in found if f is not None]
        # a scene the paper's refine never meets: the ratio is to full tracing
        ratio = min(rays) / (paper[0] if paper else 1.0) if rays else float("nan")
        print(f"| {scene} | {show(paper)} | " + " | ".join(show(f) for f in found)
              + f" | {ratio:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
