"""Recognising formulas written with absolute link angles: :func:`absolute_angle_hint`.

Many derivations measure each link's angle from the horizontal, φ_k; urdfdyn's q_k are relative,
so φ = S·q with S the n×n lower-triangular matrix of ones (φ_k = q_1 + … + q_k, likewise the
rates). Energies carry over by substitution; the generalised quantities by the Jacobian S:
M_rel(q) = Sᵀ M_abs(Sq) S, g_rel = Sᵀ g_abs(Sq), (C·dq)_rel = Sᵀ (C·dq)_abs(Sq, S·dq) (S is
constant). Some derivations keep the joint torques but write absolute angles in them (the
substitution alone). When every quantity the user gave matches the reference after either, the
mistake is the angle convention, not the physics, and the report says so once.
"""

from __future__ import annotations

from typing import Any

from .formula_canon import terms
from .formula_symbols import Names, canonical_symbol

__all__ = ["absolute_angle_hint"]


def _relative(name: str, entries: dict[tuple[int, int], Any], n: int, absolute: dict[Any, Any],
              S: Any) -> Any:
    """The user's quantity (in absolute angles) rewritten for relative ones, or None (partial).

    ``S`` is None for the angles alone (the user's torques are about the joints already).
    """
    import sympy

    if name in ("T", "V"):
        return sympy.Matrix([[sympy.sympify(entries[(0, 0)]).xreplace(absolute)]])
    cols = n if name == "M" else 1
    if S is None:
        return {ix: sympy.sympify(e).xreplace(absolute) for ix, e in entries.items()}
    if any((i, j) not in entries for i in range(n) for j in range(cols)):
        return None
    mine = sympy.Matrix(n, cols, lambda i, j: sympy.sympify(entries[(i, j)]))
    mine = mine.xreplace(absolute)
    moved = S.T * mine * S if name == "M" else S.T * mine
    return {(i, j): moved[i, j] for i in range(n) for j in range(cols)}


def _matches(user: dict[str, dict[tuple[int, int], Any]], reference: dict[str, Any], n: int,
             absolute: dict[Any, Any], S: Any) -> bool:
    for name, entries in user.items():
        relative = _relative(name, entries, n, absolute, S)
        if relative is None:
            return False
        if isinstance(relative, dict):
            pairs = [(e, reference[name][ix]) for ix, e in relative.items()]
        else:
            pairs = [(relative[0, 0], reference[name][0, 0])]
        if any(terms(mine) != terms(ref) for mine, ref in pairs):
            return False
    return True


def absolute_angle_hint(user: dict[str, dict[tuple[int, int], Any]],
                        reference: dict[str, Any], n: int, names: Names) -> str | None:
    """The note when the user's formulas are right with absolute link angles, else None.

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
    absolute = {q[k]: sympy.Add(*q[:k + 1]) for k in range(n)}
    absolute.update({dq[k]: sympy.Add(*dq[:k + 1]) for k in range(n)})
    S = sympy.Matrix(n, n, lambda i, j: 1 if j <= i else 0)
    first, second = names.user_name("q1"), names.user_name("q2")
    angles = (f"your {second} = urdfdyn's q1 + q2), but urdfdyn's are relative ({second} is "
              f"link 2's angle from link 1; only {first} is from the horizontal)")
    if _matches(user, reference, n, absolute, None):
        return (f"your formulas equal the reference if your angles are absolute (each link's "
                f"from the horizontal: {angles}")
    if any(name not in ("T", "V") for name in user) and _matches(user, reference, n, absolute, S):
        return (f"your formulas are right in absolute angles (each link's from the horizontal: "
                f"{angles}; M, g and C·dq change with the coordinates too (φ = S·q, S "
                f"lower-triangular ones: M_rel = Sᵀ·M_abs·S, g_rel = Sᵀ·g_abs): rewrite them "
                f"in relative angles")
    return None
