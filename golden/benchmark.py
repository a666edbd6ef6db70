"""Throughput of the golden model on frames traced in advance (printed only).

Run ``python -m golden.benchmark [--size 1024] [--repeat 5] [--modes ...] [--cases ...]``
(pin it to one core with ``taskset -c 0``). Every figure is also printed as a
ratio to ``refine`` on the same case and fill, and at the end each mode's
slowest ratio, flagged when below :data:`MIN_RATIO` (the goal: every mode at
least half as fast as the paper's ``refine``). The frames are synthetic and deterministic:
``smooth`` (a gradient with a few hard-edged discs and some fine noise,
roughly the paper's "medium complexity" mix), and ``noise`` (uniform random
colours, the worst case: every test fails and every pixel is traced).
"""

from __future__ import annotations

import time

import numpy as np

from contract import FILLS

from . import Params, interpolate

__all__ = ["synthetic_frame", "measure", "measure_together", "main", "METHODS", "CASES",
           "MIN_RATIO", "slowest_ratios"]

#: Benchmarked methods: name -> Params options (``docs/METHODS.md`` for those beyond the paper).
METHODS: dict[str, dict] = {
    "refine": {},
    "fixed": {"mode": "fixed"},
    "variable": {"mode": "variable"},
    "refine2d": {"mode": "refine2d"},
    "coherent": {"coherence": 1, "stagger": 1},
    "ids": {"id_bits": 8},
    "contrast": {"test": "contrast"},
    "ctr2d": {"mode": "refine2d", "test": "contrast"},
    "probe2d": {"mode": "refine2d", "probe": 1},
    "recheck2d": {"mode": "refine2d", "recheck": 1},
    "checked2d": {"mode": "refine2d", "probe": 1, "recheck": 1},
    "checked2d+ids": {"mode": "refine2d", "probe": 1, "recheck": 1, "id_bits": 11},
    "edges2d": {"mode": "refine2d", "edges": 1},
    "edges+recheck2d": {"mode": "refine2d", "edges": 1, "recheck": 1},
}


def synthetic_frame(kind: str, width: int, height: int, seed: int = 0) -> np.ndarray:
    """A deterministic test frame of packed colours.

    Parameters
    ----------
    kind : {'smooth', 'noise'}
        The frame's content (see the module docstring).
    width, height : int
        Frame size.
    seed : int
        Seed of the random parts.

    Returns
    -------
    numpy.ndarray of uint32, shape (height, width)
    """
    rng = np.random.default_rng(seed)
    if kind == "noise":
        return rng.integers(0, 1 << 24, size=(height, width), dtype=np.uint32)
    if kind != "smooth":
        raise ValueError(f"kind must be 'smooth' or 'noise', got {kind!r}")
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    rgb = np.stack([255 * xx / max(1, width - 1), 255 * yy / max(1, height - 1),
                    128 + 64 * np.sin(xx / 37.0) * np.cos(yy / 53.0)], axis=-1)
    for _ in range(12):
        cx, cy = rng.uniform(0, width), rng.uniform(0, height)
        r = rng.uniform(0.03, 0.15) * min(width, height)
        inside = (xx - cx) ** 2 + (yy - cy) ** 2 < r * r
        rgb[inside] = rng.uniform(0, 255, size=3)
    rgb += rng.normal(0.0, 0.7, size=rgb.shape)
    rgb = np.clip(np.rint(rgb), 0, 255).astype(np.uint32)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]


def measure(frame: np.ndarray, params: Params, repeat: int, ids: np.ndarray | None = None
            ) -> tuple[float, float]:
    """Best-of-``repeat`` throughput of :func:`golden.interpolate`.

    The time is the process's CPU time (``time.process_time``), so other
    processes sharing the core inflate it less than wall time.

    Returns
    -------
    mpix_per_s, ray_fraction : float
    """
    return measure_together(frame, [params], repeat, ids)[0]


def measure_together(frame: np.ndarray, params: list[Params], repeat: int,
                     ids: np.ndarray | None = None) -> list[tuple[float, float]]:
    """:func:`measure` of several runs of one frame, their repeats taken in turns.

    Each round times every run once, so a burst of load on the shared machine
    slows one round of all of them rather than every repeat of one: the
    ratios of their best times are steadier than from one run after another.
    """
    best = [float("inf")] * len(params)
    results = [interpolate(frame, p, ids=ids if p.id_bits else None)  # warm-up (compiled
               for p in params]                                     # walks load their cache)
    for _ in range(repeat):
        for k, p in enumerate(params):
            t0 = time.process_time()
            results[k] = interpolate(frame, p, ids=ids if p.id_bits else None)
            best[k] = min(best[k], time.process_time() - t0)
    return [(p.pixels / t / 1e6, r.accounting.ray_fraction)
            for p, t, r in zip(params, best, results)]


