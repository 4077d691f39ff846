"""What Drake 1.51 does to URDF inertias; the copy (``--fix-for drake``) it reads as urdfdyn does.

Drake's URDF parser (checked on 1.51):

* mass 0 with a non-zero inertia tensor: Drake cannot hold rotational inertia without mass; it
  warns (``condition 'mass > 0' failed``) and substitutes a 1 kg solid sphere of water density
  (radius 6.2 cm) at the ``<origin>``. Pinocchio keeps the tensor on a massless body.
* principal moments violating the triangle inequality (A + B < C): Drake warns
  (``did not pass the test CouldBePhysicallyValid()``) and substitutes a solid sphere of the same
  mass and water density.
* a link without ``<inertial>``: massless, no rotational inertia, as the URDF spec and urdfdyn say
  (no change needed).
* ``<dynamics damping>``: Drake's joint damping, in its forward and (through the force
  elements) inverse dynamics; urdfdyn's dynamics have none.
* a ``<mimic>`` on a fixed joint or naming an undefined joint, a ``<transmission>`` naming an
  undefined joint: the whole file is refused.
* ``<transmission>`` with ``<drake:rotor_inertia value="I">`` (and ``<drake:gear_ratio value="N">``,
  default 1): Drake adds the reflected rotor inertia ``I·N²`` to the joint's diagonal of M (so to
  τ and ddq too); urdfdyn ignores transmissions. pydrake 1.51's CalcMassMatrix differs by exactly
  ``I·N²`` there.
* the root link is left free unless welded; a URDF link named ``world`` joined to the root by a
  fixed joint is welded by Drake's parser itself.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from urdfdyn.audit.peer import PeerExplanation

__all__ = ["Rotor", "rotor_inertias", "massless_joints", "explain_warnings", "fix_for_drake",
           "drop_refused_elements", "root_link", "MOMENTS"]

MOMENTS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
"""The six attributes of a URDF ``<inertia>``."""

_TRIANGLE_SLACK = 64 * np.finfo(float).eps
"""Relative rounding accepted in A + B >= C (below Drake's own tolerance of a few eps, so a tensor
this accepts is one Drake accepts; a fixed tensor sits this far inside, surviving its rewrite)."""

_WARNING = re.compile(r":(\d+): warning: ")


@dataclass(frozen=True)
class Rotor:
    """One ``<drake:rotor_inertia>`` of a ``<transmission>``.

    Attributes:
        transmission: the transmission's name.
        joint: the joint it drives.
        inertia: the rotor inertia [kg·m²].
        gear_ratio: Drake's ``<drake:gear_ratio>`` (1 when absent).
        line: the ``<drake:rotor_inertia>`` element's line (1-based).
        transmission_line: the ``<transmission>``'s line.
    """

    transmission: str
    joint: str
    inertia: float
    gear_ratio: float
    line: int
    transmission_line: int

    @property
    def reflected(self) -> float:
        """What Drake adds to the joint's diagonal of M: ``inertia·gear_ratio²`` [kg·m²]."""
        return self.inertia * self.gear_ratio ** 2


def _local(element: Any) -> str:
    tag = element.tag if isinstance(element.tag, str) else ""
    return tag.rsplit("}", 1)[-1].rsplit(":", 1)[-1]


def _rotor_elements(transmission: Any) -> tuple[Any, Any]:
    rotor = gear = None
    for element in transmission.iter():
        if _local(element) == "rotor_inertia":
            rotor = element
        elif _local(element) == "gear_ratio":
            gear = element
    return rotor, gear


def rotor_inertias(root: Any) -> list[Rotor]:
    """The non-zero ``<drake:rotor_inertia>`` of a parsed URDF's transmissions, by joint."""
    out = []
    for transmission in root.iterchildren("transmission"):
        rotor, gear = _rotor_elements(transmission)
        joint = transmission.find("joint")
        try:
            inertia = float(rotor.get("value", "0")) if rotor is not None else 0.0
            ratio = float(gear.get("value", "1")) if gear is not None else 1.0
        except ValueError:
            continue
        if inertia == 0.0 or joint is None:
            continue
        out.append(Rotor(transmission.get("name") or "", joint.get("name") or "", inertia,
                         ratio, rotor.sourceline or 0, transmission.sourceline or 0))
    return out


