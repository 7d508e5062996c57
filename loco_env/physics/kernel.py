"""The simulator kernel's former home, kept for compatibility: the kernel is the package
``loco_env.physics.step`` (one module per integrator over a shared toolkit, dispatch in
``advance_row``; the integrators' registry is ``loco_env.physics.integrators``).  New code imports
from ``loco_env.physics.step``.
"""
from __future__ import annotations

from .step import N_SCRATCH, SCRATCH, advance, advance_parallel, advance_row, observe_row
from .step.implicit_euler import _impulse  # tests/test_multibody.py: one impulse step against the input matrix

__all__ = ["N_SCRATCH", "SCRATCH", "_impulse", "advance", "advance_parallel", "advance_row", "observe_row"]
