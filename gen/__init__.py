"""Generators, by job:

- :mod:`gen.verilog`: Verilog emission of the unit (``python -m gen.verilog``);
- :mod:`gen.resources`: synthesis with Yosys, the timing estimate, devices and the
  resource sweep (``python -m gen.resources``, ``python -m gen.sweep``);
- :mod:`gen.report`: the image-quality study, error against run time
  (``python -m gen.report``).
"""

# a Ctrl-C while `python -m` imports this package: one line, exit 130 (cmdline.starting)
from cmdline.starting import quiet_interrupt_while_starting

quiet_interrupt_while_starting()

__all__ = []
