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

``load_mesh_scene(path)`` frames any mesh file trimesh reads.
"""

from .cornell import build_cornell
from .gradient import build_gradient
from .mesh_file import load_mesh_scene
from .spheres import build_spheres
from .thin import build_thin

__all__ = ["SCENE_NAMES", "build", "load_mesh_scene"]

_BUILDERS = {
    "cornell": build_cornell,
    "spheres": build_spheres,
    "thin": build_thin,
    "gradient": build_gradient,
}

#: Names accepted by :func:`build`.
SCENE_NAMES = tuple(_BUILDERS)


def build(name, **options):
    """Build a built-in scene.

    Parameters
    ----------
    name : str
        One of :data:`SCENE_NAMES`.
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
        raise ValueError(f"scene name must be one of {SCENE_NAMES}, got {name!r}") from None
    return builder(**options)
