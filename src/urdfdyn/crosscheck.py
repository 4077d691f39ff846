"""Compare any dynamics engine with a reference, term by term: :func:`crosscheck`.

The engine is duck-typed: whichever of ``mass_matrix``, ``coriolis_matrix``, ``gravity_vector``,
``inverse_dynamics`` (or ``compute_torques``), ``forward_dynamics``, ``kinetic_energy`` and
``potential_energy`` it has are compared; the others are listed as skipped. Methods that only take
one state at a time (like the article's classes) are called in a loop.

Errors are reported absolute and relative to the largest magnitude of the reference quantity over
the sampled states. When a row fails, probes with dq = 0 and ddq = 0 separate the gravity,
inertial (M·ddq) and velocity (C·dq) parts, and :mod:`urdfdyn.diagnosis` names the pattern per
joint (sign flip, scale factor, missing term).
"""

from __future__ import annotations

import math
from typing import Callable, Mapping, Sequence

import numpy as np

from .diagnosis import describe
from .errors import EngineError, InvalidInput
from .report import CrosscheckReport, Row

__all__ = ["crosscheck", "DEFAULT_TOLERANCES", "sample_states"]

DEFAULT_TOLERANCES = {
    "M": 1e-9, "C·dq": 1e-9, "g": 1e-9, "tau": 1e-9, "ddq": 1e-8, "KE": 1e-9, "PE": 1e-9,
    "M SPD": 1e-9, "FD(ID)": 1e-8, "Mdot-2C skew": 1e-6,
}
"""Relative tolerances. Exact engines agree to ~1e-15; 1e-9 leaves room for rounding in long
arms and catches any modelling error. ``ddq`` and ``FD(ID)`` go through a solve with M, whose
condition number amplifies rounding, hence 1e-8. The skew row differentiates M by central finite
differences (step 1e-5 along dq: truncation ~1e-10, rounding ~1e-11), hence 1e-6.
``ddq`` and ``FD(ID)`` are raised to 1e-14·κ(M) (largest condition number of the reference M over
the states) when that is larger."""

_FD_STEP = 1e-5
_ALIASES = {
    "mass_matrix": ("mass_matrix",),
    "coriolis_matrix": ("coriolis_matrix",),
    "gravity_vector": ("gravity_vector",),
    "inverse_dynamics": ("inverse_dynamics", "compute_torques"),
    "forward_dynamics": ("forward_dynamics",),
    "kinetic_energy": ("kinetic_energy",),
    "potential_energy": ("potential_energy",),
}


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


class _Method:
    """One protocol method of a user engine, called on (B, ...) batches in reference order.

    Tries one batched call; if that raises, gives the wrong shape or differs from per-state calls,
    it calls the method once per state instead.
    """

    def __init__(self, fn: Callable, name: str, out_tail: tuple, to_engine, from_engine):
        self.fn, self.name, self.out_tail = fn, name, out_tail
        self.to_engine, self.from_engine = to_engine, from_engine
        self.batched: bool | None = None

    def _single(self, args):
        out = np.asarray(self.fn(*args), dtype=float)
        if out.shape != self.out_tail:
            raise EngineError(f"{self.name} returned shape {out.shape} for one state, expected "
                              f"{self.out_tail}")
        return out

    def __call__(self, *arrays):
        args = [self.to_engine(a) for a in arrays]
        B = len(args[0])
        if self.batched is None:
            first = self._single([a[0] for a in args])
            self.batched = False
            if B > 1:
                try:
                    out = np.asarray(self.fn(*args), dtype=float)
                    probe = np.array([self._single([a[i] for a in args])
                                      for i in range(min(B, 3))])
                    # rounding may differ between a batched and a single call (BLAS picks other
                    # kernels), which shows in entries that are ~0: compare against the scale
                    scale = float(np.max(np.abs(probe), initial=0.0)) if probe.size else 0.0
                    self.batched = (out.shape == (B, *self.out_tail) and np.allclose(
                        out[:len(probe)], probe, rtol=1e-12, atol=1e-12 * scale + 1e-300,
                        equal_nan=True))
                    if self.batched:
                        return self.from_engine(out)
                except Exception:
                    self.batched = False
        if self.batched:
            out = np.asarray(self.fn(*args), dtype=float)
            if out.shape != (B, *self.out_tail):
                raise EngineError(f"{self.name} returned shape {out.shape}, expected "
                                  f"{(B, *self.out_tail)}")
        else:
            out = np.array([self._single([a[i] for a in args]) for i in range(B)])
        return self.from_engine(out)


