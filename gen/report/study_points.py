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

A model point may carry the options of the methods beyond the paper
(``docs/METHODS.md``): ``step_y`` (``refine2d``), ``coherence`` and ``stagger``
(``refine``), ``id_bits`` (any mode), ``test`` (``'contrast'``, Mitchell's
contrast test, ``refine`` and ``refine2d``) and ``probe``, ``recheck`` (the checks of
what the grid skipped, ``refine2d``); at their defaults it is the paper's.

A :class:`SweepGrid` is the cross product the issue asks for (modes x fills
x steps x tolerances) plus the baselines at every step (``fig1_literal`` at
the tolerances of ``literal_eps``), plus, with ``beyond``, the variants of
:data:`BEYOND_VARIANTS` (linear fill, at :data:`BEYOND_STEPS` x
:data:`BEYOND_EPS`) and those of :data:`CONTRAST_VARIANTS` (linear fill, at
:data:`CONTRAST_STEPS` x :data:`CONTRAST_EPS`), the leading variants of
:data:`LOW_EPS_VARIANTS` again at the low tolerances :data:`LOW_EPS` with both fills, and
the settings the hardware builds, :data:`HARDWARE_VARIANTS`, at :data:`HARDWARE_STEPS` x
:data:`HARDWARE_EPS` with both fills, and the paper's refine on the variants' grid; a
setting two grids share is one point.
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
    "BEYOND_VARIANTS",
    "BEYOND_STEPS",
    "BEYOND_EPS",
    "CONTRAST_VARIANTS",
    "LOW_EPS_VARIANTS",
    "CONTRAST_STEPS",
    "CONTRAST_EPS",
    "HARDWARE_VARIANTS",
    "HARDWARE_STEPS",
    "HARDWARE_EPS",
    "OPTION_DEFAULTS",
    "SweepPoint",
    "SweepGrid",
    "point_of_row",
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

