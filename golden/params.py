"""Parameters of one interpolation run (CONTRACT section 1, ``docs/METHODS.md``).

The :class:`Params` dataclass is the single, validated description of a run:
frame size, grid step, colour tolerance, fill rule, algorithm, the parameters
of the variable-step update rule (CONTRACT section 3, ``variable``) and those of
the methods beyond the paper (``docs/METHODS.md``). Limits, choices and
validation messages come from the :mod:`contract` package.
"""

from __future__ import annotations

from dataclasses import dataclass

from contract.limits import (CHECK_MODES, COHERENCE_MODES, CONTRAST_MODES, EDGE_MODES, FILLS,
                             MAX_EPS, MAX_ID_BITS,
                             MAX_PROBE,
                             MAX_SIDE, MAX_STEP, MAX_STEP_Y, MODES, TESTS)
from contract.validate import check_choice, check_fraction, check_int

__all__ = ["Params", "OPTION_DEFAULTS", "FILLS", "MODES", "MAX_SIDE", "MAX_STEP", "MAX_EPS", "MAX_STEP_Y",
           "MAX_ID_BITS", "TESTS"]


#: Fields of the methods beyond the paper (left out of :meth:`Params.as_dict` at their defaults).
_BEYOND_PAPER = ("step_y", "coherence", "stagger", "id_bits", "test", "probe", "recheck",
                 "edges")


