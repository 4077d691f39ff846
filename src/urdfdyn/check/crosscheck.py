"""Compare any dynamics engine with a reference, term by term: :func:`crosscheck`.

The engine is duck-typed and wrapped once (:func:`urdfdyn.engines.user.wrap_engine`): whichever of
``mass_matrix``, ``coriolis_matrix``, ``gravity_vector``, ``inverse_dynamics`` (or
``compute_torques``), ``forward_dynamics``, ``kinetic_energy`` and ``potential_energy`` the user
wrote are compared; the others are listed as skipped (the wrapper's derived defaults are never
checked as if they were the user's). Methods that only take one state at a time (like the
article's classes) are called in a loop.

Errors are reported absolute and relative to the largest magnitude of the reference quantity over
the sampled states. When a row fails, probes with dq = 0 and ddq = 0 separate the gravity,
inertial (M·ddq) and velocity (C·dq) parts, and :mod:`urdfdyn.check.diagnosis` names the pattern per
joint (sign flip, scale factor, missing term).
"""

from __future__ import annotations

import math
from typing import Callable, Mapping, Sequence

import numpy as np

from ..engines._user_calls import real_output
from ..engines.base import MASSLESS_RATIO, PROTOCOL_METHODS, Engine
from ..engines.user import wrap_engine
from ..errors import EngineError, InvalidInput
from .adapter import safe_call
from .context import CheckContext
from .convention_hint import base_convention_hint
from .diagnosis import angle_hints, describe, matrix_diagnosis, probe_parts
from .report import CrosscheckReport
from .rows import all_ill_warning, compare, error_row, solve_rows
from .structure import structure_rows

__all__ = ["crosscheck", "DEFAULT_TOLERANCES", "sample_states"]

DEFAULT_TOLERANCES = {
    "M": 1e-9, "C·dq": 1e-9, "g": 1e-9, "tau": 1e-9, "ddq": 1e-8, "KE": 1e-9, "PE": 1e-9,
    "M SPD": 1e-9, "FD(ID)": 1e-8, "Mdot-2C skew": 1e-6,
}
"""Relative tolerances, each in (0, 1) (a user's too: a relative error of 1 never passes).

Exact engines agree to ~1e-15; 1e-9 leaves room for rounding in long arms and catches any
modelling error. ``ddq`` and ``FD(ID)`` go through a solve with M, whose condition number
amplifies rounding, hence 1e-8. The skew row differentiates M by central finite differences (step
1e-5 along dq: truncation ~1e-10, rounding ~1e-11), hence 1e-6.

Ill-conditioned states are judged apart, never by widening every state's tolerance
(:mod:`urdfdyn.check.rows`): states with κ(M) <= ``KAPPA_ILL`` = 1e8 (where κ·eps ≈ 2e-8
reaches the 1e-8 above) are held to these tolerances; states with κ(M) > 1e8 get their own rows
(``"ddq (ill-conditioned)"``, ``"FD(ID) (ill-conditioned)"``, with their κ), held to
``min(max(tol, 1e-14·κ_max), 1e-3)``. A report whose every state is ill-conditioned says so in a
warning under its header."""

MAX_SAMPLES = 1_000_000
"""Most random states one cross-check draws (memory grows as samples · n²)."""

def sample_states(n: int, samples: int, rng: np.random.Generator, limits=None):
    """Random states: q ~ U(−π, π) (within joint limits), dq ~ U(−2, 2), ddq ~ U(−5, 5).

    Returns:
        ``(q, dq, ddq)``, each of shape (samples, n).
    """
    lo, hi = np.full(n, -math.pi), np.full(n, math.pi)
    if limits is not None:
        lo = np.maximum(lo, np.asarray(limits[0], dtype=float))
        hi = np.minimum(hi, np.asarray(limits[1], dtype=float))
        hi = np.where(hi > lo, hi, lo)
    q = rng.uniform(lo, hi, size=(samples, n))
    dq = rng.uniform(-2.0, 2.0, size=(samples, n))
    ddq = rng.uniform(-5.0, 5.0, size=(samples, n))
    return q, dq, ddq


