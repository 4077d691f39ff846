"""The fidelity check: the model Pinocchio built is the model the file describes.

urdfdom silently drops elements it cannot read (an ``<inertial>`` whose mass is ``"1.0 "`` makes
the link massless, printing only a raw ``Error:`` line on stderr), and reads XML differently from
lxml (namespaces, literal whitespace in attributes). So after every build, :func:`check_fidelity`
compares what urdfdyn's lint read from the file with what ``pinocchio.Model`` holds:

* per moving body (Pinocchio merges links attached by fixed joints into their parent body): the
  mass, the first moment of mass ``h = m c`` and the rotational inertia about the joint origin,
  each link's spatial inertia moved into the body frame and summed;
* per joint: type, axis, origin (Pinocchio's joint placement, or the placement of a fixed
  joint's frame) and the ``<limit>`` values the file gives; for a coupled mimic joint
  (:mod:`urdfdyn.model.mimic`), its master, multiplier and offset instead of the limits (its axis
  is its motion divided by the multiplier).

Both sides read the same decimal text, so they agree to rounding: the tolerance is
:data:`RTOL` relative to the magnitude of the compared quantity. A difference raises
:class:`~urdfdyn.errors.InvalidUrdf` naming the element, its line and the cause.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidUrdf
from .urdfdom_numbers import read_numbers

if TYPE_CHECKING:
    from .urdf_text import UrdfText

__all__ = ["check_fidelity", "find_difference", "Difference", "RTOL"]

RTOL = 1e-9
"""Relative tolerance of every comparison (both sides parse the same decimal text: they agree
to a few ulps; 1e-9 leaves room for the sums of merged bodies)."""

_MIN_MASS = 1e-15
"""Below this body mass [kg] the COM and inertia are not compared: Pinocchio divides by
``max(m, eps)`` when it merges inertias, so its stored COM of a near-massless body is not m·c/m."""

_VECTORS = {"xyz": 3, "rpy": 3, "size": 3, "scale": 3}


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


@dataclass(frozen=True)
class Difference:
    """Where the built model differs from the file.

    Attributes:
        message: what differs and why (one line, urdfdom's own message folded in).
        line: the line of the link or joint in the file.
        link: the link's name (or ``None``).
        joint: the joint's name (or ``None``).
    """

    message: str
    line: int | None = None
    link: str | None = None
    joint: str | None = None


def _fail(urdf: UrdfText, message: str, cause: str, stderr: str, *, line: int | None,
          link: str | None = None, joint: str | None = None) -> Difference:
    text = message + (f": {cause}" if cause else "")
    if stderr:
        text += f" [urdfdom: {stderr}]"
    return Difference(text, line, link, joint)


def check_fidelity(model: Any, urdf: UrdfText, report: Any, stderr: str = "") -> None:
    """Raise when ``model`` differs from what ``report`` read from ``urdf``.

    Args and the comparisons: see :func:`find_difference`.

    Raises:
        InvalidUrdf: the first difference, naming the link or joint, its line and the cause.
    """
    found = find_difference(model, urdf, report, stderr)
    if found is not None:
        raise InvalidUrdf(found.message, path=urdf.path, line=found.line, link=found.link,
                          joint=found.joint)


def find_difference(model: Any, urdf: UrdfText, report: Any,
                    stderr: str = "") -> Difference | None:
    """The first place where ``model`` differs from what ``report`` read from ``urdf``.

    Args:
        model: the ``pinocchio.Model`` built from ``urdf.text``.
        urdf: the screened URDF.
        report: the :class:`~urdfdyn.lint.findings.InspectReport` of ``urdf`` (its link and
            joint tables: what urdfdyn read, with urdfdom's number grammar; its ``mimic``,
            ``"coupled"`` or ``"independent"`` (when absent), says how the model was built).
        stderr: what urdfdom printed during the build (folded into the message).

    Returns:
        The first difference, or ``None`` when the model is the file's.
    """
    import pinocchio as pin

    look = _Lookup(pin, model, urdf)
    return (_check_inertias(look, model, urdf, report, stderr)
            or _check_joints(pin, look, model, urdf, report, stderr))


class _Lookup:
    """Name -> frame / joint / element tables, built once (Pinocchio's own lookups are linear)."""

    def __init__(self, pin, model, urdf: UrdfText):
        self.body: dict[str, Any] = {}
        self.fixed: dict[str, Any] = {}
        for frame in model.frames:
            if frame.type == pin.BODY:
                self.body.setdefault(frame.name, frame)
            elif frame.type == pin.FIXED_JOINT:
                self.fixed.setdefault(frame.name, frame)
        self.joint = {name: i for i, name in enumerate(model.names) if i > 0}
        self.link_el: dict[str, Any] = {}
        self.joint_el: dict[str, Any] = {}
        for tag, table in (("link", self.link_el), ("joint", self.joint_el)):
            for el in urdf.root.iterchildren(tag):
                table.setdefault(el.get("name"), el)


def _about_origin(m, c, inertia_com):
    """Rotational inertia about the frame origin [kg·m²], (B, 3, 3).

    Args:
        m: masses [kg], shape (B,).
        c: centres of mass [m], shape (B, 3).
        inertia_com: rotational inertias about the COM [kg·m²], shape (B, 3, 3).
    """
    cc = np.einsum("bi,bi->b", c, c)
    return inertia_com + m[:, None, None] * (cc[:, None, None] * np.eye(3)
                                              - np.einsum("bi,bj->bij", c, c))


def _check_inertias(look: _Lookup, model, urdf: UrdfText, report,
                    stderr: str) -> Difference | None:
    rows = [(info, look.body[info["name"]]) for info in report.links
            if info["name"] in look.body]
    if not rows:
        return None
    infos = [info for info, _ in rows]
    body_of = np.array([frame.parentJoint for _, frame in rows], int)
    placements = [frame.placement for _, frame in rows]
    rot = np.array([p.rotation for p in placements])
    trans = np.array([p.translation for p in placements])
    m = np.array([float(info["mass"]) for info in infos])
    c = np.einsum("bij,bj->bi", rot, np.array([info["com"] for info in infos], float)) + trans
    inertia = rot @ np.array([info["inertia"] for info in infos], float) @ rot.transpose(0, 2, 1)
    n = model.njoints
    file_m, file_h, file_I = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
    np.add.at(file_m, body_of, m)
    np.add.at(file_h, body_of, m[:, None] * c)
    np.add.at(file_I, body_of, _about_origin(m, c, inertia))
    scale_m, scale_h, scale_I = np.zeros(n), np.zeros(n), np.zeros(n)
    np.add.at(scale_m, body_of, np.abs(m))
    np.add.at(scale_h, body_of, np.abs(m) * (1.0 + np.linalg.norm(c, axis=1)))
    np.add.at(scale_I, body_of, np.abs(inertia).max(axis=(1, 2))
              + np.abs(m) * (1.0 + np.einsum("bi,bi->b", c, c)))
    negative = np.zeros(n, bool)
    np.logical_or.at(negative, body_of, m < 0)
    inertias = list(model.inertias)
    pin_m = np.array([Y.mass for Y in inertias])
    lever = np.array([Y.lever for Y in inertias])
    pin_I = _about_origin(pin_m, lever, np.array([Y.inertia for Y in inertias]))
    bad_m = np.abs(pin_m - file_m) > RTOL * np.maximum(scale_m, 1e-300)
    compare = ~negative & (np.abs(file_m) >= _MIN_MASS)
    bad_h = compare & np.any(np.abs(pin_m[:, None] * lever - file_h)
                             > RTOL * scale_h[:, None], axis=1)
    bad_I = compare & np.any(np.abs(pin_I - file_I) > RTOL * scale_I[:, None, None],
                             axis=(1, 2))
    used = np.zeros(n, bool)
    used[body_of] = True
    bad = np.flatnonzero(used & (bad_m | bad_h | bad_I))
    if not len(bad):
        return None
    jid = int(bad[0])
    if bad_m[jid]:
        quantity = f"mass {pin_m[jid]:.9g} kg where the file says {file_m[jid]:.9g} kg"
    elif bad_h[jid]:
        quantity = (f"first moment of mass {np.round(pin_m[jid] * lever[jid], 9).tolist()} "
                    f"kg·m where the file says {np.round(file_h[jid], 9).tolist()} kg·m")
    else:
        quantity = "a rotational inertia different from the file's"
    links = [info for info, b in zip(infos, body_of, strict=True) if b == jid]
    blamed, cause = links[0], ""
    for info in links:
        el = look.link_el.get(info["name"])
        cause = _cause(urdf, el.find("inertial") if el is not None else None)
        if cause:
            blamed = info
            break
    names = ", ".join(i["name"] for i in links)
    merged = f" (the body of links {names}, merged by fixed joints)" if len(links) > 1 else ""
    head = (f"urdfdom ignored the <inertial> of link {blamed['name']}" if cause else
            f"Pinocchio's body of link {blamed['name']} differs from the file")
    return _fail(urdf, f"{head}{merged}: Pinocchio has {quantity}", cause, stderr,
                 line=blamed.get("line"), link=blamed["name"])


_KINDS = {"revolute": (1, 1, "angular"), "continuous": (2, 1, "angular"),
          "prismatic": (1, 1, "linear"), "floating": (7, 6, None), "planar": (4, 3, None)}


def _origins(xyz, rpy) -> np.ndarray:
    """Homogeneous transforms (B, 4, 4) of URDF origins: xyz [m] (B, 3), rpy [rad] (B, 3)."""
    r, p, y = rpy.T
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    out = np.zeros((len(xyz), 4, 4))
    out[:, 0] = np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, xyz[:, 0]], 1)
    out[:, 1] = np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, xyz[:, 1]], 1)
    out[:, 2] = np.stack([-sp, cp * sr, cp * cr, xyz[:, 2]], 1)
    out[:, 3, 3] = 1.0
    return out


