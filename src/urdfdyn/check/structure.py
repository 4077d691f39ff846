"""The rows a cross-check adds from the engine's own identities, whatever the reference says.

``M SPD`` (M = Mᵀ, positive definite), ``FD(ID)`` (forward dynamics undoes inverse dynamics) and
the property ``Mdot-2C skew`` (Ṁ − 2C skew-symmetric, Ṁ by central differences along dq: step
:data:`FD_STEP`, truncation ~1e-10, rounding ~1e-11, hence its tolerance 1e-6).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .adapter import safe_call
from .report import Row
from .rows import error_row, solve_rows, within

if TYPE_CHECKING:
    from .context import CheckContext

__all__ = ["structure_rows", "FD_STEP"]

FloatArray = NDArray[np.float64]

FD_STEP = 1e-5
"""Central-difference step [s] along dq for Ṁ."""


def structure_rows(ctx: CheckContext) -> None:
    """Append the engine's own identities to ``ctx.rows``.

    The rows: M SPD, FD(ID(ddq)) = ddq, and the property Ṁ − 2C skew-symmetric.
    """
    rows, eng, found, tol, states = ctx.rows, ctx.engine, ctx.found, ctx.tol, ctx.states
    q, dq, ddq = ctx.q, ctx.dq, ctx.ddq
    size_M = float(np.max(np.abs(ctx.ref["M"])))
    if "M" in found:
        M = found["M"]
        asym = np.abs(M - np.swapaxes(M, 1, 2)).reshape(len(M), -1).max(axis=1)
        scale = float(np.max(np.abs(M))) or 1.0
        eig = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))[:, 0]
        worst = int(np.argmax(asym))
        row = Row(quantity="M SPD", kind="structure", max_abs=float(asym[worst]),
                  max_rel=float(asym[worst]) / scale, tolerance=tol["M SPD"],
                  passed=within(float(asym[worst]) / scale, tol["M SPD"]) and bool(np.all(eig > 0)),
                  unit="kg·m²", worst=worst, detail="M = Mᵀ and positive definite")
        if not np.all(eig > 0):
            bad = int(np.argmin(eig))
            row.worst = bad
            row.diagnosis.append(f"M is not positive definite at state {bad} (smallest "
                                 f"eigenvalue {eig[bad]:.3g}) in {int(np.sum(eig <= 0))} states")
        if asym[worst] / scale > tol["M SPD"]:
            row.diagnosis.append(f"M is not symmetric (max |M − Mᵀ| = {asym[worst]:.3g})")
        row.worst_state = {k: v[row.worst].tolist() for k, v in states.items()}
        rows.append(row)
    if eng.provides("inverse_dynamics", "forward_dynamics"):
        value, error = safe_call(lambda: eng.forward_dynamics(q, dq, eng.inverse_dynamics(q, dq,
                                                                                       ddq)),
                                 causes=ctx.causes)
        if error:
            rows.append(error_row("FD(ID)", "forward_dynamics(inverse_dynamics(ddq)) = ddq",
                                   error, tol["FD(ID)"], "structure"))
        else:
            for row in solve_rows("FD(ID)", "forward_dynamics(inverse_dynamics(ddq)) = ddq",
                                  "rad/s²", value, ddq, tol["FD(ID)"], states, ctx.kappa,
                                  kind="structure"):
                if not row.passed:
                    row.diagnosis.append("the engine's forward and inverse dynamics are not "
                                         "inverse of each other (different M, C or g inside?)")
                rows.append(row)
    if eng.provides("coriolis_matrix"):
        mass = eng.mass_matrix if eng.provides("mass_matrix") else ctx.reference.mass_matrix
        value, error = safe_call(_skew_error, mass, eng.coriolis_matrix, q, dq, size_M,
                                 causes=ctx.causes)
        detail = "Ṁ − 2C skew-symmetric (Ṁ by central differences)"
        if error:
            rows.append(error_row("Mdot-2C skew", detail, error, tol["Mdot-2C skew"],
                                   "property"))
        elif value is not None:
            err, scale = value
            worst = int(np.argmax(err))
            rel = float(err[worst]) / scale
            row = Row(quantity="Mdot-2C skew", kind="property", max_abs=float(err[worst]),
                      max_rel=rel, tolerance=tol["Mdot-2C skew"],
                      passed=within(rel, tol["Mdot-2C skew"]), unit="kg·m²/s", worst=worst,
                      worst_state={k: v[worst].tolist() for k, v in states.items()},
                      detail=detail)
            if not row.passed:
                row.diagnosis = ["this C is not the Christoffel choice: Ṁ − 2C is not skew. "
                                 "C·dq can still be right (see the C·dq row); passivity-based "
                                 "controllers and proofs need the skew property"]
            rows.append(row)


def _skew_error(mass: Callable[..., Any], coriolis: Callable[..., Any], q: FloatArray,
                dq: FloatArray, size_M: float) -> tuple[FloatArray, float]:
    """Per state max |S + Sᵀ| with S = Ṁ − 2C (Ṁ by central differences), and its scale."""
    h = FD_STEP
    Mdot = (mass(q + h * dq) - mass(q - h * dq)) / (2 * h)
    S = Mdot - 2 * coriolis(q, dq)
    err = np.abs(S + np.swapaxes(S, 1, 2)).reshape(len(S), -1).max(axis=1)
    # Ṁ vanishes when M is constant (e.g. a 2-link arm whose last COM sits on its joint): the
    # natural size of Ṁ is then |M|·|dq|, which also sizes the finite-difference noise
    natural = size_M * float(np.max(np.abs(dq)))
    return err, max(float(np.max(np.abs(Mdot))), natural, 1e-300)
