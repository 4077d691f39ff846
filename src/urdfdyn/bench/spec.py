"""What the benchmark measures: engines, quantities, modes, the default sweep, the bounds.

Constants only; every other bench module reads them from here.
"""

from __future__ import annotations

__all__ = ["SCHEMA", "MEMORY_BOUND_BYTES", "HAND_ENGINES", "ENGINES", "TEXTBOOK",
           "SWEEP_ENGINES", "QUANTITIES", "MODES", "DEFAULT_DOFS", "default_dofs"]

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
DEFAULT_DOFS = (2, 3, 4, 6, 8, 12, 16, 24)
_LONG_DOFS = (32, 40, 50, 64, 80, 100)


def default_dofs(max_dof: int = 24) -> tuple[int, ...]:
    """The default sweep up to ``max_dof``, always ending at ``max_dof``.

    2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50, … ≤ max_dof.
    """
    dofs = [n for n in DEFAULT_DOFS + _LONG_DOFS if n <= max_dof]
    if not dofs or dofs[-1] != max_dof:
        dofs.append(max_dof)
    return tuple(dofs)
