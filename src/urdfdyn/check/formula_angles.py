"""Recognising formulas written with absolute link angles: :func:`absolute_angle_hint`.

Many derivations measure each link's angle from the horizontal, φ_k; urdfdyn's q_k are relative,
so φ = S·q with S the n×n lower-triangular matrix of ones (φ_k = q_1 + … + q_k, likewise the
rates). Energies carry over by substitution; the generalised quantities by the Jacobian S:
M_rel(q) = Sᵀ M_abs(Sq) S, g_rel = Sᵀ g_abs(Sq), (C·dq)_rel = Sᵀ (C·dq)_abs(Sq, S·dq) (S is
constant). Some derivations keep the joint torques but write absolute angles in them (the
substitution alone). When every quantity the user gave matches the reference after either, the
mistake is the angle convention, not the physics, and the report says so once. The reference is
moved to absolute angles (not the user's formulas to relative ones), so a few entries suffice.
"""

from __future__ import annotations

from typing import Any

from .formula_canon import terms
from .formula_symbols import Names, canonical_symbol

__all__ = ["absolute_angle_hint"]


def _absolute_reference(reference: dict[str, Any], names: list[str], n: int, back: dict[Any, Any],
                        jacobian: bool) -> dict[str, Any]:
    """The reference in absolute angles: q = S⁻¹φ put in, and with ``jacobian`` S⁻ᵀ·…·S⁻¹."""
    import sympy

    Si = sympy.Matrix(n, n, lambda i, j: 1 if j <= i else 0).inv()
    out = {}
    for name in names:
        moved = reference[name].xreplace(back)
        if jacobian and name == "M":
            moved = Si.T * moved * Si
        elif jacobian and name in ("g", "Cdq"):
            moved = Si.T * moved
        out[name] = moved
    return out


def absolute_angle_hint(user: dict[str, dict[tuple[int, int], Any]],
                        reference: dict[str, Any], n: int, names: Names) -> str | None:
    """The note when the user's formulas are right with absolute link angles, else None.

    Each entry the user gave is compared with the reference's written in absolute angles
    (any subset of entries works).

    Args:
        user: quantity (``M``, ``Cdq``, ``g``, ``T``, ``V``; a C matrix given as its C·dq) ->
            0-based index -> the user's expression (urdfdyn's symbols).
        reference: quantity -> the reference Matrix (same substitutions as the comparison).
        n: number of joints.
        names: the user's notation (for the note).
    """
    import sympy

    if n < 2 or not user:
        return None
    q = [canonical_symbol(f"q{i + 1}") for i in range(n)]
    dq = [canonical_symbol(f"dq{i + 1}") for i in range(n)]
    back = {q[k]: q[k] - (q[k - 1] if k else 0) for k in range(n)}     # q = S⁻¹·φ
    back.update({dq[k]: dq[k] - (dq[k - 1] if k else 0) for k in range(n)})

    def matches(jacobian: bool) -> bool:
        ref = _absolute_reference(reference, list(user), n, back, jacobian)
        return all(terms(sympy.sympify(expr)) == terms(ref[name][index])
                   for name, entries in user.items() for index, expr in entries.items())

    first, second = names.user_name("q1"), names.user_name("q2")
    angles = (f"your {second} = urdfdyn's q1 + q2), but urdfdyn's are relative ({second} is "
              f"link 2's angle from link 1; only {first} is from the horizontal)")
    if matches(False):
        return (f"your formulas equal the reference if your angles are absolute (each link's "
                f"from the horizontal: {angles}")
    if any(name not in ("T", "V") for name in user) and matches(True):
        return (f"your formulas are right in absolute angles (each link's from the horizontal: "
                f"{angles}; M, g and C·dq change with the coordinates too (φ = S·q, S "
                f"lower-triangular ones: M_rel = Sᵀ·M_abs·S, g_rel = Sᵀ·g_abs): rewrite them "
                f"in relative angles")
    return None
