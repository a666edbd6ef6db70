"""Embree ray tracer for the interpix project (CONTRACT sections 2 and 5).

Public API::

    from tracer import Camera, PointLight, Material, Scene, Tracer, SceneError
    from tracer import scenes
    scene = scenes.build("cornell")            # or 'spheres', 'thin', 'gradient'
    scene = scenes.load_mesh_scene("bunny.ply")
    tr = Tracer(scene, 256, 256)               # encoding='srgb', reflection_depth=4
    frame = tr.render()                        # (H, W) uint32 0xRRGGBB
    colours = tr.trace(xs, ys)                 # any subset of pixels
    tr.counters                                # primary/shadow/reflection rays, nan_pixels
"""

# a Ctrl-C while `python -m` imports this package: one line, exit 130 (cmdline.starting)
from cmdline.starting import quiet_interrupt_while_starting

quiet_interrupt_while_starting()

from . import scenes
from .camera import Camera
from .colour import NAN_COLOUR, encode_radiance, pack_rgb, srgb_decode, srgb_encode, unpack_rgb
from .counters import RayCounters
from .errors import SceneError
from .light import PointLight
from .material import Material
from .scene import MAX_LIGHTS, Scene
from .textures import Checkerboard, LinearGradient
from .tracer import DEFAULT_REFLECTION_DEPTH, MAX_REFLECTION_DEPTH, MAX_SIZE, Tracer

__all__ = [
    "Camera",
    "PointLight",
    "Material",
    "Scene",
    "SceneError",
    "Tracer",
    "RayCounters",
    "Checkerboard",
    "LinearGradient",
    "scenes",
    "NAN_COLOUR",
    "MAX_LIGHTS",
    "MAX_SIZE",
    "MAX_REFLECTION_DEPTH",
    "DEFAULT_REFLECTION_DEPTH",
    "encode_radiance",
    "pack_rgb",
    "unpack_rgb",
    "srgb_encode",
    "srgb_decode",
]
