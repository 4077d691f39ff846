"""Importer behaviours written as URDF changes: the file as the peer reads it.

Each emulator rewrites a parsed ``<robot>`` element (lxml, changed in place) the way one known
behaviour changes the model, so that Pinocchio on the rewritten file predicts what the peer
computes (:mod:`urdfdyn.audit.effects` compares the two). Keyed by the behaviour's code (a
detector's :class:`~urdfdyn.audit.detectors.Cause` or a peer's own explanation); a behaviour with
no emulator here is a peer *option* (contacts, passive forces, a free root, ...) that no URDF
change reproduces.

The rules, checked against the peers:

* Drake, mass 0 with a non-zero tensor: a 1 kg solid sphere of water density (1000 kg/m³) at the
  file's COM, ``I = 2/5·m·r²`` with ``r = (3m / (4π·1000))^(1/3)`` (pydrake 1.51's spatial
  inertia of such a body matches this to 1e-16);
* Drake, a tensor violating the triangle inequality: the same rule with the file's mass (1 kg
  where that is 0: the mass-0 rule takes precedence, as pydrake 1.51 shows on such a link);
* PyBullet, triangle violation: the tensor set to zero; no ``<inertial>``: 1 kg, unit inertia;
* PyBullet, products of inertia: Bullet's ``btMatrix3x3::diagonalize`` (Jacobi sweeps, threshold
  1e-6·trace, at most 30 steps, as its URDF importer calls it) reproduced step by step; the
  tensor becomes ``R·diag(d)·Rᵀ`` with Bullet's approximate ``R`` and ``d``;
* MuJoCo's fusestatic, a mass-0 link with a tensor fused into its parent: the tensor dropped;
* PyBullet's fixed root with an inertial rotation R: the robot turned by Rᵀ (a welded world
  link above the root);
* Drake's ``<drake:rotor_inertia>``: the reflected inertia ``I·N²`` added to the joint's diagonal
  of M, written as a ``urdfdyn_armature`` attribute of the ``<joint>`` that :func:`set_armature`
  turns into Pinocchio's ``model.armature`` (which its crba, rnea and aba include);
* PyBullet's fixed base: the root link massless (welded: only the total mass changes; links
  welded to it keep theirs).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["EMULATORS", "ALIASES", "emulate", "set_armature", "ARMATURE", "bullet_diagonalize",
           "water_sphere"]

_NAMES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
WATER = 1000.0
"""Drake's density of its substitute sphere [kg/m³]."""

ALIASES = {"mujoco-fusestatic-mass0": "mujoco-fusestatic-drops-tensor",
           "mujoco-damping": "mujoco-damping-friction"}
"""A peer's own code for a behaviour a detector also names: the same finding."""


def water_sphere(mass: float) -> float:
    """Principal moment [kg·m²] of a solid sphere of ``mass`` [kg] and water density."""
    radius = (3.0 * mass / (4.0 * math.pi * WATER)) ** (1.0 / 3.0)
    return 0.4 * mass * radius * radius


def bullet_diagonalize(tensor: np.ndarray, threshold: float = 1e-6,
                       max_steps: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """Bullet's ``btMatrix3x3::diagonalize``: Jacobi rotations until off-diagonal <= threshold.

    Args:
        tensor: a symmetric (3, 3) matrix.
        threshold: relative to the sum of the absolute diagonal.
        max_steps: the most rotations.

    Returns:
        ``(diagonal, rot)``: Bullet's diagonal, shape (3,), and its rotation, (3, 3), with
        ``tensor ≈ rot · diag(diagonal) · rotᵀ`` (exactly what Bullet keeps).
    """
    m = np.array(tensor, dtype=float)
    rot = np.eye(3)
    eps = np.finfo(float).eps
    step = max_steps
    while step > 0:
        p, q, r = 0, 1, 2
        biggest = abs(m[0, 1])
        v = abs(m[0, 2])
        if v > biggest:
            q, r, biggest = 2, 1, v
        v = abs(m[1, 2])
        if v > biggest:
            p, q, r, biggest = 1, 2, 0, v
        t = threshold * (abs(m[0, 0]) + abs(m[1, 1]) + abs(m[2, 2]))
        if biggest <= t:
            if biggest <= eps * t:
                break
            step = 1
        mpq = m[p, q]
        theta = (m[q, q] - m[p, p]) / (2.0 * mpq)
        theta2 = theta * theta
        if theta2 * theta2 < 10.0 / eps:
            t = 1.0 / (theta + math.sqrt(1.0 + theta2)) if theta >= 0 else \
                1.0 / (theta - math.sqrt(1.0 + theta2))
            cos = 1.0 / math.sqrt(1.0 + t * t)
            sin = cos * t
        else:   # nearly diagonal: Bullet's approximation for a large theta
            t = 1.0 / (theta * (2.0 + 0.5 / theta2))
            cos = 1.0 - 0.5 * t * t
            sin = cos * t
        m[p, q] = m[q, p] = 0.0
        m[p, p] -= t * mpq
        m[q, q] += t * mpq
        mrp, mrq = m[r, p], m[r, q]
        m[r, p] = m[p, r] = cos * mrp - sin * mrq
        m[r, q] = m[q, r] = cos * mrq + sin * mrp
        for i in range(3):
            mrp, mrq = rot[i, p], rot[i, q]
            rot[i, p] = cos * mrp - sin * mrq
            rot[i, q] = cos * mrq + sin * mrp
        step -= 1
    return np.diag(m).copy(), rot


def _link(root: Any, name: str | None) -> Any:
    for el in root.findall("link"):
        if el.get("name") == name:
            return el
    return None


def _inertia(link: Any) -> Any:
    inertial = None if link is None else link.find("inertial")
    return None if inertial is None else inertial.find("inertia")


def _tensor(el: Any) -> np.ndarray:
    v = {k: float(el.get(k, "0") or 0.0) for k in _NAMES}
    return np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                     [v["ixz"], v["iyz"], v["izz"]]])


