"""Moved to :mod:`sim.amaranth_frame`; re-exported here until its users import it from there."""

from sim.amaranth_frame import FrameRun, TracerModel, simulate_frame, StreamRuleError

__all__ = ["FrameRun", "TracerModel", "simulate_frame", "StreamRuleError"]