@dataclass(frozen=True)
class Params:
    """Validated parameters of one run of the golden model.

    Parameters
    ----------
    width, height : int
        Frame size ``W``, ``H`` in pixels (the paper's ``stopx``,
        ``stopy``), each in ``1..8192``.
    step : int
        Grid step ``s`` (the paper's ``skipmult``), ``1..64``. ``s = 1``
        traces every pixel. In ``variable`` mode it is the step of row 0; in
        ``refine2d`` the horizontal cell size ``s_x``.
    eps : int
        Colour tolerance, ``0..256``. A pair is OK when every channel
        differs by strictly less than ``eps``; ``0`` makes nothing OK
        (full tracing), ``256`` makes everything OK.
    fill : {'average', 'linear'}
        How the interior of an OK segment is filled (CONTRACT section 3; in
        ``refine2d`` ``linear`` is bilinear, ``docs/METHODS.md`` section 2).
    mode : {'refine', 'fixed', 'variable', 'refine2d'}
        The algorithm: the paper's hardware algorithm (Fig. 3-4), the fixed
        step (Fig. 1), the variable step (Fig. 2), or the 2D adaptive step
        (beyond the paper, ``docs/METHODS.md`` section 2).
    p_hi, p_lo : float
        Thresholds of the variable-step update rule, ``0 <= p_lo <= p_hi
        <= 1`` (defaults 0.9 and 0.5). Used only in ``variable`` mode but
        always validated.
    s_min, s_max : int
        Bounds of the variable-step update rule, ``1 <= s_min <= s_max <=
        64`` (defaults 2 and 16). The rule only moves the step towards this
        range one unit per row; ``step`` itself need not lie inside it.
    step_y : int or None
        ``refine2d`` only: the vertical cell size ``s_y``, ``1..16``;
        ``None`` (the default) means ``s_y = step`` capped at 16.
    id_bits : int
        Geometry-aware test (``docs/METHODS.md`` section 4), any mode: a test
        also fails where the low ``id_bits`` bits of the two end pixels' ID
        words differ, ``0..16``; ``0`` (default) is the paper's test and the
        trace callback returns colours only.
    coherence : int
        ``refine`` only (``docs/METHODS.md`` section 3): ``1`` adds to each
        row's grid the end pixels of the failed tests of the row above;
        ``0`` (default) is the paper's.
    stagger : int
        ``refine`` only: ``1`` shifts row ``y``'s grid by ``((s // 2 + 1) *
        y) mod s``; ``0`` (default) is the paper's grid.
    test : {'abs', 'contrast'}
        The segment (or cell) test: ``'abs'`` (default) the paper's, every
        channel differs by less than ``eps``; ``'contrast'`` Mitchell's
        (1987) contrast test with thresholds scaled by ``eps``
        (``docs/METHODS.md`` section 5), modes ``refine`` and ``refine2d``.
    probe, recheck : int
        ``refine2d`` only: the checks of what the grid skipped
        (``docs/METHODS.md`` section 6); ``probe`` ``0..6``, ``recheck`` ``0..1``.
    edges : int
        ``refine2d`` only: ``1`` makes a failed cell whose corners lie on two
        sides of one straight edge an edge cell, traced along the edge and
        filled on either side of it (``docs/METHODS.md`` section 7); with the
        paper's test and without ``id_bits``, ``probe`` or ``recheck``.

    Raises
    ------
    TypeError
        If an integer field is not an integer or a fraction is not a real
        number.
    ValueError
        If a field lies outside its range, or a method's option is given for
        a mode that does not take it; the message names the field, the bad
        value and the range.
    """

    width: int
    height: int
    step: int
    eps: int
    fill: str = "average"
    mode: str = "refine"
    p_hi: float = 0.9
    p_lo: float = 0.5
    s_min: int = 2
    s_max: int = 16
    step_y: int | None = None
    id_bits: int = 0
    coherence: int = 0
    stagger: int = 0
    test: str = "abs"
    probe: int = 0
    recheck: int = 0
    edges: int = 0

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "width", check_int("width", self.width, 1, MAX_SIDE))
        put(self, "height", check_int("height", self.height, 1, MAX_SIDE))
        put(self, "step", check_int("step", self.step, 1, MAX_STEP))
        put(self, "eps", check_int("eps", self.eps, 0, MAX_EPS))
        put(self, "fill", check_choice("fill", self.fill, FILLS))
        put(self, "mode", check_choice("mode", self.mode, MODES))
        p_hi = check_fraction("p_hi", self.p_hi)
        p_lo = check_fraction("p_lo", self.p_lo)
        if p_lo > p_hi:
            raise ValueError(
                f"p_lo must be in [0, p_hi] = [0, {p_hi!r}] "
                f"(0 <= p_lo <= p_hi <= 1), got p_lo={p_lo!r}"
            )
        put(self, "p_hi", p_hi)
        put(self, "p_lo", p_lo)
        s_min = check_int("s_min", self.s_min, 1, MAX_STEP)
        s_max = check_int("s_max", self.s_max, 1, MAX_STEP)
        if s_max < s_min:
            raise ValueError(
                f"s_max must be in s_min..{MAX_STEP} = {s_min}..{MAX_STEP} "
                f"(1 <= s_min <= s_max <= {MAX_STEP}), got s_max={s_max}"
            )
        put(self, "s_min", s_min)
        put(self, "s_max", s_max)
        self._check_methods()

    def _check_methods(self) -> None:
        """Validate the options of the methods beyond the paper."""
        put = object.__setattr__
        if self.step_y is not None:
            if self.mode != "refine2d":
                raise ValueError(f"step_y applies to mode 'refine2d' only, got mode {self.mode!r} "
                                 f"with step_y={self.step_y!r}")
            put(self, "step_y", check_int("step_y", self.step_y, 1, MAX_STEP_Y))
        put(self, "id_bits", check_int("id_bits", self.id_bits, 0, MAX_ID_BITS))
        for name, top, modes in (("coherence", 1, COHERENCE_MODES), ("stagger", 1, COHERENCE_MODES),
                                 ("probe", MAX_PROBE, CHECK_MODES), ("recheck", 1, CHECK_MODES),
                                 ("edges", 1, EDGE_MODES)):
            value = check_int(name, getattr(self, name), 0, top)
            if value and self.mode not in modes:
                allowed = ", ".join(repr(m) for m in modes)
                raise ValueError(f"{name} applies to mode {allowed} only, got mode "
                                 f"{self.mode!r} with {name}={value}")
            put(self, name, value)
        put(self, "test", check_choice("test", self.test, TESTS))
        if self.test != "abs" and self.mode not in CONTRAST_MODES:
            allowed = ", ".join(repr(m) for m in CONTRAST_MODES)
            raise ValueError(f"test={self.test!r} applies to mode {allowed} only, got mode "
                             f"{self.mode!r}")
        if self.test != "abs" and (self.probe or self.recheck):
            raise ValueError(f"probe and recheck take the paper's test only, got test={self.test!r} "
                             f"with probe={self.probe}, recheck={self.recheck}")
        clash = [k for k, on in (("test", self.test != "abs"), ("id_bits", self.id_bits),
                                 ("probe", self.probe)) if on]
        if self.edges and clash:
            raise ValueError("edges=1 takes the paper's test without id_bits or probe (recheck "
                             "may go with it), got "
                             + ", ".join(f"{k}={getattr(self, k)!r}" for k in clash))

    @property
    def pixels(self) -> int:
        """Number of pixels ``W * H``."""
        return self.width * self.height

    @property
    def cell_height(self) -> int:
        """``s_y`` of ``refine2d``: ``step_y``, or ``min(step, 16)`` when not given."""
        return self.step_y if self.step_y is not None else min(self.step, MAX_STEP_Y)

    @property
    def is_paper(self) -> bool:
        """Whether the run is exactly one of the paper's (no option beyond it given)."""
        return (self.mode != "refine2d" and self.id_bits == 0 and self.coherence == 0
                and self.stagger == 0 and self.test == "abs" and not self.probe
                and not self.recheck and not self.edges)

    def as_dict(self) -> dict:
        """Return the parameters as a JSON-able ``dict``.

        The options beyond the paper (``step_y``, ``id_bits``, ``coherence``,
        ``stagger``, ``test``) appear only when given (not at their defaults), so the
        dict of a paper run is the paper's.
        """
        out = {}
        for name, f in self.__dataclass_fields__.items():
            value = getattr(self, name)
            if name in _BEYOND_PAPER and value == f.default:
                continue
            out[name] = value
        return out


#: The options beyond the paper (``docs/METHODS.md``) and their defaults, the paper's: what
#: a setting that does not give an option runs with.
OPTION_DEFAULTS: dict = {name: Params.__dataclass_fields__[name].default for name in _BEYOND_PAPER}