class _Adapter:
    """The engine's methods, mapped to the reference's joint order by name."""

    def __init__(self, engine, functions: Mapping[str, Callable], n: int, perm):
        self.methods: dict[str, _Method] = {}
        self.skipped: dict[str, str] = {}
        perm = np.asarray(perm)
        inv = np.argsort(perm)
        vec_in = lambda a: a[..., perm]              # reference order -> engine order
        vec_out = lambda a: a[..., inv]              # engine order -> reference order
        mat_out = lambda a: a[..., inv, :][..., :, inv]
        for method, aliases in _ALIASES.items():
            fn = functions.get(method)
            if fn is None and engine is not None:
                fn = next((getattr(engine, a) for a in aliases
                           if callable(getattr(engine, a, None))), None)
            if fn is None:
                self.skipped[method] = "not provided"
                continue
            tail = (n, n) if method in ("mass_matrix", "coriolis_matrix") else (
                () if method.endswith("energy") else (n,))
            out = mat_out if len(tail) == 2 else (vec_out if tail else (lambda a: a))
            self.methods[method] = _Method(fn, method, tail, vec_in, out)

    def has(self, *names) -> bool:
        return all(name in self.methods for name in names)

    def __getattr__(self, name):
        try:
            return self.__dict__["methods"][name]
        except KeyError:
            raise AttributeError(name) from None


def _name_of(obj) -> str:
    if obj is None:
        return "functions"
    name = getattr(obj, "name", None)
    return name if isinstance(name, str) else type(obj).__name__


def _joint_perm(engine, reference, n: int, joint_names):
    ref_names = tuple(getattr(reference, "joint_names", ()) or ())
    names = joint_names if joint_names is not None else getattr(engine, "joint_names", None)
    if names is None or not ref_names:
        return np.arange(n), ref_names
    names = tuple(names)
    if len(names) != n:
        raise InvalidInput(f"the engine names {len(names)} joints but the reference has {n}: "
                           f"{', '.join(ref_names)}")
    missing = [x for x in names if x not in ref_names]
    if missing:
        if joint_names is None:  # the engine's own labels do not match: compare by position
            return np.arange(n), ref_names
        raise InvalidInput(f"joint names {', '.join(missing)} are not in the reference; valid "
                           f"names: {', '.join(ref_names)}")
    return np.array([ref_names.index(x) for x in names]), ref_names


def _safe(fn, *args):
    try:
        return fn(*args), None
    except Exception as exc:  # a user engine's bug becomes a failed row, not a crash
        return None, f"raised {type(exc).__name__}: {exc}"


def _compare(quantity, detail, unit, e, r, tol, states, *, kind="reference",
             floor: float = 0.0) -> Row:
    err = np.abs(e - r).reshape(len(e), -1).max(axis=1)
    if not np.all(np.isfinite(e)):
        err = np.where(np.isfinite(e).reshape(len(e), -1).all(axis=1), err, np.inf)
    scale = max(float(np.max(np.abs(r))) if r.size else 0.0, floor)
    worst = int(np.argmax(err))
    max_abs = float(err[worst])
    max_rel = max_abs / scale if scale > 0 else (0.0 if max_abs == 0 else math.inf)
    return Row(quantity=quantity, kind=kind, max_abs=max_abs, max_rel=max_rel, tolerance=tol,
               passed=bool(max_rel <= tol), unit=unit, worst=worst,
               worst_state={k: v[worst].tolist() for k, v in states.items()}, detail=detail)


