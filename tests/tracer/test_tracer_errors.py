"""Bad input raises an error that names the problem."""

import numpy as np
import pytest

from tracer import Camera, Material, PointLight, Scene, SceneError, Tracer, scenes
from tracer.scenes import load_mesh_scene

TRI = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
CAM = Camera(position=(0.3, 0.3, -3.0), look_at=(0.3, 0.3, 0.0))


def _scene(**over):
    kw = dict(vertices=TRI, faces=[[0, 1, 2]], material_ids=[0], materials=[Material()],
              lights=[PointLight(position=(0, 0, -5))], camera=CAM)
    kw.update(over)
    return Scene(**kw)


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def test_scene_error_is_a_value_error():
    assert issubclass(SceneError, ValueError)


# ---------------------------------------------------------------- mesh files

def test_missing_file(tmp_path):
    with pytest.raises(SceneError, match="not found.*nope.obj"):
        load_mesh_scene(tmp_path / "nope.obj")


def test_directory_is_not_a_file(tmp_path):
    with pytest.raises(SceneError, match="not a file"):
        load_mesh_scene(tmp_path)


@pytest.mark.parametrize("name, text, match", [
    ("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nbroken\n",
     "broken.ply does not parse"),
    ("oor.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n", "oor.obj"),          # face index out of range
    ("mesh.nosuchformat", "v 0 0 0\n", "does not parse"),
    ("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n",
     "line.obj.*degenerate"),
    ("point.obj", "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n", "point.obj.*degenerate"),
])
def test_a_bad_mesh_file_names_itself_and_the_problem(tmp_path, name, text, match):
    with pytest.raises(SceneError, match=match):
        load_mesh_scene(_write(tmp_path, name, text))


