"""Ray arbiter: one registered ray-request stream, refinements before grid pixels.

The output register (``ray``) loads when it is empty or transferring; it takes
the PE array's centre-ray request (``ref``) if there is one, else the grid
issuer's next pixel (``grid``), else it empties. Its payload holds while
``valid & ~ready`` (AXI4-Stream rule of ``m_ray``).
"""

from amaranth import Module
from amaranth.lib import wiring, stream
from amaranth.lib.wiring import In, Out

from .payloads import ray_layout

__all__ = ["RayArbiter"]


class RayArbiter(wiring.Component):
    """Priority merge of two request streams into a registered one.

    Parameters
    ----------
    params : UnitParams

    Attributes
    ----------
    ref : In(stream.Signature(ray_layout))
        Refinement (centre-ray) requests, first priority.
    grid : In(stream.Signature(ray_layout))
        Grid-pixel requests.
    ray : Out(stream.Signature(ray_layout))
        The registered request stream (``m_ray``).
    """

    def __init__(self, params):
        lay = ray_layout(params)
        super().__init__({
            "ref": In(stream.Signature(lay)),
            "grid": In(stream.Signature(lay)),
            "ray": Out(stream.Signature(lay)),
        })

    def elaborate(self, platform):
        m = Module()
        load = ~self.ray.valid | self.ray.ready
        m.d.comb += [self.ref.ready.eq(load), self.grid.ready.eq(load & ~self.ref.valid)]
        with m.If(load):
            with m.If(self.ref.valid):
                m.d.sync += [self.ray.valid.eq(1), self.ray.payload.eq(self.ref.payload)]
            with m.Elif(self.grid.valid):
                m.d.sync += [self.ray.valid.eq(1), self.ray.payload.eq(self.grid.payload)]
            with m.Else():
                m.d.sync += self.ray.valid.eq(0)
        return m
