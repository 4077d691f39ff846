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
