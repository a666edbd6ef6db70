"""``python -m tracer render``: PNGs, printed figures, and refusal of bad arguments."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import golden
from tracer import Tracer, scenes
from tracer.cli import main


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "tracer", *args],
                          capture_output=True, text=True, timeout=300)


def test_render_writes_pngs_matching_the_model(tmp_path):
    out = tmp_path / "o"
    rc = main(["render", "--scene", "gradient", "--size", "40x24", "--step", "4",
               "--eps", "6", "--fill", "linear", "-o", str(out)])
    assert rc == 0
    ref = np.asarray(Image.open(out / "reference.png"))
    interp = np.asarray(Image.open(out / "interpolated.png"))
    traced = np.asarray(Image.open(out / "traced.png"))
    err = np.asarray(Image.open(out / "error.png"))
    assert ref.shape == interp.shape == err.shape == (24, 40, 3)
    assert traced.shape == (24, 40)

    # The PNGs hold what the tracer and the model compute, independently recomputed here.
    frame = Tracer(scenes.build("gradient"), 40, 24).render()
    res = golden.interpolate(frame, golden.Params(width=40, height=24, step=4, eps=6, fill="linear"))
    def packed(img):
        img = img.astype(np.uint32)
        return (img[..., 0] << 16) | (img[..., 1] << 8) | img[..., 2]
    assert np.array_equal(packed(ref), frame)
    assert np.array_equal(packed(interp), res.frame)
    assert np.array_equal(traced == 255, res.traced)
    # Exact pixels are black in the error map, and only those.
    exact = res.frame == frame
    assert np.all(err[exact] == err[exact][0])
    assert not np.any(np.all(err[~exact] == err[exact][0], axis=-1))


def test_render_prints_accounting_and_error(tmp_path):
    r = run_cli("render", "--scene", "thin", "--size", "32x16", "--step", "5", "--eps", "8",
                "-o", str(tmp_path))
    assert r.returncode == 0, r.stderr
    for word in ("rays:", "ok segments", "PSNR", "largest channel error", "tracing wall time"):
        assert word in r.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["reference.png", "interpolated.png", "error.png", "traced.png"])


@pytest.mark.parametrize("args, needle", [
    (["--size", "0x10"], "1..8192"),
    (["--size", "9000x10"], "1..8192"),
    (["--size", "12"], "WxH"),
    (["--step", "65"], "1..64"),
    (["--step", "0"], "1..64"),
    (["--eps", "257"], "0..256"),
    (["--eps", "-1"], "0..256"),
    (["--fill", "cubic"], "average"),
    (["--mode", "zigzag"], "refine"),
    (["--scene", "nowhere"], "cornell"),
])
def test_bad_arguments_exit_nonzero_naming_the_range(tmp_path, args, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["render", *args, "-o", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert needle in err and err.startswith("error: ") and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_bad_mesh_file_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    assert main(["render", "--mesh", str(bad), "--size", "8x8", "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and ("NaN" in err or "nan" in err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.obj"]


def test_render_checks_its_folder_first_and_creates_it_only_at_the_end(tmp_path, monkeypatch):
    """The renders run only after -o is checked; a failure after them leaves no folder."""
    calls = []

    def boom(*a, **k):
        calls.append(1)
        raise RuntimeError("interrupted")

    monkeypatch.setattr(golden, "run", boom)
    out = tmp_path / "a" / "b"
    with pytest.raises(RuntimeError):
        main(["render", "--scene", "gradient", "--size", "8x4", "-o", str(out)])
    assert calls and not (tmp_path / "a").exists() and not any(tmp_path.iterdir())
    (tmp_path / "file").write_text("x")
    assert main(["render", "--scene", "gradient", "--size", "8x4",
                 "-o", str(tmp_path / "file")]) == 2
    assert len(calls) == 1          # refused before any tracing


def _packed_png(path):
    img = np.asarray(Image.open(path)).astype(np.uint32)
    return (img[..., 0] << 16) | (img[..., 1] << 8) | img[..., 2]


@pytest.mark.parametrize("scene, extra, options", [
    ("gradient", ["--mode", "refine2d", "--step-y", "3"], {"mode": "refine2d", "step_y": 3}),
    ("thin", ["--coherence", "--stagger"], {"coherence": 1, "stagger": 1}),
    ("cornell", ["--id-bits", "8"], {"id_bits": 8}),
    ("duck", ["--mode", "variable"], {"mode": "variable"}),
    ("soccerball", ["--mode", "fixed", "--id-bits", "11"], {"mode": "fixed", "id_bits": 11}),
    ("cornell", ["--test", "contrast"], {"test": "contrast"}),
    ("duck", ["--mode", "refine2d", "--test", "contrast"], {"mode": "refine2d", "test": "contrast"}),
])
def test_render_methods_beyond_the_paper_match_the_model(tmp_path, scene, extra, options):
    out = tmp_path / "o"
    rc = main(["render", "--scene", scene, "--size", "36x20", "--step", "6", "--eps", "8",
               "--fill", "linear", *extra, "-o", str(out)])
    assert rc == 0
    frame, ids = Tracer(scenes.build(scene), 36, 20).render_ids()
    params = golden.Params(width=36, height=20, step=6, eps=8, fill="linear", **options)
    res = golden.interpolate(frame, params, ids=ids if params.id_bits else None)
    assert np.array_equal(_packed_png(out / "reference.png"), frame)
    assert np.array_equal(_packed_png(out / "interpolated.png"), res.frame)
    assert np.array_equal(np.asarray(Image.open(out / "traced.png")) == 255, res.traced)


def test_render_id_test_changes_the_ray_set(tmp_path):
    """The ID test is really applied: with 11 bits cornell traces more rays than without."""
    rays = []
    for bits in ("0", "11"):
        out = tmp_path / bits
        assert main(["render", "--scene", "cornell", "--size", "40x30", "--step", "8", "--eps",
                     "64", "--id-bits", bits, "-o", str(out)]) == 0
        rays.append(int((np.asarray(Image.open(out / "traced.png")) == 255).sum()))
    assert rays[1] > rays[0]


def test_render_help_lists_every_scene_and_mode():
    from contract import MODES
    from tracer.scenes import ALL_SCENE_NAMES

    r = run_cli("render", "--help")
    assert r.returncode == 0
    text = " ".join(r.stdout.split())
    for name in ALL_SCENE_NAMES + MODES:
        assert name in text
    for flag in ("--step-y", "--coherence", "--stagger", "--id-bits", "--test"):
        assert flag in text


@pytest.mark.parametrize("extra, needle", [
    (["--step-y", "4"], "--step-y applies to mode 'refine2d' only"),
    (["--mode", "fixed", "--coherence"], "applies to mode 'refine' only"),
    (["--mode", "refine2d", "--step-y", "17"], "1..16"),
    (["--id-bits", "17"], "0..16"),
    (["--mode", "fixed", "--test", "contrast"], "--test='contrast' applies to mode 'refine', 'refine2d' only"),
    (["--test", "mitchell"], "invalid choice: 'mitchell'"),
])
def test_render_refuses_bad_method_options(tmp_path, capsys, extra, needle):
    try:
        rc = main(["render", "--scene", "gradient", "--size", "16x8", *extra, "-o", str(tmp_path / "x")])
    except SystemExit as exc:  # argparse refuses a value out of its range
        rc = exc.code
    assert rc == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
