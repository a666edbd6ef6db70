"""What the formal checks expect of the unit on a small frame: the golden model's colours
and traced pixels (the golden model stays the one definition of the algorithm)."""

import numpy as np

import golden

__all__ = ["expected_frame"]


def expected_frame(colours, params, ids=None, row_model=False):
    """The golden model's frame for a traced frame ``colours`` (the algorithm the unit runs:
    ``refine`` with its ``stagger``, or ``refine2d`` with its ``step_y``; see
    :meth:`hdl.UnitParams.golden_kwargs`).

    Parameters
    ----------
    colours : sequence of int
        ``W*H`` packed traced colours in raster order.
    params : hdl.UnitParams
        The unit's parameters (``eps`` must be fixed).
    ids : sequence of int or None
        ``W*H`` ID words (raster order): the model runs with ``params.id_bits`` on
        them; ``None``: the paper's test (``id_bits = 0``).
    row_model : bool
        For a ``step_y`` unit: the frame of the row algorithm (``refine``) instead (the
        ``row_model`` mutant).

    Returns
    -------
    (list of int, list of bool)
        The expected colour and the traced flag of every pixel, raster order.
    """
    frame = np.array(colours, dtype=np.uint32).reshape(params.height, params.width)
    id_bits = params.id_bits if ids is not None else 0
    kw = params.golden_kwargs()
    if row_model and params.step_y:
        kw = {k: v for k, v in kw.items() if k != "step_y"}
        kw.update(mode="refine", stagger=0)
    gp = golden.Params(**{**kw, "id_bits": id_bits})
    id_map = (np.array(ids, dtype=np.uint16).reshape(params.height, params.width)
              if id_bits else None)
    result = golden.interpolate(frame, gp, ids=id_map)
    return ([int(v) for v in result.frame.reshape(-1)],
            [bool(t) for t in result.traced.reshape(-1)])
