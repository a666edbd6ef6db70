"""Every command line of the project, as the tests of ``tests/contract/test_cli_*.py`` drive them.

One row per entry point (each ``python -m`` the README or the Makefile documents; the
Makefile targets that run it). A new command is covered by every check of bad input
once it has a row here; ``test_cli_table_covers_every_documented_command`` fails until
it has. ``docs/STABILITY.md`` ("Command lines") lists the same rows.

In the arguments, ``{out}`` is a fresh folder of the test, ``{json}`` a corrupt JSON file
and ``{json_dir}`` a folder whose JSON files (``sweep.json``, ``points.json``, ...) are all
corrupt.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

__all__ = ["Command", "Output", "COMMANDS", "by_name"]


@dataclass(frozen=True)
class Output:
    """One output path of a command: its flag, ``"file"`` or ``"folder"``, and for a folder a
    file the command writes in it (refused first when a folder of that name is in the way)."""
    flag: str
    kind: str
    inside: str | None = None


@dataclass(frozen=True)
class Command:
    """One entry point.

    Attributes
    ----------
    name : str
        As typed after ``python -m`` (``"tracer render"``: module ``tracer``, sub-command
        ``render``).
    main : str
        ``module:function`` of its ``main(argv) -> int``, run in-process by the fast checks.
    args : list
        Arguments of a small valid run, outputs left out (they come from ``outputs``).
    outputs : tuple of Output
        Its output paths.
    bad : list of (list, str)
        Bad values: arguments, and a word the one ``error:`` line must contain.
    long : list
        Arguments of a run long enough to be interrupted (outputs under ``{out}``).
    clash : list of (list, str)
        Output paths that collide (``{out}``), and a word of the message.
    bad_json : list of (list, str)
        Arguments reading a corrupt JSON file ``{json}``, and a word of the message.
    busy : str or None
        Text of its stderr that shows the work under way (child processes started): the
        Ctrl-C check waits for it after the start (None: interrupt as soon as it starts).
    make : tuple of str
        Makefile targets that run it.
    """
    name: str
    main: str
    args: list
    outputs: tuple = ()
    bad: list = field(default_factory=list)
    long: list = field(default_factory=list)
    clash: list = field(default_factory=list)
    bad_json: list = field(default_factory=list)
    busy: str | None = None
    make: tuple = ()

    @property
    def module(self) -> str:
        return self.name.split()[0]

    @property
    def argv(self) -> list:
        """The sub-command, if any, that goes before the arguments."""
        return self.name.split()[1:]

    def function(self):
        """Its ``main``."""
        module, _, name = self.main.partition(":")
        return getattr(importlib.import_module(module), name)


_UNIT = ["--width", "8", "--height", "2", "--step", "3", "--eps", "4", "--fill", "linear"]
_BIG_UNIT = ["--width", "1024", "--height", "768", "--step", "5", "--eps-port", "--fill", "linear"]

COMMANDS: tuple[Command, ...] = (
    Command("tracer render", "tracer.cli:main", ["--scene", "gradient", "--size", "8x4"],
            (Output("-o", "folder", "traced.png"),),
            bad=[(["--size", "0x4"], "width"), (["--step", "65"], "1..64"),
                 (["--mesh", "{json}"], "error")],
            long=["--scene", "cornell", "--size", "2048x2048", "-o", "{out}/r"],
            make=("demo",)),
    Command("tracer bench", "tracer.cli:main", ["--size", "8x8", "--repeat", "1"],
            bad=[(["--repeat", "0"], "1..20"), (["--size", "x"], "WxH")],
            long=["--size", "2048x2048"], make=("bench",)),
    Command("tracer.bench", "tracer.bench:main", ["--size", "8", "--repeat", "1", "--no-pin"],
            bad=[(["--repeat", "0"], "1..20"), (["--size", "0"], "1..8192")],
            long=["--size", "4096", "--no-pin"]),
    Command("gen.verilog", "gen.verilog:main", _UNIT, (Output("-o", "file"),),
            bad=[(["--step", "0"], "1..64"), (["--base", "-1"], "0..4294967295"),
                 (["--rows", "3"], "power of two")],
            long=[*_BIG_UNIT, "-o", "{out}/u.v"],
            clash=[(["-o", "{out}/u.json"], "clashes"), (["-o", "{out}/u.vlt"], "clashes")],
            bad_json=[(["--from-report", "{json}", "--scene", "cornell"], "JSON")]),
    Command("gen.resources", "gen.resources.cli:main", [*_UNIT, "--family", "xc2v", "--no-depth"],
            (Output("--out", "folder", "resources.json"), Output("-o", "file")),
            bad=[(["--family", "xc9"], "invalid choice"), (["--pending", "0"], "pending")],
            long=["--family", "xc2v", "--out", "{out}/res"],
            clash=[(["--out", "{out}/res", "-o", "{out}/res/resources.md"], "clashes"),
                   (["--out", "{out}/res", "-o", "{out}/res"], "clashes")],
            make=("resources",)),
    Command("gen.resources --family ecp5", "gen.resources.cli:main", _UNIT,
            (Output("--out", "folder", "pnr.json"), Output("-o", "file")),
            bad=[(["--freq", "0"], "[1.0, 1000.0]"), (["--threads", "0"], "1..256")],
            long=["--family", "ecp5", "--out", "{out}/pnr"],
            clash=[(["--out", "{out}/p", "-o", "{out}/p/pnr.md"], "clashes")],
            bad_json=[(["--estimate", "{json}"], "JSON")],
            make=("pnr",)),
    Command("gen.sweep", "gen.sweep:main", ["--plot-only"], (Output("--out", "folder"),),
            bad=[(["--steps", "65"], "1..64"), (["--lanes", "3"], "1..2")],
            long=["--widths", "64", "--steps", "4", "--fills", "linear", "--lanes", "2",
                  "--out", "{out}/sweep"],
            bad_json=[(["--plot-only", "--out", "{json_dir}"], "not valid JSON")]),
    Command("gen.report", "gen.report.cli:main",
            ["--scenes", "gradient", "--size", "16x8", "--no-progress"],
            (Output("-o", "folder", "REPORT.md"), Output("--cache", "folder")),
            bad=[(["--steps", "8-2"], "is empty"), (["--scheduler", "notaurl"], "HOST:PORT"),
                 (["--scheduler", "tcp://127.0.0.1:1"], "nothing answers"),
                 (["--target-share1", "101"], "[0.0, 100.0]")],
            long=["--scenes", "gradient", "--size", "32x32", "--no-timing", "--no-hw-sim",
                  "-o", "{out}/rep"],
            busy="sweep:",
            clash=[(["-o", "{out}/r", "--cache", "{out}/r/REPORT.md"], "clashes"),
                   (["-o", "{out}/r", "--cache", "{out}/r"], "clashes")],
            bad_json=[(["--from-run", "{json_dir}"], "JSON")],
            make=("report",)),
    Command("sim.cycle_bench", "sim.cycle_bench:main", ["--sizes", "8x2", "--latencies", "0"],
            bad=[(["--pending", "0"], "1..256"), (["--lanes", "3"], "1..2"),
                 (["--latencies", "-1"], "0..256"), (["--sizes", "4"], "WxH")],
            long=["--sizes", "512x64", "--latencies", "0,128"]),
    Command("sim.frame_time_fit", "sim.frame_time_fit:main", ["--only-done", "--unit", "row"],
            (Output("--out", "folder"),),
            bad=[(["--unit", "nope"], "invalid choice")],
            long=["--unit", "row", "--out", "{out}/f"],
            bad_json=[(["--only-done", "--out", "{json_dir}"], "runs.jsonl")]),
    Command("tb.bench", "tb.bench:main", ["--size", "8x2", "--skip-wall"],
            (Output("--out", "folder", "bench_cosim.json"),),
            bad=[(["--step", "0"], "1..64"), (["--timing-sim", "x"], "invalid choice")],
            long=["--out", "{out}/b"], make=("bench",)),
    Command("tb.bench_frame", "tb.bench_frame:main", ["--size", "8x2", "--sim", "icarus"],
            (Output("--out", "folder"),),
            bad=[(["--latency", "257"], "0..256"), (["--rows", "3"], "power of two")],
            long=["--size", "256x64", "--sim", "icarus", "--out", "{out}/bf"],
            make=("bench", "bench-frame")),
    Command("tb.demo", "tb.demo:main", ["--size", "8x4", "--no-cosim"],
            (Output("--out", "folder", "cosim_paper_hw.png"),),
            bad=[(["--scene", "nope"], "invalid choice"),
                 (["--size", "8"], "WxH")],
            long=["--out", "{out}/demo"],
            bad_json=[(["--report", "{json}"], "JSON")],
            make=("demo",)),
    Command("golden.benchmark", "golden.benchmark:main", ["--size", "4", "--repeat", "1"],
            bad=[(["--size", "0"], "1..8192"), (["--size", "-5"], "1..8192"),
                 (["--modes", "nope"], "refine")],
            long=["--size", "2048", "--modes", "refine"],    # no numba compile (not interruptible)
            make=("bench",)),
    Command("golden.compare_methods", "golden.compare_methods:main", ["--size", "16"],
            (Output("--cache", "folder"),),
            bad=[(["--size", "8"], "16..2048"), (["--scenes", "nope"], "cornell")],
            long=["--size", "1024", "--cache", "{out}/c"]),
    Command("golden.target_rays", "golden.target_rays:main",
            ["--size", "16x16", "--scenes", "gradient"], (Output("--cache", "folder"),),
            bad=[(["--size", "0x4"], "width"), (["--scenes", "nope"], "cornell"),
                 (["--relax", "0.5"], "[1.0, 100.0]")],
            long=["--size", "1024x768", "--scenes", "cornell,spheres,thin,gradient",
                  "--cache", "{out}/c"]),
    Command("formal", "formal.runner:main", ["--only", "tiny", "--depth", "2"],
            (Output("--out", "folder"),),
            bad=[(["--depth", "0"], "1..1000"), (["--jobs", "17"], "1..16"),
                 (["--only", "nope"], "tiny")],
            long=["--only", "tiny", "--out", "{out}/f"], make=("formal",)),
)


def by_name(name: str) -> Command:
    """The row of ``name``."""
    return next(c for c in COMMANDS if c.name == name)
