"""Real meshes we did not make: the textured models shipped in ``pybullet_data``.

``pybullet`` (in the extra ``report`` of ``pyproject.toml``) installs the folder
``pybullet_data`` with its example models; nothing is downloaded at run time.
Each is loaded with :func:`~tracer.scenes.mesh_file.load_mesh_scene` (its own
MTL colours and UV texture, default camera and light). Sources and licences
are in ``tracer/README.md``.
"""

import os

from ..errors import SceneError
from .mesh_file import load_mesh_scene

__all__ = ["MESH_SCENES", "mesh_scene_path", "build_mesh_scene"]

#: Named real-mesh scenes: name -> file in ``pybullet_data``.
MESH_SCENES = {
    "duck": "duck.obj",              # UV texture duckCM.png (COLLADA sample duck)
    "soccerball": "soccerball.obj",  # UV texture colors16.png
    "bunny": "bunny.obj",            # the Stanford bunny, no colours (grey)
}


def mesh_scene_path(name):
    """Path of the named mesh in the installed ``pybullet_data``.

    Raises
    ------
    SceneError
        If ``pybullet`` is not installed or the file is missing.
    """
    try:
        import pybullet_data
    except ImportError as exc:
        raise SceneError(f"scene {name!r} needs the package pybullet (pybullet_data), part of the "
                         f"extra 'report': pip install 'interpix[report]' ({exc})") from exc
    path = os.path.join(pybullet_data.getDataPath(), MESH_SCENES[name])
    if not os.path.isfile(path):
        raise SceneError(f"scene {name!r}: {path} is not in the installed pybullet_data")
    return path


def build_mesh_scene(name):
    """The named real-mesh scene (one of :data:`MESH_SCENES`)."""
    return load_mesh_scene(mesh_scene_path(name), name=name)
