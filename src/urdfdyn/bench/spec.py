"""What the benchmark measures: engines, quantities, modes, the default sweep, the bounds.

Constants only; every other bench module reads them from here.
"""

from __future__ import annotations

__all__ = ["SCHEMA", "MEMORY_BOUND_BYTES", "HAND_ENGINES", "ENGINES", "TEXTBOOK",
           "SWEEP_ENGINES", "QUANTITIES", "MODES", "DEFAULT_DOFS", "DEFAULT_MAX_DOF",
           "FULL_BATCH_DOF", "default_dofs", "batch_for"]

SCHEMA = "urdfdyn.bench/1"
MEMORY_BOUND_BYTES = 64 << 20
"""The stated bound on peak memory above a batched call's output (temporaries are processed in
blocks of O(block · n²) bytes, independent of the batch size)."""
HAND_ENGINES = ("lagrangian", "newton-euler")
"""urdfdyn's hand-written planar engines the bench times: names of the engine registry
(:mod:`urdfdyn.engines.registry`), built through it."""
ENGINES = (*HAND_ENGINES, "pinocchio")
"""Every engine the bench times (registry names): the hand engines and the reference."""
TEXTBOOK = "lagrangian-textbook"
"""The textbook Lagrangian inverse dynamics ``M(q) q̈ + C(q, q̇) q̇ + g(q)`` with the full
Christoffel C (urdfdyn's ``coriolis_matrix``, O(n³)), timed for inverse dynamics only: the
article's way, next to urdfdyn's Jacobian-factored Lagrangian (O(n²))."""
SWEEP_ENGINES = ("lagrangian", TEXTBOOK, "newton-euler", "pinocchio")
QUANTITIES = ("mass_matrix", "inverse_dynamics", "forward_dynamics")
MODES = ("batch", "single")
_SWEEP = (2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50, 64, 80, 100)
DEFAULT_MAX_DOF = 50
"""Largest n of the default sweep (``urdfdyn bench`` without ``--max-dof``)."""
DEFAULT_DOFS = tuple(n for n in _SWEEP if n <= DEFAULT_MAX_DOF)
"""The default sweep: 2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50."""
FULL_BATCH_DOF = 16
"""Up to this n a batched case runs on the whole ``batch``; beyond, on ``batch·(16/n)²`` states
(:func:`batch_for`): an O(n²) call then costs about the same per case at every n, and the
default sweep to n = 50 stays within a minute (4,444 states at n = 24, 1,024 at n = 50: enough
that numpy's per-call overhead is a small part of a per-state time)."""


def default_dofs(max_dof: int = DEFAULT_MAX_DOF) -> tuple[int, ...]:
    """The default sweep up to ``max_dof``, always ending at ``max_dof``.

    2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50, 64, 80, 100 ≤ max_dof.
    """
    dofs = [n for n in _SWEEP if n <= max_dof]
    if not dofs or dofs[-1] != max_dof:
        dofs.append(max_dof)
    return tuple(dofs)


def batch_for(n: int, batch: int) -> int:
    """States per batched call at n: ``batch`` up to :data:`FULL_BATCH_DOF`, then fewer.

    ``batch·(16/n)²`` beyond, at least ``min(batch, 64)``.
    """
    if n <= FULL_BATCH_DOF:
        return batch
    return max(min(batch, 64), int(batch * (FULL_BATCH_DOF / n) ** 2))
