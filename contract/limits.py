"""Parameter limits and allowed choices of the contract (``docs/CONTRACT.md``, section 1).

The methods beyond the paper (``docs/METHODS.md``) add the mode ``refine2d``
and the limits of their parameters (``step_y``, ``id_bits``, ``coherence``,
``stagger``); with none of those given a run is exactly the paper's.
"""

__all__ = ["MAX_SIDE", "MAX_STEP", "MAX_EPS", "EPS_BITS", "FILLS", "MODES", "PAPER_MODES",
           "HW_MODES", "HW_OPTIONS", "ENCODINGS", "MAX_BASE", "MAX_STEP_Y", "MAX_BAND_BITS",
           "MAX_ID_BITS", "ID_WORD_BITS", "MAX_TID_BITS", "COHERENCE_MODES", "CHECK_MODES",
           "EDGE_MODES",
           "MAX_PROBE", "TESTS", "CONTRAST_MODES", "CONTRAST_WEIGHTS", "CONTRAST_SCALE",
           "CONTRAST_FLOOR"]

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
#: Algorithms the hardware unit implements: the paper's row unit and, with the generation
#: option ``step_y``, the 2D adaptive step (``docs/METHODS.md``, section 2).
HW_MODES: tuple[str, ...] = ("refine", "refine2d")
#: Transfer curves of the tracer's 8-bit output.
ENCODINGS: tuple[str, ...] = ("srgb", "linear")
#: Largest frame-buffer base address of the hardware unit.
MAX_BASE: int = 2 ** 32 - 1
#: Largest vertical step ``s_y`` of ``refine2d`` (its line buffer holds ``s_y + 1`` rows).
MAX_STEP_Y: int = 16
#: Most block-RAM bits the memories of the ``refine2d`` unit may take (band buffer, its
#: request/return flags in one copy per read port, cell queue): the XC2V6000's block RAM in
#: total, 144 RAMB16 of 18 Kbit (Xilinx DS031). A unit above it cannot be built on the
#: project's target device, whatever else it holds.
MAX_BAND_BITS: int = 144 * 18 * 1024
#: Width of the per-pixel ID word the tracer returns beside each colour.
ID_WORD_BITS: int = 16
#: Modes that take the checks of what the grid skipped, ``probe`` and ``recheck``
#: (``docs/METHODS.md`` section 6).
CHECK_MODES: tuple[str, ...] = ("refine2d",)
#: Modes that take the edge cells, ``edges`` (``docs/METHODS.md`` section 7).
EDGE_MODES: tuple[str, ...] = ("refine2d",)
#: Largest ``probe``: the depths whose OK cells are probed (a cell of ``s <= 64`` has at most 6).
MAX_PROBE: int = 6
#: Largest ``id_bits`` (the low bits of the ID word that the geometry-aware test compares).
MAX_ID_BITS: int = ID_WORD_BITS
#: Largest ``tid_bits`` of the row unit: the width of the ray-request ID ``m_ray_tid`` that
#: the tracer echoes on ``s_pix_tid`` (``docs/CONTRACT.md`` section 8). It changes no frame.
MAX_TID_BITS: int = 16
#: What the hardware builds beyond the paper's unit: its generation options (keyword
#: arguments of ``hdl.params.UnitParams`` and flags of ``python -m gen.verilog``), each with
#: its inclusive range; at 0 an option is left out and the unit is the paper's. The unit runs
#: :data:`HW_MODES` with the paper's test (``test = "abs"``, no ``coherence``): ``refine``
#: alone or with ``stagger`` (the staggered grid, ``docs/METHODS.md`` section 3) and/or
#: ``id_bits`` (the ID test on that many low bits of the ID word, section 4; the tracer
#: returns them in ``s_pix_tuser`` above ``{y, x}``), and ``refine2d`` with ``step_y`` =
#: its cell height ``s_y`` (1..``MAX_STEP_Y``; 0 = the row unit, ``refine``), alone or with
#: ``id_bits``, never with ``stagger``. Everything else of ``docs/METHODS.md``
#: (``coherence``, the contrast test, the modes ``fixed`` and ``variable``) the hardware
#: does not build.
HW_OPTIONS: dict[str, tuple[int, int]] = {"stagger": (0, 1), "id_bits": (0, MAX_ID_BITS),
                                          "step_y": (0, MAX_STEP_Y)}
#: The segment tests: the paper's absolute test, Mitchell's (1987) contrast test
#: (``docs/METHODS.md`` section 5).
TESTS: tuple[str, ...] = ("abs", "contrast")
#: Modes that take ``test = "contrast"``.
CONTRAST_MODES: tuple[str, ...] = ("refine", "refine2d")
#: Mitchell's per-channel contrast thresholds R 0.4, G 0.3, B 0.6, times 10.
CONTRAST_WEIGHTS: tuple[int, int, int] = (4, 3, 6)
#: ``T_k = CONTRAST_WEIGHTS[k] * eps / CONTRAST_SCALE``: ``eps = 32`` gives Mitchell's thresholds.
CONTRAST_SCALE: int = 320
#: Dark floor of the contrast test: ``M + m + CONTRAST_FLOOR`` in place of Mitchell's
#: ``M + m`` (defines the test at black, where ``(M - m) / (M + m)`` is ``0 / 0``).
CONTRAST_FLOOR: int = 1