def _fix_rotors(root: Any, changes: list[str]) -> None:
    for transmission in root.iterchildren("transmission"):
        rotor, _ = _rotor_elements(transmission)
        found = {r.line: r for r in rotor_inertias(root)}
        if rotor is None or rotor.sourceline not in found:
            continue
        what = found[rotor.sourceline]
        changes.append(f"line {rotor.sourceline}: transmission {what.transmission!r}: "
                       f"<drake:rotor_inertia value=\"{rotor.get('value')}\"> removed (Drake adds "
                       f"the reflected rotor inertia {what.inertia:g}·{what.gear_ratio:g}² = "
                       f"{what.reflected:g} kg·m² to joint {what.joint!r}'s diagonal of M; "
                       "urdfdyn ignores transmissions: keep it for a Drake model with its motors)")
        _replace_by_comment(rotor, "a <drake:rotor_inertia> urdfdyn does not model")


def _link_lines(root: Any) -> list[tuple[int, int, str]]:
    """``(first line, last line, link name)`` per ``<link>`` of a parsed URDF."""
    out = []
    for link in root.iterchildren("link"):
        lines = [e.sourceline for e in link.iter() if isinstance(e.sourceline, int)]
        if lines:
            out.append((min(lines), max(lines), link.get("name") or ""))
    return out


def explain_warnings(urdf: Any, messages: list[str]) -> list[PeerExplanation]:
    """The Drake inertia substitutions behind ``messages``, each naming its link and line.

    Args:
        urdf: the :class:`~urdfdyn.model.urdf_text.UrdfText` Drake read.
        messages: Drake's logged messages while parsing it.
    """
    spans = _link_lines(urdf.root)
    massless = {link.get("name") for link in urdf.root.iterchildren("link")
                if link.find("inertial/mass") is not None
                and float(link.find("inertial/mass").get("value", "0") or 0) == 0.0}
    out = []
    for message in messages:
        found = _WARNING.search(message)
        if not found:
            continue
        line = int(found.group(1))
        link = next((name for lo, hi, name in spans if lo <= line <= hi), None)
        where = f"link {link!r} (line {line})"
        if "'mass > 0' failed" in message:
            out.append(PeerExplanation(
                "drake-zero-mass-sphere", f"{where}: mass 0 with a non-zero inertia tensor; Drake "
                "substituted a 1 kg solid sphere of water density", link=link, line=line,
                remedy="zero the tensor, or give the link its real mass "
                "(urdfdyn audit --fix-for drake)"))
        elif ("triangle inequality" in message or "CouldBePhysicallyValid" in message) \
                and link in massless:   # Drake's 1 kg sphere: the mass-0 rule comes first
            out.append(PeerExplanation(
                "drake-zero-mass-sphere", f"{where}: mass 0 with an inertia tensor violating the "
                "triangle inequality; Drake substituted a 1 kg solid sphere of water density",
                link=link, line=line, remedy="zero the tensor, or give the link its real mass "
                "(urdfdyn audit --fix-for drake)"))
        elif "triangle inequality" in message or "CouldBePhysicallyValid" in message:
            out.append(PeerExplanation(
                "drake-triangle-sphere", f"{where}: principal moments violate the triangle "
                "inequality; Drake substituted a solid sphere of the same mass", link=link,
                line=line,
                remedy="correct the tensor so that A + B >= C (urdfdyn audit --fix-for drake "
                "lowers the largest moment to the sum of the other two)"))
    return out


def _tensor(inertia: Any) -> np.ndarray:
    v = {k: float(inertia.get(k, "0")) for k in MOMENTS}
    return np.array([[v["ixx"], v["ixy"], v["ixz"]],
                     [v["ixy"], v["iyy"], v["iyz"]],
                     [v["ixz"], v["iyz"], v["izz"]]])


def _write_tensor(inertia: Any, tensor: np.ndarray) -> None:
    values = {"ixx": tensor[0, 0], "ixy": tensor[0, 1], "ixz": tensor[0, 2],
              "iyy": tensor[1, 1], "iyz": tensor[1, 2], "izz": tensor[2, 2]}
    for key, value in values.items():
        inertia.set(key, repr(float(value)) if value != 0 else "0")


