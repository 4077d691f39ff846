"""Compare a user's derivatives with Pinocchio's analytical ones: :func:`check_derivatives`.

The user's engine defines any of the methods of :mod:`~urdfdyn.check.derivative_protocol`
(``rnea_derivatives``, ``aba_derivatives``, ``dtau_dq``, ..., ``linearize``). On the cross-check's
seeded random states (:func:`~urdfdyn.check.crosscheck.sample_states`: q, dq, ddq, and
τ = RNEA(q, dq, ddq) for the forward dynamics' derivatives, so that ddq is the sampled one), each
matrix is compared with the reference's ``rnea_derivatives`` / ``aba_derivatives``
(Pinocchio's ``computeRNEADerivatives`` / ``computeABADerivatives``) and the ``A``, ``B`` of
:func:`~urdfdyn.engines.derivatives.linearize`; one report row per matrix, relative to the
largest magnitude of the reference's matrix over the states (at least ``max |y| / max |x|`` for
``∂y/∂x``, since a derivative can vanish identically: :func:`_floors`). A failed row names its wrong
entries by joint (``∂τ[elbow]/∂q[shoulder]``: sign flipped, scaled, missing) and recognises a
transposed matrix (:mod:`~urdfdyn.check.derivative_diagnosis`).

For a floating base the reference's derivatives are in Pinocchio's tangent convention (the
base's six columns along its local twist): a user's derivatives in another base convention fail
on the base columns, which the report names.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..engines.base import Engine, FloatArray
from ..engines.derivatives import has_derivatives, linearize
from ..errors import EngineError, InvalidInput
from .adapter import safe_call
from .crosscheck import sample_states
from .derivative_diagnosis import (
    confusion,
    entry_labels,
    matrix_findings,
    missing_acceleration_term,
    parts,
)
from .derivative_protocol import QUANTITIES, UserDerivatives, user_derivatives
from .report import CrosscheckReport, Row
from .rows import ILL_SUFFIX, KAPPA_ILL, all_ill_warning, compare, error_row, solve_rows

__all__ = ["check_derivatives", "DERIVATIVE_TOLERANCES", "DEFAULT_DERIVATIVE_SAMPLES"]

DERIVATIVE_TOLERANCES = {q.row: 1e-8 for q in QUANTITIES}
"""Relative tolerance of every row, 1e-8 (a user's own override must lie in (0, 1)).

Analytic derivatives agree with Pinocchio's to ~1e-14 relative (measured for the planar engines
up to 6 links: ≤ 1e-13 on 1000 states); a user's derivatives by central finite differences of
an exact engine reach ~1e-10. 1e-8 leaves room for both and for long chains, while any wrong
term (an error of order 1 relative to that term) fails. Rows through a solve with M (∂ddq/∂·,
A, B) judge ill-conditioned states apart (κ(M) > 1e8, :func:`~urdfdyn.check.rows.solve_rows`)."""

DEFAULT_DERIVATIVE_SAMPLES = 200
"""Random states of :func:`check_derivatives` by default (each state is n² numbers per row)."""

_THROUGH_M = frozenset({"∂ddq/∂q", "∂ddq/∂dq", "∂ddq/∂τ", "A", "B"})


def _tolerances(overrides: Mapping[str, float] | None) -> dict[str, float]:
    tol = dict(DERIVATIVE_TOLERANCES)
    for key, value in (overrides or {}).items():
        if key not in tol:
            raise InvalidInput(f"unknown tolerance {key!r}; valid: {', '.join(tol)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
            raise InvalidInput(f"tolerance {key!r} must be a number in (0, 1), got {value!r}")
        tol[key] = float(value)
    return tol


def _reference(reference: Engine, q: FloatArray, dq: FloatArray, ddq: FloatArray,
               tau: FloatArray) -> dict[str, FloatArray]:
    """The reference's matrices per row name."""
    rnea = reference.rnea_derivatives(q, dq, ddq)   # type: ignore[attr-defined]
    aba = reference.aba_derivatives(q, dq, tau)     # type: ignore[attr-defined]
    A, B = linearize(reference, q, dq, tau, method="analytic")
    values = dict(zip([x.row for x in QUANTITIES], (*rnea, *aba, A, B), strict=True))
    for row, value in values.items():
        if not np.all(np.isfinite(value)):
            raise EngineError(f"the reference {reference.name}'s {row} is not finite at some "
                              "sampled states; a reference must be finite wherever it judges")
    return values


