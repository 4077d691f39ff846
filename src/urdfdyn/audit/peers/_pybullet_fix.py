"""``--fix-for pybullet``: a copy of a URDF that PyBullet reads as urdfdyn does.

Changes (each listed with its link and line):

* **missing ``<inertial>``**: PyBullet gives such a link 1 kg and a unit inertia (the URDF
  spec says massless). An explicit zero ``<inertial>`` is added; PyBullet reads mass 0 on a
  non-root link exactly (measured: M, τ equal Pinocchio's to rounding). A root link of mass 0
  makes PyBullet's base static, which is what a fixed base is anyway, but a floating-base
  copy cannot have a massless root (noted, not changed).
* **products of inertia**: PyBullet diagonalises a tensor with non-zero products by Jacobi
  sweeps that stop at off-diagonal ≤ 1e-6·trace. The copy gives the tensor on its principal
  axes (``numpy.linalg.eigh``), the inertial ``<origin rpy>`` rotated to them, so PyBullet's
  sweeps have nothing to do; the rotation is written with 17 significant digits (error
  ~1e-16).
* **a rotated root inertial frame**: PyBullet's mass matrix and inverse dynamics take the root
  link's (principal-axes) inertial frame as the world frame, so a fixed root whose inertial
  frame is rotated tilts the robot under gravity. The copy moves the root's inertia to a new
  link ``<root>_inertia`` on a fixed joint placed at the principal frame (the root keeps a zero
  ``<inertial>``): exact for a fixed base. With ``floating=True`` the root keeps its inertia
  (PyBullet would make a massless root static) and is pre-diagonalised like any link: a free
  root's pose comes from the state, and the adapter converts its inertial frame exactly.
* **a fixed root's mass**: PyBullet's ``useFixedBase`` gives the base mass 0, so its total
  mass leaves the root's out (no effect on the dynamics); the copy moves a fixed root's inertia
  to the same carrier link, whose mass PyBullet keeps.
* **heavy rotated inertias**: PyBullet's inverse dynamics refuses a link whose tensor about the
  link frame (its own rotation and parallel-axis shift, in floating point) is asymmetric by
  more than ~1e-15 — an absolute test that heavy links with an off-axis COM fail by rounding
  ("calculateMassMatrix failed"). A link whose inertia about its frame reaches :data:`HEAVY`
  and whose principal frame is rotated gets the same carrier link, whose tensor is diagonal
  at its own origin, so no rotation or shift is left to round.

urdfdyn (Pinocchio) merges the fixed-joint carrier links into their parents: the copy's
dynamics equal the original's to rounding, and its movable joints are the same.

What it cannot fix (noted in the changes): an inertia violating the triangle inequality
(PyBullet sets it to zero; no physical tensor equals it), and a floating-base copy whose root
would be massless.
"""

from __future__ import annotations

import copy
import itertools

import numpy as np
from lxml import etree

from ...model.urdf_text import parse_urdf_text

__all__ = ["fix_for_pybullet", "principal_axes", "rpy_matrix", "matrix_rpy"]

HEAVY = 0.5
"""Inertia about the link frame [kg·m²] from which a rotated inertia moves to a carrier link:
PyBullet's inverse dynamics refuses a link-frame tensor asymmetric by more than ~1e-15 (an
absolute test), which the rounding of its own rotation and parallel-axis shift reaches there."""

