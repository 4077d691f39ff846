"""Check a user's joint-torque regressor against Pinocchio's, column by column.

:func:`check_regressor` is the entry point.

On random states (:func:`~urdfdyn.check.crosscheck.sample_states`, within the joint limits), each
of the user's columns is compared with the reference column of the same parameter
(:mod:`~urdfdyn.regressors.parameter_vector` names them). A column that differs is
diagnosed: ``wrong sign`` (it is −1 times the reference), ``scaled by S`` (S times it),
``missing`` (all zero where the reference is not), ``swapped with column L (N)`` (two columns
exchanged), ``equals column L (N)`` (another parameter's column: a misnamed one), ``extra``
(nonzero where the reference is zero), else ``wrong``.

Then the torques: the reference's own identity Y·π = RNEA (π from the URDF), and the user's Y·π:
with the URDF's π when the user's columns cover every nonzero reference column; otherwise (a base
regressor, or the identifiable columns only) the user's Y must still span the torques: π is
fitted by least squares over the samples and the residual is the row's error. That fit only sees
the URDF's π: an omitted column whose URDF value is 0 (a planar arm's m·c_z) leaves no residual.
So every omitted column that is nonzero on the samples must also lie in the span of the user's
columns (:func:`unspanned`, a least-squares rank test with :data:`SPAN_TOLERANCE`); one that does
not is an identifiable parameter the regressor cannot express, and the check FAILs naming it.
For a planar chain,
the report shows the base parameters symbolically and their values from the URDF (sympy is
imported only then).
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from ..engines.pinocchio import PinocchioDynamics
from ..errors import InvalidInput, UrdfDynError
from ..model.robot import Robot
from ..regressors.parameter_vector import ParameterVector, parameters
from ..regressors.reference import regressor
from ..regressors.user_regressor import UserRegressor, load_user_regressor
from .crosscheck import sample_states
from .regressor_report import ColumnRow, RegressorReport, TorqueRow

__all__ = ["check_regressor", "unspanned", "DEFAULT_TOLERANCE", "SPAN_TOLERANCE", "ZERO_FLOOR"]

DEFAULT_TOLERANCE = 1e-9
"""Relative tolerance of every row. Pinocchio's regressor and an exact hand derivation agree to
~1e-15 relative; 1e-9 leaves room for rounding in long chains and catches any modelling error
(a wrong sign, factor, term or column is an O(1) relative error)."""

SPAN_TOLERANCE = 1e-8
"""An omitted reference column b is in the span of the user's columns A when the least-squares
residual over all samples is small: ||b − A·x|| <= SPAN_TOLERANCE·||b|| (2-norms over every
state and joint). A column that is a combination of the user's (a base regressor's folded mass
m2 = l1·m1c1x-column + l1²·I1yy-column) leaves ~1e-15 relative (rounding, times the condition of
A, ~1e3 for a 6-link arm); an identifiable direction the user left out leaves O(1)."""

ZERO_FLOOR = 1e-3
"""A column's error is relative to max(its own largest |reference|, ZERO_FLOOR × the largest
|entry| of the whole reference Y): a column that is zero in the reference (a planar chain's
m·c_y, I_xx, ...) must be zero to 1e-12 of Y's scale, not exactly."""


def _worst(err: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray
           ) -> dict[str, list[float]]:
    b = int(np.unravel_index(np.argmax(err), err.shape)[0])
    return {"q": q[b].tolist(), "dq": dq[b].tolist(), "ddq": ddq[b].tolist()}


def _distinct(s: float) -> str:
    """``s`` with enough digits (6 to 17) that the text is not ``1`` or ``-1`` unless s is."""
    for digits in range(6, 18):
        text = f"{s:.{digits}g}"
        if abs(float(text)) != 1.0 or abs(s) == 1.0:
            return text
    return repr(s)