def check_derivatives(engine: object, reference: Engine, samples: int = DEFAULT_DERIVATIVE_SAMPLES,
                      seed: int | None = 0, tolerances: Mapping[str, float] | None = None, *,
                      joint_names: Sequence[str] | None = None, name: str | None = None,
                      rng: np.random.Generator | None = None) -> CrosscheckReport:
    """Compare the derivative methods of ``engine`` with ``reference``'s on random states.

    Args:
        engine: an object with any of the methods of
            :mod:`~urdfdyn.check.derivative_protocol` (one state or batched); a
            :class:`~urdfdyn.engines.user.UserEngine` is unwrapped to the user's object.
        reference: an engine with ``rnea_derivatives`` and ``aba_derivatives``, normally
            :class:`~urdfdyn.PinocchioDynamics`.
        samples: random states (>= 1).
        seed: seed of ``np.random.default_rng`` (ignored when ``rng`` is given).
        tolerances: relative tolerances overriding :data:`DERIVATIVE_TOLERANCES` by row name.
        joint_names: the engine's joint order by name, when it differs from the reference's.
        name: the engine's name in the report.
        rng: a generator to draw the states from.

    Returns:
        A :class:`~urdfdyn.check.report.CrosscheckReport` with one row per matrix the engine
        gives; the ones it does not give are listed as skipped.

    Raises:
        InvalidInput: bad ``samples``, tolerances or joint names; a reference without
            derivatives.
        EngineError: the engine defines no derivative method (the message lists the accepted
            names), or the reference's values are not finite.
    """
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InvalidInput(f"samples must be an integer >= 1, got {samples!r}")
    if not has_derivatives(reference):
        raise InvalidInput(f"the reference {type(reference).__name__} has no rnea_derivatives "
                           "and aba_derivatives; use PinocchioDynamics(robot)")
    tol = _tolerances(tolerances)
    n = int(reference.n_dof)
    from ..model.limits import check_crosscheck_memory, require_movable
    require_movable(n, reference.identity.name, "check --derivatives")
    check_crosscheck_memory(2 * n, int(samples))   # the A rows are (2n)² per state
    wrapped = getattr(engine, "wrapped", None)
    if wrapped is not None and not has_derivatives(engine):   # a UserEngine: the user's object
        name = name or getattr(engine, "name", None)
        engine = wrapped
    names = tuple(reference.joint_names)
    given_rng = rng
    rng = rng if rng is not None else np.random.default_rng(seed)
    q, dq, ddq = sample_states(n, int(samples), rng, reference.limits().position)
    tau = np.asarray(reference.inverse_dynamics(q, dq, ddq), dtype=float)
    user = user_derivatives(engine, n, names, name=name, joint_names=joint_names,
                            probe={"rnea": (q[0], dq[0], ddq[0]), "aba": (q[0], dq[0], tau[0])})
    ref = _reference(reference, q, dq, ddq, tau)
    kappa = np.linalg.cond(ref["∂τ/∂ddq"])
    states = {"q": q, "dq": dq, "ddq": ddq, "tau": tau}
    floors = _floors(states)
    causes: list[BaseException] = []
    rows: list[Row] = []
    for quantity in QUANTITIES:
        if user.provides(quantity.row):
            rows += _rows(quantity, user, ref, tol[quantity.row], states, kappa, names,
                          reference, causes, floors[quantity.row])
    skipped = {x.row: _how_to_provide(x) for x in QUANTITIES if not user.provides(x.row)}
    warnings = [w for w in (all_ill_warning(kappa), _floating_note(reference)) if w]
    return CrosscheckReport(engine=user.name, reference=f"{reference.name} derivatives",
                            n_dof=n, samples=int(samples),
                            seed=seed if given_rng is None else None, rows=rows,
                            skipped=skipped, joint_names=names, warnings=warnings,
                            causes=causes)


def _how_to_provide(quantity: Any) -> str:
    """The skipped row's reason: which method would give it."""
    if quantity.separate is None:
        return "not provided: define linearize(q, dq, tau) -> (A, B)"
    combined = {"rnea": "rnea_derivatives", "aba": "aba_derivatives"}[quantity.family]
    place = "or return it third from" if quantity.index == 2 else "or"
    return f"not provided: define {quantity.separate} {place} {combined}"


def _floating_note(reference: Engine) -> str | None:
    robot: Any = getattr(reference, "robot", None)
    if robot is None or not getattr(robot, "floating_base", False):
        return None
    return ("floating base: the reference's derivatives are in Pinocchio's tangent convention "
            "(the base's columns along its local twist, linear first), not along the base's "
            "nv coordinates")


def _floors(states: dict[str, FloatArray]) -> dict[str, float]:
    """Per row, the least scale its errors are measured against: |output| / |input| sampled.

    A derivative can vanish identically (∂τ/∂dq of an arm whose outer COMs sit on their joints,
    ∂g/∂q without gravity), and rounding would then be a large relative error. The floor of
    ``∂y/∂x`` is ``max |y| / max |x|`` over the sampled states (``max |q|`` taken as π): an error
    below ``tol`` times it moves y by less than ``tol`` of its size as x sweeps its range.
    """
    size = {k: float(np.max(np.abs(v))) if v.size else 0.0 for k, v in states.items()}
    size["q"] = float(np.pi)
    size["τ"] = size["tau"]
    floors = {}
    for x in QUANTITIES:
        out = size["tau" if x.output == "τ" else "ddq"]
        var = size.get(x.variable, 0.0)
        floors[x.row] = out / var if x.row not in ("A", "B") and var > 0 else 0.0
    return floors


