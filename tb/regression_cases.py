"""The parameter sets and scenarios of the co-simulation regression (``make sim``).

Each :class:`Case` is one generated unit (its own Verilog and build folder per
simulator), the frames it is fed, the ``eps`` values, and the cocotb tests to
run on it. :data:`DEFAULT_CASES` is the default regression (at most 10
minutes on 2 cores); :data:`LONG_CASES` are added with ``SIM_LONG=1``.
"""

from __future__ import annotations

import ast
import importlib.util
import os
from dataclasses import dataclass, field

from tb.runner import SIMULATORS, UnitConfig

__all__ = ["Case", "cocotb_tests", "ALL_TESTS", "DEFAULT_CASES", "LONG_CASES", "selected_cases", "selected_sim",
           "long_enabled"]

TEST_MODULE = "tb.cocotb_unit"
"""The module holding the cocotb tests."""


def _is_cocotb_test(decorator) -> bool:
    target = decorator.func if isinstance(decorator, ast.Call) else decorator
    return (isinstance(target, ast.Attribute) and target.attr == "test"
            and isinstance(target.value, ast.Name) and target.value.id == "cocotb")


def cocotb_tests(module: str = TEST_MODULE) -> tuple[str, ...]:
    """Names of the functions decorated with ``cocotb.test`` in ``module``, in source order.

    The module's source is parsed, not imported (it needs the simulator to run).

    Raises
    ------
    ValueError
        The module cannot be found or holds no cocotb test.
    """
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.origin:
        raise ValueError(f"no module {module!r}")
    with open(spec.origin, encoding="utf-8") as f:
        tree = ast.parse(f.read(), filename=spec.origin)
    names = tuple(node.name for node in tree.body
                  if isinstance(node, (ast.AsyncFunctionDef, ast.FunctionDef))
                  and any(_is_cocotb_test(d) for d in node.decorator_list))
    if not names:
        raise ValueError(f"{module} holds no function decorated with cocotb.test")
    return names


ALL_TESTS = cocotb_tests()
"""Every cocotb test of :mod:`tb.cocotb_unit` (derived from the module)."""

BASIC = ("test_outputs_defined", "test_frames", "test_back_to_back")


@dataclass(frozen=True)
class Case:
    """One regression case.

    Parameters
    ----------
    name : str
        Identifier (pytest id).
    unit : UnitConfig
        Generation parameters.
    frames : tuple of str
        Frame sources: scene names (traced in advance) or ``"random"``.
    eps_values : tuple of int
        Tolerances to run when the unit has an ``eps`` port (ignored when fixed).
    tests : tuple of str
        cocotb tests to run.
    seed : int
        Random seed.
    """

    name: str
    unit: UnitConfig
    frames: tuple = ("random",)
    eps_values: tuple = (16,)
    tests: tuple = BASIC
    seed: int = 1
    timing: dict = field(default_factory=dict)

    def __post_init__(self):
        unknown = [t for t in self.tests if t not in ALL_TESTS]
        if unknown:
            raise ValueError(f"tests {unknown} are not cocotb tests of tb.cocotb_unit {ALL_TESTS}")


