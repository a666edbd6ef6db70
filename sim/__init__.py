"""Simulation support outside the hardware: the tracer timing model and the Amaranth harness.

- :mod:`sim.tracer_timing`: the one tracer timing model (latency, reordering,
  rate) in plain Python; :mod:`tb.tracer_model` is its cocotb adapter;
- :mod:`sim.amaranth_frame`: its Amaranth adapter and the whole-frame harness
  :func:`~sim.amaranth_frame.simulate_frame`;
- :mod:`sim.cycle_bench`: cycles per frame (``python -m sim.cycle_bench``).
"""

# a Ctrl-C while `python -m` imports this package: one line, exit 130 (cmdline.starting)
from cmdline.starting import quiet_interrupt_while_starting

quiet_interrupt_while_starting()
