"""Every constructor and command line refuses out-of-range values with a message
naming the range (issue 7).

One case per parameter and side (below / above its range). Already tested by
the owners and not repeated: ``golden.Params`` (``tests/golden/test_golden_params.py``),
``python -m tracer render`` (``tests/tracer/test_cli_render.py``), ``python -m
gen.verilog`` (``tests/gen/test_gen_verilog.py``), the tracer's size and the trace
coordinates (``tests/tracer/test_tracer_errors.py``).
"""

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hdl import InterpUnit
from hdl.colour_compare import ColourCompare
from hdl.interp_datapath import InterpDatapath
from tracer import Camera, Checkerboard, Material, PointLight, Tracer, scenes

REPO = Path(__file__).resolve().parents[2]


def _unit(**kw):
    args = dict(width=16, height=4, step=4, eps=8)
    args.update(kw)
    return InterpUnit(**args)


def _cornell():
    return scenes.build("cornell")


def _tb_config(**kw):
    from tb.runner import UnitConfig
    args = dict(width=16, height=4, step=4, eps=8)
    args.update(kw)
    return UnitConfig(**args)


def _formal(**kw):
    from formal import UnitProperties
    args = dict(width=8, height=2, step=3, eps=None)
    args.update(kw)
    return UnitProperties(**args)


CONSTRUCTORS = [
    # (id, callable, range text that must appear in the message)
    ("unit width low", lambda: _unit(width=0), "1..8192"),
    ("unit width high", lambda: _unit(width=8193), "1..8192"),
    ("unit height low", lambda: _unit(height=0), "1..8192"),
    ("unit height high", lambda: _unit(height=8193), "1..8192"),
    ("unit step low", lambda: _unit(step=0), "1..64"),
    ("unit step high", lambda: _unit(step=65), "1..64"),
    ("unit eps low", lambda: _unit(eps=-1), "0..256"),
    ("unit eps high", lambda: _unit(eps=257), "0..256"),
    ("unit base low", lambda: _unit(base=-1), "0..4294967295"),
    ("unit base high", lambda: _unit(base=2**32), "0..4294967295"),
    ("unit rows low", lambda: _unit(rows=1), "2..64"),
    ("unit rows high", lambda: _unit(rows=128), "2..64"),
    ("unit rows not 2^k", lambda: _unit(rows=12), "2, 4, 8, 16, 32, 64"),
    ("unit pending low", lambda: _unit(step=64, pending=31), "32..256"),
    ("unit pending high", lambda: _unit(pending=257), "..256"),
    ("unit lanes low", lambda: _unit(lanes=0), "1..2"),
    ("unit lanes high", lambda: _unit(lanes=3), "1..2"),
    ("unit fill_fifo low", lambda: _unit(fill_fifo=1), "2..64"),
    ("unit fill_fifo high", lambda: _unit(fill_fifo=65), "2..64"),
    ("unit fill", lambda: _unit(fill="cubic"), "average, linear"),
    ("comparator eps low", lambda: ColourCompare(-1), "0..256"),
    ("comparator eps high", lambda: ColourCompare(257), "0..256"),
    ("datapath max_n low", lambda: InterpDatapath("linear", 0), "1..64"),
    ("datapath max_n high", lambda: InterpDatapath("linear", 65), "1..64"),
    ("datapath fill", lambda: InterpDatapath("cubic", 4), "average, linear"),
    ("tracer reflection_depth low", lambda: Tracer(_cornell(), 8, 8, reflection_depth=-1), "0..16"),
    ("tracer reflection_depth high", lambda: Tracer(_cornell(), 8, 8, reflection_depth=17), "0..16"),
    ("camera fov low", lambda: Camera(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=0.0), "(0"),
    ("material diffuse", lambda: Material(diffuse=1.5), "[0, 1]"),
    ("material specular", lambda: Material(specular=-0.1), "[0, 1]"),
    ("material exponent", lambda: Material(exponent=0.5), "[1.0, 10000.0]"),
    ("material reflectivity", lambda: Material(reflectivity=2.0), "[0, 1]"),
    ("material emission", lambda: Material(emission=-1.0), "[0, inf)"),
    ("light intensity", lambda: PointLight(position=(0, 0, 0), intensity=-1.0), "[0.0, inf]"),
    ("light reference_distance", lambda: PointLight(position=(0, 0, 0), reference_distance=0.0),
     "(0.0, inf]"),
    ("checker size", lambda: Checkerboard(0.5, 0.5, size=0.0), "(0.0, inf]"),
    ("checker colour", lambda: Checkerboard(1.5, 0.5, size=1.0), "[0, 1]"),
    ("spheres checker_size", lambda: scenes.build("spheres", checker_size=0.0), "(0.0, inf]"),
    ("tb config width", lambda: _tb_config(width=0), "1..8192"),
    ("tb config step", lambda: _tb_config(step=65), "1..64"),
    ("tb config eps", lambda: _tb_config(eps=257), "0..256"),
    ("formal size", lambda: _formal(width=32, height=16), "1..256"),
    ("formal data_mask", lambda: _formal(data_mask=1 << 24), "0..0xFFFFFF"),
    ("formal groups", lambda: _formal(groups=("nonsense",)), "reset"),
]