DEFAULT_CASES = (
    # The default scene with an eps port: eps 0, 1, 255, 256 and a middle value, every test.
    Case("cornell_w24_s4_epsport", UnitConfig(24, 8, 4, None, "average"),
         frames=("cornell", "spheres", "thin", "random"), eps_values=(0, 1, 16, 255, 256),
         tests=ALL_TESTS),
    # Linear fill, s = 5 with (W-1) % s == 0 (a full last segment), fixed eps.
    Case("spheres_w21_s5_eps16_linear", UnitConfig(21, 6, 5, 16, "linear"),
         frames=("spheres", "random"),
         tests=BASIC + ("test_stress", "test_reset_mid_frame")),
    # s = 2: one interior pixel per segment, a last segment without interior.
    Case("thin_w16_s2_eps8", UnitConfig(16, 6, 2, 8, "average"), frames=("thin", "random"),
         tests=BASIC + ("test_start_while_busy",)),
    # s = 1: every pixel traced.
    Case("cornell_w8_s1_eps16", UnitConfig(8, 4, 1, 16, "average"), frames=("cornell", "random")),
    # s >= W: the grid is the two end pixels of a row.
    Case("random_w7_s8_epsport_linear", UnitConfig(7, 5, 8, None, "linear"),
         frames=("random", "thin"), eps_values=(0, 1, 255, 256), tests=BASIC + ("test_stress",)),
    # s = W - 1 exactly, a 1-pixel-high frame.
    Case("random_w9_h1_s8_eps255", UnitConfig(9, 1, 8, 255, "average"), frames=("random",)),
    # s = 16: refinement three and more levels deep; fixed eps at the two extremes.
    Case("thin_w33_s16_epsport_linear", UnitConfig(33, 6, 16, None, "linear"),
         frames=("thin", "random", "spheres"), eps_values=(1, 8, 64), tests=BASIC,
),
    Case("spheres_w20_s4_eps0", UnitConfig(20, 4, 4, 0, "average"), frames=("spheres",)),
    Case("spheres_w20_s4_eps256", UnitConfig(20, 4, 4, 256, "linear"), frames=("spheres",)),
    # A frame-buffer base address.
    Case("random_w12_s3_eps32_base", UnitConfig(12, 5, 3, 32, "average", base=1000),
         frames=("random",), tests=("test_frames",)),
    # The staggered grid (generation option stagger = 1): row y's grid shifted by
    # ((s//2+1)*y) mod s. H = 7 >= s reaches every offset 0..4; W - 1 = 23 is on no
    # shifted grid; every test (random latency, reordering, back-pressure, resets).
    Case("cornell_w24_h7_s5_epsport_linear_stagger",
         UnitConfig(24, 7, 5, None, "linear", extra={"stagger": 1}),
         frames=("cornell", "spheres", "random"), eps_values=(0, 8, 256), tests=ALL_TESTS),
    # s = 8, offsets 0, 5, 2, 7, 4, 1, 6, 3 over 9 rows, W not a multiple of s.
    Case("spheres_w23_h9_s8_eps16_stagger", UnitConfig(23, 9, 8, 16, "average", extra={"stagger": 1}),
         frames=("spheres", "thin", "random"),
         tests=BASIC + ("test_stress", "test_tracer_timing", "test_reset_mid_frame")),
    # W < s: rows of grid {0, o_y, W-1} or {0, W-1}.
    Case("thin_w4_h6_s5_eps8_linear_stagger", UnitConfig(4, 6, 5, 8, "linear", extra={"stagger": 1}),
         frames=("thin", "random"), tests=BASIC + ("test_stress",)),
    # id_bits (docs/CONTRACT.md "Generation options"): the tracer model returns the Embree
    # ID words' low bits in s_pix_tuser (random IDs on the random frame); random latency,
    # reordering, every tracer timing; material IDs (8 bits) on cornell and a real mesh.
    Case("cornell_duck_w32_s5_epsport_linear_ids8",
         UnitConfig(32, 10, 5, None, "linear", extra={"id_bits": 8}),
         frames=("cornell", "duck", "random"), eps_values=(8, 40),
         tests=BASIC + ("test_tracer_timing",), seed=3,
         timing={"latency": "random", "reorder": True}),
    # material and normal class (11 bits): idle cycles x back-pressure, reset mid-frame.
    Case("cornell_w24_s4_eps16_ids11", UnitConfig(24, 8, 4, 16, "average", extra={"id_bits": 11}),
         frames=("cornell", "spheres", "random"),
         tests=BASIC + ("test_stress", "test_reset_mid_frame"), seed=4,
         timing={"latency": "random", "rate": "random", "reorder": True}),
    # tid_bits (request IDs, docs/CONTRACT.md "Generation options"): the tracer model echoes
    # m_ray_tid on s_pix_tid and checks the IDs (the grid ID on grid pixels, a free entry
    # number on centres); random latency with reordering, back-pressure, a reset mid-frame;
    # 8 entries, so IDs are reused within a frame.
    Case("spheres_w20_h6_s5_epsport_linear_tid4",
         UnitConfig(20, 6, 5, None, "linear", extra={"tid_bits": 4, "pending": 8}),
         frames=("spheres", "random"), eps_values=(8,),
         tests=BASIC + ("test_reset_mid_frame",), seed=8,
         timing={"latency": "random", "reorder": True}),
    # step_y (the 2D adaptive step refine2d, docs/CONTRACT.md "Generation options"): cells of
    # s x s_y pixels, a band buffer of s_y + 1 rows. Every test (random latency, reordering,
    # back-pressure, idle, resets mid-frame, starts while busy) on an eps port; H = 9 is two
    # bands, W not a multiple of s.
    Case("cornell_w21_h9_s4_sy4_epsport_linear_2d",
         UnitConfig(21, 9, 4, None, "linear", extra={"step_y": 4}),
         frames=("cornell", "spheres", "thin", "random"), eps_values=(0, 8, 256), tests=ALL_TESTS,
         seed=5),
    # s_y = 8 with its last band short (H = 11), average fill, a real mesh, every timing.
    Case("duck_w24_h11_s8_sy8_eps16_2d", UnitConfig(24, 11, 8, 16, "average", extra={"step_y": 8}),
         frames=("duck", "cornell", "random"), tests=BASIC + ("test_tracer_timing", "test_stress"),
         seed=6, timing={"latency": "random", "reorder": True}),
    # With the ID test (the report's refine2d+sy8+ids11): the Embree IDs in s_pix_tuser.
    Case("cornell_duck_w20_h9_s4_sy8_eps16_ids11_2d",
         UnitConfig(20, 9, 4, 16, "linear", extra={"step_y": 8, "id_bits": 11}),
         frames=("cornell", "duck", "random"),
         tests=BASIC + ("test_reset_mid_frame", "test_tracer_timing"), seed=7,
         timing={"latency": "random", "rate": "random", "reorder": True}),
    # s_y = 2 on H = 8: four bands (grid rows 0, 2, 4, 6, 7), two in the middle and a
    # short last one; W = 11, s = 3: a last cell column 9..10 (its last cell has no
    # interior); eps 32, so that on thin some cells pass after one level of cuts;
    # back-pressure and idle cycles across the band switches.
    Case("thin_w11_h8_s3_sy2_eps32_linear_2d",
         UnitConfig(11, 8, 3, 32, "linear", extra={"step_y": 2}),
         frames=("thin", "cornell"), tests=BASIC + ("test_stress",), seed=8),
)
"""The default regression."""

