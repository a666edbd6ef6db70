"""The points of the error-against-run-time sweep (``python -m gen.report``).

A :class:`SweepPoint` is one setting evaluated on one scene: a model point
(``method`` is a golden-model mode: ``refine``, ``fixed`` or ``variable``)
or a baseline:

* ``full`` -- every pixel traced: the reference (zero error, all rays);
* ``naive`` -- naive subsampling: trace every ``s``-th pixel of a row (and
  the last one) and fill every segment linearly, without any test;
* ``fig1_literal`` -- the paper's Fig. 1 taken literally: the fixed-step
  walk, but ``ColAvrg`` is written over the ``s + 1`` pixels of an OK
  segment, its traced end pixels (and traced pixels inside it) included.

A :class:`SweepGrid` is the cross product the issue asks for (modes x fills
x steps x tolerances) plus the baselines at every step (``fig1_literal`` at
the tolerances of ``literal_eps``).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

from contract import FILLS, MODES

__all__ = [
    "MODEL_METHODS",
    "BASELINE_METHODS",
    "METHODS",
    "DEFAULT_STEPS",
    "DEFAULT_EPS",
    "DEFAULT_MODES",
    "DEFAULT_FILLS",
    "SweepPoint",
    "SweepGrid",
]

#: Golden-model modes.
MODEL_METHODS: tuple[str, ...] = MODES
#: Baselines (see the module docstring).
BASELINE_METHODS: tuple[str, ...] = ("full", "naive", "fig1_literal")
#: Every method a point can have.
METHODS: tuple[str, ...] = MODEL_METHODS + BASELINE_METHODS
#: Steps of the default sweep, ``s = 2..8``.
DEFAULT_STEPS: tuple[int, ...] = tuple(range(2, 9))
#: Tolerances of the default sweep.
DEFAULT_EPS: tuple[int, ...] = (1, 2, 4, 8, 16, 32, 64)
#: Modes of the default sweep.
DEFAULT_MODES: tuple[str, ...] = MODEL_METHODS
#: Fills of the default sweep.
DEFAULT_FILLS: tuple[str, ...] = FILLS

#: The fill each baseline uses (fixed by its definition).
_BASELINE_FILL = {"full": "none", "naive": "linear", "fig1_literal": "colavrg"}


@dataclass(frozen=True)
class SweepPoint:
    """One setting on one scene.

    Parameters
    ----------
    scene : str
        Scene name (a built-in scene or the stem of a mesh file).
    method : str
        One of :data:`METHODS`.
    fill : str
        ``average`` or ``linear`` for model points; for baselines the fill
        of the baseline's definition (``none``, ``linear``, ``colavrg``).
    step : int
        ``s``, 1..64 (``1`` for ``full``).
    eps : int or None
        Tolerance 0..256; ``None`` for ``full`` and ``naive`` (no test).

    Raises
    ------
    ValueError
        If a field is out of range or does not fit the method.
    TypeError
        If ``step`` or ``eps`` is not an integer.
    """

    scene: str
    method: str
    fill: str
    step: int
    eps: int | None

    def __post_init__(self) -> None:
        if not isinstance(self.scene, str) or not self.scene:
            raise ValueError(f"scene must be a non-empty string, got {self.scene!r}")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if isinstance(self.step, bool) or not isinstance(self.step, numbers.Integral):
            raise TypeError(f"step must be an integer in 1..64, got {self.step!r}")
        if not 1 <= int(self.step) <= 64:
            raise ValueError(f"step must be in 1..64, got {self.step}")
        if self.method in MODEL_METHODS:
            if self.fill not in DEFAULT_FILLS:
                raise ValueError(
                    f"fill of a {self.method} point must be one of {DEFAULT_FILLS}, got {self.fill!r}"
                )
        elif self.fill != _BASELINE_FILL[self.method]:
            raise ValueError(
                f"fill of a {self.method} point must be {_BASELINE_FILL[self.method]!r}, "
                f"got {self.fill!r}"
            )
        needs_eps = self.method in MODEL_METHODS or self.method == "fig1_literal"
        if needs_eps:
            if isinstance(self.eps, bool) or not isinstance(self.eps, numbers.Integral):
                raise TypeError(f"eps of a {self.method} point must be an integer in 0..256, "
                                f"got {self.eps!r}")
            if not 0 <= int(self.eps) <= 256:
                raise ValueError(f"eps must be in 0..256, got {self.eps}")
        elif self.eps is not None:
            raise ValueError(f"eps of a {self.method} point must be None (no test), got {self.eps!r}")
        if self.method == "full" and self.step != 1:
            raise ValueError(f"step of a full point must be 1, got {self.step}")

    @property
    def is_baseline(self) -> bool:
        """Whether the point is a baseline rather than a golden-model mode."""
        return self.method in BASELINE_METHODS

    @property
    def key(self) -> str:
        """A unique, readable identifier, e.g. ``cornell/refine/linear/s5/e8``."""
        eps = "-" if self.eps is None else str(self.eps)
        return f"{self.scene}/{self.method}/{self.fill}/s{self.step}/e{eps}"

    @property
    def label(self) -> str:
        """The setting without the scene, e.g. ``refine linear s=5 eps=8``."""
        if self.method == "full":
            return "full tracing"
        eps = "" if self.eps is None else f" eps={self.eps}"
        return f"{self.method} {self.fill} s={self.step}{eps}"

    def as_dict(self) -> dict:
        """The fields as a JSON-able ``dict``."""
        return {"scene": self.scene, "method": self.method, "fill": self.fill,
                "step": int(self.step), "eps": None if self.eps is None else int(self.eps)}


def _int_tuple(name: str, values: object, lo: int, hi: int) -> tuple[int, ...]:
    """Validate a non-empty collection of distinct integers in ``lo..hi``."""
    try:
        items = list(values)  # type: ignore[arg-type]
    except TypeError:
        raise TypeError(f"{name} must be a collection of integers in {lo}..{hi}, got {values!r}") from None
    if not items:
        raise ValueError(f"{name} must not be empty (integers in {lo}..{hi})")
    out = []
    for v in items:
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise TypeError(f"{name} must hold integers in {lo}..{hi}, got {v!r}")
        if not lo <= int(v) <= hi:
            raise ValueError(f"{name} must hold integers in {lo}..{hi}, got {v}")
        out.append(int(v))
    if len(set(out)) != len(out):
        raise ValueError(f"{name} must hold distinct values, got {out}")
    return tuple(sorted(out))


def _str_tuple(name: str, values: object, allowed: tuple[str, ...]) -> tuple[str, ...]:
    """Validate a non-empty collection of distinct names from ``allowed``."""
    items = [values] if isinstance(values, str) else list(values)  # type: ignore[arg-type]
    if not items:
        raise ValueError(f"{name} must not be empty (choose from {allowed})")
    for v in items:
        if v not in allowed:
            raise ValueError(f"{name} must hold values from {allowed}, got {v!r}")
    if len(set(items)) != len(items):
        raise ValueError(f"{name} must hold distinct values, got {items}")
    return tuple(a for a in allowed if a in items)


@dataclass(frozen=True)
class SweepGrid:
    """The settings swept on every scene.

    Parameters
    ----------
    modes : collection of str
        Golden-model modes, from :data:`MODEL_METHODS`.
    fills : collection of str
        ``average`` and/or ``linear``.
    steps : collection of int
        Steps ``s``, each in 2..64 (``s = 1`` is full tracing, always in the
        sweep as the reference).
    eps : collection of int
        Tolerances, each in 0..256.
    baselines : bool
        Add the ``naive`` and ``fig1_literal`` baselines.
    literal_eps : collection of int or None
        Tolerances of the ``fig1_literal`` baseline (at every step); ``None``
        (default): the middle tolerance of ``eps`` only, which keeps the
        default report within its time budget.

    Raises
    ------
    ValueError, TypeError
        On an empty, repeated or out-of-range value (the message names the
        field and the allowed range).
    """

    modes: tuple[str, ...] = DEFAULT_MODES
    fills: tuple[str, ...] = DEFAULT_FILLS
    steps: tuple[int, ...] = DEFAULT_STEPS
    eps: tuple[int, ...] = DEFAULT_EPS
    baselines: bool = True
    literal_eps: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "modes", _str_tuple("modes", self.modes, MODEL_METHODS))
        put(self, "fills", _str_tuple("fills", self.fills, DEFAULT_FILLS))
        put(self, "steps", _int_tuple("steps", self.steps, 2, 64))
        put(self, "eps", _int_tuple("eps", self.eps, 0, 256))
        put(self, "baselines", bool(self.baselines))
        if self.literal_eps is None:
            put(self, "literal_eps", (self.eps[len(self.eps) // 2],))
        else:
            put(self, "literal_eps", _int_tuple("literal_eps", self.literal_eps, 0, 256))

    def points(self, scene: str) -> list[SweepPoint]:
        """Every point of the grid on ``scene``: full, model points, baselines.

        Returns
        -------
        list of SweepPoint
            ``full`` first, then the model points (mode, fill, step, eps
            order), then ``naive`` per step and ``fig1_literal`` per step
            and tolerance of ``literal_eps``.
        """
        out = [SweepPoint(scene, "full", "none", 1, None)]
        for mode in self.modes:
            for fill in self.fills:
                for s in self.steps:
                    for e in self.eps:
                        out.append(SweepPoint(scene, mode, fill, s, e))
        if self.baselines:
            out += [SweepPoint(scene, "naive", "linear", s, None) for s in self.steps]
            out += [SweepPoint(scene, "fig1_literal", "colavrg", s, e)
                    for s in self.steps for e in self.literal_eps]
        return out

    def size(self) -> int:
        """Number of points per scene."""
        n = 1 + len(self.modes) * len(self.fills) * len(self.steps) * len(self.eps)
        if self.baselines:
            n += len(self.steps) * (1 + len(self.literal_eps))
        return n