def _check_joints(pin, look: _Lookup, model, urdf: UrdfText, report,
                  stderr: str) -> Difference | None:
    placed: list[tuple[dict, Any, Any]] = []   # (info, parent body frame, actual placement)
    axes: list[tuple[dict, np.ndarray, np.ndarray]] = []   # (info, Pinocchio's, the file's)
    neutral = None
    vectors: dict[str, np.ndarray] | None = None   # Pinocchio's limits (copied once)
    coupled = getattr(report, "mimic", "independent") == "coupled"
    for info in report.joints:
        name, kind = info["name"], info["type"]
        parent = look.body.get(info["parent"] or "")
        if info["xyz"] is None or info["rpy"] is None or parent is None:
            continue
        if kind == "fixed":
            if name in look.fixed:
                placed.append((info, parent, look.fixed[name].placement))
            continue
        if kind not in _KINDS:
            continue
        if name not in look.joint:
            return _joint_fail(urdf, look, info, "Pinocchio has no such joint", stderr)
        jid = look.joint[name]
        joint = model.joints[jid]
        nq, nv, part = _KINDS[kind]
        el = look.joint_el.get(name)
        scale = 1.0   # a coupled mimic joint's motion is its multiplier times its axis
        if joint.shortname() == "JointModelMimic":
            scale, problem = _check_mimic(model, jid, el, kind, urdf)
            if problem is not None:
                return _joint_fail(urdf, look, info, problem, stderr)
        elif (joint.nq, joint.nv) != (nq, nv):
            return _joint_fail(urdf, look, info, f"Pinocchio built a {joint.shortname()} for a "
                               f"{kind} joint", stderr)
        elif coupled and info.get("mimic") is not None:
            return _joint_fail(urdf, look, info, f"Pinocchio built an independent joint where "
                               f"the file makes it mimic {info['mimic']!r} (coupled)", stderr)
        placed.append((info, parent, model.jointPlacements[jid]))
        axis = info.get("axis")
        if part is not None and axis is not None and any(axis) and scale != 0:
            if neutral is None:
                neutral = pin.neutral(model)
            data = joint.createData()
            joint.calc(data, neutral)
            motion = np.asarray(data.S, float).ravel() / scale
            axes.append((info, motion[3:6] if part == "angular" else motion[0:3],
                         np.asarray(axis, float) / np.linalg.norm(axis)))
        if joint.nv == 0:
            continue   # a coupled mimic joint keeps no limits of its own in Pinocchio
        limit = el.find("limit") if el is not None else None
        if limit is not None and vectors is None:
            vectors = {"effort": np.asarray(model.effortLimit),
                       "velocity": np.asarray(model.velocityLimit),
                       "lower": np.asarray(model.lowerPositionLimit),
                       "upper": np.asarray(model.upperPositionLimit)}
        problem = (_check_limits(vectors, joint, kind, limit, urdf)
                   if limit is not None and vectors is not None else None)
        if problem is not None:
            return _joint_fail(urdf, look, info, problem, stderr)
    if axes:
        actual = np.array([a for _, a, _ in axes])
        wanted = np.array([w for _, _, w in axes])
        bad = np.flatnonzero(np.any(np.abs(actual - wanted) > RTOL, axis=1))
        if len(bad):
            info, a, w = axes[int(bad[0])]
            return _joint_fail(urdf, look, info, f"Pinocchio's axis is {np.round(a, 9).tolist()} "
                               f"where the file says {w.round(9).tolist()}", stderr)
    if placed:
        parents = np.array([frame.placement.homogeneous for _, frame, _ in placed])
        actual = np.array([p.homogeneous for _, _, p in placed])
        expected = parents @ _origins(np.array([i["xyz"] for i, _, _ in placed], float),
                                      np.array([i["rpy"] for i, _, _ in placed], float))
        scale = np.maximum(1.0, np.abs(expected[:, :3, 3]).max(axis=1))
        bad = np.flatnonzero(np.any(np.abs(actual - expected) > RTOL * scale[:, None, None],
                                    axis=(1, 2)))
        if len(bad):
            k = int(bad[0])
            return _joint_fail(urdf, look, placed[k][0], "Pinocchio places it at xyz "
                               f"{np.round(actual[k, :3, 3], 9).tolist()} where the file says "
                               f"{np.round(expected[k, :3, 3], 9).tolist()} (or a different "
                               "rotation)", stderr)
    return None


