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
- :mod:`tb.demo` and :mod:`tb.bench`: the demo and the throughput benchmark.
"""

__all__ = []