#: Benchmark cases: name -> (frame kind, step, eps); each runs with both fills.
CASES: dict[str, tuple[str, int, int]] = {
    "smooth-s4-e8": ("smooth", 4, 8),
    "smooth-s8-e8": ("smooth", 8, 8),
    "smooth-s16-e16": ("smooth", 16, 16),
    "noise-s8-e0": ("noise", 8, 0),
    "smooth-s8-e256": ("smooth", 8, 256),
}

#: The speed every mode must keep: this share of the Mpixel/s of ``refine`` on the same case.
MIN_RATIO = 0.5


def slowest_ratios(speeds: dict[tuple[str, str, str], float]) -> dict[str, tuple[float, str, str]]:
    """Per mode, its slowest Mpixel/s over ``refine``'s on the same case and fill.

    Parameters
    ----------
    speeds : dict
        ``(mode, case, fill) -> Mpixel/s``; ``refine`` measured on every case and fill given.

    Returns
    -------
    dict
        ``mode -> (ratio, case, fill)`` of its slowest case, for every mode but ``refine``.
    """
    out: dict[str, tuple[float, str, str]] = {}
    for (mode, case, fill), mpix in speeds.items():
        if mode == "refine":
            continue
        ratio = mpix / speeds[("refine", case, fill)]
        if mode not in out or ratio < out[mode][0]:
            out[mode] = (ratio, case, fill)
    return out


def main(argv: list[str] | None = None) -> int:
    """Print Mpixel/s for several modes and settings, each as a ratio to ``refine`` on the same
    case, and per mode the slowest ratio (flagged below :data:`MIN_RATIO`); exit status 0, 2
    with one ``error:`` line on a bad argument, 130 on Ctrl-C."""
    from cmdline import guarded

    return guarded(_main)(argv)


def _main(argv):
    from cmdline import ArgumentParser, int_in, name_list
    from contract import MAX_SIDE

    ap = ArgumentParser(prog="python -m golden.benchmark", description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int_in(1, MAX_SIDE, "--size"), default=1024,
                    help=f"frame width and height, 1..{MAX_SIDE} (default 1024)")
    ap.add_argument("--repeat", type=int_in(1, 1000, "--repeat"), default=5,
                    help="runs per figure, 1..1000, the fastest counts (default 5)")
    ap.add_argument("--modes", type=name_list(METHODS, "--modes"), default=list(METHODS),
                    help=f"comma-separated, of {', '.join(METHODS)} (default all; refine, "
                         f"which the ratios are to, is always measured)")
    ap.add_argument("--cases", type=name_list(CASES, "--cases"), default=list(CASES),
                    help=f"comma-separated, of {', '.join(CASES)} (default all; each with both "
                         f"fills)")
    args = ap.parse_args(argv)
    modes = ["refine"] + [m for m in args.modes if m != "refine"]
    n = args.size
    frames = {k: synthetic_frame(k, n, n) for k in ("smooth", "noise")}
    ids = {k: (f >> 20).astype(np.uint16) for k, f in frames.items()}  # 16 colour classes
    speeds: dict[tuple[str, str, str], float] = {}
    width = max(len(m) for m in modes)
    for case in args.cases:               # case by case, the modes in turns (measure_together)
        kind, step, eps = CASES[case]
        for fill in FILLS:
            runs = [Params(width=n, height=n, step=step, eps=eps, fill=fill, **METHODS[mode])
                    for mode in modes]
            for mode, (mpix, frac) in zip(modes, measure_together(frames[kind], runs,
                                                                  args.repeat, ids[kind])):
                speeds[(mode, case, fill)] = mpix
                ratio = mpix / speeds[("refine", case, fill)]
                print(f"{mode:{width}s} {kind:6s} {n}x{n} s={step:2d} eps={eps:3d} {fill:7s}: "
                      f"{mpix:7.2f} Mpixel/s  rays {100 * frac:6.2f}%  {ratio:5.2f} x refine",
                      flush=True)
    print(f"slowest ratio to refine on the same case and fill ({len(args.cases)} cases x "
          f"{len(FILLS)} fills; the goal is >= {MIN_RATIO}):")
    for mode, (ratio, case, fill) in slowest_ratios(speeds).items():
        flag = "  BELOW HALF" if ratio < MIN_RATIO else ""
        print(f"  {mode:{width}s} {ratio:5.2f}  ({case} {fill}){flag}")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
