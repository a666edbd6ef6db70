"""Quick comparison of the methods beyond the paper with the paper's refine (printed only).

Run ``python -m golden.compare_methods [--size 512] [--cache build/compare]``.
Each scene is traced fully once (colours and ID words, cached as ``.npz``);
every method then runs on the frame with :func:`golden.interpolate`. For each
method the table gives, among a small grid of its settings, the one with the
fewest pixels off by more than 25% whose rays do not exceed those of the
paper's ``refine`` at the reference setting (``s = 8, eps = 8``, linear
fill): the comparison at equal (or fewer) rays. ">1%" and ">25%" are the
shares of pixels whose largest channel error is above 2.55 and above 63.75.
The full study (Pareto fronts, FLIP, wall time) is ``gen.report``'s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import Params, interpolate

__all__ = ["SCENES", "METHODS", "render", "error_shares", "main"]

#: Scenes compared.
SCENES: tuple[str, ...] = ("cornell", "spheres", "thin", "gradient")

#: Methods: name -> (Params options, grid of (step, eps, extra options)).
METHODS: dict[str, tuple[dict, list]] = {
    "refine (paper)": ({}, [(s, e, {}) for s in (4, 6, 8, 12, 16) for e in (4, 8, 16, 32)]),
    "refine+stagger": ({"stagger": 1}, [(s, e, {}) for s in (4, 6, 8, 12, 16) for e in (4, 8, 16, 32)]),
    "coherent": ({"coherence": 1}, [(s, e, {}) for s in (6, 8, 12, 16) for e in (4, 8, 16, 32)]),
    "coherent+stagger": ({"coherence": 1, "stagger": 1},
                         [(s, e, {}) for s in (6, 8, 12, 16) for e in (4, 8, 16, 32)]),
    "refine+ids8": ({"id_bits": 8}, [(s, e, {}) for s in (6, 8, 12, 16) for e in (4, 8, 16, 32)]),
    "refine+ids11": ({"id_bits": 11}, [(s, e, {}) for s in (6, 8, 12, 16) for e in (4, 8, 16, 32)]),
    "coherent+stagger+ids11": ({"coherence": 1, "stagger": 1, "id_bits": 11},
                               [(s, e, {}) for s in (8, 12, 16) for e in (4, 8, 16, 32)]),
    "refine2d": ({"mode": "refine2d"},
                 [(s, e, {"step_y": sy}) for s in (8, 16) for sy in (4, 8, 16) for e in (4, 8, 16, 32)]),
    "refine2d+ids11": ({"mode": "refine2d", "id_bits": 11},
                       [(s, e, {"step_y": sy}) for s in (8, 16) for sy in (4, 8, 16) for e in (4, 8, 16)]),
    "refine+contrast": ({"test": "contrast"},
                        [(s, e, {}) for s in (2, 4, 6, 8, 12, 16) for e in (4, 8, 16, 32, 64)]),
    "coherent+stagger+contrast": ({"coherence": 1, "stagger": 1, "test": "contrast"},
                                  [(s, e, {}) for s in (6, 8, 12, 16) for e in (4, 8, 16, 32, 64)]),
    "refine2d+contrast": ({"mode": "refine2d", "test": "contrast"},
                          [(s, e, {"step_y": 8}) for s in (8, 16) for e in (8, 16, 32, 64)]),
}


def render(scene: str, size: int, cache: Path, height: int | None = None
           ) -> tuple[np.ndarray, np.ndarray]:
    """Full frame and ID words of a built-in scene, ``size`` x ``height`` (default square),
    cached in ``cache``."""
    height = size if height is None else height
    path = cache / (f"{scene}_{size}.npz" if height == size else f"{scene}_{size}x{height}.npz")
    if path.exists():
        data = np.load(path)
        return data["frame"], data["ids"]
    from tracer import Tracer, scenes

    frame, ids = Tracer(scenes.build(scene), size, height).render_ids()
    from cmdline import replacing

    cache.mkdir(parents=True, exist_ok=True)
    with replacing(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, frame=frame, ids=ids)
    return frame, ids


def error_shares(reference: np.ndarray, image: np.ndarray) -> tuple[float, float]:
    """Shares of pixels whose largest channel error is above 2.55 and above 63.75."""
    a = reference.astype(np.int64)
    b = image.astype(np.int64)
    err = np.zeros(a.shape, dtype=np.int64)
    for sh in (16, 8, 0):
        err = np.maximum(err, np.abs(((a >> sh) & 0xFF) - ((b >> sh) & 0xFF)))
    return float(np.mean(err > 2.55)), float(np.mean(err > 63.75))


def _evaluate(frame, ids, options, step, eps, extra):
    H, W = frame.shape
    p = Params(W, H, step, eps, "linear", **options, **extra)
    res = interpolate(frame, p, ids=ids if p.id_bits else None)
    over1, over25 = error_shares(frame, res.frame)
    return res.accounting.ray_fraction, over1, over25


def main(argv: list[str] | None = None) -> int:
    """Print, per scene, each method's best setting at no more rays than the paper's; exit status
    0, 2 with one ``error:`` line on a bad argument or cache folder, 130 on Ctrl-C."""
    from cmdline import guarded

    return guarded(_main)(argv)


def _main(argv):
    from cmdline import ArgumentParser, check_path, int_in, name_list

    ap = ArgumentParser(prog="python -m golden.compare_methods",
                        description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int_in(16, 2048, "--size"), default=512,
                    help="frame width and height, 16..2048 (default 512)")
    ap.add_argument("--cache", default="build/compare",
                    help="folder of the traced frames, kept between runs (default build/compare)")
    ap.add_argument("--scenes", type=name_list(SCENES, "--scenes"), default=list(SCENES),
                    help=f"comma-separated, of {', '.join(SCENES)} (default all)")
    args = ap.parse_args(argv)
    cache = check_path(args.cache, "--cache")
    print("| scene | method | setting | rays | >1% | >25% |")
    print("|---|---|---|---|---|---|")
    for scene in args.scenes:
        frame, ids = render(scene, args.size, cache)
        budget, o1, o25 = _evaluate(frame, ids, {}, 8, 8, {})
        print(f"| {scene} | refine (paper), reference | s=8 eps=8 | {100 * budget:.1f}% | "
              f"{100 * o1:.2f}% | {100 * o25:.2f}% |")
        for name, (options, grid) in METHODS.items():
            best = None
            for step, eps, extra in grid:
                rays, over1, over25 = _evaluate(frame, ids, options, step, eps, extra)
                if rays <= budget and (best is None or (over25, over1) < best[1:3]):
                    best = (rays, over25, over1, step, eps, extra)
            if best is None:
                print(f"| {scene} | {name} | (none within {100 * budget:.1f}% rays) | | | |")
                continue
            rays, over25, over1, step, eps, extra = best
            setting = " ".join([f"s={step}", f"eps={eps}"] + [f"{k}={v}" for k, v in extra.items()])
            print(f"| {scene} | {name} | {setting} | {100 * rays:.1f}% | {100 * over1:.2f}% | "
                  f"{100 * over25:.2f}% |", flush=True)
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
