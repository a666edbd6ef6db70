"""Parameter limits and allowed choices of the contract (``docs/CONTRACT.md``, section 1)."""

__all__ = ["MAX_SIDE", "MAX_STEP", "MAX_EPS", "EPS_BITS", "FILLS", "MODES", "HW_MODES",
           "ENCODINGS", "MAX_BASE"]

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
#: Algorithms of the golden model (the paper's three).
MODES: tuple[str, ...] = ("refine", "fixed", "variable")
#: Algorithms the hardware unit implements.
HW_MODES: tuple[str, ...] = ("refine",)
#: Transfer curves of the tracer's 8-bit output.
ENCODINGS: tuple[str, ...] = ("srgb", "linear")
#: Largest frame-buffer base address of the hardware unit.
MAX_BASE: int = 2 ** 32 - 1
