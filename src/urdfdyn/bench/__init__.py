"""Benchmarks of the hand engines against Pinocchio: :func:`run_bench` -> :class:`BenchResult`.

Modules, in import order: ``spec`` (what is measured: constants), ``format`` (tables and plot),
``results`` (the result objects), ``cases`` (the timed cases, targets, memory), ``run`` (the sweep).
"""

from __future__ import annotations

from .results import BenchResult, Fit, Memory, Target, Timing
from .run import machine_info, run_bench
from .spec import (
                   DEFAULT_DOFS,
                   DEFAULT_MAX_DOF,
                   ENGINES,
                   MEMORY_BOUND_BYTES,
                   MODES,
                   QUANTITIES,
                   SWEEP_ENGINES,
                   TEXTBOOK,
                   batch_for,
                   default_dofs,
)

__all__ = ["run_bench", "machine_info", "BenchResult", "Timing", "Fit", "Target", "Memory",
           "DEFAULT_DOFS", "DEFAULT_MAX_DOF", "default_dofs", "batch_for", "ENGINES",
           "SWEEP_ENGINES", "TEXTBOOK", "QUANTITIES", "MODES", "MEMORY_BOUND_BYTES"]