def _column_row(j: int, user: UserRegressor, Yu: np.ndarray, Yr: np.ndarray,
                ref: ParameterVector, tol: float, floor: float,
                states: tuple[np.ndarray, np.ndarray, np.ndarray]) -> ColumnRow:
    k = user.columns[j]
    u, r = Yu[..., j], Yr[..., k]
    scale = float(np.max(np.abs(r)))
    bound = tol * max(scale, floor)
    diff = np.abs(u - r)
    err = float(np.max(diff))
    name, lab = ref.names[k], ref.labels[k]
    if err <= bound:
        verdict = "zero in both" if scale <= floor * tol else "ok"
        return ColumnRow(name, lab, verdict, err, scale, True)
    worst = _worst(diff, *states)
    if float(np.max(np.abs(u))) <= bound:
        return ColumnRow(name, lab, "missing (all zero where the reference is not)", err, scale,
                         False, worst)
    if scale > floor * tol:
        s = float(np.vdot(u, r) / np.vdot(r, r))
        if float(np.max(np.abs(u - s * r))) <= tol * max(scale, floor) * max(1.0, abs(s)):
            verdict = ("wrong sign" if abs(s + 1.0) <= max(tol, 1e-12)
                       else f"scaled by {_distinct(s)}")
            return ColumnRow(name, lab, verdict, err, scale, False, worst)
    for other in range(Yr.shape[-1]):
        if other == k:
            continue
        o = Yr[..., other]
        o_scale = float(np.max(np.abs(o)))
        if o_scale <= floor * tol:
            continue
        for sign, word in ((1.0, "equals"), (-1.0, "equals minus")):
            if float(np.max(np.abs(u - sign * o))) <= tol * max(o_scale, floor):
                verdict = (f"{word} column {ref.labels[other]} ({ref.names[other]}): swapped or "
                           "misnamed")
                return ColumnRow(name, lab, verdict, err, scale, False, worst)
    if scale <= floor * tol:
        return ColumnRow(name, lab, "extra (nonzero where the reference is zero)", err, scale,
                         False, worst)
    return ColumnRow(name, lab, "wrong", err, scale, False, worst)


def _swaps(rows: list[ColumnRow]) -> list[ColumnRow]:
    """Two columns that each equal the other's reference: ``swapped with column L (N)``."""
    from dataclasses import replace
    by_name = {r.name: r for r in rows}
    out = []
    for r in rows:
        other = r.verdict.partition("(")[2].partition(")")[0]
        partner = by_name.get(other)
        if r.verdict.startswith("equals column") and partner is not None \
                and partner.verdict.startswith(f"equals column {r.label} ({r.name})"):
            r = replace(r, verdict=f"swapped with column {partner.label} ({partner.name})")
        out.append(r)
    return out


def _torque_row(quantity: str, tau_fit: np.ndarray, tau: np.ndarray, tol: float,
                note: str = "") -> TorqueRow:
    err = float(np.max(np.abs(tau_fit - tau)))
    scale = float(np.max(np.abs(tau)))
    rel = err / scale if scale > 0 else err
    return TorqueRow(quantity, err, rel, tol, bool(rel <= tol), note)


def unspanned(Yr: np.ndarray, columns: tuple[int, ...] | list[int], absent: list[int],
              tol: float = SPAN_TOLERANCE) -> list[int]:
    """The omitted reference columns that carry directions the user's columns do not span.

    Args:
        Yr: the reference regressor over the samples, shape (B, n, P).
        columns: the reference indices of the user's columns (their reference values are used,
            so a wrong column is reported once, by its own row, not again here).
        absent: the omitted reference columns that are nonzero on the samples, in reference
            order.
        tol: relative residual above which a column is outside the span (see
            :data:`SPAN_TOLERANCE`).

    Returns:
        The indices in ``absent``, taken in order, each of whose column is not a combination of
        the user's columns and of the ones returned before it (relative least-squares residual
        > tol): as many as the identifiable directions lost (rank([Y_user, Y_absent]) −
        rank(Y_user)). A column that is a combination of those is not named again (leaving out
        I1yy makes the mass m2 unexpressible too; only I1yy is named).
    """
    flat = Yr.reshape(-1, Yr.shape[-1])
    A = flat[:, list(columns)]
    basis = np.zeros((flat.shape[0], 0))
    if A.shape[1]:
        u, sv, _ = np.linalg.svd(A, full_matrices=False)
        basis = u[:, sv > tol * sv[0]] if sv[0] > 0 else basis
    out = []
    for k in absent:
        b = flat[:, k]
        r = b - basis @ (basis.T @ b)
        r = r - basis @ (basis.T @ r)        # twice: Gram-Schmidt stays orthogonal to rounding
        size = float(np.linalg.norm(b))
        if size > 0 and float(np.linalg.norm(r)) > tol * size:
            out.append(k)
            basis = np.hstack([basis, (r / np.linalg.norm(r))[:, None]])
    return out


def _planar_base(robot: Robot, ref: ParameterVector) -> tuple[Any, np.ndarray] | None:
    """The planar base parameters and their values from the URDF, or ``None`` (not planar)."""
    from ..model.arm import PlanarArm
    if robot.floating_base:
        return None
    try:
        arm = PlanarArm.from_urdf(cast(Any, robot.urdf))   # a UrdfText is read too
    except UrdfDynError:
        return None
    from .._util.optional import require
    require("sympy", "check --regressor of a planar chain (its base parameters, exact)")
    from ..regressors.planar_base import base_parameters
    base = base_parameters(arm.n_dof, links=ref.links)
    return base, base.values(ref.as_dict(), [link.length for link in arm.links])


