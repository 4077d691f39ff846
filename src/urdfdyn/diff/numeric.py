"""The largest change of M, g, C·dq, total mass and COM over random states: :func:`numeric_rows`.

Both models are evaluated by Pinocchio at the same states of their common degrees of freedom
(matched by name); a degree of freedom in one model only is held at 0. States are drawn by
:func:`sample_states` (a seeded ``numpy.random.Generator``): each common joint angle uniformly
within both files' position limits (their intersection; ``[−π, π]`` for a continuous or
unlimited joint, ``[−1, 1]`` for a free flyer's coordinates), each velocity uniformly within
``±min(velocity limit, 2π)`` (``±1`` without a positive limit).

The relative change divides by the quantity's size in A; for g and C·dq that size is at least
:data:`TORQUE_FLOOR` (1e-3) of the larger of the two, so a torque zero in A (C·dq of a robot whose
only moving link sits on its axis) does not turn a rounding change into ``inf``.

The total mass and the centre of mass are the whole robot's: every link, the root link of a
fixed base (welded to the world, which ``pinocchio.computeTotalMass`` and
``pinocchio.centerOfMass`` leave out) included, in the root (world) frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.robot import Robot
from .props import UrdfProps
from .report import NumericRow

__all__ = ["Common", "common_dofs", "sample_states", "quantities", "numeric_rows", "total_mass"]


@dataclass(frozen=True)
class Common:
    """The degrees of freedom two robots share.

    Attributes:
        names: the common DOF names, in A's order.
        index_a, index_b: their positions in A's and B's velocity vectors, shape (k,).
        only_a, only_b: DOF names in one robot only.
    """

    names: tuple[str, ...]
    index_a: np.ndarray
    index_b: np.ndarray
    only_a: tuple[str, ...]
    only_b: tuple[str, ...]


def common_dofs(a: Robot, b: Robot) -> Common:
    """The DOFs of ``a`` and ``b`` matched by name."""
    names = tuple(n for n in a.dof_names if n in b.dof_names)
    return Common(names, np.array([a.dof_names.index(n) for n in names], int),
                  np.array([b.dof_names.index(n) for n in names], int),
                  tuple(n for n in a.dof_names if n not in names),
                  tuple(n for n in b.dof_names if n not in names))


def _range(name: str, a: UrdfProps, b: UrdfProps, notes: list[str]) -> tuple[float, float, float]:
    """``(lower, upper, speed)`` of one DOF (see the module doc)."""
    ja, jb = a.joints.get(name), b.joints.get(name)
    if ja is None or jb is None:   # a free flyer's or multi-DOF joint's coordinate
        return (-1.0, 1.0, 1.0) if "." in name and name.rsplit(".", 1)[1] in (
            "vx", "vy", "vz", "wx", "wy", "wz") else (-math.pi, math.pi, 1.0)
    bounds = []
    for joint in (ja, jb):
        lo, hi = joint.limit.get("lower"), joint.limit.get("upper")
        if joint.type != "continuous" and lo is not None and hi is not None and lo < hi:
            bounds.append((lo, hi))
    lo, hi = (-math.pi, math.pi) if not bounds else (max(x for x, _ in bounds),
                                                     min(y for _, y in bounds))
    if bounds and not lo < hi:
        notes.append(f"joint {name!r}: the position limits of A and B do not overlap; "
                     "sampled within A's")
        lo, hi = bounds[0]
    speeds = [j.limit["velocity"] for j in (ja, jb) if j.limit.get("velocity", 0.0) > 0]
    return lo, hi, min(speeds + [2 * math.pi]) if speeds else 1.0


def sample_states(common: Common, a: UrdfProps, b: UrdfProps, samples: int,
                  rng: np.random.Generator,
                  notes: list[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Random states of the common DOFs (see the module doc).

    Returns:
        ``(q, dq)``, each shape (samples, k) [rad or m, rad/s or m/s].
    """
    notes = [] if notes is None else notes
    ranges = np.array([_range(n, a, b, notes) for n in common.names], float).reshape(-1, 3)
    q = rng.uniform(ranges[:, 0], ranges[:, 1], size=(samples, len(common.names)))
    dq = rng.uniform(-ranges[:, 2], ranges[:, 2], size=(samples, len(common.names)))
    return q, dq


