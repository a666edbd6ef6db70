"""cmdline: argument types, the one-line error exit, staged outputs and PNG writing."""

import argparse
import os
import sys

import numpy as np
import pytest
from PIL import Image

from cmdline import (EXIT_INTERRUPTED, ArgumentParser, CommandError, Outputs, address,
                     check_path, check_reachable, endpoint, guarded, int_in, int_list, name_list,
                     read_json, real_in, replacing, size, size_list, write_png)


def _refused(conv, text):
    with pytest.raises(argparse.ArgumentTypeError) as exc:
        conv(text)
    return str(exc.value)


def test_int_in_names_flag_range_and_value():
    conv = int_in(1, 64, "--step")
    assert conv("1") == 1 and conv("64") == 64
    assert _refused(conv, "65") == "--step must be in 1..64 (got 65)"
    assert "whole number in 1..64" in _refused(conv, "2.5")


def test_real_in_bounds():
    conv = real_in(0.0, 1.0, "--rate", open_lo=True)
    assert conv("1") == 1.0 and conv("0.5") == 0.5
    assert "(0.0, 1.0]" in _refused(conv, "0")
    assert "(0.0, 1.0]" in _refused(conv, "nan")
    assert "must be a number" in _refused(conv, "fast")


def test_size():
    assert size("512x256") == (512, 256) and size("1X1") == (1, 1)
    assert "WxH" in _refused(size, "12")
    assert "width must be in 1..8192 (got 0)" in _refused(size, "0x4")
    assert "height must be in 1..8192 (got 9000)" in _refused(size, "4x9000")


def test_int_list_values_ranges_and_messages():
    conv = int_list(2, 64, "--steps")
    assert conv("2-5,8") == [2, 3, 4, 5, 8]
    assert conv("7") == [7]
    msg = _refused(conv, "8-2")
    assert "range 8-2 is empty" in msg and "2-8" in msg and "distinct" not in msg
    assert "lists 3 more than once" in _refused(conv, "3,2-4")
    assert "--steps values must be in 2..64 (got 1)" in _refused(conv, "1")
    assert "--steps values must be in 2..64 (got 65)" in _refused(conv, "60-65")
    assert "comma-separated" in _refused(conv, "3,,5")


def test_name_list_and_address():
    conv = name_list(("average", "linear"), "--fills")
    assert conv("linear,average") == ["linear", "average"]
    assert "average, linear" in _refused(conv, "cubic")
    assert address("--base")("0x10") == 16 and address("--base")("17") == 17
    assert "0..4294967295" in _refused(address("--base"), str(2 ** 32))


