"""Helpers for the formula-check tests: the reference's formulas written as a user's LaTeX."""

from __future__ import annotations

import sympy

from urdfdyn.symbolic import planar


def latex_names(n: int) -> dict:
    """urdfdyn's symbols -> a report's notation (θ, θ̇, L, l_c, I)."""
    sym = planar(n)
    names = {sym.gravity: "g"}
    for i in range(n):
        k = i + 1
        names.update({sym.q[i]: rf"\theta_{{{k}}}", sym.dq[i]: rf"\dot{{\theta}}_{{{k}}}",
                      sym.m[i]: f"m_{{{k}}}", sym.l[i]: f"L_{{{k}}}", sym.r[i]: f"l_{{c{k}}}",
                      sym.I[i]: f"I_{{{k}}}"})
    return names


def to_latex(n: int, **quantities) -> str:
    """An ``align`` block with one line per entry (``M_{12} &= …``) of the given quantities."""
    names = latex_names(n)
    lines = []
    for name, value in quantities.items():
        matrix = value if isinstance(value, sympy.MatrixBase) else sympy.Matrix([[value]])
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                rhs = sympy.latex(matrix[i, j], symbol_names=names)
                if name in ("M", "C"):
                    lhs = f"{name}_{{{i + 1}{j + 1}}}"
                elif name == "g":
                    lhs = f"G_{{{i + 1}}}"
                elif name == "Cdq":
                    lhs = rf"(C\dot{{q}})_{{{i + 1}}}"
                else:
                    lhs = name
                lines.append(f"  {lhs} &= {rhs}")
    return "\\begin{align}\n" + " \\\\\n".join(lines) + "\n\\end{align}\n"


def relative_from_absolute(n: int, **quantities):
    """urdfdyn's (relative-angle) quantities as a derivation in absolute angles writes them.

    The user's θ_k is link k's angle from the horizontal, φ = S·q (S lower-triangular ones), so
    M_abs = S⁻ᵀ M(S⁻¹φ) S⁻¹, g_abs = S⁻ᵀ g(S⁻¹φ), C_abs = S⁻ᵀ C S⁻¹ (rates likewise), T and V by
    substitution; the result is in urdfdyn's symbol names standing for the absolute angles.
    """
    sym = planar(n)
    S = sympy.Matrix(n, n, lambda i, j: 1 if j <= i else 0)
    Si = S.inv()
    back = {sym.q[k]: sym.q[k] - (sym.q[k - 1] if k else 0) for k in range(n)}
    back.update({sym.dq[k]: sym.dq[k] - (sym.dq[k - 1] if k else 0) for k in range(n)})
    out = {}
    for name, value in quantities.items():
        moved = sympy.sympify(value).xreplace(back)
        if name in ("M", "C"):
            moved = Si.T * moved * Si
        elif name in ("g", "Cdq"):
            moved = Si.T * moved
        out[name] = sympy.Matrix(moved.applyfunc(sympy.expand)) \
            if isinstance(moved, sympy.MatrixBase) else sympy.expand(moved)
    return out