def _check_mimic(model, jid: int, el, kind: str, urdf: UrdfText) -> tuple[float, str | None]:
    """(multiplier, the first difference of a coupled mimic joint from its ``<mimic>`` or None).

    Pinocchio's ``JointModelMimic`` must follow the file's master with its multiplier and
    offset (URDF defaults 1 and 0), and mimic a joint of the file's type.
    """
    from .mimic import COUPLABLE

    joint = model.joints[jid].extract()
    scaling, offset = float(joint.scaling), float(joint.offset)
    mimic = el.find("mimic") if el is not None else None
    if mimic is None:
        return scaling, "Pinocchio made it a mimic joint but the file has no <mimic>"
    masters = dict(zip((int(i) for i in model.mimicking_joints),
                       (int(i) for i in model.mimicked_joints), strict=True))
    master = model.names[masters[jid]] if jid in masters else None
    if master != mimic.get("joint"):
        return scaling, (f"Pinocchio's mimic joint follows {master!r} where the file says "
                         f"{mimic.get('joint')!r}")
    if kind not in COUPLABLE:
        return scaling, f"Pinocchio built a mimic joint for a {kind} joint"
    for key, actual, default in (("multiplier", scaling, 1.0), ("offset", offset, 0.0)):
        text = mimic.get(key)
        values = [default] if text is None else read_numbers(urdf.raw_value(key, text), 1)[0]
        if values is None:
            continue  # lint reports it (and load refuses it) before this check
        if abs(actual - values[0]) > RTOL * max(1.0, abs(values[0])):
            return scaling, (f"Pinocchio's mimic {key} is {actual:.9g} where the file says "
                             f"{values[0]:.9g}")
    return scaling, None


def _joint_fail(urdf: UrdfText, look: _Lookup, info: dict, what: str,
                stderr: str) -> Difference:
    name = info["name"]
    return _fail(urdf, f"urdfdom read joint {name} differently: {what}",
                 _cause(urdf, look.joint_el.get(name)), stderr, line=info.get("line"),
                 joint=name)


def _check_limits(vectors: dict[str, np.ndarray], joint, kind: str, limit,
                  urdf: UrdfText) -> str | None:
    """The first ``<limit>`` value Pinocchio holds differently, as a phrase (``None``: none)."""
    keys = ("effort", "velocity", "lower", "upper") if kind in ("revolute", "prismatic") else (
        "effort", "velocity")
    for key in keys:
        text = limit.get(key)
        if text is None:
            continue
        values, _ = read_numbers(urdf.raw_value(key, text), 1)
        if values is None:
            continue  # lint reports it (and load refuses it) before this check
        value = values[0]
        actual = float(vectors[key][joint.idx_v if key in ("effort", "velocity") else joint.idx_q])
        if abs(actual - value) > RTOL * max(1.0, abs(value)):
            return f"Pinocchio's {key} limit is {actual:.9g} where the file says {value:.9g}"
    return None
