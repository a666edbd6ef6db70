"""The methods the report studies: one registry entry per method.

A :class:`ReportMethod` is a golden-model mode with its options beyond the paper
(any field of :class:`golden.Params` past the paper's, ``docs/METHODS.md``) and the
steps ``s`` the report tries it at; for each step and fill the report finds the
tolerance that meets the quality target (:mod:`gen.report.eps_search`). A new
method of the golden model is one entry of :data:`REGISTRY`; a new *mode* needs
none (every mode of :data:`contract.MODES` without an entry is studied at
:data:`ROW_STEPS`, see :func:`report_methods`).
"""

from __future__ import annotations

from dataclasses import dataclass

from contract import MODES
from contract.limits import PAPER_MODES
from golden.params import OPTION_DEFAULTS as _OPTION_DEFAULTS

__all__ = ["ReportMethod", "REGISTRY", "BASELINES", "ROW_STEPS", "WIDE_STEPS", "report_methods",
           "OPTION_DEFAULTS", "POINT_OPTIONS"]

#: Options a point of the study has a named field (and a CSV column) for, in that order;
#: the others ride in its ``extra``.
POINT_OPTIONS = ("step_y", "coherence", "stagger", "id_bits", "test")


#: Options of a model point beyond the paper and their defaults (the paper's): golden's
#: :data:`golden.params.OPTION_DEFAULTS`, whose order starts with :data:`POINT_OPTIONS`.
OPTION_DEFAULTS: dict = _OPTION_DEFAULTS
if tuple(OPTION_DEFAULTS)[:len(POINT_OPTIONS)] != POINT_OPTIONS:  # pragma: no cover
    raise RuntimeError("golden.params.OPTION_DEFAULTS must start with POINT_OPTIONS")

#: Steps of the paper's row methods (the paper's own range, and two wider ones).
ROW_STEPS: tuple[int, ...] = (2, 3, 4, 5, 6, 8, 12, 16)
#: Steps of the methods whose point is to reach larger steps.
WIDE_STEPS: tuple[int, ...] = (4, 6, 8, 12, 16)


@dataclass(frozen=True)
class ReportMethod:
    """One method of the study.

    Parameters
    ----------
    mode : str
        A golden-model mode (:data:`contract.MODES`) or a baseline (``naive``,
        ``fig1_literal``; :mod:`gen.report.baselines`).
    options : tuple of (str, value)
        Options of :class:`golden.Params` beyond the paper, at their non-default values.
    steps : tuple of int
        Steps ``s`` the method is tried at.
    """

    mode: str
    options: tuple = ()
    steps: tuple = ROW_STEPS

    @property
    def is_paper(self) -> bool:
        """The paper's own method (a paper mode without options, or a baseline)."""
        return not self.options and self.mode not in set(MODES) - set(PAPER_MODES)


#: The methods of the study beyond each mode's plain entry. Add a method here.
REGISTRY: tuple[ReportMethod, ...] = (
    ReportMethod("refine"),
    ReportMethod("fixed", (), (2, 3, 4, 5, 6, 8)),
    ReportMethod("variable", (), (2, 3, 4, 5, 6, 8)),
    ReportMethod("refine2d", (), WIDE_STEPS),
    ReportMethod("refine", (("stagger", 1),), WIDE_STEPS),
    ReportMethod("refine", (("coherence", 1),), WIDE_STEPS),
    ReportMethod("refine", (("coherence", 1), ("stagger", 1)), WIDE_STEPS),
    ReportMethod("refine", (("id_bits", 8),), WIDE_STEPS),
    ReportMethod("refine", (("id_bits", 11),), WIDE_STEPS),
    ReportMethod("refine", (("stagger", 1), ("id_bits", 8)), WIDE_STEPS),
    ReportMethod("refine", (("stagger", 1), ("id_bits", 11)), WIDE_STEPS),
    ReportMethod("refine", (("coherence", 1), ("stagger", 1), ("id_bits", 11)), WIDE_STEPS),
    ReportMethod("refine2d", (("step_y", 4),), WIDE_STEPS),
    ReportMethod("refine2d", (("step_y", 8),), WIDE_STEPS),
    ReportMethod("refine2d", (("step_y", 8), ("id_bits", 11)), WIDE_STEPS),
    ReportMethod("refine", (("test", "contrast"),), (2, 4, 8, 12, 16)),
    ReportMethod("refine", (("coherence", 1), ("stagger", 1), ("test", "contrast")),
                 (2, 4, 8, 12, 16)),
    ReportMethod("refine2d", (("step_y", 8), ("test", "contrast")), (4, 8, 12, 16)),
    # the checks of what the grid skipped (docs/METHODS.md; studied once golden has them)
    ReportMethod("refine2d", (("step_y", 16), ("recheck", 1)), WIDE_STEPS),
    ReportMethod("refine2d", (("step_y", 16), ("probe", 1), ("recheck", 1)), WIDE_STEPS),
    ReportMethod("refine2d", (("step_y", 16), ("probe", 1), ("recheck", 1), ("id_bits", 11)),
                 WIDE_STEPS),
    # edge cells: traced along a straight edge, filled on either side (docs/METHODS.md)
    ReportMethod("refine2d", (("edges", 1),), WIDE_STEPS[2:] + (24, 32)),
    ReportMethod("refine2d", (("recheck", 1), ("edges", 1)), WIDE_STEPS[2:] + (24, 32)),
    ReportMethod("refine2d", (("step_y", 8), ("recheck", 1), ("edges", 1)),
                 WIDE_STEPS[2:] + (24, 32)),
)

#: The baselines (no option; ``naive`` has no tolerance, ``fig1_literal`` the fixed walk's).
BASELINES: tuple[ReportMethod, ...] = (
    ReportMethod("naive", (), ROW_STEPS),
    ReportMethod("fig1_literal", (), (2, 3, 4, 5, 6, 8)),
)


def report_methods(modes=MODES, beyond: bool = True, baselines: bool = True) -> list:
    """The methods of a study: the registry's entries of ``modes`` (those beyond the
    paper only with ``beyond``; an entry whose options :class:`golden.Params` does not
    have is not studied), a plain entry for every mode of ``modes`` the registry lacks,
    then the baselines (with ``baselines``)."""
    out = [m for m in REGISTRY if m.mode in modes and (beyond or m.is_paper)
           and all(k in OPTION_DEFAULTS for k, _ in m.options)]
    out += [ReportMethod(mode) for mode in modes
            if not any(m.mode == mode and not m.options for m in REGISTRY)
            and (beyond or mode in PAPER_MODES)]
    return out + (list(BASELINES) if baselines else [])