def quantities(robot: Robot, index: np.ndarray, q: np.ndarray, dq: np.ndarray) -> dict:
    """M, g, C·dq (on the DOFs ``index``), COM and reach of ``robot`` at one state.

    Args:
        robot: the robot.
        index: where the common DOFs are in its velocity vector, shape (k,).
        q: the common DOFs' positions [rad or m], shape (k,); the others are 0.
        dq: their velocities [rad/s or m/s], shape (k,); the others are 0.

    Returns:
        ``{"M": (k, k), "g": (k,), "C·dq": (k,), "COM": (3,), "reach": float}`` [SI units];
        COM is the whole robot's (``pinocchio.centerOfMass`` of the moving bodies combined with
        the root link welded to the world), in the world frame.
    """
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    angles, velocity = np.zeros(robot.nv), np.zeros(robot.nv)
    angles[index], velocity[index] = q, dq
    config = robot.q_from_angles(angles)
    mass = pin.crba(model, data, config)
    mass = np.triu(mass) + np.triu(mass, 1).T
    gravity = pin.computeGeneralizedGravity(model, data, config).copy()
    cdq = pin.rnea(model, data, config, velocity, np.zeros(robot.nv)) - gravity
    moving = float(pin.computeTotalMass(model))
    com = np.array(pin.centerOfMass(model, data, config)) * moving
    root = model.inertias[0]   # the root link welded to the world (mass 0 for a free flyer)
    com = (com + root.mass * np.asarray(root.lever)) / max(moving + root.mass, 1e-300)
    reach = max([float(np.linalg.norm(m.translation)) for m in data.oMi] + [
        float(np.linalg.norm(com))])
    return {"M": mass[np.ix_(index, index)], "g": gravity[index], "C·dq": cdq[index],
            "COM": com, "reach": reach}


TORQUE_FLOOR = 1e-3
"""The smallest scale of g and C·dq, as a fraction of the larger of their scales in A: a torque
that is (almost) zero in A is judged against the robot's torques, not against itself (the
audit's rule, :mod:`urdfdyn.audit.compare`); else a 1e-13 N·m rounding change reads as ``inf``."""

_UNITS = {"M": "kg·m²", "g": "N·m", "C·dq": "N·m", "COM": "m"}


def numeric_rows(a: Robot, b: Robot, common: Common, q: np.ndarray,
                 dq: np.ndarray) -> list[NumericRow]:
    """The largest change of each quantity over the states ``(q, dq)`` (see :class:`NumericRow`).

    Args:
        a: robot A.
        b: robot B.
        common: their common DOFs (:func:`common_dofs`).
        q: positions of the common DOFs [rad or m], shape (samples, k).
        dq: their velocities [rad/s or m/s], shape (samples, k).
    """
    best = {k: (-1.0, 0) for k in _UNITS}
    scale = dict.fromkeys(_UNITS, 0.0)
    for s in range(len(q)):
        qa = quantities(a, common.index_a, q[s], dq[s])
        qb = quantities(b, common.index_b, q[s], dq[s])
        for key in _UNITS:
            delta = qb[key] - qa[key]
            size = float(np.linalg.norm(delta)) if key == "COM" else float(
                np.max(np.abs(delta), initial=0.0))
            if size > best[key][0]:
                best[key] = (size, s)
            scale[key] = max(scale[key], qa["reach"] if key == "COM" else float(
                np.max(np.abs(qa[key]), initial=0.0)))
    torque = max(scale["g"], scale["C·dq"])
    for key in ("g", "C·dq"):   # a torque zero in A (C·dq at rest, g of a level arm): judged
        scale[key] = max(scale[key], TORQUE_FLOOR * torque)   # against the larger one, as the audit
    rows = []
    mass_a, mass_b = total_mass(a), total_mass(b)
    rows.append(NumericRow("total mass", "kg", abs(mass_b - mass_a),
                           _ratio(abs(mass_b - mass_a), mass_a), mass_a))
    for key in ("M", "g", "C·dq", "COM"):
        size, s = best[key]
        if len(q) == 0:
            size = 0.0
        state = {} if len(q) == 0 else {
            "q": {n: float(v) for n, v in zip(common.names, q[s], strict=True)},
            "dq": {n: float(v) for n, v in zip(common.names, dq[s], strict=True)}}
        rows.append(NumericRow(key, _UNITS[key], size, _ratio(size, scale[key]), scale[key],
                               state))
    return rows


def total_mass(robot: Robot) -> float:
    """Every link's mass [kg], the root link of a fixed base included.

    Pinocchio's moving bodies plus the root link welded to the world (``model.inertias[0]``,
    which ``pinocchio.computeTotalMass`` leaves out).
    """
    return float(sum(inertia.mass for inertia in robot.model.inertias))


def _ratio(size: float, scale: float) -> float:
    if size == 0.0:
        return 0.0
    return size / scale if scale > 0 else math.inf
