"""Generators, by job:

- :mod:`gen.verilog`: Verilog emission of the unit (``python -m gen.verilog``);
- :mod:`gen.resources`: synthesis with Yosys, the timing estimate, devices and the
  resource sweep (``python -m gen.resources``, ``python -m gen.sweep``);
- :mod:`gen.report`: the image-quality study, error against run time
  (``python -m gen.report``).
"""

__all__ = []
