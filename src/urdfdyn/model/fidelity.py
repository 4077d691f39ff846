"""The fidelity check: the model Pinocchio built is the model the file describes.

urdfdom silently drops elements it cannot read (an ``<inertial>`` whose mass is ``"1.0 "`` makes
the link massless, printing only a raw ``Error:`` line on stderr), and reads XML differently from
lxml (namespaces, literal whitespace in attributes). So after every build, :func:`check_fidelity`
compares what urdfdyn's lint read from the file with what ``pinocchio.Model`` holds:

* per moving body (Pinocchio merges links attached by fixed joints into their parent body): the
  mass, the first moment of mass ``h = m c`` and the rotational inertia about the joint origin,
  each link's spatial inertia moved into the body frame and summed;
* per joint: type, axis, origin (Pinocchio's joint placement, or the placement of a fixed
  joint's frame) and the ``<limit>`` values the file gives.

Both sides read the same decimal text, so they agree to rounding: the tolerance is
:data:`RTOL` relative to the magnitude of the compared quantity. A difference raises
:class:`~urdfdyn.errors.InvalidUrdf` naming the element, its line and the cause.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidUrdf
from .urdfdom_numbers import read_numbers

if TYPE_CHECKING:
    from .urdf_text import UrdfText

__all__ = ["check_fidelity", "RTOL"]

RTOL = 1e-9
"""Relative tolerance of every comparison (both sides parse the same decimal text: they agree
to a few ulps; 1e-9 leaves room for the sums of merged bodies)."""

_MIN_MASS = 1e-15
"""Below this body mass [kg] the COM and inertia are not compared: Pinocchio divides by
``max(m, eps)`` when it merges inertias, so its stored COM of a near-massless body is not m·c/m."""

_VECTORS = {"xyz": 3, "rpy": 3, "size": 3, "scale": 3}


def _rpy(rpy) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _cause(urdf: UrdfText, element: Any) -> str:
    """The first number under ``element`` urdfdom would not read, as a phrase ('' if none)."""
    if element is None:
        return ""
    for el in element.iter():
        if not isinstance(el.tag, str):
            continue
        for attr, value in el.attrib.items():
            if attr in ("name", "link", "joint", "type", "filename"):
                continue
            values, reason = read_numbers(urdf.raw_value(attr, value), _VECTORS.get(attr, 1))
            if values is None:
                return f"<{el.tag}> {attr} {reason} (line {el.sourceline})"
    return ""


def _fail(urdf: UrdfText, message: str, cause: str, stderr: str, *, line: int | None,
          link: str | None = None, joint: str | None = None) -> None:
    text = message + (f": {cause}" if cause else "")
    if stderr:
        text += f" [urdfdom: {stderr}]"
    raise InvalidUrdf(text, path=urdf.path, line=line, link=link, joint=joint)


def _close(a, b, scale: float) -> bool:
    return bool(np.all(np.abs(np.asarray(a, float) - np.asarray(b, float)) <= RTOL * scale))


def check_fidelity(model: Any, urdf: UrdfText, report: Any, stderr: str = "") -> None:
    """Raise when ``model`` differs from what ``report`` read from ``urdf``.

    Args:
        model: the ``pinocchio.Model`` built from ``urdf.text``.
        urdf: the screened URDF.
        report: the :class:`~urdfdyn.lint.findings.InspectReport` of ``urdf`` (its link and
            joint tables: what urdfdyn read, with urdfdom's number grammar).
        stderr: what urdfdom printed during the build (folded into the message).

    Raises:
        InvalidUrdf: the first difference, naming the link or joint, its line and the cause.
    """
    import pinocchio as pin

    _check_inertias(pin, model, urdf, report, stderr)
    _check_joints(pin, model, urdf, report, stderr)


def _check_inertias(pin, model, urdf: UrdfText, report, stderr: str) -> None:
    bodies: dict[int, dict[str, Any]] = {}
    for info in report.links:
        name = info["name"]
        if not model.existFrame(name, pin.BODY):
            continue
        frame = model.frames[model.getFrameId(name, pin.BODY)]
        rot, trans = frame.placement.rotation, frame.placement.translation
        m = float(info["mass"])
        c = rot @ np.asarray(info["com"], float) + trans
        inertia = rot @ np.asarray(info["inertia"], float) @ rot.T
        about_origin = inertia + m * (c @ c * np.eye(3) - np.outer(c, c))
        body = bodies.setdefault(frame.parentJoint, {"m": 0.0, "h": np.zeros(3),
                                                     "I": np.zeros((3, 3)), "links": [],
                                                     "scale_m": 0.0, "scale_h": 0.0,
                                                     "scale_I": 0.0, "negative": False})
        body["m"] += m
        body["h"] += m * c
        body["I"] += about_origin
        body["links"].append(info)
        body["scale_m"] += abs(m)
        body["scale_h"] += abs(m) * (1.0 + float(np.linalg.norm(c)))
        body["scale_I"] += float(np.abs(inertia).max()) + abs(m) * (1.0 + float(c @ c))
        body["negative"] |= m < 0
    for jid, body in bodies.items():
        Y = model.inertias[jid]
        m_p = float(Y.mass)
        c_p = np.asarray(Y.lever, float)
        h_p = m_p * c_p
        I_p = np.asarray(Y.inertia, float) + m_p * (c_p @ c_p * np.eye(3) - np.outer(c_p, c_p))
        quantity = None
        if not _close(m_p, body["m"], max(body["scale_m"], 1e-300)):
            quantity = f"mass {m_p:.9g} kg where the file says {body['m']:.9g} kg"
        elif body["negative"] or abs(body["m"]) < _MIN_MASS:
            continue
        elif not _close(h_p, body["h"], body["scale_h"]):
            quantity = (f"first moment of mass {np.round(h_p, 9).tolist()} kg·m where the file "
                        f"says {np.round(body['h'], 9).tolist()} kg·m")
        elif not _close(I_p, body["I"], body["scale_I"]):
            quantity = "a rotational inertia different from the file's"
        if quantity is None:
            continue
        blamed, cause = body["links"][0], ""
        for info in body["links"]:
            el = next((e for e in urdf.root.iterchildren("link")
                       if e.get("name") == info["name"]), None)
            cause = _cause(urdf, el.find("inertial") if el is not None else None)
            if cause:
                blamed = info
                break
        names = ", ".join(i["name"] for i in body["links"])
        merged = f" (the body of links {names}, merged by fixed joints)" if len(
            body["links"]) > 1 else ""
        _fail(urdf, f"urdfdom ignored (part of) the <inertial> of link {blamed['name']}"
              f"{merged}: Pinocchio has {quantity}", cause, stderr,
              line=blamed.get("line"), link=blamed["name"])


_KINDS = {"revolute": (1, 1, "angular"), "continuous": (2, 1, "angular"),
          "prismatic": (1, 1, "linear"), "floating": (7, 6, None), "planar": (4, 3, None)}


def _origin(info) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = _rpy(info["rpy"])
    out[:3, 3] = info["xyz"]
    return out


def _check_joints(pin, model, urdf: UrdfText, report, stderr: str) -> None:
    for info in report.joints:
        name, kind = info["name"], info["type"]
        el = next((e for e in urdf.root.iterchildren("joint") if e.get("name") == name), None)
        line = info.get("line")

        def fail(what: str, name=name, el=el, line=line) -> None:
            _fail(urdf, f"urdfdom read joint {name} differently: {what}", _cause(urdf, el),
                  stderr, line=line, joint=name)

        if info["xyz"] is None or info["rpy"] is None or not model.existFrame(
                info["parent"] or "", pin.BODY):
            continue
        parent = model.frames[model.getFrameId(info["parent"], pin.BODY)]
        expected = parent.placement.homogeneous @ _origin(info)
        if kind == "fixed":
            if not model.existFrame(name, pin.FIXED_JOINT):
                continue
            actual = model.frames[model.getFrameId(name, pin.FIXED_JOINT)].placement.homogeneous
        elif kind in _KINDS:
            if not model.existJointName(name):
                fail("Pinocchio has no such joint")
            jid = model.getJointId(name)
            joint = model.joints[jid]
            nq, nv, part = _KINDS[kind]
            if (joint.nq, joint.nv) != (nq, nv):
                fail(f"Pinocchio built a {joint.shortname()} for a {kind} joint")
            actual = model.jointPlacements[jid].homogeneous
            if part is not None and info.get("axis") is not None:
                _check_axis(pin, model, joint, info, part, fail)
            if info.get("limit") and el is not None:
                _check_limits(model, joint, kind, el.find("limit"), urdf, fail)
        else:
            continue
        scale = max(1.0, float(np.abs(expected[:3, 3]).max()))
        if not _close(actual, expected, scale):
            fail(f"Pinocchio places it at xyz {np.round(actual[:3, 3], 9).tolist()} where the "
                 f"file says {np.round(expected[:3, 3], 9).tolist()} (or a different rotation)")


def _check_axis(pin, model, joint, info, part: str, fail) -> None:
    axis = np.asarray(info["axis"], float)
    norm = float(np.linalg.norm(axis))
    if norm == 0:
        return
    data = joint.createData()
    joint.calc(data, pin.neutral(model))
    motion = np.asarray(data.S, float).ravel()
    actual = motion[3:6] if part == "angular" else motion[0:3]
    if not _close(actual, axis / norm, 1.0):
        fail(f"Pinocchio's axis is {np.round(actual, 9).tolist()} where the file says "
             f"{(axis / norm).round(9).tolist()}")


def _check_limits(model, joint, kind: str, limit, urdf: UrdfText, fail) -> None:
    if limit is None:
        return
    slots = {"effort": (model.effortLimit, joint.idx_v),
             "velocity": (model.velocityLimit, joint.idx_v)}
    if kind in ("revolute", "prismatic"):
        slots.update(lower=(model.lowerPositionLimit, joint.idx_q),
                     upper=(model.upperPositionLimit, joint.idx_q))
    for key, (vector, index) in slots.items():
        text = limit.get(key)
        if text is None:
            continue
        values, _ = read_numbers(urdf.raw_value(key, text), 1)
        if values is None:
            continue  # lint reports it (and load refuses it) before this check
        value = values[0]
        actual = float(vector[index])
        if not _close(actual, value, max(1.0, abs(value))):
            fail(f"Pinocchio's {key} limit is {actual:.9g} where the file says {value:.9g}")