def check_regressor(user: str | object, robot: Robot, *, samples: int = 200, seed: int = 0,
                    tol: float = DEFAULT_TOLERANCE, base: bool = True,
                    name: str | None = None) -> RegressorReport:
    """Compare a user's regressor with Pinocchio's on random states.

    Args:
        user: ``MODULE:ATTR`` (see :mod:`~urdfdyn.regressors.user_regressor`) or an object
            with ``regressor(q, dq, ddq)`` (and optionally ``parameter_names``).
        robot: the model (the reference regressor, π and RNEA come from it).
        samples: random states, >= 1.
        seed: seed of the states' generator.
        tol: relative tolerance of every row, in (0, 1).
        base: for a planar chain, add its base parameters (imports sympy; n = 6 takes seconds).
        name: what to call the user's regressor in the report (default: the spec or the
            object's class name).

    Returns:
        The :class:`~urdfdyn.check.regressor_report.RegressorReport`.

    Raises:
        InvalidInput: bad samples or tolerance, bad ``parameter_names``.
        EngineError: the user's object cannot be loaded or called, or returns a wrong shape.
    """
    from ..regressors.user_regressor import wrap_regressor

    if not isinstance(samples, int) or samples < 1:
        raise InvalidInput(f"samples must be an integer >= 1, got {samples!r}")
    if not 0.0 < float(tol) < 1.0:
        raise InvalidInput(f"tol must be in (0, 1), got {tol!r}")
    reference = PinocchioDynamics(robot)
    ref = parameters(robot)
    rng = np.random.default_rng(seed)
    q, dq, ddq = sample_states(robot.nv, samples, rng, reference.limits().position)
    probe = (q[0], dq[0], ddq[0])
    if name is None:
        name = user if isinstance(user, str) else type(user).__name__
    wrapped = (load_user_regressor(user, robot, ref, probe) if isinstance(user, str)
               else wrap_regressor(user, robot, ref, name, probe))
    Yr = regressor(reference, q, dq, ddq)
    Yu = wrapped(q, dq, ddq)
    floor = ZERO_FLOOR * float(np.max(np.abs(Yr)))
    states = (q, dq, ddq)
    columns = [_column_row(j, wrapped, Yu, Yr, ref, tol, floor, states)
               for j in range(len(wrapped.columns))]
    columns = _swaps(columns)
    nonzero = [k for k in range(len(ref)) if float(np.max(np.abs(Yr[..., k]))) > floor * tol]
    absent = [ref.names[k] for k in nonzero if k not in wrapped.columns]
    outside = unspanned(Yr, wrapped.columns, [ref.names.index(a) for a in absent])
    tau = reference.inverse_dynamics(q, dq, ddq)
    torques = [_torque_row("reference Y·π (URDF's π) vs RNEA", Yr @ ref.values, tau, tol)]
    if not absent:
        pi_user = ref.values[list(wrapped.columns)]
        torques.append(_torque_row("your Y·π (URDF's π) vs RNEA", Yu @ pi_user, tau, tol))
    else:
        A = Yu.reshape(-1, Yu.shape[-1])
        fit, *_ = np.linalg.lstsq(A, tau.reshape(-1), rcond=None)
        torques.append(_torque_row(
            "your Y·π (π fitted) vs RNEA", Yu @ fit, tau, tol,
            f"{len(absent)} nonzero reference columns are not yours, so π is fitted by least "
            "squares over the samples (a base regressor spans τ): π_fit = "
            + ", ".join(f"{n}={v:.6g}" for n, v in zip(wrapped.names, fit, strict=True))))
    report = RegressorReport(robot=robot.name, regressor=name, samples=samples, seed=seed,
                             tol=float(tol), columns=columns, absent=absent, torques=torques,
                             missing=[{"name": ref.names[k], "label": ref.labels[k],
                                       "urdf_value": float(ref.values[k])} for k in outside],
                             lost=len(outside))
    planar = _planar_base(robot, ref) if base else None
    if planar is not None:
        info, values = planar
        data = info.to_json_data()
        data["values"] = dict(zip(info.columns, values.tolist(), strict=True))
        cols = [ref.names.index(c) for c in info.columns]
        report.torques.append(_torque_row("reference Y_base·π_base vs RNEA", Yr[..., cols] @ values,
                                          tau, tol))
        report.base = data
        report.base_text = info.to_text() + "\n  values from the URDF: " + ", ".join(
            f"{c}={v:.6g}" for c, v in zip(info.columns, values, strict=True))
    return report