def _set(el: Any, tensor: np.ndarray) -> None:
    for k, (i, j) in zip(_NAMES, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), strict=True):
        el.set(k, f"{tensor[i, j]:.17g}")


def _mass(link: Any) -> Any:
    inertial = link.find("inertial")
    return None if inertial is None else inertial.find("mass")


def _sphere(root: Any, link_name: str | None, kilograms: float | None) -> bool:
    """A water-density sphere of ``kilograms`` (``None``: the file's mass) on the link."""
    link = _link(root, link_name)
    el, mass_el = _inertia(link), None if link is None else _mass(link)
    if el is None or mass_el is None:
        return False
    mass = float(mass_el.get("value", "0") or 0.0) if kilograms is None else kilograms
    mass = mass or 1.0   # the mass-0 rule first: Drake's sphere of a massless link has 1 kg
    mass_el.set("value", f"{mass:.17g}")
    _set(el, water_sphere(mass) * np.eye(3))
    return True


def _zero_tensor(root: Any, link_name: str | None) -> bool:
    el = _inertia(_link(root, link_name))
    if el is None or not np.any(_tensor(el)):
        return False
    _set(el, np.zeros((3, 3)))
    return True


def _default_inertial(root: Any, link_name: str | None) -> bool:
    from lxml import etree

    link = _link(root, link_name)
    if link is None or link.find("inertial") is not None:
        return False
    inertial = etree.SubElement(link, "inertial")
    etree.SubElement(inertial, "mass", value="1")
    _set(etree.SubElement(inertial, "inertia"), np.eye(3))
    return True


def _jacobi(root: Any, link_name: str | None) -> bool:
    el = _inertia(_link(root, link_name))
    if el is None:
        return False
    tensor = _tensor(el)
    diagonal, rot = bullet_diagonalize(tensor)
    _set(el, rot @ np.diag(diagonal) @ rot.T)
    return True