def _reference_values(reference: Engine, q: np.ndarray, dq: np.ndarray,
                      ddq: np.ndarray) -> dict[str, np.ndarray]:
    """The reference's values per row name, each checked: real, finite, of the right shape.

    Raises:
        EngineError: a value of the reference is not (a reference that is wrong cannot judge).
    """
    B, n = q.shape
    ref: dict[str, np.ndarray] = {}

    def value(key: str, method: str, shape: tuple[int, ...], *args: np.ndarray) -> np.ndarray:
        what = f"the reference {reference.name}'s {method}"
        out = real_output(getattr(reference, method)(*args), what, shape, f" for {B} states")
        bad = ~np.isfinite(out).reshape(B, -1).all(axis=1)
        if bad.any():
            raise EngineError(f"{what} gave non-finite values at {int(bad.sum())} of {B} "
                              f"sampled states (first: q = {q[int(np.argmax(bad))].tolist()}); a "
                              "reference must be finite wherever it judges")
        ref[key] = out
        return out

    value("M", "mass_matrix", (B, n, n), q)
    # the one singular-M policy, as in simulate and inspect: a joint that moves (numerically) no
    # mass is a model error for every engine, not a row some engines fail and others pass
    reference.check_mass(ref["M"])
    value("g", "gravity_vector", (B, n), q)
    C = value("C", "coriolis_matrix", (B, n, n), q, dq)
    ref["C·dq"] = np.einsum("bij,bj->bi", C, dq)
    del ref["C"]
    value("tau", "inverse_dynamics", (B, n), q, dq, ddq)
    value("ddq", "forward_dynamics", (B, n), q, dq, ref["tau"])   # = ddq up to rounding
    value("KE", "kinetic_energy", (B,), q, dq)
    value("PE", "potential_energy", (B,), q)
    return ref


