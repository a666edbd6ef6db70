"""cocotb co-simulation regression of the interpolation unit.

The package is arranged like the verilog-axis testbenches, in three layers:

- the environment, :mod:`tb.env`: the ``TB`` class holding the clock, the reset,
  the bus-functional models (the tracer model of :mod:`tb.tracer_model` on
  ``m_ray``/``s_pix``, a ``cocotbext-axi`` sink on ``m_fb``), the per-cycle
  protocol monitor and the scoreboard (:mod:`tb.scoreboard`: frame-buffer writes,
  ray set and statistics against the golden model);
- the cocotb tests, :mod:`tb.cocotb_unit` (run inside the simulator);
- the pytest driver, ``tb/test_regression.py`` with ``tb/conftest.py`` (the merged
  coverage report): one pytest test per parameter set of :mod:`tb.regression_cases`,
  which takes the list of cocotb tests from :mod:`tb.cocotb_unit` itself (every
  function decorated with ``cocotb.test``).

Beside them: :mod:`tb.runner` emits the Verilog for a parameter set, builds it in
Icarus Verilog or Verilator through :mod:`cocotb_tools.runner` and runs the cocotb
tests, failing loudly when one fails; :mod:`tb.frames` holds frames traced in advance
by the Embree tracer (docs/CONTRACT.md section 5), cached on disk, plus random rows;
:mod:`tb.coverage` the functional coverage (cocotb-coverage) and its merge;
:mod:`tb.generator_adapter` the one place that knows how :func:`gen.verilog.generate`
takes parameters; :mod:`tb.cocotb_selftest` two cocotb tests (one fails on purpose)
that check the runner's failure reporting; :mod:`tb.demo` and :mod:`tb.bench` the
demo and the throughput benchmark.

Environment: ``SIM`` (``icarus`` by default, or ``verilator``), ``SIM_LONG=1``
(adds 320x240 frames), ``WAVES=1`` (FST from Icarus, VCD from Verilator, in
the build folder ``build/tb/<sim>/<key>_waves/``).
"""

# a Ctrl-C while `python -m` imports this package: one line, exit 130 (cmdline.starting)
from cmdline.starting import quiet_interrupt_while_starting

quiet_interrupt_while_starting()

__all__ = []