@pytest.mark.parametrize("make, needle", [c[1:] for c in CONSTRUCTORS],
                         ids=[c[0] for c in CONSTRUCTORS])
def test_constructor_refuses_out_of_range_naming_the_range(make, needle):
    with pytest.raises(ValueError) as info:
        make()
    assert needle in str(info.value), str(info.value)


def test_range_ends_are_accepted():
    """The ends of every hardware range are legal (the refusals above are not off by one)."""
    _unit(width=1, height=1, step=1, eps=0)
    _unit(step=64, eps=256, base=2**32 - 1, rows=64, pending=256, lanes=1, fill_fifo=64)
    ColourCompare(0), ColourCompare(256), InterpDatapath("linear", 64), InterpDatapath("average", 1)
    Tracer(_cornell(), 8, 8, reflection_depth=16)


def test_camera_fov_range_is_named_consistently():
    msgs = []
    for fov in (0.0, 180.0):
        with pytest.raises(ValueError) as info:
            Camera(position=(0, 0, 0), look_at=(0, 0, 1), fov_deg=fov)
        msgs.append(re.sub(r".*must be (?:finite and )?in ", "", str(info.value)).split(",")[:2])
    assert msgs[0] == msgs[1]


def test_tb_config_base_range():
    with pytest.raises(ValueError, match="0..4294967295"):
        _tb_config(base=2**32)


# ------------------------------------------------------------- command lines


def _cli(*args, timeout=30):
    """Run ``python -m ...`` from the repository; a command still running after
    ``timeout`` s has not refused its arguments (a refusal needs only the imports).
    It runs in its own process group, killed whole on timeout (no orphaned tools)."""
    proc = subprocess.Popen([sys.executable, "-m", *args], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"python -m {' '.join(args)} ran on instead of refusing its arguments")
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


CLIS = [
    (("tracer", "bench", "--repeat", "0"), "1..20"),
    (("tracer", "bench", "--size", "0x4"), "1..8192"),
    (("tracer", "bench", "--step", "65"), "1..64"),
    (("tracer", "bench", "--eps", "257"), "0..256"),
    (("tb.bench", "--step", "0"), "1..64"),
    (("tb.bench", "--eps", "300"), "0..256"),
    (("tb.demo", "--size", "0x4"), "1..8192"),
    (("sim.cycle_bench", "--pending", "0", "--sizes", "8x2", "--latencies", "0"), "..256"),
    (("sim.cycle_bench", "--lanes", "3", "--sizes", "8x2", "--latencies", "0"), "1..2"),
    (("sim.cycle_bench", "--sizes", "0x4", "--latencies", "0"), "1..8192"),
    (("golden.benchmark", "--size", "0"), "1..8192"),
    (("golden.benchmark", "--repeat", "0"), "1..1000"),
    (("tracer.bench", "--repeat", "0", "--size", "8"), "1..20"),
    (("sim.cycle_bench", "--latencies", "-1", "--sizes", "8x2"), "0..256"),
    (("formal", "--depth", "0", "--list"), "1..1000"),
    (("formal", "--jobs", "0", "--list"), "1..16"),
    (("formal", "--only", "nonsense"), "known checks: tiny"),
]


@pytest.mark.parametrize("args, needle", CLIS, ids=[" ".join(c[0]) for c in CLIS])
def test_cli_refuses_out_of_range_naming_the_range(args, needle):
    r = _cli(*args)
    assert r.returncode != 0
    assert needle in r.stderr, r.stderr[-2000:]


_SWEEP_TAIL = ("--fills", "average", "--family", "xc2v", "--out", "build/stability_sweep")
CLI_FIXED = [  # D6, fixed: gen/sweep.py refuses --widths/--steps/--lanes out of range
    (("gen.sweep", "--widths", "16", "--steps", "65", "--lanes", "2", *_SWEEP_TAIL), "1..64"),
    (("gen.sweep", "--widths", "0", "--steps", "5", "--lanes", "2", *_SWEEP_TAIL), "1..8192"),
    (("gen.sweep", "--widths", "16", "--steps", "5", "--lanes", "3", *_SWEEP_TAIL), "1..2"),
]


@pytest.mark.parametrize("args, needle", [
    pytest.param(a, n, id=" ".join(a[:5])) for a, n in CLI_FIXED])
def test_cli_range_defects(args, needle):
    """Defects found here and fixed: each refuses with the range named, before any work."""
    r = _cli(*args, timeout=20)
    assert r.returncode != 0 and needle in r.stderr and "Traceback" not in r.stderr
