"""Generators: Verilog emission (:mod:`gen.verilog`), resource and error reports."""

__all__ = []
