"""Built-in scenes and mesh-file scenes.

``build(name, **options)`` makes one of :data:`SCENE_NAMES`:

* ``cornell`` -- the Cornell box from its published dimensions
  (:mod:`tracer.scenes.cornell`);
* ``spheres`` -- mirror and diffuse spheres on a fine checkerboard
  (:mod:`tracer.scenes.spheres`);
* ``thin`` -- thin poles and wires in front of a smooth wall
  (:mod:`tracer.scenes.thin`);
* ``gradient`` -- one smoothly shaded wall, the best case
  (:mod:`tracer.scenes.gradient`).

``build`` also makes the real meshes of :data:`MESH_SCENE_NAMES` (``duck``,
``soccerball``, ``bunny``, shipped in ``pybullet_data``;
:mod:`tracer.scenes.real_meshes`). ``load_mesh_scene(path)`` frames any mesh
file trimesh reads, with its own colours and textures.
"""

from functools import partial

from .cornell import build_cornell
from .gradient import build_gradient
from .mesh_file import load_mesh_scene
from .real_meshes import MESH_SCENES, build_mesh_scene
from .spheres import build_spheres
from .thin import build_thin

__all__ = ["SCENE_NAMES", "MESH_SCENE_NAMES", "ALL_SCENE_NAMES", "build", "load_mesh_scene"]

_BUILDERS = {
    "cornell": build_cornell,
    "spheres": build_spheres,
    "thin": build_thin,
    "gradient": build_gradient,
}

#: The built-in (procedural) scenes.
SCENE_NAMES = tuple(_BUILDERS)
#: The real meshes shipped in ``pybullet_data``.
MESH_SCENE_NAMES = tuple(MESH_SCENES)
#: Every name :func:`build` accepts.
ALL_SCENE_NAMES = SCENE_NAMES + MESH_SCENE_NAMES
_BUILDERS.update({name: partial(build_mesh_scene, name) for name in MESH_SCENE_NAMES})


def build(name, **options):
    """Build a built-in scene.

    Parameters
    ----------
    name : str
        One of :data:`ALL_SCENE_NAMES`.
    **options
        Keyword options of the scene's builder (e.g. ``light_grid`` for
        ``cornell``, ``checker_size`` for ``spheres``).

    Returns
    -------
    tracer.Scene

    Raises
    ------
    ValueError
        If ``name`` is not a built-in scene, or an option is out of range.
    TypeError
        If an option is unknown to that scene.
    """
    try:
        builder = _BUILDERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"scene name must be one of {ALL_SCENE_NAMES}, got {name!r}") from None
    return builder(**options)