@pytest.mark.parametrize("name, text", [
    ("empty.obj", ""),
    ("garbage.obj", "this is not a mesh\nat all\n"),
    ("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
])
def test_empty_mesh(tmp_path, name, text):
    with pytest.raises(SceneError, match=f"{name}.*(empty|no triangle)"):
        load_mesh_scene(_write(tmp_path, name, text))


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_one_non_finite_vertex(tmp_path, value):
    text = f"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 {value}\nf 1 2 3\nf 2 4 3\n"
    path = _write(tmp_path, f"bad_{value}.obj", text)
    with pytest.raises(SceneError, match=r"1 NaN or infinite vertices.*vertex 3"):
        load_mesh_scene(path)


def test_nan_vertex_in_binary_stl(tmp_path):
    import trimesh

    mesh = trimesh.creation.box()
    path = tmp_path / "nan.stl"
    mesh.export(path)
    data = bytearray(path.read_bytes())
    # Binary STL: 80-byte header, count, then per triangle 12 floats + 2 bytes.
    # Overwrite the first vertex's x of the first triangle with a float32 NaN.
    data[84 + 12: 84 + 16] = np.array([np.nan], dtype="<f4").tobytes()
    path.write_bytes(bytes(data))
    with pytest.raises(SceneError, match="NaN or infinite"):
        load_mesh_scene(path)


def test_partly_degenerate_mesh_is_counted_not_rejected(tmp_path):
    path = _write(tmp_path, "part.obj",
                  "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n")
    scene = load_mesh_scene(path)
    assert scene.degenerate_faces == 1 and scene.live_faces.tolist() == [0]


# ------------------------------------------------------------- Scene checks

def test_scene_with_no_triangles():
    with pytest.raises(SceneError, match="no triangles"):
        _scene(faces=np.zeros((0, 3), dtype=int), material_ids=np.zeros(0, dtype=int))


def test_scene_with_nan_vertex():
    v = TRI.copy()
    v[1, 2] = np.nan
    with pytest.raises(SceneError, match="NaN or infinite.*vertex 1"):
        _scene(vertices=v)


def test_scene_face_index_out_of_range():
    with pytest.raises(SceneError, match=r"0\.\.2"):
        _scene(faces=[[0, 1, 3]])


def test_scene_material_id_out_of_range():
    with pytest.raises(SceneError, match="material_ids"):
        _scene(material_ids=[1])


def test_scene_all_degenerate():
    with pytest.raises(SceneError, match="degenerate"):
        _scene(faces=[[0, 0, 1]])


def test_too_many_lights():
    lights = [PointLight(position=(0, 0, -5))] * 257
    with pytest.raises(ValueError, match=r"257.*0\.\.256"):
        _scene(lights=lights)
    assert len(_scene(lights=lights[:256]).lights) == 256


def test_coordinate_span_too_large_for_float32():
    v = np.vstack([TRI, TRI + 1.0, [[1e35, 1e35, 0.0]]])
    scene = _scene(vertices=v, faces=[[0, 1, 2], [3, 4, 5], [0, 1, 6]],
                   material_ids=[0, 0, 0])
    with pytest.raises(SceneError, match="float32"):
        Tracer(scene, 8, 8)


def test_vertex_beyond_float32_range_is_refused_by_the_scene():
    v = np.vstack([TRI, [[1e45, 1e45, 0.0]]])
    with pytest.raises(SceneError, match="out of float32 range.*vertex 3"):
        _scene(vertices=v, faces=[[0, 1, 2], [0, 1, 3]], material_ids=[0, 0])


# --------------------------------------------------------- parameter checks

@pytest.mark.parametrize("kwargs, word", [
    (dict(width=0, height=8), "width"),
    (dict(width=8193, height=8), "width"),
    (dict(width=8, height=0), "height"),
    (dict(width=8, height=9000), "height"),
    (dict(width=8, height=8, encoding="gamma"), "encoding"),
    (dict(width=8, height=8, reflection_depth=17), "reflection_depth"),
    (dict(width=8, height=8, reflection_depth=-1), "reflection_depth"),
])
def test_tracer_parameter_ranges(kwargs, word):
    with pytest.raises(ValueError, match=word):
        Tracer(_scene(), **kwargs)


def test_size_range_is_named():
    with pytest.raises(ValueError, match=r"1\.\.8192"):
        Tracer(_scene(), 10000, 8)
    with pytest.raises(TypeError, match="width"):
        Tracer(_scene(), 8.0, 8)
    with pytest.raises(TypeError, match="scene"):
        Tracer("cornell", 8, 8)


def test_trace_coordinates_checked():
    tr = Tracer(_scene(), 8, 6)
    with pytest.raises(ValueError, match=r"xs must be in 0\.\.7"):
        tr.trace(np.array([8]), np.array([0]))
    with pytest.raises(ValueError, match=r"ys must be in 0\.\.5"):
        tr.trace(np.array([0]), np.array([-1]))
    with pytest.raises(ValueError, match="same shape"):
        tr.trace(np.array([0, 1]), np.array([0]))
    with pytest.raises(TypeError, match="integers"):
        tr.trace(np.array([0.5]), np.array([0]))
    assert tr.counters.primary == 0


@pytest.mark.parametrize("make, word", [
    (lambda: Material(diffuse=(0.5, -0.1, 0.5)), "diffuse"),
    (lambda: Material(diffuse=1.5), "diffuse"),
    (lambda: Material(reflectivity=float("nan")), "reflectivity"),
    (lambda: Material(exponent=0.5), "exponent"),
    (lambda: Material(emission=-1.0), "emission"),
    (lambda: PointLight(position=(0, 0, 0), intensity=float("inf")), "intensity"),
    (lambda: PointLight(position=(0, 0, 0), intensity=-1.0), "intensity"),
    (lambda: PointLight(position=(0, 0, 0), reference_distance=0.0), "reference_distance"),
    (lambda: PointLight(position=(0, float("nan"), 0)), "position"),
])
def test_bad_material_and_light_parameters(make, word):
    with pytest.raises(ValueError, match=word):
        make()


def test_bad_scene_options():
    with pytest.raises(ValueError, match="checker_size"):
        scenes.build("spheres", checker_size=0.0)
    with pytest.raises(ValueError, match="pole_radius"):
        scenes.build("thin", pole_radius=-1.0)