def _fix_inertial(link: Any, changes: list[str]) -> None:
    name = link.get("name")
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass_element, inertia = inertial.find("mass"), inertial.find("inertia")
    if mass_element is None or inertia is None:
        return
    mass = float(mass_element.get("value", "0"))
    tensor = _tensor(inertia)
    line = inertia.sourceline   # the element changed (the audit's finding names this line too)
    if mass == 0 and np.any(tensor != 0):
        _write_tensor(inertia, np.zeros((3, 3)))
        changes.append(f"line {line}: link {name!r}: mass 0 with a non-zero inertia tensor: "
                       "tensor set to zero (Drake would substitute a 1 kg water-density sphere; "
                       "Pinocchio keeps the tensor, so this drops that rotational inertia for "
                       "every reader: give the link its real mass if it has one)")
        return
    moments, axes = np.linalg.eigh(tensor)
    slack = _TRIANGLE_SLACK * max(float(moments[2]), 0.0)
    if mass > 0 and moments[0] >= -slack and moments[0] + moments[1] < moments[2] - slack:
        fixed = np.maximum(moments, 0.0)   # eigen-noise of a rod-like tensor: -1e-22 -> 0
        fixed[2] = (fixed[0] + fixed[1]) * (1 - _TRIANGLE_SLACK)
        _write_tensor(inertia, axes @ np.diag(fixed) @ axes.T)
        changes.append(f"line {line}: link {name!r}: principal moments {moments[0]:.6g}, "
                       f"{moments[1]:.6g}, {moments[2]:.6g} violate the triangle inequality: the "
                       f"largest lowered to {fixed[2]:.6g} (Drake would substitute a sphere of "
                       "the same mass; this changes the link's inertia for every reader)")


def _has_inertia(link: Any) -> bool:
    inertial = link.find("inertial")
    if inertial is None:
        return False
    mass, inertia = inertial.find("mass"), inertial.find("inertia")
    try:
        weight = float(mass.get("value", "0") or 0) if mass is not None else 0.0
    except ValueError:
        return True
    return weight != 0.0 or (inertia is not None and bool(np.any(_tensor(inertia))))


def massless_joints(root: Any) -> list[str]:
    """The moving joints of a parsed URDF whose subtree has no mass and no inertia at all.

    Such a joint moves nothing: M is singular (urdfdyn's dynamics and the audit refuse it).
    """
    links = {e.get("name"): e for e in root.iterchildren("link")}
    below: dict[str, list[str]] = {}
    joints = []
    for joint in root.iterchildren("joint"):
        parent, child = _link_of(joint, "parent"), _link_of(joint, "child")
        below.setdefault(parent, []).append(child)
        joints.append((joint.get("name") or "", joint.get("type"), child))
    out = []
    for name, kind, child in joints:
        if kind == "fixed":
            continue
        todo, seen, heavy = [child], set(), False
        while todo and not heavy:
            link = todo.pop()
            if link in seen:
                continue
            seen.add(link)
            heavy = link in links and _has_inertia(links[link])
            todo += below.get(link, [])
        if not heavy:
            out.append(name)
    return out


def _fix_damping(joint: Any, changes: list[str]) -> None:
    dynamics = joint.find("dynamics")
    if dynamics is None or float(dynamics.get("damping", "0") or 0) == 0:
        return
    value = dynamics.get("damping")
    dynamics.set("damping", "0")
    changes.append(f"line {dynamics.sourceline}: joint {joint.get('name')!r}: <dynamics "
                   f"damping=\"{value}\"> set to 0 (Drake applies it as joint damping in τ and "
                   "ddq; urdfdyn's dynamics have none: keep it for a damped Drake simulation)")


def drop_refused_elements(root: Any) -> list[str]:
    """Remove the elements for which Drake's parser refuses the whole file.

    Drake 1.51 refuses a ``<mimic>`` on a joint without degrees of freedom (``fixed``), one
    naming a joint the file does not define, and a ``<transmission>`` naming an undefined joint;
    urdfdyn (mimic joints independent, transmissions unused) ignores all three. Each is replaced
    by a comment of as many lines, so the rest keeps its line numbers.

    Args:
        root: the parsed ``<robot>`` element, changed in place.

    Returns:
        The changes, each naming its line and joint.
    """
    names = {e.get("name") for e in root.iterchildren("joint")}
    changes = []
    for joint in root.iterchildren("joint"):
        for mimic in joint.findall("mimic"):
            master = mimic.get("joint")
            if joint.get("type") == "fixed":
                why = "a fixed joint cannot mimic"
            elif master not in names:
                why = f"it names joint {master!r}, which the file does not define"
            else:
                continue
            changes.append(f"line {mimic.sourceline}: joint {joint.get('name')!r}: <mimic> "
                           f"removed (Drake refuses the whole file: {why}; urdfdyn ignores it)")
            _replace_by_comment(mimic, "a <mimic> Drake refuses")
    for transmission in root.iterchildren("transmission"):
        missing = [j.get("name") for j in transmission.iter("joint") if j.get("name") not in names]
        if missing:
            changes.append(f"line {transmission.sourceline}: transmission "
                           f"{transmission.get('name')!r}: removed (it names joint "
                           f"{missing[0]!r}, which the file does not define: Drake refuses the "
                           "whole file; urdfdyn does not use transmissions)")
            _replace_by_comment(transmission, "a <transmission> Drake refuses")
    return changes


