"""The points of the study (``python -m gen.report``) and the lines they lie on.

A :class:`SweepPoint` is one setting evaluated on one scene: a model point
(``method`` is a golden-model mode, :data:`contract.MODES`) or a baseline:

* ``full`` -- every pixel traced: the reference (zero error, all rays);
* ``naive`` -- naive subsampling: trace every ``s``-th pixel of a row (and
  the last one) and fill every segment linearly, without any test;
* ``fig1_literal`` -- the paper's Fig. 1 taken literally: the fixed-step
  walk, but ``ColAvrg`` is written over the ``s + 1`` pixels of an OK
  segment, its traced end pixels (and traced pixels inside it) included.

A model point may carry options beyond the paper (``docs/METHODS.md``): every field
of :class:`golden.Params` past the paper's (:data:`OPTION_DEFAULTS`); at their defaults
it is the paper's.

A :class:`StudyLine` is a method (:mod:`gen.report.methods`) at one fill and step on
one scene, its tolerance searched (:mod:`gen.report.eps_search`) or taken from a list;
:class:`SweepGrid` says which lines a study has.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

from contract import FILLS, MAX_EPS, MODES

from .methods import OPTION_DEFAULTS, POINT_OPTIONS, report_methods

__all__ = ["MODEL_METHODS", "BASELINE_METHODS", "METHODS", "DEFAULT_FILLS", "OPTION_DEFAULTS",
           "SweepPoint", "StudyLine", "SweepGrid", "point_of_row"]

#: Golden-model modes.
MODEL_METHODS: tuple[str, ...] = MODES
#: Baselines (see the module docstring).
BASELINE_METHODS: tuple[str, ...] = ("full", "naive", "fig1_literal")
#: Every method a point can have.
METHODS: tuple[str, ...] = MODEL_METHODS + BASELINE_METHODS
#: Fills of the study.
DEFAULT_FILLS: tuple[str, ...] = FILLS
#: Options a SweepPoint has a field for; any other option goes in its ``extra``.
_NAMED = POINT_OPTIONS
_SHORT = {"step_y": "sy", "coherence": "coh", "stagger": "stag", "id_bits": "ids", "test": "",
          "probe": "probe", "recheck": "rchk", "edges": "edge"}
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
    step_y, coherence, stagger, id_bits, test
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
    extra: tuple = ()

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
        named = {k: getattr(self, k) for k in _NAMED if getattr(self, k) != OPTION_DEFAULTS.get(k)}
        return {**named, **{k: v for k, v in self.extra if v != OPTION_DEFAULTS.get(k)}}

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
            parts.append(_SHORT.get(k, k) + ("" if k in ("coherence", "stagger", "recheck", "edges") else str(v)))
        return "+".join(parts)

    @property
    def is_model(self) -> bool:
        """Whether the point is a golden-model mode (not a baseline)."""
        return self.method in MODEL_METHODS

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
                **dict(self.extra)}


@dataclass(frozen=True)
class StudyLine:
    """A method at one fill and step on one scene.

    Parameters
    ----------
    scene : str
    method : gen.report.methods.ReportMethod
    fill : str
        The fill (a baseline's own).
    step : int
    eps : tuple of int or None
        Tolerances to evaluate; ``None``: search for the largest that meets the target
        (every method with a tolerance); a method without one (``naive``) has ``()``.
    """

    scene: str
    method: object
    fill: str
    step: int
    eps: tuple | None

    def point(self, eps: int | None) -> SweepPoint:
        """The line's point at tolerance ``eps``."""
        named = {k: v for k, v in self.method.options if k in _NAMED}
        extra = tuple((k, v) for k, v in self.method.options if k not in _NAMED)
        return SweepPoint(self.scene, self.method.mode, self.fill, self.step, eps, extra=extra,
                          **named)

    @property
    def label(self) -> str:
        """``scene/variant/fill/sS`` (the keys of its points without the tolerance)."""
        return self.point(None if not self.has_eps else 0).key.rsplit("/", 1)[0]

    @property
    def has_eps(self) -> bool:
        """Whether the method has a tolerance (every one but ``naive``)."""
        return self.method.mode != "naive"


def _int_tuple(name: str, values: object, lo: int, hi: int) -> tuple[int, ...]:
    from contract.validate import check_int

    items = list(values)
    if not items:
        raise ValueError(f"{name} must not be empty (integers in {lo}..{hi})")
    out = sorted({check_int(name, v, lo, hi) for v in items})
    if len(out) != len(items):
        raise ValueError(f"{name} must hold distinct values, got {items}")
    return tuple(out)


@dataclass(frozen=True)
class SweepGrid:
    """Which lines a study has.

    Parameters
    ----------
    modes : collection of str
        Golden-model modes, from :data:`MODEL_METHODS` (their methods of
        :mod:`gen.report.methods`).
    fills : collection of str
        ``average`` and/or ``linear``.
    steps : collection of int or None
        Steps, each in 2..64, replacing every method's own (None: the registry's).
    eps : collection of int or None
        Tolerances 0..256 evaluated on every line (a grid, for small studies); None
        (default): each line's tolerance is searched.
    baselines : bool
        Add the ``naive`` and ``fig1_literal`` baselines.
    beyond : bool
        Add the methods beyond the paper.

    Raises
    ------
    ValueError, TypeError
        On an empty, repeated or out-of-range value (the message names the field and
        the allowed range).
    """

    modes: tuple = MODEL_METHODS
    fills: tuple = DEFAULT_FILLS
    steps: tuple | None = None
    eps: tuple | None = None
    baselines: bool = True
    beyond: bool = True

    def __post_init__(self) -> None:
        from contract.validate import check_choice

        put = object.__setattr__
        modes = tuple(check_choice("modes", m, MODEL_METHODS) for m in self.modes)
        fills = tuple(check_choice("fills", f, DEFAULT_FILLS) for f in self.fills)
        for name, values in (("modes", modes), ("fills", fills)):
            if not values or len(set(values)) != len(values):
                raise ValueError(f"{name} must be distinct and not empty, got {list(values)}")
        put(self, "modes", modes)
        put(self, "fills", fills)
        if self.steps is not None:
            put(self, "steps", _int_tuple("steps", self.steps, 2, 64))
        if self.eps is not None:
            put(self, "eps", _int_tuple("eps", self.eps, 0, MAX_EPS))
        put(self, "baselines", bool(self.baselines))
        put(self, "beyond", bool(self.beyond))

    @property
    def searched(self) -> bool:
        """Whether tolerances are searched (no ``eps`` grid given)."""
        return self.eps is None

    def lines(self, scene: str) -> list:
        """The study's lines on ``scene`` (every method, fill and step)."""
        out = []
        for m in report_methods(self.modes, self.beyond, self.baselines):
            fills = (_BASELINE_FILL[m.mode],) if m.mode in _BASELINE_FILL else self.fills
            for fill in fills:
                for s in (m.steps if self.steps is None else self.steps):
                    eps = () if m.mode == "naive" else self.eps
                    out.append(StudyLine(scene, m, fill, s, eps))
        return out

    def full_point(self, scene: str) -> SweepPoint:
        """The reference point of ``scene`` (every pixel traced)."""
        return SweepPoint(scene, "full", "none", 1, None)


def point_of_row(row: dict) -> SweepPoint:
    """The :class:`SweepPoint` of a row of ``points.json`` (or of the study)."""
    named = {k: row[k] for k in _NAMED if row.get(k) is not None}
    extra = tuple((k, row[k]) for k in OPTION_DEFAULTS
                  if k not in _NAMED and row.get(k) not in (None, OPTION_DEFAULTS[k]))
    return SweepPoint(row["scene"], row["method"], row["fill"], int(row["step"]),
                      None if row.get("eps") is None else int(row["eps"]), extra=extra, **named)
