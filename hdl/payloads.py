"""The payloads of the unit's internal streams, one ``StructLayout`` each.

Every stream between the unit's components carries one of these layouts, built
from the :class:`~hdl.params.UnitParams` widths (``xw``, ``yw``, ``sw``, ``nw``,
``addr_width``). Fields are listed low bits first, so a ray request's raw value
is the CONTRACT 4 coordinate word ``{y, x}`` (x in the low ``xw`` bits).

| layout | from -> to | stream kind |
|---|---|---|
| :func:`ray_layout` | ``PEArray.ref`` -> ``RowControl.ref``; ``RowControl.ray`` -> ``m_ray`` | valid/ready |
| :func:`return_layout` | ``s_pix`` -> ``RowControl.pix``; ``RowControl.ret`` -> ``PEArray.ret`` | always ready (see below) |
| :func:`segment_layout` | ``RowControl.seg`` -> ``PEArray.seg`` | valid/ready |
| :func:`fill_job_layout` | ``PEArray.job`` -> ``FillEngine.job`` | valid/ready |
| :func:`lb_write_layout` | ``RowControl.traced`` -> ``FrameBufferWriter.traced`` (always ready); ``FillEngine.fill`` -> ``FrameBufferWriter.fill`` (valid/ready) | |
| :func:`fb_beat_layout` | ``FrameBufferWriter.fb`` -> ``m_fb`` | valid/ready |
| :func:`grid_return_layout` | ``ReturnRouter.grid`` -> ``RowLauncher.grid`` | always ready |

Inside the PE array (entry numbers of :func:`entry_id_bits` bits):

| layout | from -> to | stream kind |
|---|---|---|
| :func:`entry_write_layout` | ``SegmentPipeline.write`` -> ``EntryStore.write`` | always ready |
| :func:`need_layout` | ``EntryStore.need`` -> ``TagMatch.need`` | valid/ready |
| :func:`centre_layout` | ``TagMatch.centre`` -> ``EntryStore.centre`` | always ready |
| :func:`returned_entry_layout` | ``EntryStore.fetch`` -> ``SegmentPipeline.fetch`` | valid/ready |
| ``entry_id_bits`` bits | ``SegmentPipeline.free`` -> ``EntryStore.free`` | always ready |

Returns are never refused (``s_pix_tready = 1``), so ``RowControl.pix`` and the
traced-colour line-buffer write are ``always_ready`` streams. ``RowControl.ret``
is a return *offered* to the PE array for one cycle: its ``ready`` is the PE
array's answer "this was the centre of a waiting entry, taken here"; a return
not taken is not held but routed on by the return router in the same cycle.

Every *end colour* the unit keeps (a return's ``data``, a grid segment's ``a``,
``b``, an entry's ``a``, ``b``, a centre colour ``cm``) is a *pixel* of
``p.pixel_width`` bits: RGB888 in bits 0-23 and, with ``id_bits = m > 0``, the
``m`` low bits of the tracer's ID word in bits 24..24+m-1 (``docs/METHODS.md``
section 4). Fill jobs, line-buffer writes and frame-buffer beats carry RGB888
only (:func:`rgb_of`).

With ``tid_bits = T > 0`` a ray request and a return carry a ``T``-bit request ID ``tid``
(``m_ray_tid`` / ``s_pix_tid``): the PE entry's number for a centre ray, the reserved
``UnitParams.grid_tid`` for a grid ray. Without the option no layout has the field.
"""

from amaranth.lib import data

__all__ = ["ray_layout", "return_layout", "segment_layout", "fill_job_layout",
           "lb_write_layout", "fb_beat_layout", "grid_return_layout", "entry_id_bits",
           "entry_layout", "entry_write_layout", "need_layout", "centre_layout",
           "returned_entry_layout", "stored_entry_layout", "rgb_of"]


def rgb_of(pixel):
    """The RGB888 colour (bits 0-23) of a pixel value; the value itself when it has no ID bits."""
    return pixel if len(pixel) == 24 else pixel[:24]


