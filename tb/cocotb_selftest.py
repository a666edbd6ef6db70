"""cocotb tests that check the runner itself (used by ``tests/tb/test_tb_runner.py``).

``test_passes`` passes on any unit; ``test_fails`` always fails. Running both
through :func:`tb.runner.run_tests` must raise :class:`tb.runner.CocotbFailure`
naming ``test_fails``; running only ``test_passes`` must succeed.
"""

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import RisingEdge, Timer

__all__ = []


@cocotb.test()
async def test_passes(dut):
    """Clock the unit through a reset; ``busy`` stays low."""
    Clock(dut.clk, 10, unit="ns").start()
    dut.rst.value = 1
    dut.start.value = 0
    for _ in range(3):
        await RisingEdge(dut.clk)
    dut.rst.value = 0
    await RisingEdge(dut.clk)
    assert str(dut.busy.value) == "0"


@cocotb.test()
async def test_fails(dut):
    """Fails on purpose, so the runner's failure path can be tested."""
    await Timer(1, "ns")
    assert False, "deliberate failure of tb.cocotb_selftest.test_fails"