#: Variants beyond the paper swept with ``beyond``: (mode, options); every
#: option the model has, alone and in the combinations worth having.
BEYOND_VARIANTS: tuple[tuple[str, tuple], ...] = (
    ("refine", (("stagger", 1),)),
    ("refine", (("coherence", 1),)),
    ("refine", (("coherence", 1), ("stagger", 1))),
    ("refine", (("id_bits", 8),)),
    ("refine", (("id_bits", 11),)),
    ("refine", (("coherence", 1), ("stagger", 1), ("id_bits", 11))),
    ("refine2d", (("step_y", 4),)),
    ("refine2d", (("step_y", 8),)),
    ("refine2d", (("step_y", 8), ("id_bits", 11))),
    ("refine2d", (("step_y", 16), ("recheck", 1))),
    ("refine2d", (("step_y", 16), ("probe", 1), ("recheck", 1))),
    ("refine2d", (("step_y", 16), ("probe", 1), ("recheck", 1), ("id_bits", 11))),
)
#: Steps of the variants beyond the paper (their point is to reach larger steps).
BEYOND_STEPS: tuple[int, ...] = (4, 6, 8, 12, 16)
#: Tolerances of the variants beyond the paper.
BEYOND_EPS: tuple[int, ...] = (4, 8, 16, 32)
#: Variants with Mitchell's contrast test (``docs/METHODS.md`` section 5), swept with
#: ``beyond`` on their own grid: the paper's refine, the best row method and the 2D step.
CONTRAST_VARIANTS: tuple[tuple[str, tuple], ...] = (
    ("refine", (("test", "contrast"),)),
    ("refine", (("coherence", 1), ("stagger", 1), ("test", "contrast"))),
    ("refine2d", (("step_y", 8), ("test", "contrast"))),
)
#: Steps of the contrast variants (``s = 2`` too: the contrast test's best refine settings
#: on cornell use it).
CONTRAST_STEPS: tuple[int, ...] = (2, 4, 8, 16)
#: Tolerances of the contrast variants; ``eps = 32`` is Mitchell's thresholds, ``64`` twice them.
CONTRAST_EPS: tuple[int, ...] = (4, 8, 16, 32, 64)
#: The leading variants swept again at low tolerances with both fills: the paper's refine
#: meets the target on the meshes at eps 1 with average fill, where the grids above never go.
LOW_EPS_VARIANTS: tuple[tuple[str, tuple], ...] = (
    ("refine", (("coherence", 1),)),
    ("refine", (("coherence", 1), ("stagger", 1))),
    ("refine2d", (("step_y", 4),)),
    ("refine2d", (("step_y", 8),)),
) + CONTRAST_VARIANTS
#: Steps, tolerances and fills of :data:`LOW_EPS_VARIANTS`.
LOW_EPS_STEPS: tuple[int, ...] = (2, 4, 8, 12, 16)
LOW_EPS: tuple[int, ...] = (1, 2)
LOW_EPS_FILLS: tuple[str, ...] = ("average", "linear")
#: The row-unit settings the hardware builds (``contract.HW_MODES`` with ``contract.HW_OPTIONS``:
#: ``refine`` with the staggered grid and/or the ID test), the paper's ``refine`` among them,
#: swept with ``beyond`` on one grid with both fills, so that the report's ``hardware``
#: recommendation is chosen among them and the paper's refine on the same steps. The
#: hardware builds ``refine2d`` (with ``step_y``, ``id_bits``) too: its points of the default
#: grid, :data:`BEYOND_VARIANTS` and :data:`LOW_EPS_VARIANTS` with the paper's test are
#: candidates of the ``hardware`` recommendation as well.
HARDWARE_VARIANTS: tuple[tuple[str, tuple], ...] = (
    ("refine", ()),
    ("refine", (("stagger", 1),)),
    ("refine", (("id_bits", 8),)),
    ("refine", (("id_bits", 11),)),
    ("refine", (("stagger", 1), ("id_bits", 8))),
    ("refine", (("stagger", 1), ("id_bits", 11))),
)
#: Steps, tolerances (and both fills) of :data:`HARDWARE_VARIANTS`.
HARDWARE_STEPS: tuple[int, ...] = (3, 4, 6, 8, 12, 16)
HARDWARE_EPS: tuple[int, ...] = (1, 2, 4)
#: The paper's refine is swept on the grid of :data:`BEYOND_VARIANTS` too (linear fill,
#: :data:`BEYOND_STEPS` x :data:`BEYOND_EPS`), so that every variant of ``refine`` is
#: compared with it on the same settings.
#: Options of a model point beyond the paper, and their defaults (the paper's).
OPTION_DEFAULTS: dict = {"step_y": None, "coherence": 0, "stagger": 0, "id_bits": 0,
                         "test": "abs", "probe": 0, "recheck": 0}
_SHORT = {"step_y": "sy", "coherence": "coh", "stagger": "stag", "id_bits": "ids", "test": "",
          "probe": "probe", "recheck": "rchk"}
