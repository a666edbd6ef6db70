"""The 2D adaptive step ``refine2d`` in hardware (generation option ``step_y``).

:class:`~hdl.cells.unit.Refine2dUnit` has the ports of :class:`hdl.top.InterpUnit`
(CONTRACT section 4) and runs ``refine2d`` (``docs/METHODS.md`` section 2): the frame
is processed in bands of ``s_y + 1`` rows (:mod:`hdl.cells.band_control`), cells are
tested on their four corners (:mod:`hdl.cells.corner_test`) and refined as a quadtree,
OK cells are filled (:mod:`hdl.cells.cell_fill`, :mod:`hdl.cells.bilinear`), the rows
shared by two bands by a 1D pass between their traced pixels
(:mod:`hdl.cells.row_pass`), and the band is written out in raster order
(:mod:`hdl.cells.band_output`).
"""

from .unit import Refine2dUnit  # noqa: E402

__all__ = ["Refine2dUnit"]