def _rows(quantity: Any, user: UserDerivatives, ref: dict[str, FloatArray], tol: float,
          states: dict[str, FloatArray], kappa: FloatArray, names: tuple[str, ...],
          reference: Engine, causes: list[BaseException], floor: float) -> list[Row]:
    """The row(s) of one matrix: compared, then diagnosed when failed (``floor``: _floors)."""
    row_name = quantity.row
    q, dq, ddq, tau = states["q"], states["dq"], states["ddq"], states["tau"]
    third = ddq if quantity.family == "rnea" else tau
    detail = f"{user.sources[row_name]} vs {reference.name}"
    value, error = safe_call(user, row_name, q, dq, third, causes=causes)
    if error:
        return [error_row(row_name, detail, error, tol)]
    r = ref[row_name]
    unit = quantity.unit
    if row_name in _THROUGH_M:
        out = solve_rows(row_name, detail, unit, value, r, tol, states, kappa, floor=floor)
    else:
        out = [compare(row_name, detail, unit, value, r, tol, states, floor=floor)]
    outs, ins = entry_labels(row_name, quantity.output, quantity.variable, names, r.shape[1:])
    for row in out:
        if not row.passed:
            row.diagnosis += _diagnose(row, quantity, user, value, r, states, kappa, len(out) > 1,
                                       (outs, ins), reference, causes, floor)
    return out


def _diagnose(row: Row, quantity: Any, user: UserDerivatives, value: FloatArray, r: FloatArray,
              states: dict[str, FloatArray], kappa: FloatArray, split: bool,
              labels: tuple[list[str], list[str]], reference: Engine,
              causes: list[BaseException], floor: float) -> list[str]:
    """The findings of a failed row, on the states it judges (its κ half when ``split``)."""
    row_name = quantity.row
    q, dq, ddq = states["q"], states["dq"], states["ddq"]
    if split:   # a row of the well- or of the ill-conditioned states: those states only
        ill = np.where(np.isfinite(kappa), kappa, np.inf) > KAPPA_ILL
        mask = ill if row.quantity.endswith(ILL_SUFFIX) else ~ill
        value, r, q, dq, ddq = (x[mask] for x in (value, r, q, dq, ddq))
    outs, ins = labels
    lines = matrix_findings(value, r, row.tolerance, outs, ins, floor)
    whole = bool(lines) and lines[0].startswith("the whole matrix")
    if row_name == "∂τ/∂q" and not whole:
        found, err = safe_call(parts, lambda *a: user(row_name, *a),
                               lambda *a: reference.rnea_derivatives(*a)[0],  # type: ignore[attr-defined]
                               q, dq, ddq, row.tolerance, outs, ins, floor, causes=causes)
        lines += found if found else [f"probes at dq = 0, ddq = 0 failed: {err}"]
    if row_name == "∂ddq/∂q":
        at_rest = reference.rnea_derivatives(q, dq, np.zeros_like(q))[0]  # type: ignore[attr-defined]
        M = np.asarray(reference.mass_matrix(q), dtype=float)
        hint = missing_acceleration_term(value, at_rest, M, row.tolerance)
        if hint:   # the cause first: the entries it explains follow
            lines.insert(0, hint)
    hint = confusion(value, _usual_confusions(row_name, r, reference, q, dq))
    if hint:
        lines.insert(0, hint)
    return lines


def _usual_confusions(row: str, r: FloatArray, reference: Engine, q: FloatArray,
                      dq: FloatArray) -> list[tuple[str, FloatArray]]:
    """Matrices a user's row is often mistaken for, with the finding that names the mistake.

    ``r`` is the reference's matrix at the states ``q``, ``dq`` (a subset of all the states for
    a row of ill- or well-conditioned states); M and M⁻¹ are recomputed there.
    """
    if row == "∂ddq/∂τ":
        return [("this is M, not ∂ddq/∂τ = M⁻¹", np.asarray(reference.mass_matrix(q), float))]
    if row == "∂τ/∂ddq":
        return [("this is M⁻¹, not ∂τ/∂ddq = M", np.asarray(np.linalg.inv(r), dtype=float))]
    if row == "∂τ/∂dq":
        C = np.asarray(reference.coriolis_matrix(q, dq), dtype=float)
        return [("this is C(q, dq), not ∂τ/∂dq = ∂(C·dq)/∂dq = C + (∂C/∂dq)·dq (2C for the "
                 "Christoffel C)", C), ("this is half of ∂τ/∂dq: for the Christoffel C, "
                 "∂(C·dq)/∂dq = 2C, not C", 0.5 * r)]
    return []
