"""Lint rules on the URDF schema: every element and attribute is one urdfdom reads at that place.

urdfdom (the parser inside Pinocchio) looks elements up by name and ignores every other one, so
a typo such as ``<orgin>`` on a joint, ``<axsi>`` or ``<limits>`` loads without a word and the
robot gets urdfdom's default instead (an identity origin, the axis (1, 0, 0), no limits). This
rule walks the screened XML once and reports each unknown element (``unknown-element``) and
attribute (``unknown-attribute``) as a warning with the closest valid names
(:func:`difflib.get_close_matches`) and what the robot gets instead.

The schema (:data:`SCHEMA`) is what urdfdom 6 reads (``urdf_parser/src/{model,link,joint,
pose}.cpp``), including the joint elements it parses but urdfdyn's dynamics do not use
(``<safety_controller>``, ``<calibration>``, ``<mimic>``, ``<dynamics>``) and the version-gated
extras (``quat_xyzw`` and ``<capsule>`` from URDF 1.1, ``acceleration``/``deceleration``/``jerk``
limits from 1.2; used below that version they are ignored, a ``version-feature`` warning).

Decisions, checked on every example-robot-data robot (no finding on a stock robot that is not a
real problem):

- Elements other tools read and urdfdom ignores are accepted silently and not entered
  (:data:`EXTENSIONS`): at the top level ``<gazebo>``, ``<transmission>``, ``<ros2_control>``,
  ``<sensor>`` (urdfdom's sensor parser), ``<mujoco>``; in a link PyBullet's ``<contact>``,
  ``<self_filter>``, ``<collision_checking>`` and Gazebo's ``<gravity>``, ``<kinematic>``,
  ``<surface>``; ``<material>`` and the old ``<verbose>`` in a ``<collision>``; and attributes
  such as ``dont_collapse`` (sdformat), Franka's ``K``/``D``/``mu_*`` dynamics, ANYmal's
  ``current``/``gear_velocity``/``command_effort`` limits, ROS 1's calibration
  ``reference_position`` and a geometry ``name``.
- ``<origin>`` directly in a ``<link>`` (a common mistake: urdfdom ignores it) is a warning, or
  an ``info`` when it is the identity and so changes nothing.
- Elements and attributes in a foreign XML namespace are left to the namespace rules.
- A ``<geometry>`` with several shapes: urdfdom reads the first only (``extra-shape``).
- An ``<axis>`` without ``xyz`` is an error: urdfdom reads the axis as (0, 0, 0) (the joint
  moves nothing; Pinocchio builds M = 0 for it without a word).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .context import LintContext
from .registry import rule

__all__ = ["Spec", "SCHEMA", "EXTENSIONS", "suggestions", "valid_children", "valid_attributes"]


@dataclass(frozen=True)
class Spec:
    """What urdfdom reads in one kind of element.

    Attributes:
        attributes: the attribute names.
        children: child tag -> the kind (a :data:`SCHEMA` key) of that child.
    """

    attributes: tuple[str, ...] = ()
    children: dict[str, str] = field(default_factory=dict)


_ORIGIN = Spec(("xyz", "rpy", "quat_xyzw"))
_MATERIAL = Spec(("name",), {"color": "color", "texture": "texture"})
SCHEMA: dict[str, Spec] = {
    "robot": Spec(("name", "version"), {"link": "link", "joint": "joint",
                                        "material": "material"}),
    "link": Spec(("name",), {"inertial": "inertial", "visual": "visual",
                             "collision": "collision"}),
    "inertial": Spec((), {"origin": "origin", "mass": "mass", "inertia": "inertia"}),
    "mass": Spec(("value",)),
    "inertia": Spec(("ixx", "ixy", "ixz", "iyy", "iyz", "izz")),
    "visual": Spec(("name",), {"origin": "origin", "geometry": "geometry",
                               "material": "material"}),
    "collision": Spec(("name",), {"origin": "origin", "geometry": "geometry"}),
    "origin": _ORIGIN,
    "geometry": Spec((), {"box": "box", "cylinder": "cylinder", "sphere": "sphere",
                          "mesh": "mesh", "capsule": "capsule"}),
    "box": Spec(("size",)),
    "cylinder": Spec(("radius", "length")),
    "sphere": Spec(("radius",)),
    "capsule": Spec(("radius", "length")),
    "mesh": Spec(("filename", "scale")),
    "material": _MATERIAL,
    "color": Spec(("rgba",)),
    "texture": Spec(("filename",)),
    "joint": Spec(("name", "type"), {
        "origin": "origin", "parent": "joint_link", "child": "joint_link", "axis": "axis",
        "limit": "limit", "dynamics": "dynamics", "mimic": "mimic",
        "calibration": "calibration", "safety_controller": "safety_controller"}),
    "joint_link": Spec(("link",)),
    "axis": Spec(("xyz",)),
    "limit": Spec(("lower", "upper", "effort", "velocity", "acceleration", "deceleration",
                   "jerk")),
    "dynamics": Spec(("damping", "friction")),
    "mimic": Spec(("joint", "multiplier", "offset")),
    "calibration": Spec(("rising", "falling")),
    "safety_controller": Spec(("soft_lower_limit", "soft_upper_limit", "k_position",
                               "k_velocity")),
}
"""Element kind -> what urdfdom reads in it (the root is kind ``robot``)."""

EXTENSIONS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # kind: (child elements, attributes) other tools read and urdfdom ignores
    "robot": (("gazebo", "transmission", "ros2_control", "sensor", "mujoco"), ()),
    "link": (("contact", "self_filter", "collision_checking", "surface", "gravity",
              "kinematic"), ("type",)),
    "collision": (("material", "verbose"), ("group",)),
    "geometry": ((), ("name",)),
    "joint": ((), ("dont_collapse",)),
    "limit": ((), ("current", "gear_velocity", "command_effort")),
    "dynamics": ((), ("K", "D", "mu_coulomb", "mu_viscous")),
    "calibration": ((), ("reference_position",)),
}
"""Kind -> (child tags, attribute names) accepted silently (see the module docstring)."""

_VERSIONED = {("origin", "quat_xyzw"): (1, 1), ("geometry", "capsule"): (1, 1),
              ("limit", "acceleration"): (1, 2), ("limit", "deceleration"): (1, 2),
              ("limit", "jerk"): (1, 2)}
"""(kind, name) -> the URDF version (``<robot version>``) from which urdfdom reads it."""

_SHAPES = ("box", "cylinder", "sphere", "mesh", "capsule")


def valid_children(kind: str) -> tuple[str, ...]:
    """The child tags urdfdom reads in an element of ``kind``."""
    return tuple(SCHEMA[kind].children)


def valid_attributes(kind: str) -> tuple[str, ...]:
    """The attribute names urdfdom reads on an element of ``kind``."""
    return SCHEMA[kind].attributes


def suggestions(word: str, choices: tuple[str, ...] | list[str],
                present: Callable[[str], bool] = lambda name: False) -> list[str]:
    """The valid names close to ``word`` (case-insensitive; at most 3).

    Args:
        word: the unknown name.
        choices: the valid names.
        present: whether a name is already used in the element (those come last: a typo
            usually stands for a name that is missing).

    Returns:
        Names, the missing ones first, then by closeness (:func:`difflib.get_close_matches`).
    """
    lowered = {c.lower(): c for c in choices}
    close = [lowered[m] for m in difflib.get_close_matches(word.lower(), list(lowered),
                                                           n=len(lowered), cutoff=0.6)]
    return sorted(close, key=present)[:3]


@dataclass
class _Where:
    """The link or joint an element belongs to, for findings and messages."""

    link: str | None = None
    joint: str | None = None
    joint_el: Any = None


@rule("unknown-element", "unknown-attribute", "extra-shape", "version-feature", "zero-axis")
def schema(ctx: LintContext) -> None:
    """Every element and attribute is one urdfdom reads there (see the module docstring)."""
    root = ctx.urdf.root
    version = _version(root.get("version"))
    stack: list[tuple[Any, str, _Where]] = [(root, "robot", _Where())]
    while stack:
        el, kind, where = stack.pop()
        _attributes(ctx, el, kind, where, version)
        spec, extra_children = SCHEMA[kind], EXTENSIONS.get(kind, ((), ()))[0]
        shapes = 0
        for child in el.iterchildren():
            tag = child.tag
            if not isinstance(tag, str) or tag.startswith("{"):
                continue                     # comments, processing instructions, namespaces
            if tag in extra_children:
                continue
            if tag not in spec.children:
                _unknown_element(ctx, child, el, kind, where)
                continue
            if kind == "geometry":
                shapes += 1
                if shapes == 2:
                    ctx.add("warning", "extra-shape", f"<geometry> holds more than one shape "
                            f"(<{tag}> after the first): urdfdom reads only the first",
                            link=where.link, line=child.sourceline)
            _versioned(ctx, kind, tag, version, where, child.sourceline, element=True)
            stack.append((child, spec.children[tag], _enter(where, kind, child)))


def _enter(where: _Where, kind: str, child: Any) -> _Where:
    if kind != "robot":
        return where
    if child.tag == "link":
        return _Where(link=child.get("name"))
    if child.tag == "joint":
        return _Where(joint=child.get("name"), joint_el=child)
    return _Where()


def _attributes(ctx: LintContext, el: Any, kind: str, where: _Where,
                version: tuple[int, int]) -> None:
    valid = SCHEMA[kind].attributes
    extra = EXTENSIONS.get(kind, ((), ()))[1]
    for name in el.attrib:
        if name.startswith("{") or name in extra:
            continue
        if name not in valid:
            close = suggestions(name, valid, lambda c: el.get(c) is not None)
            hint = _did_you_mean(close, "{}=")
            instead = _attribute_instead(kind, close[0], el, where) if (
                close and el.get(close[0]) is None) else ""
            ctx.add("warning", "unknown-attribute", f"unknown attribute {name}= on <{el.tag}>"
                    f"{hint}: {_ignored(instead)}"
                    + (f" (valid: {', '.join(valid) or 'none'})" if not close else ""),
                    link=where.link, joint=where.joint, line=el.sourceline)
        else:
            _versioned(ctx, kind, name, version, where, el.sourceline, element=False)
    if kind == "axis" and el.get("xyz") is None and where.joint_el is not None \
            and where.joint_el.get("type") in ("revolute", "continuous", "prismatic"):
        ctx.add("error", "zero-axis", "<axis> has no xyz=: urdfdom then reads the axis as "
                "(0, 0, 0) and the joint moves nothing (Pinocchio builds a zero row in M)",
                joint=where.joint, line=el.sourceline)


def _unknown_element(ctx: LintContext, child: Any, parent: Any, kind: str,
                     where: _Where) -> None:
    tag, line = child.tag, child.sourceline
    if kind == "link" and tag == "origin":
        identity = all(float(x) == 0 for a in ("xyz", "rpy")
                       for x in _words(child.get(a)))
        ctx.add("info" if identity else "warning", "unknown-element",
                "<origin> directly in a <link> is ignored by urdfdom (an origin belongs in "
                "<inertial>, <visual>, <collision> or the link's joint)"
                + (": this one is the identity, so nothing changes" if identity else ""),
                link=where.link, line=line)
        return
    valid = SCHEMA[kind].children
    close = suggestions(tag, list(valid) + list(EXTENSIONS.get(kind, ((), ()))[0]),
                        lambda c: parent.find(c) is not None)
    message = f"unknown element <{tag}> in <{parent.tag}>{_did_you_mean(close, '<{}>')}"
    elsewhere = sorted({k for k, spec in SCHEMA.items() if tag in spec.children} - {kind})
    if elsewhere and not close:
        message += f" (<{tag}> belongs in <{'>, <'.join(elsewhere)}>)"
    instead = _element_instead(kind, close[0], where) if (
        close and close[0] in valid and parent.find(close[0]) is None) else ""
    message += f": {_ignored(instead)}"
    if not close and not elsewhere:
        message += f" (valid here: {', '.join(f'<{v}>' for v in valid) or 'nothing'})"
    ctx.add("warning", "unknown-element", message, link=where.link, joint=where.joint,
            line=line)


def _versioned(ctx: LintContext, kind: str, name: str, version: tuple[int, int],
               where: _Where, line: int | None, *, element: bool) -> None:
    needed = _VERSIONED.get((kind, name))
    if needed is None or version >= needed:
        return
    what = f"<{name}>" if element else f"{name}="
    ctx.add("warning", "version-feature", f"{what} needs URDF version {needed[0]}.{needed[1]} "
            f"(<robot version=\"{needed[0]}.{needed[1]}\">); this file is version "
            f"{version[0]}.{version[1]}, so urdfdom ignores it", link=where.link,
            joint=where.joint, line=line)


def _ignored(instead: str) -> str:
    """``"urdfdom ignores it, so <what the robot gets>"`` (or ``"... and rejects ..."``)."""
    if not instead:
        return "urdfdom ignores it"
    return f"urdfdom ignores it{' and' if instead.startswith('rejects') else ', so'} {instead}"


def _did_you_mean(close: list[str], form: str) -> str:
    if not close:
        return ""
    return " (did you mean " + " or ".join(form.format(c) for c in close) + "?)"


def _joint_links(where: _Where) -> tuple[str, str, str]:
    el = where.joint_el
    if el is None:
        return "?", "?", "?"
    parent, child = el.find("parent"), el.find("child")
    return (el.get("type") or "?", (parent.get("link") if parent is not None else None) or "?",
            (child.get("link") if child is not None else None) or "?")


def _element_instead(kind: str, tag: str, where: _Where) -> str:
    """What the robot gets without a ``<tag>`` in an element of ``kind`` ('' if unknown)."""
    if kind == "joint":
        jtype, parent, child = _joint_links(where)
        moving = jtype in ("revolute", "continuous", "prismatic")
        return {
            "origin": f"the joint's origin is the identity: link {child!r} sits at the origin "
                      f"of link {parent!r}",
            "axis": "the joint's axis is urdfdom's default (1, 0, 0)" if moving else "",
            "limit": (f"rejects the {jtype} joint (it needs <limit>)"
                      if jtype in ("revolute", "prismatic") else
                      "the joint has no effort or velocity limit" if moving else ""),
            "dynamics": "the joint has no damping or friction",
            "mimic": "the joint moves independently (no mimic)",
            "parent": "rejects the joint (it needs <parent>)",
            "child": "rejects the joint (it needs <child>)",
        }.get(tag, "")
    return {
        ("robot", "link"): "that link is not defined",
        ("robot", "joint"): "that joint is not defined",
        ("link", "inertial"): "the link has no <inertial>: Pinocchio makes it massless",
        ("link", "visual"): "the link has no visual geometry",
        ("link", "collision"): "the link has no collision geometry",
        ("inertial", "origin"): "the centre of mass is at the link origin, in the link's axes",
        ("inertial", "mass"): "rejects the <inertial> (it needs <mass>)",
        ("inertial", "inertia"): "rejects the <inertial> (it needs <inertia>)",
        ("visual", "origin"): "the geometry sits at the link origin",
        ("collision", "origin"): "the geometry sits at the link origin",
        ("visual", "geometry"): "rejects the <visual> (it needs <geometry>)",
        ("collision", "geometry"): "rejects the <collision> (it needs <geometry>)",
        ("visual", "material"): "the visual has no material",
    }.get((kind, tag), "")


def _attribute_instead(kind: str, name: str, el: Any, where: _Where) -> str:
    """What the robot gets without attribute ``name`` on an element of ``kind``."""
    if kind in ("origin", "axis") and name in ("xyz", "rpy", "quat_xyzw"):
        if kind == "axis":
            return "the axis is (0, 0, 0): the joint moves nothing"
        return "the position is (0, 0, 0)" if name == "xyz" else "the rotation is the identity"
    if kind == "limit":
        return (f"the {name} limit is 0" if name in ("lower", "upper") else
                f"rejects the <limit> (it needs {name}=)"
                if name in ("effort", "velocity") else f"there is no {name} limit")
    if kind == "dynamics":
        return f"the {name} is 0"
    if kind == "mimic" and name in ("multiplier", "offset"):
        return f"the {name} is {1 if name == 'multiplier' else 0}"
    if kind == "mesh" and name == "scale":
        return "the mesh scale is (1, 1, 1)"
    if kind == "robot" and name == "version":
        return "the version is 1.0"
    if kind in ("visual", "collision", "calibration", "safety_controller", "color",
                "texture"):
        return f"<{el.tag}> has no {name}"
    return f"rejects the <{el.tag}> (it needs {name}=)"


def _words(text: str | None) -> list[str]:
    words = (text or "0").split()
    try:
        [float(w) for w in words]
    except ValueError:
        return ["1"]        # unreadable: not the identity (the number rules report it)
    return words


def _version(text: str | None) -> tuple[int, int]:
    """``<robot version>`` as (major, minor): 1.0 when absent or unreadable.

    urdfdom rejects an unreadable version itself.
    """
    try:
        major, minor = (text or "1.0").split(".")
        return int(major), int(minor)
    except ValueError:
        return 1, 0
