"""Parameter limits and allowed choices of the contract (``docs/CONTRACT.md``, section 1).

The methods beyond the paper (``docs/METHODS.md``) add the mode ``refine2d``
and the limits of their parameters (``step_y``, ``id_bits``, ``coherence``,
``stagger``); with none of those given a run is exactly the paper's.
"""

__all__ = ["MAX_SIDE", "MAX_STEP", "MAX_EPS", "EPS_BITS", "FILLS", "MODES", "PAPER_MODES",
           "HW_MODES", "ENCODINGS", "MAX_BASE", "MAX_STEP_Y", "MAX_ID_BITS", "ID_WORD_BITS",
           "COHERENCE_MODES"]

#: Largest frame width or height ``W``, ``H``.
MAX_SIDE: int = 8192
#: Largest grid step ``s`` (and largest ``s_max`` of the variable step).
MAX_STEP: int = 64
#: Largest tolerance; ``eps = 256`` makes every pair of colours OK.
MAX_EPS: int = 256
#: Width of the hardware's ``eps`` port (holds ``0..MAX_EPS``).
EPS_BITS: int = 9
#: Fill rules of an OK segment's interior.
FILLS: tuple[str, ...] = ("average", "linear")
#: The paper's algorithms.
PAPER_MODES: tuple[str, ...] = ("refine", "fixed", "variable")
#: Algorithms of the golden model: the paper's three and the 2D adaptive step
#: (``docs/METHODS.md``, section 2).
MODES: tuple[str, ...] = PAPER_MODES + ("refine2d",)
#: Modes that take the coherence-across-rows options ``coherence`` and ``stagger``.
COHERENCE_MODES: tuple[str, ...] = ("refine",)
#: Algorithms the hardware unit implements.
HW_MODES: tuple[str, ...] = ("refine",)
#: Transfer curves of the tracer's 8-bit output.
ENCODINGS: tuple[str, ...] = ("srgb", "linear")
#: Largest frame-buffer base address of the hardware unit.
MAX_BASE: int = 2 ** 32 - 1
#: Largest vertical step ``s_y`` of ``refine2d`` (its line buffer holds ``s_y + 1`` rows).
MAX_STEP_Y: int = 16
#: Width of the per-pixel ID word the tracer returns beside each colour.
ID_WORD_BITS: int = 16
#: Largest ``id_bits`` (the low bits of the ID word that the geometry-aware test compares).
MAX_ID_BITS: int = ID_WORD_BITS