def _massless(root: Any, link_name: str | None) -> bool:
    """PyBullet's useFixedBase: the root link massless (it is welded: only the total changes)."""
    link = _link(root, link_name)
    mass_el = None if link is None else _mass(link)
    if mass_el is None or float(mass_el.get("value", "0") or 0.0) == 0.0:
        return False
    mass_el.set("value", "0")
    _zero_tensor(root, link_name)
    return True


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's ``Rz(yaw)·Ry(pitch)·Rx(roll)`` [rad] as a (3, 3) matrix."""
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _matrix_rpy(R: np.ndarray) -> np.ndarray:
    """The URDF ``rpy`` [rad] of a rotation (the inverse of :func:`_rpy_matrix`)."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) < 1e-12:   # gimbal lock: roll carries the rotation
        return np.array([math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0])
    return np.array([math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])])


def _tilted(root: Any, link_name: str | None) -> bool:
    """PyBullet's fixed root with an inertial rotation R: the whole robot turned by Rᵀ.

    Written as a new world link above the root, welded with ``rpy`` of Rᵀ (checked against
    PyBullet 3.2.7: g then agrees exactly).
    """
    from lxml import etree

    link = _link(root, link_name)
    inertial = None if link is None else link.find("inertial")
    origin = None if inertial is None else inertial.find("origin")
    rpy = [float(v) for v in (origin.get("rpy") or "0 0 0").split()] if origin is not None \
        else [0.0, 0.0, 0.0]
    if len(rpy) != 3 or not any(rpy):
        return False
    tilt = _matrix_rpy(_rpy_matrix(np.array(rpy)).T)
    names = {el.get("name") for el in root.iter("link")}
    world = next(n for n in (f"urdfdyn_tilt_{i}" for i in range(len(names) + 1))
                 if n not in names)
    root.insert(0, etree.Element("link", name=world))
    joint = etree.SubElement(root, "joint", name=world, type="fixed")
    etree.SubElement(joint, "parent", link=world)
    etree.SubElement(joint, "child", link=link_name or "")
    etree.SubElement(joint, "origin", xyz="0 0 0", rpy=" ".join(f"{v:.17g}" for v in tilt))
    return True


ARMATURE = "urdfdyn_armature"
"""The ``<joint>`` attribute an emulation adds the reflected rotor inertia to [kg·m²]."""


def _rotor(root: Any, joint_name: str | None) -> bool:
    """Drake's reflected rotor inertia of the joint, as a ``urdfdyn_armature`` attribute."""
    from urdfdyn.audit.peers._drake_fix import rotor_inertias

    added = sum(r.reflected for r in rotor_inertias(root) if r.joint == joint_name)
    joint = next((j for j in root.findall("joint") if j.get("name") == joint_name), None)
    if joint is None or added == 0.0:
        return False
    joint.set(ARMATURE, f"{float(joint.get(ARMATURE, '0')) + added:.17g}")
    return True


def set_armature(robot: Any) -> bool:
    """Pinocchio's ``model.armature`` from the ``urdfdyn_armature`` of ``robot``'s URDF joints.

    Args:
        robot: a :class:`~urdfdyn.model.robot.Robot` loaded from an emulated text (changed in
            place, before any engine is built on it).

    Returns:
        Whether any armature was set.
    """
    model = robot.model
    changed = False
    for joint in robot.urdf.root.iter("joint"):
        value = joint.get(ARMATURE)
        name = joint.get("name")
        if value is None or not model.existJointName(name):
            continue
        index = model.joints[model.getJointId(name)].idx_v
        model.armature[index] += float(value)
        changed = True
    return changed


Emulator = Callable[[Any, Any], bool]
"""``emulator(robot_element, cause) -> changed``: rewrites the tree in place."""

EMULATORS: dict[str, Emulator] = {
    "drake-zero-mass-sphere": lambda root, c: _sphere(root, c.link, 1.0),
    "drake-triangle-sphere": lambda root, c: _sphere(root, c.link, None),
    "pybullet-triangle-zero": lambda root, c: _zero_tensor(root, c.link),
    "pybullet-default-inertial": lambda root, c: _default_inertial(root, c.link),
    "mujoco-fusestatic-drops-tensor": lambda root, c: _zero_tensor(root, c.link),
    "pybullet-jacobi-diagonalisation": lambda root, c: _jacobi(root, c.link),
    "pybullet-fixed-base-mass": lambda root, c: _massless(root, c.link),
    "pybullet-root-inertial-rotation": lambda root, c: _tilted(root, c.link),
    "drake-rotor-inertia": lambda root, c: _rotor(root, c.joint),
}
"""Every behaviour that a URDF change reproduces, by code (see :data:`ALIASES`)."""


def _root_name(root: Any) -> str | None:
    children = {j.find("child").get("link") for j in root.findall("joint")
                if j.find("child") is not None}
    names = [el.get("name") for el in root.findall("link") if el.get("name") not in children]
    return names[0] if names else None


def emulate(root: Any, causes: list[Any], *, floating: bool = False) -> tuple[str, list[Any]]:
    """The URDF text of ``root`` as a peer with ``causes`` reads it.

    Args:
        root: the parsed ``<robot>`` element (not changed: a copy is rewritten).
        causes: objects with ``code`` and ``link`` (causes or peer explanations).
        floating: whether the base floats (PyBullet's fixed base is massless whatever its
            ``<inertial>``: its 1 kg default does not apply to a fixed root).

    Returns:
        ``(text, applied)``: the rewritten URDF text and the causes that changed it.
    """
    import copy

    from lxml import etree

    tree = copy.deepcopy(root)
    applied = []
    fixed_root = None if floating else _root_name(tree)
    for cause in causes:
        if cause.code == "pybullet-default-inertial" and cause.link == fixed_root:
            continue
        emulator = EMULATORS.get(ALIASES.get(cause.code, cause.code))
        if emulator is not None and emulator(tree, cause):
            applied.append(cause)
    return etree.tostring(tree, encoding="unicode"), applied
