"""The planar engines' single-state fast path: jitted kernels, imported on first use.

A public method of :class:`~urdfdyn.engines.newton_euler.NewtonEulerDynamics` or
:class:`~urdfdyn.engines.lagrangian.LagrangianDynamics` called with one native float64 state
(:func:`~urdfdyn.engines._single.vectors`) runs the engine's kernel of
:mod:`~urdfdyn.engines._planar_kernels` (numba); every other call, and every call when numba is
not installed, runs the readable numpy implementation, which stays the reference the kernels are
tested against.

numba is imported only here, at the first single-state call of a planar engine (its import costs
a few tenths of a second; ``import urdfdyn`` and the commands that never call one state do not pay
it). The first call of each kernel in a process compiles it, or loads it from numba's cache
(``cache=True``: files in the package's ``__pycache__``, or numba's user cache directory when
that is not writable); ``scripts/bench_single_state.py --first-call`` measures both.
"""

from __future__ import annotations

from functools import cached_property, lru_cache
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from .base import FloatArray

if TYPE_CHECKING:
    from ._planar import PlanarChain

__all__ = ["kernels", "batch_kernels", "JitLinks"]


@lru_cache(maxsize=1)
def kernels() -> ModuleType | None:
    """The kernels module (numba-compiled on use), or ``None`` when numba cannot be imported."""
    try:
        from . import _planar_kernels
    except ImportError:   # no numba (an unsupported Python, say): the numpy path serves all calls
        return None
    return _planar_kernels


@lru_cache(maxsize=1)
def batch_kernels() -> ModuleType | None:
    """The batched kernels (:mod:`~urdfdyn.engines._planar_batch_kernels`); ``None``: no numba."""
    try:
        from . import _planar_batch_kernels
    except ImportError:   # no numba: the numpy recursion serves the batch
        return None
    return _planar_batch_kernels


class JitLinks:
    """Mixin of the planar engines: their constants in the kernels' layout, and the kernels."""

    chain: PlanarChain   # set by PlanarEngine.__init__

    @cached_property
    def _jit_links(self) -> FloatArray:
        """(4, n) masses, lengths, joint-to-COM distances, inertias (the kernels' ``links``)."""
        ch = self.chain
        return np.ascontiguousarray([ch.m, ch.L, ch.r, ch.I])

    def _kernels(self) -> ModuleType | None:
        """:func:`kernels` (looked up at call time, so a test can replace it)."""
        return kernels()

    def _batch_kernels(self) -> ModuleType | None:
        """:func:`batch_kernels` (looked up at call time, so a test can replace it)."""
        return batch_kernels()
