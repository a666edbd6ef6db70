"""Mesh files as a new user writes them (issue 11 defects) and the tracer's ID words."""

import numpy as np
import pytest

from tracer import SceneError, Tracer, scenes
from tracer.scenes import load_mesh_scene

OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    return path


def test_obj_with_a_latin1_byte_in_a_comment_loads(tmp_path):
    path = _write(tmp_path, "latin.obj", b"# caf\xe9 au lait\n" + OBJ)
    scene = load_mesh_scene(path)
    assert scene.triangle_count == 1
    assert scene.vertices.max() == 1.0


def test_binary_garbage_is_named_binary(tmp_path):
    data = bytes(np.random.default_rng(3).integers(0, 256, 600, dtype=np.uint8))
    path = _write(tmp_path, "garbage.obj", data)
    with pytest.raises(SceneError, match="garbage.obj does not parse: it holds binary data"):
        load_mesh_scene(path)


def test_empty_text_file_is_still_called_empty(tmp_path):
    with pytest.raises(SceneError, match="is empty: no triangles"):
        load_mesh_scene(_write(tmp_path, "blank.obj", b"# nothing here\n"))


@pytest.mark.parametrize("value", ["1e39", "-4e38", "1e300"])
def test_vertex_beyond_float32_is_named_out_of_range(tmp_path, value):
    path = _write(tmp_path, "big.obj", f"v 0 0 0\nv {value} 0 0\nv 0 1 0\nf 1 2 3\n".encode())
    with pytest.raises(SceneError, match="out of float32 range") as info:
        load_mesh_scene(path)
    assert "degenerate" not in str(info.value)


def test_trace_ids_costs_no_extra_ray_and_matches_trace():
    tr = Tracer(scenes.build("cornell"), 40, 30)
    frame = tr.render()
    primary = tr.counters.primary
    colours, ids = tr.render_ids()
    assert tr.counters.primary == 2 * primary
    assert np.array_equal(colours, frame)
    assert ids.dtype == np.uint16 and ids.shape == frame.shape
    # material ids + 1 in bits 0-7, normal class 1..6 in bits 8-10 (0 on a miss)
    mat, normal = ids & 0xFF, ids >> 8
    assert set(np.unique(normal).tolist()) <= set(range(7))
    assert np.array_equal(mat == 0, normal == 0)
    assert len(np.unique(mat[mat > 0])) >= 3           # walls, blocks, light
    xs, ys = np.array([5, 30, 12]), np.array([7, 20, 29])
    c, i = tr.trace_ids(xs, ys)
    assert np.array_equal(c, frame[ys, xs]) and np.array_equal(i, ids[ys, xs])


def test_a_tracer_is_a_golden_trace_callback_with_ids():
    import golden

    tr = Tracer(scenes.build("thin"), 48, 16)
    frame, ids = tr.render_ids()
    p = golden.Params(48, 16, 8, 8, "linear", id_bits=8)
    live = golden.run(tr, p)
    known = golden.interpolate(frame, p, ids=ids)
    assert np.array_equal(live.frame, known.frame) and np.array_equal(live.traced, known.traced)
    plain = golden.interpolate(frame, golden.Params(48, 16, 8, 8, "linear"))
    assert known.accounting.rays >= plain.accounting.rays