def _replace_by_comment(element: Any, what: str) -> None:
    from lxml import etree

    lines = etree.tostring(element, encoding="unicode", with_tail=False).count("\n")
    comment = etree.Comment(f" {what}, removed " + "\n" * lines)
    comment.tail = element.tail
    element.getparent().replace(element, comment)


def _link_of(joint: Any, tag: str) -> str:
    element = joint.find(tag)
    return "" if element is None else element.get("link") or ""


def root_link(root: Any) -> str | None:
    """The root link of a parsed URDF ``<robot>`` element (``None`` for a loop)."""
    from urdfdyn.model.urdf_tree import UrdfTree

    links = [e.get("name") or "" for e in root.iterchildren("link")]
    joints = [(e.get("name") or "", _link_of(e, "parent"), _link_of(e, "child"))
              for e in root.iterchildren("joint")]
    return UrdfTree.build(links, joints).root


def _unique(name: str, taken: set[str]) -> str:
    out, k = name, 1
    while out in taken:
        k += 1
        out = f"{name}_{k}"
    return out


def fix_for_drake(urdf_text: str, *, floating: bool = False) -> tuple[str, list[str]]:
    """A copy of ``urdf_text`` that Drake reads as urdfdyn does, and the changes made.

    Changes: the tensor of a mass-0 link zeroed; a tensor violating the triangle inequality made
    valid (its largest principal moment lowered to the sum of the other two, axes kept); joint
    damping set to 0; the ``<mimic>`` and ``<transmission>`` elements Drake refuses removed; for a
    fixed-base robot (``floating=False``) a ``world`` link and a fixed joint from it to the root
    link, so Drake welds the root without code (urdfdyn and Pinocchio read the same robot).

    Args:
        urdf_text: the URDF.
        floating: whether the robot is meant to have a free-flyer root (no ``world`` link added).

    Returns:
        ``(fixed text, changes)``; each change names its line and link. Unchanged text when
        nothing needed fixing.

    Raises:
        InvalidUrdf: the text is not a screened, well-formed URDF.
    """
    from lxml import etree

    from urdfdyn.model.urdf_text import parse_urdf_text

    urdf = parse_urdf_text(urdf_text)
    root = urdf.root
    changes: list[str] = []
    massless = set(massless_joints(root))
    for link in root.iterchildren("link"):
        _fix_inertial(link, changes)
    for name in massless_joints(root):
        if name not in massless:
            joint = root.find(f"joint[@name='{name}']")
            changes.append(
                f"line {joint.sourceline}: joint {name!r}: now moves no mass (the zeroed tensor "
                "was the only inertia of its subtree): the copy's M is singular, so neither "
                "urdfdyn's forward dynamics nor the audit can read it; give the link its real "
                "mass and inertia instead")
    for joint in root.iterchildren("joint"):
        _fix_damping(joint, changes)
    changes += drop_refused_elements(root)
    _fix_rotors(root, changes)
    top = root_link(root)
    if not floating and top is not None and top != "world":
        joint_name = _unique("world_joint", {e.get("name") or "" for e in root.iter("joint")})
        first = next(root.iterchildren("link"))
        world = etree.Element("link", name="world")
        joint = etree.fromstring(f'<joint name="{joint_name}" type="fixed"><parent link="world"/>'
                                 f'<child link="{top}"/></joint>')
        previous = first.getprevious()
        world.tail = joint.tail = (root.text if previous is None else previous.tail) or "\n"
        first.addprevious(world)
        first.addprevious(joint)
        line = root.find(f"link[@name='{top}']").sourceline
        changes.append(f"line {line}: root link {top!r}: added a `world` link and fixed joint "
                       f"{joint_name!r} to it (Drake leaves an unwelded root free)")
    if not changes:
        return urdf_text, []
    return etree.tostring(root, encoding="unicode") + "\n", changes
