"""Shared helpers of the tests: colour packing, Amaranth simulation, stream put/get.

Import them in a test module with ``from conftest import pack, run_sim, ...``
(pytest puts ``tests/`` on the import path for its conftest).
"""

import numpy as np
import pytest
from amaranth.sim import Simulator

from contract import pack_rgb, unpack_rgb

__all__ = ["pack", "unpack", "run_sim", "stream_put", "stream_get"]


def pytest_collection_modifyitems(config, items):
    """Mark every test of a ``test_stability_*.py`` file ``stability`` (``-m stability``)."""
    for item in items:
        if item.path.name.startswith("test_stability_"):
            item.add_marker(pytest.mark.stability)


def pack(r, g, b):
    """``0xRRGGBB`` from channels (ints or arrays), as :func:`contract.pack_rgb`; arrays
    come back as ``uint32``."""
    code = pack_rgb(r, g, b)
    return code if isinstance(code, int) else np.asarray(code, dtype=np.uint32)


def unpack(codes):
    """Channels of ``0xRRGGBB`` codes, as :func:`contract.unpack_rgb`."""
    return unpack_rgb(codes)


def run_sim(dut, *benches, period=1e-8, deadline=None):
    """Simulate ``dut`` with a clock on its ``sync`` domain and run every testbench.

    Parameters
    ----------
    dut : Elaboratable
    *benches : async callables ``f(ctx)``
        Testbenches (``Simulator.add_testbench``).
    period : float
        Clock period in seconds.
    deadline : float or None
        Stop at this simulation time (seconds) even if a testbench is still running.
    """
    sim = Simulator(dut)
    sim.add_clock(period)
    for bench in benches:
        sim.add_testbench(bench)
    if deadline is None:
        sim.run()
    else:
        sim.run_until(deadline)


async def stream_put(ctx, stream, payload):
    """Offer ``payload`` on ``stream`` (a sink of the DUT) until it is taken."""
    ctx.set(stream.valid, 1)
    ctx.set(stream.payload, payload)
    await ctx.tick().until(stream.ready)
    ctx.set(stream.valid, 0)


async def stream_get(ctx, stream):
    """Take one payload from ``stream`` (a source of the DUT)."""
    ctx.set(stream.ready, 1)
    payload, = await ctx.tick().sample(stream.payload).until(stream.valid)
    ctx.set(stream.ready, 0)
    return payload