def crosscheck(engine=None, reference=None, samples: int = 1000, seed: int | None = 0,
               tolerances: Mapping[str, float] | None = None, *,
               joint_names: Sequence[str] | None = None, rng: np.random.Generator | None = None,
               **functions: Callable) -> CrosscheckReport:
    """Compare ``engine`` with ``reference`` on random states.

    Args:
        engine: any object with some of the protocol's methods (single-state or batched), or
            ``None`` when plain functions are given by keyword (``mass_matrix=f, ...``).
        reference: a full engine, normally :class:`~urdfdyn.PinocchioDynamics`.
        samples: number of random states (>= 1).
        seed: seed for ``np.random.default_rng`` (ignored when ``rng`` is given).
        tolerances: relative tolerances overriding :data:`DEFAULT_TOLERANCES` by row name.
        joint_names: the engine's joint order by name, when it differs from the reference's.
        rng: a generator to draw the states from.
        **functions: protocol methods as plain functions, overriding the engine's.

    Returns:
        A :class:`~urdfdyn.check.report.CrosscheckReport`.

    Raises:
        InvalidInput: no reference, nothing to compare (no engine and no functions), a reference
            without joints, bad ``samples``, a tolerance outside (0, 1), unknown function names
            or joint names.
        EngineError: the engine has none of the protocol methods, or the reference's values are
            not real, finite arrays of the right shape.
    """
    if reference is None:
        raise InvalidInput("crosscheck needs a reference engine, e.g. "
                           "PinocchioDynamics.from_urdf(path)")
    if engine is None and not functions:
        raise InvalidInput("crosscheck has nothing to compare: give an engine (an object with "
                           f"some of {', '.join(PROTOCOL_METHODS)}) or functions by keyword, "
                           "e.g. crosscheck(None, ref, gravity_vector=g)")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InvalidInput(f"samples must be an integer >= 1, got {samples!r}")
    tol = dict(DEFAULT_TOLERANCES)
    for key, value in (tolerances or {}).items():
        if key not in tol:
            raise InvalidInput(f"unknown tolerance {key!r}; valid: {', '.join(tol)}")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                             np.integer)) or not 0 < value < 1:
            raise InvalidInput(f"tolerance {key!r} must be a number in (0, 1), got {value!r}: it "
                               "is relative, and a relative error of 1 means the engine is as "
                               "far from the reference as the reference is from zero")
        tol[key] = float(value)
    from ..model.robot import Robot
    if isinstance(reference, Robot):   # a loaded robot: its Pinocchio dynamics are the reference
        from ..engines.pinocchio import PinocchioDynamics
        reference = PinocchioDynamics(reference)
    if not isinstance(reference, Engine):
        raise InvalidInput(f"the reference {type(reference).__name__} is not a urdfdyn Engine; "
                           "give a full engine such as PinocchioDynamics(robot) (or a Robot)")
    n = int(reference.n_dof)
    from ..model.limits import check_crosscheck_memory, require_movable
    require_movable(n, reference.identity.name, "check")
    check_crosscheck_memory(n, int(samples))   # before the samples x n x n arrays exist
    eng = wrap_engine(engine, reference, joint_names=joint_names, functions=functions)
    if rng is None and seed is not None and (isinstance(seed, bool) or not isinstance(
            seed, (int, np.integer)) or seed < 0):
        raise InvalidInput(f"seed must be an integer >= 0 (or None for fresh entropy), got "
                           f"{seed!r}")
    if samples > MAX_SAMPLES:
        raise InvalidInput(f"samples must be <= {MAX_SAMPLES}, got {samples}; a few thousand "
                           "random states already find any modelling error")
    given_rng = rng
    rng = rng if rng is not None else np.random.default_rng(seed)
    q, dq, ddq = sample_states(n, int(samples), rng, reference.limits().position)
    states = {"q": q, "dq": dq, "ddq": ddq}
    robot = getattr(reference, "robot", None)
    configuration = None
    if isinstance(robot, Robot) and robot.floating_base:   # the worst states also as q_pin
        configuration = states["q_configuration"] = robot.q_from_angles(q)
    names = tuple(reference.joint_names) or tuple(f"joint {j}" for j in range(n))

    ref = _reference_values(reference, q, dq, ddq)
    kappa = np.linalg.cond(ref["M"])   # per state: rows through a solve are split by it
    if kappa.size and np.all(~(kappa < 1.0 / MASSLESS_RATIO)):
        # singular to working precision at every state, though no joint alone is massless (a
        # massless floating base with one joint below it): a model error, not an engine's row
        raise reference.singular_error(ref["M"])
    ctx = CheckContext(engine=eng, reference=reference, q=q, dq=dq, ddq=ddq, tol=tol,
                       names=names, ref=ref, kappa=kappa, q_configuration=configuration)
    rows, found = ctx.rows, ctx.found
    # C·dq and g are parts of tau, PE and KE of the total energy; either can vanish identically
    # (an arm whose last COM sits on its joint has C = 0; no gravity gives g = 0), so their
    # relative error is taken against at least the size of the whole they belong to.
    size_tau = float(np.max(np.abs(ref["tau"])))
    size_energy = float(max(np.max(np.abs(ref["KE"])), np.max(np.abs(ref["PE"]))))
    floors = {"C·dq": size_tau, "g": size_tau, "KE": size_energy, "PE": size_energy}

    def add(quantity, detail, unit, method, compute, *, offsets=False):
        if not eng.provides(method):
            return
        value, error = safe_call(compute, causes=ctx.causes)
        if error:
            message = error if error.startswith(method) else f"{method} {error}"
            rows.append(error_row(quantity, detail, message, tol[quantity]))
            return
        found[quantity] = value
        if quantity == "ddq":   # through a solve with M: ill-conditioned states apart
            for row in solve_rows(quantity, detail, unit, value, ref[quantity], tol[quantity],
                                  states, kappa):
                if not row.passed:
                    row.diagnosis += describe(value, ref[quantity], row.tolerance, names)
                rows.append(row)
            return
        row = compare(quantity, detail, unit, value, ref[quantity], tol[quantity], states,
                      floor=floors.get(quantity, 0.0))
        if not row.passed:
            row.diagnosis = describe(value, ref[quantity], tol[quantity], names, offsets=offsets)
        rows.append(row)

    add("M", "mass_matrix(q) vs CRBA", "kg·m²", "mass_matrix", lambda: eng.mass_matrix(q))
    add("C·dq", "coriolis_matrix(q, dq) @ dq", "N·m", "coriolis_matrix",
        lambda: np.einsum("bij,bj->bi", eng.coriolis_matrix(q, dq), dq))
    add("g", "gravity_vector(q)", "N·m", "gravity_vector", lambda: eng.gravity_vector(q))
    add("tau", "inverse_dynamics(q, dq, ddq)", "N·m", "inverse_dynamics",
        lambda: eng.inverse_dynamics(q, dq, ddq))
    add("ddq", "forward_dynamics(q, dq, tau)", "rad/s²", "forward_dynamics",
        lambda: eng.forward_dynamics(q, dq, ref["tau"]))
    add("KE", "kinetic_energy(q, dq)", "J", "kinetic_energy", lambda: eng.kinetic_energy(q, dq),
        offsets=True)
    add("PE", "potential_energy(q)", "J", "potential_energy", lambda: eng.potential_energy(q),
        offsets=True)
    matrix_diagnosis(ctx)
    probe_parts(ctx)
    for quantity, method, mine, ref_method in (
            ("g", "gravity_vector", eng.gravity_vector, reference.gravity_vector),
            ("M", "mass_matrix", eng.mass_matrix, reference.mass_matrix)):
        angle_hints(ctx, quantity, mine if eng.provides(method) else None, ref_method)
    base_convention_hint(ctx)   # a floating base read in another convention?
    structure_rows(ctx)
    skipped = {m: "not provided" for m in PROTOCOL_METHODS if not eng.provides(m)}
    ill = all_ill_warning(kappa)
    return CrosscheckReport(engine=eng.name, reference=reference.name, n_dof=n,
                            samples=int(samples), seed=seed if given_rng is None else None,
                            rows=rows, skipped=skipped, joint_names=tuple(names),
                            warnings=[ill] if ill else [], causes=ctx.causes)
