"""What a run of the golden model returns: the frame, the ray set, accounting."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .params import Params

__all__ = ["Accounting", "Result"]


@dataclass(frozen=True)
class Accounting:
    """Statistics of one run (CONTRACT section 3, "Accounting").

    These definitions are the contract for the hardware's statistics ports.

    Attributes
    ----------
    pixels : int
        ``W * H``.
    rays : int
        Rays traced: distinct pixels asked of the trace callback.
    ray_fraction : float
        ``rays / pixels``.
    ok_segments : int
        Number of ``ok()`` tests that returned true. Every such segment had
        its interior filled. A segment with ``x1 - x0 <= 1`` has no interior
        and is never tested, in every mode (so it counts neither here nor in
        ``failed_tests``; ``s = 1`` therefore makes no tests at all).
    failed_tests : int
        Number of ``ok()`` tests that returned false. In ``refine`` mode each
        failed test traces exactly one centre pixel, so ``rays = H *
        len(grid) + failed_tests``.
    pairs : int
        Neighbouring traced pairs: two traced pixels of one row, consecutive
        in the row's traced mask (whatever their distance). Every row has at
        least one traced pixel, so ``pairs = rays - H``.
    pairs_below_1pct, pairs_above_25pct : int
        Pairs whose largest channel difference is ``< 2.55`` (``<= 2``) and
        ``> 63.75`` (``>= 64``): the paper's 1% and 25% of full scale.
    share_below_1pct, share_above_25pct : float or None
        The same as a fraction of ``pairs``; ``None`` when ``pairs == 0``
        (``W = 1``), where the share is undefined.
    depth_histogram : tuple of int or None
        ``refine`` mode only (else ``None``). Grid segments are depth 0, the
        two halves of a depth-``d`` segment are depth ``d + 1``.
        ``depth_histogram[d]`` is the number of OK (filled) segments at depth
        ``d``; the tuple has one entry per depth at which a segment can still
        be tested, ``(s - 1).bit_length()`` entries (``ceil(log2 s)``; none
        for ``s = 1``), zeros included. ``sum(depth_histogram) ==
        ok_segments``.
    failed_depth_histogram : tuple of int or None
        ``refine`` mode only: failed tests by depth, same indexing;
        ``sum(failed_depth_histogram) == failed_tests``.
    steps_per_row : tuple of int or None
        ``variable`` mode only: the step ``s_y`` used for each row ``y``.
    """

    pixels: int
    rays: int
    ray_fraction: float
    ok_segments: int
    failed_tests: int
    pairs: int
    pairs_below_1pct: int
    pairs_above_25pct: int
    share_below_1pct: float | None
    share_above_25pct: float | None
    depth_histogram: tuple[int, ...] | None = None
    failed_depth_histogram: tuple[int, ...] | None = None
    steps_per_row: tuple[int, ...] | None = None

    def as_dict(self) -> dict:
        """Return the accounting as a JSON-able ``dict`` (tuples become lists)."""
        out = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            out[name] = list(value) if isinstance(value, tuple) else value
        return out

    def summary(self) -> str:
        """Return a multi-line human-readable summary."""

        def share(value: float | None) -> str:
            return "n/a" if value is None else f"{100.0 * value:.2f}%"

        lines = [
            f"rays: {self.rays} of {self.pixels} pixels ({100.0 * self.ray_fraction:.2f}%)",
            f"ok segments: {self.ok_segments}, failed tests: {self.failed_tests}",
            f"traced pairs: {self.pairs}; below 1%: {self.pairs_below_1pct} "
            f"({share(self.share_below_1pct)}); above 25%: {self.pairs_above_25pct} "
            f"({share(self.share_above_25pct)})",
        ]
        if self.depth_histogram is not None:
            ok_d = ", ".join(f"{d}: {n}" for d, n in enumerate(self.depth_histogram)) or "none"
            fail_d = ", ".join(f"{d}: {n}" for d, n in enumerate(self.failed_depth_histogram or ())) or "none"
            lines.append(f"ok segments by depth: {ok_d}")
            lines.append(f"failed tests by depth: {fail_d}")
        if self.steps_per_row is not None:
            steps = np.asarray(self.steps_per_row)
            lines.append(
                f"steps per row: min {int(steps.min())}, max {int(steps.max())}, "
                f"mean {float(steps.mean()):.2f}"
            )
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class Result:
    """The output of one run.

    Attributes
    ----------
    frame : numpy.ndarray of uint32, shape (H, W)
        The interpolated frame: traced pixels hold their traced colour,
        every other pixel the fill of the OK segment it lies in.
    traced : numpy.ndarray of bool, shape (H, W)
        The ray set.
    accounting : Accounting
        Statistics of the run.
    params : Params
        The parameters of the run.
    """

    frame: np.ndarray
    traced: np.ndarray
    accounting: Accounting
    params: Params = field(repr=False)

    def as_dict(self) -> dict:
        """Return parameters and accounting as a JSON-able ``dict`` (no arrays)."""
        return {"params": self.params.as_dict(), "accounting": self.accounting.as_dict()}

    def summary(self) -> str:
        """Return a multi-line human-readable summary of the run."""
        p = self.params
        head = (
            f"mode {p.mode}, fill {p.fill}, {p.width}x{p.height}, step {p.step}, eps {p.eps}"
        )
        if p.mode == "variable":
            head += f" (p_lo {p.p_lo}, p_hi {p.p_hi}, s_min {p.s_min}, s_max {p.s_max})"
        return head + "\n" + self.accounting.summary()
