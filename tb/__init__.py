"""cocotb co-simulation regression of the interpolation unit.

The package holds the pieces of the regression:

- :mod:`tb.runner`: emits the Verilog for a parameter set, builds it in Icarus
  Verilog or Verilator through :mod:`cocotb_tools.runner` and runs the cocotb
  tests, failing loudly when one fails;
- :mod:`tb.frames`: frames traced in advance by the Embree tracer (SPEC 5),
  cached on disk per scene and size, plus random rows;
- :mod:`tb.tracer_model`: the tracer model that answers ray requests;
- :mod:`tb.scoreboard`: checks of the frame-buffer writes, the ray set and the
  statistics against the golden model;
- :mod:`tb.coverage`: functional coverage (cocotb-coverage) and its merge;
- :mod:`tb.cocotb_unit`: the cocotb tests themselves (run inside the simulator);
- :mod:`tb.cocotb_selftest`: two cocotb tests (one fails on purpose) that
  check the runner's failure reporting;
- :mod:`tb.generator_adapter`: the one place that knows how
  :func:`gen.verilog.generate` takes parameters and names its info;
- :mod:`tb.regression_cases`: the parameter sets of ``make sim``;
- ``tb/test_regression.py`` and ``tb/conftest.py``: the pytest side
  (``python -m pytest -n 2 tb``) and the merged coverage report;
- :mod:`tb.demo` and :mod:`tb.bench`: the demo and the throughput benchmark.

Environment: ``SIM`` (``icarus`` by default, or ``verilator``), ``SIM_LONG=1``
(adds 320x240 frames), ``WAVES=1`` (FST from Icarus, VCD from Verilator, in
the build folder ``build/tb/<sim>/<key>_waves/``).
"""

__all__ = []
