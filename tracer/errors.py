"""Errors raised by the tracer package."""

__all__ = ["SceneError"]


class SceneError(ValueError):
    """A scene, or the mesh file it comes from, cannot be traced.

    Raised for a missing file, a file that does not parse, an empty mesh,
    NaN or infinite vertices, a mesh whose triangles are all degenerate,
    out-of-range face or material indices, and too many lights. The message
    always names the problem (and the file, when there is one).
    """