def _tid_field(p):
    """The request ID field (``tid_bits`` wide) of a ray or a return; none without the option."""
    return {"tid": p.tid_bits} if p.tid_bits else {}


def ray_layout(p):
    """Ray request (or a return's tag) ``{y, x}``: x in the low ``xw`` bits; with
    ``tid_bits`` its request ID ``tid`` above."""
    return data.StructLayout({"x": p.xw, "y": p.yw, **_tid_field(p)})


def return_layout(p):
    """Traced pixel ``(y, x)``: colour and ID bits (``pixel_width``); with ``tid_bits`` the
    echoed request ID ``tid``."""
    return data.StructLayout({"x": p.xw, "y": p.yw, "data": p.pixel_width, **_tid_field(p)})


def segment_layout(p):
    """Grid segment ``(y, x0, x1)`` with end colours ``a`` (at ``x0``) and ``b`` (at ``x1``)."""
    return data.StructLayout({"y": p.yw, "x0": p.xw, "x1": p.xw, "a": p.pixel_width,
                              "b": p.pixel_width})


def fill_job_layout(p):
    """Fill job: half 0 ``(x0, x0+n0, c0, c1)``, half 1 ``(x0+n0, x0+n0+n1, c1, c2)``,
    each filled when its ``en``, in line-buffer slot ``slot``."""
    return data.StructLayout({
        "slot": p.sw, "x0": p.xw, "n0": p.nw, "n1": p.nw,
        "c0": 24, "c1": 24, "c2": 24, "en0": 1, "en1": 1,
    })


def lb_write_layout(p):
    """Line-buffer write: colour ``data`` at address ``{slot, x}``."""
    return data.StructLayout({"slot": p.sw, "x": p.xw, "data": 24})


def fb_beat_layout(p):
    """Frame-buffer beat: colour, ``first`` (contract ``tuser``), ``last`` (``tlast``), address."""
    return data.StructLayout({"data": 24, "first": 1, "last": 1, "addr": p.addr_width})


def grid_return_layout(p):
    """A requested grid pixel's first return: colour ``data`` of grid index ``k`` in ``slot``
    (the grid colour store's address ``{slot, k}``)."""
    return data.StructLayout({"k": p.kw, "slot": p.sw, "data": p.pixel_width})


def entry_id_bits(p):
    """Bits of a PE-array entry number ``0..pending-1``."""
    return max(1, (p.pending - 1).bit_length())


def entry_layout(p):
    """A PE entry's payload: failing segment ``(y, x0, x1)``, centre ``m``, end colours ``a, b``."""
    return data.StructLayout({"y": p.yw, "x0": p.xw, "x1": p.xw, "m": p.xw,
                              "a": p.pixel_width, "b": p.pixel_width})


def stored_entry_layout(p):
    """A PE entry's payload as the block-RAM entry store keeps it (``tid_bits``): the
    segment as ``(y, x0, n = x1 - x0)`` (``x1`` and ``m = x0 + n // 2`` are recomputed on
    the read), so that it fits two 36-bit block-RAM words at the default widths."""
    return data.StructLayout({"y": p.yw, "x0": p.xw, "n": p.nw,
                              "a": p.pixel_width, "b": p.pixel_width})


def entry_write_layout(p):
    """Entry ``id`` written with ``entry`` (and queued for its centre ray)."""
    return data.StructLayout({"id": entry_id_bits(p), "entry": entry_layout(p)})


def need_layout(p):
    """An entry waiting for its centre ray ``(y, m)`` to be requested."""
    return data.StructLayout({"id": entry_id_bits(p), "y": p.yw, "m": p.xw})


def centre_layout(p):
    """The centre colour ``cm`` returned for entry ``id``."""
    return data.StructLayout({"id": entry_id_bits(p), "cm": p.pixel_width})


def returned_entry_layout(p):
    """A returned entry: its number, centre colour and payload."""
    return data.StructLayout({"id": entry_id_bits(p), "cm": p.pixel_width,
                              "entry": entry_layout(p)})