def test_parser_error_is_one_line_exit_2(capsys):
    ap = ArgumentParser(prog="prog")
    ap.add_argument("--step", type=int_in(1, 64, "--step"))
    with pytest.raises(SystemExit) as exc:
        ap.parse_args(["--step", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert "--step must be in 1..64 (got 0)" in err and "prog --help" in err


def test_guarded_turns_command_and_os_errors_into_one_line(capsys):
    @guarded
    def bad(argv):
        raise CommandError(argv)

    @guarded
    def full(argv):
        raise OSError(28, "No space left on device", "/dev/full")

    assert bad("the\nreason") == 2
    assert capsys.readouterr().err == "error: the reason\n"
    assert full(None) == 2
    assert capsys.readouterr().err == "error: No space left on device (/dev/full)\n"


def _tree(path):
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


def test_outputs_commit_renames_everything_at_once(tmp_path):
    with Outputs() as out:
        folder = out.folder(tmp_path / "a" / "b", "--out")
        single = out.file(tmp_path / "x.v", "-o")
        assert not (tmp_path / "a").exists()
        out.stage(folder / "sub" / "one.txt").write_text("1")
        out.stage(single).write_text("v")
        work = out.stage(folder / "work", folder=True)
        (work / "log").write_text("l")
        assert not (tmp_path / "a").exists() and not single.exists()
        out.commit()
    assert _tree(tmp_path) == ["a", "a/b", "a/b/sub", "a/b/sub/one.txt", "a/b/work",
                               "a/b/work/log", "x.v"]


def test_outputs_leave_nothing_behind_on_failure(tmp_path):
    (tmp_path / "keep").mkdir()
    (tmp_path / "keep" / "old.txt").write_text("old")
    with pytest.raises(RuntimeError):
        with Outputs() as out:
            folder = out.folder(tmp_path / "keep", "--out")
            out.stage(folder / "old.txt").write_text("new")
            out.stage(folder / "new.txt").write_text("new")
            out.file(tmp_path / "n" / "x.v", "-o")
            raise RuntimeError("interrupted")
    assert _tree(tmp_path) == ["keep", "keep/old.txt"]
    assert (tmp_path / "keep" / "old.txt").read_text() == "old"


def test_outputs_commit_refuses_before_moving_anything(tmp_path):
    with Outputs() as out:
        folder = out.folder(tmp_path / "o", "--out")
        out.stage(folder / "a.txt").write_text("a")
        out.stage(folder / "b.txt").write_text("b")
        (tmp_path / "o" / "b.txt").mkdir(parents=True)     # appears while the command runs
        with pytest.raises(CommandError, match="folder of that name"):
            out.commit()
    assert _tree(tmp_path) == ["o", "o/b.txt"]


@pytest.mark.parametrize("kind, make, needle", [
    ("file", lambda t: t / "d", "is a folder"),
    ("file", lambda t: t / "f" / "x.v", "is a file, not a folder"),
    ("folder", lambda t: t / "f", "exists and is not a folder"),
    ("folder", lambda t: t / "f" / "sub", "is a file, not a folder"),
])
def test_check_path_refusals(tmp_path, kind, make, needle):
    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("x")
    with pytest.raises(CommandError, match=needle):
        check_path(make(tmp_path), "-o", kind)
    assert _tree(tmp_path) == ["d", "f"]


def test_check_path_special_paths(tmp_path):
    with pytest.raises(CommandError, match="is empty"):
        check_path("", "-o")
    with pytest.raises(CommandError, match="not a regular file"):
        check_path("/dev/full", "-o", "file")
    with pytest.raises(CommandError, match="cannot write in /proc"):
        check_path("/proc/x", "-o", "folder")
    assert check_path(tmp_path / "new" / "deeper", "--out") == tmp_path / "new" / "deeper"
    assert not any(tmp_path.iterdir())


def test_write_png_frames_images_and_masks(tmp_path):
    frame = np.array([[0x102030, 0xFFFFFF]], dtype=np.uint32)
    rgb = np.asarray(Image.open(write_png(tmp_path / "f.png", frame)))
    assert rgb.tolist() == [[[0x10, 0x20, 0x30], [255, 255, 255]]]
    mask = np.asarray(Image.open(write_png(tmp_path / "m.png", np.array([[True, False]]))))
    assert mask.tolist() == [[255, 0]]
    img = np.zeros((1, 2, 3), dtype=np.uint8)
    assert np.array_equal(np.asarray(Image.open(write_png(tmp_path / "i.png", img))), img)
    with pytest.raises(ValueError, match="0..16777215"):
        write_png(tmp_path / "bad.png", np.array([[1 << 24]], dtype=np.uint32))
    with pytest.raises(ValueError, match="packed"):
        write_png(tmp_path / "bad.png", np.zeros((2, 2, 4), dtype=np.uint8))
    assert sorted(os.listdir(tmp_path)) == ["f.png", "i.png", "m.png"]


def test_sigterm_unwinds_a_guarded_command_and_removes_what_it_staged(tmp_path):
    """SIGTERM while a command works raises SystemExit(143) there: its staged files go."""
    import signal
    import threading

    from cmdline import errors

    # signal handlers can only be installed from the main thread; pytest runs tests there
    assert threading.current_thread() is threading.main_thread()
    before = signal.getsignal(signal.SIGTERM)

    @guarded
    def command(argv):
        with Outputs() as out:
            folder = out.folder(tmp_path / "o", "--out")
            out.stage(folder / "half.txt").write_text("half")
            assert signal.getsignal(signal.SIGTERM) is errors._terminate
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):          # the handler runs at the next bytecode
                pass
            out.commit()
        return 0

    with pytest.raises(SystemExit) as exc:
        command(None)
    assert exc.value.code == 143
    assert not any(tmp_path.iterdir())
    assert signal.getsignal(signal.SIGTERM) is before


def test_size_list_and_endpoint():
    assert size_list("--sizes")("64x64, 8x2") == [(64, 64), (8, 2)]
    assert "width must be in 1..8192 (got 0) in '8x2,0x4'" in _refused(size_list("--sizes"), "8x2,0x4")
    conv = endpoint("--scheduler")
    assert conv("tcp://host:8786") == ("tcp://host:8786", "host", 8786)
    assert conv("10.0.0.1:1") == ("10.0.0.1:1", "10.0.0.1", 1)
    for bad in ("notaurl", "tcp://host", "tcp://host:0", "udp://host:5", "tcp://:5"):
        assert "HOST:PORT" in _refused(conv, bad), bad


def test_check_reachable_and_read_json(tmp_path):
    import socket

    with socket.socket() as server:      # something answers: accepted
        server.bind(("127.0.0.1", 0))
        server.listen()
        check_reachable("127.0.0.1", server.getsockname()[1], "--scheduler x")
        port = server.getsockname()[1]
    with pytest.raises(CommandError, match=f"--scheduler x: nothing answers at 127.0.0.1:{port}"):
        check_reachable("127.0.0.1", port, "--scheduler x")
    (tmp_path / "a.json").write_text('{"rows": [1]}')
    assert read_json(tmp_path / "a.json") == {"rows": [1]}
    (tmp_path / "b.json").write_text('{"rows": [1')
    with pytest.raises(CommandError, match=r"b.json is not valid JSON \(.*line 1.*\); redo it"):
        read_json(tmp_path / "b.json", "redo it")
    with pytest.raises(CommandError, match="c.json: no such file"):
        read_json(tmp_path / "c.json")


def test_guarded_turns_ctrl_c_into_one_line_exit_130(tmp_path, capsys):
    @guarded
    def command(argv):
        with Outputs() as out:
            folder = out.folder(tmp_path / "o", "--out")
            out.stage(folder / "half.txt").write_text("half")
            raise KeyboardInterrupt
        return 0

    assert command(None) == EXIT_INTERRUPTED == 130
    assert capsys.readouterr().err == "interrupted\n"
    assert not any(tmp_path.iterdir())


def test_a_ctrl_c_python_cannot_raise_leaves_no_traceback(monkeypatch):
    """A Ctrl-C that lands in a finaliser (as in the import machinery's weakref callback,
    seen in CI) is dropped silently, for the interrupt's repeat to end the command; any other
    exception there is still reported."""
    class Interrupted:
        def __del__(self):
            raise KeyboardInterrupt

    class Broken:
        def __del__(self):
            raise ValueError("a real fault in a finaliser")

    @guarded
    def command(argv):
        Interrupted()
        Broken()
        return 0

    reported = []

    def hook(unraisable):
        reported.append(unraisable.exc_type)

    monkeypatch.setattr(sys, "unraisablehook", hook)
    assert command(None) == 0
    assert reported == [ValueError]
    assert sys.unraisablehook is hook           # given back when the command ends


@pytest.mark.parametrize("declare, needle", [
    (lambda o, t: (o.file(t / "u.v", "-o"), o.file(t / "u.v", "--copy")), "which writes the same"),
    (lambda o, t: (o.folder(t / "r", "--out", ["a.md"]), o.file(t / "r" / "a.md", "-o")),
     "--out (its a.md)"),
    (lambda o, t: (o.file(t / "x", "-o"), o.folder(t / "x" / "sub", "--out")),
     "would have to be a folder"),
    (lambda o, t: (o.folder(t / "r" / "sub", "--out"), o.file(t / "r", "-o")),
     "so this file would have to be a folder"),
    (lambda o, t: (o.folder(t / "r", "-o", ["a.md"]), o.claim(t / "r" / "a.md", "--cache")),
     "clashes with -o (its a.md)"),
])
def test_outputs_refuse_outputs_that_clash(declare, needle, tmp_path):
    with pytest.raises(CommandError, match="clashes with") as exc:
        with Outputs() as out:
            declare(out, tmp_path)
    assert needle in str(exc.value)
    assert not any(tmp_path.iterdir())


def test_outputs_take_distinct_outputs_in_one_folder(tmp_path):
    with Outputs() as out:
        folder = out.folder(tmp_path / "r", "--out", ["a.md"])
        copy = out.file(tmp_path / "r" / "copy.v", "-o")
        cache = out.claim(tmp_path / "cache", "--cache")
        out.stage(folder / "a.md").write_text("a")
        out.stage(copy).write_text("v")
        out.commit()
    assert _tree(tmp_path) == ["r", "r/a.md", "r/copy.v"] and cache == tmp_path / "cache"


def test_replacing_is_all_or_nothing(tmp_path):
    path = tmp_path / "store.json"
    with replacing(path) as tmp:
        tmp.write_text("one")
    assert path.read_text() == "one"
    with pytest.raises(KeyboardInterrupt):
        with replacing(path) as tmp:
            tmp.write_text("half")
            raise KeyboardInterrupt
    assert path.read_text() == "one" and _tree(tmp_path) == ["store.json"]