def _error_row(quantity, detail, message, tol, kind="reference") -> Row:
    return Row(quantity=quantity, kind=kind, max_abs=math.nan, max_rel=math.nan, tolerance=tol,
               passed=False, detail=detail, diagnosis=[message])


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
        A :class:`~urdfdyn.report.CrosscheckReport`.

    Raises:
        InvalidInput: no reference, bad ``samples`` or tolerances, unknown function names or
            joint names.
    """
    if reference is None:
        raise InvalidInput("crosscheck needs a reference engine, e.g. "
                           "PinocchioDynamics.from_urdf(path)")
    unknown = set(functions) - set(_ALIASES) - {"compute_torques"}
    if unknown:
        raise InvalidInput(f"unknown function(s) {', '.join(sorted(unknown))}; valid: "
                           f"{', '.join(_ALIASES)}")
    if "compute_torques" in functions:
        functions.setdefault("inverse_dynamics", functions.pop("compute_torques"))
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InvalidInput(f"samples must be an integer >= 1, got {samples!r}")
    tol = dict(DEFAULT_TOLERANCES)
    for key, value in (tolerances or {}).items():
        if key not in tol:
            raise InvalidInput(f"unknown tolerance {key!r}; valid: {', '.join(tol)}")
        if not (isinstance(value, (int, float)) and value > 0):
            raise InvalidInput(f"tolerance {key!r} must be a positive number, got {value!r}")
        tol[key] = float(value)
    n = int(reference.n_dof)
    engine_n = getattr(engine, "n_dof", None)
    if engine_n is not None and int(engine_n) != n:
        raise InvalidInput(f"the engine has {engine_n} DOF but the reference has {n}")
    perm, ref_names = _joint_perm(engine, reference, n, joint_names)
    eng = _Adapter(engine, functions, n, perm)
    given_rng = rng
    rng = rng if rng is not None else np.random.default_rng(seed)
    limits = getattr(reference, "position_limits", None)
    q, dq, ddq = sample_states(n, int(samples), rng, limits)
    states = {"q": q, "dq": dq, "ddq": ddq}
    names = ref_names or tuple(f"joint {j}" for j in range(n))
    zero = np.zeros_like(q)

    ref = {"M": reference.mass_matrix(q), "g": reference.gravity_vector(q)}
    ref["C·dq"] = np.einsum("bij,bj->bi", reference.coriolis_matrix(q, dq), dq)
    ref["tau"] = reference.inverse_dynamics(q, dq, ddq)
    ref["ddq"] = reference.forward_dynamics(q, dq, ref["tau"])  # = ddq up to rounding
    ref["KE"] = reference.kinetic_energy(q, dq)
    ref["PE"] = reference.potential_energy(q)
    rows: list[Row] = []
    found: dict[str, np.ndarray] = {}
    # C·dq and g are parts of tau, PE and KE of the total energy; either can vanish identically
    # (an arm whose last COM sits on its joint has C = 0; no gravity gives g = 0), so their
    # relative error is taken against at least the size of the whole they belong to.
    size_tau = float(np.max(np.abs(ref["tau"])))
    size_energy = float(max(np.max(np.abs(ref["KE"])), np.max(np.abs(ref["PE"]))))
    floors = {"C·dq": size_tau, "g": size_tau, "KE": size_energy, "PE": size_energy}
    # A solve with M loses up to κ(M)·(a few eps) in any algorithm, the reference's too: the
    # accelerations' tolerance is at least 1e-14·κ(M) (so ill-conditioned robots do not fail).
    kappa = float(np.max(np.linalg.cond(ref["M"])))
    for key in ("ddq", "FD(ID)"):
        tol[key] = max(tol[key], 1e-14 * kappa)

    def add(quantity, detail, unit, method, compute, *, offsets=False):
        if not eng.has(method):
            return
        value, error = _safe(compute)
        if error:
            rows.append(_error_row(quantity, detail, f"{method} {error}", tol[quantity]))
            return
        found[quantity] = value
        row = _compare(quantity, detail, unit, value, ref[quantity], tol[quantity], states,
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
    _matrix_diagnosis(rows, found, ref, tol, names)
    _probe_parts(rows, eng, reference, q, dq, ddq, zero, tol, names, found)
    for quantity, method, ref_method in (("g", "gravity_vector", reference.gravity_vector),
                                         ("M", "mass_matrix", reference.mass_matrix)):
        _angle_hints(rows, quantity, getattr(eng, method, None), ref_method, q, tol, names)
    _structure_rows(rows, eng, found, reference.mass_matrix, q, dq, ddq, tol, states)
    return CrosscheckReport(engine=_name_of(engine), reference=_name_of(reference), n_dof=n,
                            samples=int(samples), seed=seed if given_rng is None else None,
                            rows=rows, skipped=eng.skipped, joint_names=tuple(names))


def _matrix_diagnosis(rows, found, ref, tol, names):
    """For a failed M row: which entries and patterns."""
    row = next((r for r in rows if r.quantity == "M" and not r.passed and "M" in found), None)
    if row is None:
        return
    e, r = found["M"], ref["M"]
    n = e.shape[-1]
    lines = []
    for j in range(n):
        for k in range(j, n):
            found_jk = describe(e[:, j, k], r[:, j, k], tol["M"])
            scale = np.max(np.abs(r))
            if found_jk and np.max(np.abs(e[:, j, k] - r[:, j, k])) > tol["M"] * scale:
                lines.append(f"M[{names[j]}, {names[k]}]: {found_jk[0]}")
    row.diagnosis = lines[:12] + ([f"... and {len(lines) - 12} more entries"]
                                  if len(lines) > 12 else [])


def _angle_hints(rows, quantity, engine_fn, ref_fn, q, tol, names):
    """For a failed q-only row: does the error vanish whenever one joint angle is zero?

    That is the signature of an angle entering wrongly, e.g. ``cos(q2)`` written for
    ``cos(q1 + q2)`` vanishes in error when q1 = 0.
    """
    row = next((r for r in rows if r.quantity == quantity and not r.passed), None)
    if row is None or engine_fn is None or math.isnan(row.max_abs):
        return
    for j in range(q.shape[1]):
        qj = q.copy()
        qj[:, j] = 0.0
        value, error = _safe(engine_fn, qj)
        if error:
            return
        reference = ref_fn(qj)
        scale = max(float(np.max(np.abs(reference))), 1e-300)
        if np.max(np.abs(value - reference)) <= tol[quantity] * scale:
            row.diagnosis.append(f"the error vanishes whenever {names[j]} = 0: check how "
                                 f"{names[j]}'s angle enters (e.g. cos(q2) written where "
                                 "cos(q1 + q2), an absolute link angle, belongs)")


def _probe_parts(rows, eng, reference, q, dq, ddq, zero, tol, names, found):
    """For a failed tau row: separate gravity, inertial and velocity parts with dq/ddq = 0."""
    row = next((r for r in rows if r.quantity == "tau" and not r.passed), None)
    if row is None or "tau" not in found:
        return
    t = tol["tau"]
    g_e, err = _safe(eng.inverse_dynamics, q, zero, zero)
    if err:
        row.diagnosis.append(f"probe inverse_dynamics(q, 0, 0) {err}")
        return
    inertial_e = eng.inverse_dynamics(q, zero, ddq) - g_e
    velocity_e = eng.inverse_dynamics(q, dq, zero) - g_e
    g_r = reference.gravity_vector(q)
    parts = [("gravity part g(q) = tau(q, 0, 0)", g_e, g_r),
             ("inertial part M(q)·ddq = tau(q, 0, ddq) − tau(q, 0, 0)", inertial_e,
              reference.inverse_dynamics(q, zero, ddq) - g_r),
             ("velocity part C(q, dq)·dq = tau(q, dq, 0) − tau(q, 0, 0)", velocity_e,
              reference.inverse_dynamics(q, dq, zero) - g_r)]
    scale = float(np.max(np.abs(reference.inverse_dynamics(q, dq, ddq))))
    lines = []
    for label, e, r in parts:
        # judged against the full torque's scale: a part is wrong if it moves tau beyond tolerance
        if np.max(np.abs(e - r)) <= t * scale:
            lines.append(f"{label}: agrees")
            continue
        lines.append(f"{label}: WRONG")
        lines += [f"    {x}" for x in describe(e, r, t, names)]
    row.diagnosis = lines


def _structure_rows(rows, eng, found, ref_mass, q, dq, ddq, tol, states):
    """The engine's own identities: M SPD, FD(ID(ddq)) = ddq, Ṁ − 2C skew-symmetric."""
    if "M" in found:
        M = found["M"]
        asym = np.abs(M - np.swapaxes(M, 1, 2)).reshape(len(M), -1).max(axis=1)
        scale = float(np.max(np.abs(M))) or 1.0
        eig = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2)))[:, 0]
        worst = int(np.argmax(asym))
        row = Row(quantity="M SPD", kind="structure", max_abs=float(asym[worst]),
                  max_rel=float(asym[worst]) / scale, tolerance=tol["M SPD"],
                  passed=bool(asym[worst] / scale <= tol["M SPD"] and np.all(eig > 0)),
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
    if eng.has("inverse_dynamics", "forward_dynamics"):
        value, error = _safe(lambda: eng.forward_dynamics(q, dq, eng.inverse_dynamics(q, dq,
                                                                                       ddq)))
        if error:
            rows.append(_error_row("FD(ID)", "forward_dynamics(inverse_dynamics(ddq)) = ddq",
                                   error, tol["FD(ID)"], "structure"))
        else:
            row = _compare("FD(ID)", "forward_dynamics(inverse_dynamics(ddq)) = ddq", "rad/s²",
                           value, ddq, tol["FD(ID)"], states, kind="structure")
            if not row.passed:
                row.diagnosis = ["the engine's forward and inverse dynamics are not inverse of "
                                 "each other (different M, C or g inside?)"]
            rows.append(row)
    if eng.has("coriolis_matrix"):
        mass = eng.mass_matrix if eng.has("mass_matrix") else ref_mass
        value, error = _safe(_skew_error, mass, eng.coriolis_matrix, q, dq)
        detail = "Ṁ − 2C skew-symmetric (Ṁ by central differences)"
        if error:
            rows.append(_error_row("Mdot-2C skew", detail, error, tol["Mdot-2C skew"],
                                   "property"))
        elif value is not None:
            err, scale = value
            worst = int(np.argmax(err))
            rel = float(err[worst]) / scale
            row = Row(quantity="Mdot-2C skew", kind="property", max_abs=float(err[worst]),
                      max_rel=rel, tolerance=tol["Mdot-2C skew"],
                      passed=bool(rel <= tol["Mdot-2C skew"]), unit="kg·m²/s", worst=worst,
                      worst_state={k: v[worst].tolist() for k, v in states.items()},
                      detail=detail)
            if not row.passed:
                row.diagnosis = ["this C is not the Christoffel choice: Ṁ − 2C is not skew. "
                                 "C·dq can still be right (see the C·dq row); passivity-based "
                                 "controllers and proofs need the skew property"]
            rows.append(row)


def _skew_error(mass, coriolis, q, dq):
    h = _FD_STEP
    Mdot = (mass(q + h * dq) - mass(q - h * dq)) / (2 * h)
    S = Mdot - 2 * coriolis(q, dq)
    err = np.abs(S + np.swapaxes(S, 1, 2)).reshape(len(S), -1).max(axis=1)
    return err, max(float(np.max(np.abs(Mdot))), 1e-300)