_NAMES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` of ``rpy`` [rad], shape (3, 3)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def matrix_rpy(R: np.ndarray) -> np.ndarray:
    """The URDF ``rpy`` [rad] of a rotation matrix (inverse of :func:`rpy_matrix`)."""
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:   # gimbal lock: roll carries the rotation
        return np.array([np.arctan2(-R[1, 2], R[1, 1]), pitch, 0.0])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def principal_axes(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal moments [kg·m²], shape (3,), and axes (columns, a proper rotation), (3, 3)."""
    moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def _well_posed(moments: np.ndarray, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The principal frame least near rpy's gimbal lock, and the moments permuted with it.

    Columns permuted and signed (still a proper rotation) to keep the pitch away from ±π/2,
    where rpy loses digits; among equals the frame closest to the link frame.
    """
    best: tuple[float, float] | None = None
    chosen = (moments, frame)
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            F = frame[:, perm] * np.array(signs)
            if np.linalg.det(F) < 0:
                continue
            key = (round(abs(F[2, 0]), 6), -float(np.trace(F)))
            if best is None or key < best:
                best, chosen = key, (moments[list(perm)], F)
    return chosen


def _floats(text: str | None, n: int) -> np.ndarray:
    return np.array([float(x) for x in text.split()]) if text else np.zeros(n)


def _tensor(el: etree._Element) -> np.ndarray:
    v = {k: float(el.get(k, "0")) for k in _NAMES}
    return np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                     [v["ixz"], v["iyz"], v["izz"]]])


def _set_tensor(el: etree._Element, moments: np.ndarray) -> None:
    for k in _NAMES:
        el.set(k, "0")
    for k, m in zip(("ixx", "iyy", "izz"), moments, strict=True):
        el.set(k, f"{m:.17g}")


def _origin(inertial: etree._Element) -> etree._Element:
    origin = inertial.find("origin")
    if origin is None:
        origin = etree.Element("origin")
        inertial.insert(0, origin)
    return origin


def _root_link(root: etree._Element) -> str | None:
    children = {j.find("child").get("link") for j in root.iter("joint")
                if j.find("child") is not None}
    roots = [link.get("name") for link in root.iter("link") if link.get("name") not in children]
    return roots[0] if len(roots) == 1 else None


def _zero_inertial(link: etree._Element) -> None:
    inertial = etree.SubElement(link, "inertial")
    etree.SubElement(inertial, "mass", value="0")
    etree.SubElement(inertial, "inertia", **{k: "0" for k in _NAMES})


def _unique(root: etree._Element, tag: str, name: str) -> str:
    taken = {e.get("name") for e in root.iter(tag)}
    k, out = 1, name
    while out in taken:
        k, out = k + 1, f"{name}{k}"
    return out


def _carry(root: etree._Element, link: etree._Element, inertial: etree._Element,
           com: np.ndarray, frame: np.ndarray, moments: np.ndarray, mass: float) -> None:
    """Move ``link``'s inertia to a new child link on a fixed joint at its principal frame."""
    name = link.get("name")
    carrier = _unique(root, "link", f"{name}_inertia")
    joint_name = _unique(root, "joint", f"{name}_inertia_joint")
    link.remove(inertial)
    _zero_inertial(link)
    new = etree.SubElement(root, "link", name=carrier)
    new_inertial = etree.SubElement(new, "inertial")
    etree.SubElement(new_inertial, "mass", value=f"{mass:.17g}")
    tensor = etree.SubElement(new_inertial, "inertia")
    _set_tensor(tensor, moments)
    joint = etree.SubElement(root, "joint", name=joint_name, type="fixed")
    etree.SubElement(joint, "parent", link=name)
    etree.SubElement(joint, "child", link=carrier)
    etree.SubElement(joint, "origin", xyz=" ".join(f"{x:.17g}" for x in com),
                     rpy=" ".join(f"{x:.17g}" for x in matrix_rpy(frame)))


def fix_for_pybullet(urdf_text: str, *, floating: bool = False) -> tuple[str, list[str]]:
    """A copy of ``urdf_text`` that PyBullet reads as urdfdyn does (see the module docstring).

    Args:
        urdf_text: the URDF text (screened and parsed strictly).
        floating: the copy is for a floating base: the root keeps its inertia (a massless root
            would be static in PyBullet) and is only pre-diagonalised like any link; PyBullet
            takes a floating root's pose from the state, so its inertial rotation tilts nothing.

    Returns:
        The fixed URDF text and one line per change or note (``link 'x' (line n): ...``).

    Raises:
        InvalidUrdf: the text is not a valid URDF (with its line).
    """
    parsed = parse_urdf_text(urdf_text)
    root = copy.deepcopy(parsed.root)
    changes: list[str] = []
    base = _root_link(root)
    for link in root.iter("link"):
        name, line = link.get("name"), link.sourceline
        where = f"link {name!r} (line {line})"
        inertial = link.find("inertial")
        if inertial is None and floating and name == base:
            changes.append(f"{where}: cannot fix: a floating root without <inertial> gets 1 kg "
                           f"in PyBullet, and a massless root would be static; give the root "
                           f"its mass (or merge it with the link fixed to it)")
            continue
        if inertial is None:
            _zero_inertial(link)
            changes.append(f"{where}: no <inertial> (PyBullet: 1 kg, unit inertia): an explicit "
                           f"zero <inertial> added")
            if name == base:
                changes.append(f"{where}: note: PyBullet makes a massless root static"
                               + ("; this floating-base copy cannot be read free: give the root "
                                  "a mass" if floating else "; use this copy with a fixed base"))
            continue
        tensor_el = inertial.find("inertia")
        if tensor_el is None:
            continue
        where = f"link {name!r} (line {tensor_el.sourceline})"   # the <inertia> it changes
        mass = float(inertial.find("mass").get("value", "0")) if inertial.find("mass") \
            is not None else 0.0
        origin = _origin(inertial)
        R = rpy_matrix(_floats(origin.get("rpy"), 3))
        tensor = _tensor(tensor_el)
        moments, axes = principal_axes(tensor)
        a, b, c = moments
        slack = 1e-12 * max(abs(moments).max(), 1e-300)   # rounding of eigh [kg·m²]
        if min(a + b - c, a + c - b, b + c - a) < -slack or moments.min() < -slack:
            changes.append(f"{where}: cannot fix: the inertia violates the triangle inequality "
                           f"(principal moments {a:.6g}, {b:.6g}, {c:.6g}); PyBullet sets it to "
                           f"zero, and no physical tensor equals it")
            continue
        if mass == 0.0 and np.any(tensor != 0):
            changes.append(f"{where}: note: mass 0 with a non-zero inertia; PyBullet keeps the "
                           f"tensor as urdfdyn does")
        moments, frame = _well_posed(moments, R @ axes)
        rotated = bool(np.any(frame != np.eye(3)))
        com = _floats(origin.get("xyz"), 3)
        about_frame = max(moments) + mass * float(com @ com)   # [kg·m²]
        if name == base and rotated and not floating and (mass != 0.0 or np.any(tensor != 0)):
            _carry(root, link, inertial, com, frame, moments, mass)
            changes.append(f"{where}: root inertial frame rotated (PyBullet takes it as the "
                           f"world frame: the robot tilts under gravity): the inertia moved to "
                           f"a new link {name + '_inertia'!r} on a fixed joint (for a fixed base; "
                           f"PyBullet makes the now massless root static)")
        elif name == base and not floating and mass != 0.0:
            _carry(root, link, inertial, com, frame, moments, mass)
            changes.append(f"{where}: root mass {mass:g} kg (PyBullet's useFixedBase drops the "
                           f"base's mass from its total; it never enters a fixed base's "
                           f"dynamics): the inertia moved to a new link {name + '_inertia'!r} on "
                           f"a fixed joint, whose mass PyBullet keeps")
        elif rotated and about_frame >= HEAVY and not (floating and name == base):
            # (a free root's tensor is used about its own inertial frame: nothing to round)
            _carry(root, link, inertial, com, frame, moments, mass)
            changes.append(f"{where}: heavy rotated inertia ({about_frame:.3g} kg·m² about the "
                           f"link frame: PyBullet's inverse dynamics refuses the rounding "
                           f"asymmetry of its parallel-axis shift): the inertia moved, on its "
                           f"principal axes, to a new link {name + '_inertia'!r} on a fixed joint")
        elif np.any(tensor != np.diag(np.diag(tensor))):
            origin.set("rpy", " ".join(f"{x:.17g}" for x in matrix_rpy(frame)))
            _set_tensor(tensor_el, moments)
            changes.append(f"{where}: products of inertia (PyBullet's Jacobi diagonalisation "
                           f"stops at 1e-6·trace): tensor given on its principal axes, "
                           f"<origin rpy> rotated to them")
    text = etree.tostring(root, encoding="unicode")
    return '<?xml version="1.0"?>\n' + text + "\n", changes