#: How a non-default ``test`` is named in a variant (``refine+ctr``).
_TEST_SHORT = {"contrast": "ctr"}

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
    step_y, coherence, stagger, id_bits, test, probe, recheck
        Options beyond the paper (``golden.Params``; model points only);
        the defaults are the paper's.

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
    step_y: int | None = None
    coherence: int = 0
    stagger: int = 0
    id_bits: int = 0
    test: str = "abs"
    probe: int = 0
    recheck: int = 0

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
        if self.options and self.method not in MODEL_METHODS:
            raise ValueError(f"a {self.method} point takes no option beyond the paper, got {self.options}")
        if self.method in MODEL_METHODS:
            self.params(1, 1)  # golden.Params validates the options against the mode

    @property
    def options(self) -> dict:
        """The options beyond the paper that are not at their defaults."""
        return {k: getattr(self, k) for k, d in OPTION_DEFAULTS.items() if getattr(self, k) != d}

    @property
    def is_paper(self) -> bool:
        """Whether the point is one of the paper's methods (or a baseline)."""
        return not self.options and self.method != "refine2d"

    @property
    def variant(self) -> str:
        """The method with its options, e.g. ``refine+coh+stag+ids11``, ``refine2d+sy8+ctr``."""
        parts = [self.method]
        for k, v in self.options.items():
            if k == "test":
                parts.append(_TEST_SHORT[v])
                continue
            parts.append(_SHORT[k] + ("" if k in ("coherence", "stagger", "recheck") else str(v)))
        return "+".join(parts)

    def params(self, width: int, height: int):
        """The :class:`golden.Params` of a model point on a ``width x height`` frame."""
        import golden

        return golden.Params(width=width, height=height, step=self.step, eps=self.eps,
                             fill=self.fill, mode=self.method, **self.options)

    @property
    def is_baseline(self) -> bool:
        """Whether the point is a baseline rather than a golden-model mode."""
        return self.method in BASELINE_METHODS

    @property
    def key(self) -> str:
        """A unique, readable identifier, e.g. ``cornell/refine/linear/s5/e8``."""
        eps = "-" if self.eps is None else str(self.eps)
        return f"{self.scene}/{self.variant}/{self.fill}/s{self.step}/e{eps}"

    @property
    def label(self) -> str:
        """The setting without the scene, e.g. ``refine linear s=5 eps=8``."""
        if self.method == "full":
            return "full tracing"
        eps = "" if self.eps is None else f" eps={self.eps}"
        return f"{self.variant} {self.fill} s={self.step}{eps}"

    def as_dict(self) -> dict:
        """The fields as a JSON-able ``dict`` (``variant`` and every option included)."""
        return {"scene": self.scene, "method": self.method, "variant": self.variant,
                "fill": self.fill, "step": int(self.step),
                "eps": None if self.eps is None else int(self.eps),
                "step_y": self.step_y, "coherence": int(self.coherence),
                "stagger": int(self.stagger), "id_bits": int(self.id_bits), "test": self.test,
                "probe": int(self.probe), "recheck": int(self.recheck)}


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
    beyond : bool
        Add the variants of :data:`BEYOND_VARIANTS` (linear fill,
        :data:`BEYOND_STEPS` x :data:`BEYOND_EPS`) and of
        :data:`CONTRAST_VARIANTS` (:data:`CONTRAST_STEPS` x
        :data:`CONTRAST_EPS`), default True.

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
    beyond: bool = True

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "modes", _str_tuple("modes", self.modes, MODEL_METHODS))
        put(self, "fills", _str_tuple("fills", self.fills, DEFAULT_FILLS))
        put(self, "steps", _int_tuple("steps", self.steps, 2, 64))
        put(self, "eps", _int_tuple("eps", self.eps, 0, 256))
        put(self, "baselines", bool(self.baselines))
        put(self, "beyond", bool(self.beyond))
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
        if self.beyond:
            out += [SweepPoint(scene, mode, "linear", s, e, **dict(opts))
                    for mode, opts in BEYOND_VARIANTS for s in BEYOND_STEPS for e in BEYOND_EPS]
            out += [SweepPoint(scene, mode, "linear", s, e, **dict(opts))
                    for mode, opts in CONTRAST_VARIANTS for s in CONTRAST_STEPS
                    for e in CONTRAST_EPS]
            out += [SweepPoint(scene, mode, fill, s, e, **dict(opts))
                    for mode, opts in LOW_EPS_VARIANTS for fill in LOW_EPS_FILLS
                    for s in LOW_EPS_STEPS for e in LOW_EPS]
            out += [SweepPoint(scene, mode, fill, s, e, **dict(opts))
                    for mode, opts in HARDWARE_VARIANTS for fill in DEFAULT_FILLS
                    for s in HARDWARE_STEPS for e in HARDWARE_EPS]
            out += [SweepPoint(scene, "refine", "linear", s, e)
                    for s in BEYOND_STEPS for e in BEYOND_EPS]
        seen: set = set()  # the grids overlap: each setting once, where it first appears
        return [p for p in out if not (p.key in seen or seen.add(p.key))]

    def size(self) -> int:
        """Number of points per scene (distinct settings of :meth:`points`)."""
        return len(self.points("size"))


def point_of_row(row: dict) -> SweepPoint:
    """The :class:`SweepPoint` of a row of ``points.json`` (or of the sweep)."""
    return SweepPoint(row["scene"], row["method"], row["fill"], int(row["step"]),
                      None if row.get("eps") is None else int(row["eps"]),
                      step_y=row.get("step_y"), coherence=int(row.get("coherence") or 0),
                      stagger=int(row.get("stagger") or 0), id_bits=int(row.get("id_bits") or 0),
                      test=row.get("test") or "abs", probe=int(row.get("probe") or 0),
                      recheck=int(row.get("recheck") or 0))