LONG_CASES = (
    Case("cornell_w320_h240_s4_eps16", UnitConfig(320, 240, 4, 16, "average"),
         frames=("cornell",), tests=("test_outputs_defined", "test_frames"),
),
    Case("spheres_w320_h240_s8_epsport_linear", UnitConfig(320, 240, 8, None, "linear"),
         frames=("spheres",), eps_values=(8,), tests=("test_frames",)),
)
"""Bigger frames, added by ``SIM_LONG=1``."""


def long_enabled() -> bool:
    """True when ``SIM_LONG`` asks for the bigger frames."""
    return os.environ.get("SIM_LONG", "0").strip().lower() not in ("", "0", "no", "false", "off")


def selected_sim() -> str:
    """The simulator of this run: ``SIM`` (``icarus`` by default, or ``verilator``).

    Raises
    ------
    ValueError
        ``SIM`` names another simulator.
    """
    sim = os.environ.get("SIM", "").strip().lower() or "icarus"
    if sim not in SIMULATORS:
        raise ValueError(f"SIM = {sim!r} is not one of {SIMULATORS}")
    return sim


def selected_cases() -> list[Case]:
    """The cases of this run (:data:`DEFAULT_CASES`, plus :data:`LONG_CASES` with ``SIM_LONG=1``)."""
    return list(DEFAULT_CASES) + (list(LONG_CASES) if long_enabled() else [])
