"""Each peer and reading against Pinocchio: M, g, C·dq, τ, ddq and total mass over seeded states.

The reference is Pinocchio (:func:`urdfdyn.load` + :class:`~urdfdyn.engines.pinocchio.
PinocchioDynamics`) on the same file, fixed or floating base as urdfdyn reads it. The states are
drawn by the checker's :func:`~urdfdyn.check.crosscheck.sample_states` within the joint limits
(seeded); a floating base adds a random pose (position in [−1, 1] m, a uniformly random unit
quaternion) and a random twist in [−2, 2].

Errors are relative to the quantity's magnitude over the states: ``max |peer − ref| / scale`` with
``scale = max |ref|`` over every state and entry. A quantity that is (numerically) zero for the
reference everywhere (g of joints whose axes are vertical) is judged against the robot's torque
scale instead (``1e-3`` of the largest of g, C·dq, τ): the rounding of a zero is not a difference.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from urdfdyn.audit.peer import READINGS, Peer, PeerExplanation, peer_explanations

__all__ = ["TOLERANCE", "QUANTITIES", "ReadingResult", "Reference", "reference_for",
           "compare_peer", "urdf_path_for", "evaluate", "errors_against"]

TOLERANCE = 1e-9
"""Largest accepted relative error of M, g, C·dq, τ and total mass. Peers loaded as intended agree
with Pinocchio to ~1e-15 (both evaluate the same rigid-body algorithms in float64); 1e-9 leaves six
orders of magnitude for rounding in deep trees while every importer behaviour the audit knows
changes a quantity by far more (PyBullet's Jacobi diagonalisation, the smallest, by up to 1e-6)."""

QUANTITIES = ("M", "g", "Cdq", "tau", "ddq", "mass")
"""The compared quantities, in report order (``mass``: total mass)."""


def ddq_tolerance(condition: float) -> float:
    """Tolerance of forward dynamics: ddq = M⁻¹(τ − b) amplifies relative errors by κ(M).

    A peer whose M and τ agree within :data:`TOLERANCE` can differ in ddq by up to κ times that
    (PyBullet's Jacobi error of 3e-11 in panda's M shows as 1.5e-9 in ddq), so ddq is held to
    ``TOLERANCE · max(1, κ)``; M itself is compared directly.

    Args:
        condition: the largest condition number of the reference's M over the states.
    """
    return TOLERANCE * max(1.0, float(condition))


@dataclass
class ReadingResult:
    """One peer's one reading compared with Pinocchio.

    Attributes:
        peer: the peer's name.
        reading: ``"as-loaded"`` or ``"as-intended"``.
        floating: whether the base was floating.
        status: ``"agree"``, ``"disagree"``, ``"joints"`` (the joint sets differ: not compared),
            ``"failed"`` (the peer refused to load or compute: ``error`` says why) or ``"absent"``.
        errors: max relative error per quantity (keys of :data:`QUANTITIES`; ``ddq`` missing when
            the peer has no forward dynamics).
        tolerances: the tolerance each quantity was judged with.
        missing_joints: reference joints the peer lacks (by URDF name).
        extra_joints: joints the peer has that the reference lacks.
        warnings: the peer's own messages on load.
        error: why the peer failed, or the install hint of an absent peer.
        total_mass: ``(peer, reference)`` [kg], or ``None``.
        explanations: the peer's own explanations of its differences.
        values: the peer's own ``M``, ``g``, ``Cdq``, ``tau`` (and ``ddq``) on the states, for
            checking an explanation's size (:mod:`urdfdyn.audit.effects`); not in the JSON.
        uncomputed: quantity -> why the peer could not compute it at some states (the others
            are still compared; e.g. ``ddq`` where PyBullet's M is singular).
    """

    peer: str
    reading: str
    floating: bool
    status: str
    errors: dict[str, float] = field(default_factory=dict)
    tolerances: dict[str, float] = field(default_factory=dict)
    missing_joints: tuple[str, ...] = ()
    extra_joints: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    error: str = ""
    total_mass: tuple[float, float] | None = None
    explanations: tuple[PeerExplanation, ...] = ()
    values: dict[str, np.ndarray] = field(default_factory=dict)
    uncomputed: dict[str, str] = field(default_factory=dict)

    @property
    def failing(self) -> tuple[str, ...]:
        """The quantities above their tolerance."""
        tol = self.tolerances
        return tuple(k for k, v in self.errors.items() if not v <= tol.get(k, TOLERANCE))

    @property
    def differs(self) -> bool:
        """Whether this reading disagrees with Pinocchio (a failure or a joint mismatch counts)."""
        return self.status in ("disagree", "joints", "failed")


@dataclass
class Reference:
    """Pinocchio's values on the sampled states.

    Attributes:
        robot: the loaded :class:`~urdfdyn.model.robot.Robot`.
        joints: the 1-DOF joints the peers must have, by URDF name, in urdfdyn's order.
        q_peer: the states as the peers get them, shape (B, 7 + n) floating or (B, n) fixed.
        dq, ddq, tau: velocities, accelerations and Pinocchio's inverse dynamics, shape (B, nv).
        values: Pinocchio's ``M`` (B, nv, nv), ``g``, ``Cdq``, ``tau``, ``ddq`` (B, nv).
        condition: the largest condition number of M over the states.
        total_mass: [kg].
        static_mass: of a fixed base, the mass of the links welded to the world [kg] (it does
            not enter the dynamics: a peer that leaves it out, as PyBullet's massless fixed base
            and MuJoCo's world body do, agrees); 0 for a floating base.
        q_ref: the states as Pinocchio gets them (configurations), shape (B, nq).
    """

    robot: Any
    joints: tuple[str, ...]
    q_peer: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray
    values: dict[str, np.ndarray]
    condition: float
    total_mass: float
    static_mass: float = 0.0
    q_ref: np.ndarray | None = None


def _random_quaternions(rng: np.random.Generator, samples: int) -> np.ndarray:
    """Uniformly random unit quaternions (x, y, z, w), shape (samples, 4)."""
    quat = rng.normal(size=(samples, 4))
    return quat / np.linalg.norm(quat, axis=1, keepdims=True)


def reference_for(robot: Any, samples: int, seed: int) -> Reference:
    """Pinocchio's M, g, C·dq, τ and ddq on ``samples`` seeded random states of ``robot``.

    Args:
        robot: a loaded robot (its floating base as urdfdyn reads it).
        samples: number of states (>= 1).
        seed: seed of ``np.random.default_rng``.

    Returns:
        The reference values and the states in the peers' convention.
    """
    from urdfdyn.check.crosscheck import sample_states
    from urdfdyn.engines.pinocchio import PinocchioDynamics

    engine = PinocchioDynamics(robot)
    rng = np.random.default_rng(seed)
    lo, hi = engine.limits().position
    base = 6 if robot.floating_base else 0
    n = robot.nv - base
    q_joints, dq, ddq = sample_states(n, samples, rng, (lo[base:], hi[base:]))
    if base:
        pos = rng.uniform(-1.0, 1.0, size=(samples, 3))
        quat = _random_quaternions(rng, samples)
        base_dq = rng.uniform(-2.0, 2.0, size=(samples, 6))
        base_ddq = rng.uniform(-5.0, 5.0, size=(samples, 6))
        q_peer = np.concatenate([pos, quat, q_joints], axis=1)
        config = robot.q_from_angles(np.concatenate([np.zeros((samples, 6)), q_joints], axis=1))
        config[:, :7] = q_peer[:, :7]
        dq = np.concatenate([base_dq, dq], axis=1)
        ddq = np.concatenate([base_ddq, ddq], axis=1)
        q_ref = config
    else:
        q_peer = q_ref = q_joints
    M = engine.mass_matrix(q_ref)
    engine.check_mass(M)   # the checker's singular-M policy: a joint moving no mass is refused
    g = engine.gravity_vector(q_ref)
    Cdq = np.einsum("bij,bj->bi", engine.coriolis_matrix(q_ref, dq), dq)
    tau = engine.inverse_dynamics(q_ref, dq, ddq)
    fd = engine.forward_dynamics(q_ref, dq, tau)
    condition = float(np.max(np.linalg.cond(M))) if M.size else 1.0
    inertias = robot.model.inertias
    total = float(sum(inertias[i].mass for i in range(len(inertias))))
    joints = tuple(name for name in robot.joint_names if name != "root_joint")
    return Reference(robot=robot, joints=joints, q_peer=q_peer, dq=dq, ddq=ddq, tau=tau,
                     values={"M": M, "g": g, "Cdq": Cdq, "tau": tau, "ddq": fd},
                     condition=condition, total_mass=total,
                     static_mass=0.0 if base else float(inertias[0].mass), q_ref=q_ref)


def evaluate(robot: Any, ref: Reference) -> tuple[dict[str, np.ndarray], float, float]:
    """Pinocchio's quantities of another reading of the file on ``ref``'s very states.

    Args:
        robot: the robot as a peer reads it (an emulated URDF, same joints as ``ref.robot``).
        ref: the reference whose states (and torques, for ddq) are used.

    Returns:
        ``(values, total_mass, static_mass)``: ``M``, ``g``, ``Cdq``, ``tau`` (inverse dynamics
        at ``ref.ddq``) and ``ddq`` (forward dynamics at ``ref.tau``; left out when M is
        singular), and the masses [kg] as in :class:`Reference`.
    """
    from urdfdyn.engines.pinocchio import PinocchioDynamics

    engine = PinocchioDynamics(robot)
    q = ref.q_ref if ref.q_ref is not None else ref.q_peer
    M = engine.mass_matrix(q)
    values = {"M": M, "g": engine.gravity_vector(q),
              "Cdq": np.einsum("bij,bj->bi", engine.coriolis_matrix(q, ref.dq), ref.dq),
              "tau": engine.inverse_dynamics(q, ref.dq, ref.ddq)}
    if M.size and np.all(np.linalg.eigvalsh(M)[:, 0] > 0.0):
        values["ddq"] = engine.forward_dynamics(q, ref.dq, ref.tau)
    inertias = robot.model.inertias
    total = float(sum(inertias[i].mass for i in range(len(inertias))))
    return values, total, 0.0 if robot.floating_base else float(inertias[0].mass)


def errors_against(values: dict[str, np.ndarray], peer: dict[str, np.ndarray],
                   masses: tuple[float, float, float]) -> dict[str, float]:
    """The relative errors of a peer's ``values`` against other reference ``values``.

    Args:
        values: reference quantities (as :attr:`Reference.values`).
        peer: the peer's (as :attr:`ReadingResult.values`).
        masses: ``(peer total, reference total, reference static)`` [kg].

    Returns:
        Max relative error per quantity both have, and ``mass``, as :func:`compare_peer` does.
    """
    got = {k: list(v) for k, v in peer.items() if k in values}
    out = _relative_errors(values, got)
    off = min(abs(masses[0] - masses[1]), abs(masses[0] - (masses[1] - masses[2])))
    out["mass"] = off / max(abs(masses[1]), 1e-300)
    return out


def _scale(values: dict[str, np.ndarray], key: str) -> float:
    """The magnitude a quantity's error is relative to (see the module docstring)."""
    own = float(np.max(np.abs(values[key]))) if values[key].size else 0.0
    if key in ("g", "Cdq", "tau"):
        torque = max(float(np.max(np.abs(values[k]))) if values[k].size else 0.0
                     for k in ("g", "Cdq", "tau"))
        own = max(own, 1e-3 * torque)
    return max(own, 1e-300)


def _relative_errors(values: dict[str, np.ndarray],
                     got: dict[str, list[np.ndarray]]) -> dict[str, float]:
    """Max relative error per quantity (``inf`` where the peer gave non-finite numbers)."""
    out: dict[str, float] = {}
    for key, rows in got.items():
        if not rows:
            continue
        peer = np.asarray(rows, dtype=float)
        want = values[key]
        if peer.shape != want.shape:
            out[key] = math.inf
            continue
        diff = np.abs(peer - want)
        worst = float(np.max(diff)) if diff.size else 0.0
        out[key] = math.inf if not np.all(np.isfinite(peer)) else worst / _scale(values, key)
    return out


def _reason(exc: BaseException) -> str:
    """One line naming an exception from a peer."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return f"{type(exc).__name__}: {text}"[:400]


def compare_peer(peer: Peer, ref: Reference, urdf_path: str,
                 readings: Sequence[str] = READINGS) -> list[ReadingResult]:
    """Load ``urdf_path`` into ``peer`` in each reading and compare it with ``ref``.

    A peer that is absent, refuses the file or fails at a state gives a result (``"absent"``,
    ``"failed"``), never an exception; so does a joint set that differs (``"joints"``).

    Args:
        peer: the adapter.
        ref: Pinocchio's values (:func:`reference_for`).
        urdf_path: the URDF file the peer reads (the same text as ``ref.robot``).
        readings: the readings to compare.

    Returns:
        One result per reading.
    """
    floating = bool(ref.robot.floating_base)
    missing = peer.available()
    if missing is not None:
        return [ReadingResult(peer.name, r, floating, "absent", error=missing) for r in readings]
    out = []
    for reading in readings:
        out.append(_compare_reading(peer, ref, urdf_path, reading, floating))
    return out


def _compare_reading(peer: Peer, ref: Reference, urdf_path: str, reading: str,
                     floating: bool) -> ReadingResult:
    """One reading of one peer (see :func:`compare_peer`)."""
    result = ReadingResult(peer.name, reading, floating, "failed")
    try:
        model = peer.load(urdf_path, reading, floating=floating)
    except Exception as exc:   # a peer that refuses the file is a finding, not a crash
        result.error = f"{peer.name} refused to load the file: {_reason(exc)}"
        return result
    result.warnings = tuple(str(w) for w in getattr(model, "warnings", ()))
    result.explanations = tuple(peer_explanations(model))
    peer_mass, ref_mass = float(model.total_mass), ref.total_mass
    result.total_mass = (peer_mass, ref_mass)
    names = tuple(model.joint_names)
    result.missing_joints = tuple(j for j in ref.joints if j not in names)
    result.extra_joints = tuple(j for j in names if j not in ref.joints)
    off = min(abs(peer_mass - ref_mass), abs(peer_mass - (ref_mass - ref.static_mass)))
    mass_error = off / max(abs(ref_mass), 1e-300)
    if result.missing_joints or result.extra_joints:
        result.status = "joints"
        result.errors = {"mass": mass_error}
        result.tolerances = {"mass": TOLERANCE}
        return result
    got: dict[str, list[np.ndarray]] = {k: [] for k in ("M", "g", "Cdq", "tau", "ddq")}
    try:
        for i in range(len(ref.q_peer)):
            values = model.quantities(ref.q_peer[i], ref.dq[i], ref.ddq[i], ref.tau[i])
            for key in ("M", "g", "Cdq", "tau"):
                got[key].append(np.asarray(getattr(values, key), dtype=float))
            if values.ddq is not None:
                got["ddq"].append(np.asarray(values.ddq, dtype=float))
    except Exception as exc:   # e.g. PyBullet refusing inverse dynamics
        result.error = f"{peer.name} failed at a state: {_reason(exc)}"
        return result
    finally:   # what the peer saw at the sampled states (MuJoCo's contacts and limits)
        result.warnings = tuple(str(w) for w in getattr(model, "warnings", ()))
        result.explanations = tuple(peer_explanations(model))
    refused = tuple(getattr(model, "refusals", ()) or ())   # what the peer could not compute
    missing = getattr(model, "uncomputed", {}).get("ddq")   # the peer says why (PyBullet)
    partial = bool(got["ddq"]) and len(got["ddq"]) != len(ref.q_peer)
    if partial and not (missing or refused):   # never silent: say it was not computed
        missing = (f"{peer.name} returned ddq at {len(got['ddq'])} of {len(ref.q_peer)} states "
                   "without saying why")
    if missing or refused or partial:
        got["ddq"] = []
    if missing:
        result.uncomputed = {"ddq": missing}
    result.warnings += refused
    result.errors = _relative_errors(ref.values, got)
    if refused:   # never a silent "-": a quantity the peer refuses is an infinite difference
        result.errors["ddq"] = math.inf
    result.values = {k: np.asarray(v, dtype=float) for k, v in got.items() if v}
    result.errors["mass"] = mass_error
    result.tolerances = {k: TOLERANCE for k in result.errors}
    if "ddq" in result.errors:
        result.tolerances["ddq"] = ddq_tolerance(ref.condition)
    result.status = "disagree" if result.failing or result.uncomputed else "agree"
    return result


def urdf_path_for(robot: Any, folder: str | None = None) -> tuple[str, str | None]:
    """A file holding exactly ``robot``'s URDF text, for the peers.

    The robot's own file when its text is that file's (a URDF path, most robot names); else (a
    xacro expansion, a robot cut from another's file) a temporary copy.

    Args:
        robot: the loaded robot.
        folder: where a temporary copy goes (default: next to the robot's file, so its
            relative mesh paths resolve, else the system's temporary folder).

    Returns:
        ``(path, temporary)``: the path, and the same path again when it is a temporary file the
        caller removes (else ``None``).
    """
    path = robot.urdf.path
    if path and os.path.isfile(path):
        try:
            with open(path, encoding="utf-8") as fh:
                if fh.read() == robot.urdf.text:
                    return path, None
        except (OSError, UnicodeDecodeError):
            pass
    # next to the original first: its relative mesh paths then resolve for the peers too
    places: list[str | None] = [folder] if folder else []
    places += [os.path.dirname(path)] if path else []
    places.append(None)
    for place in places:
        try:
            fd, tmp = tempfile.mkstemp(suffix=".urdf", prefix=".urdfdyn-audit-", dir=place)
        except OSError:   # a read-only folder: the next place
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(robot.urdf.text)
        return tmp, tmp
    raise OSError("no folder to write the URDF copy for the peers")
