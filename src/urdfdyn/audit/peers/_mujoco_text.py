"""URDF text for MuJoCo: the two readings' copies of a URDF and the ``--fix-for mujoco`` copy.

MuJoCo's URDF importer (checked on MuJoCo 4.1):

- ``package://`` mesh paths are not resolved (``Error opening file 'package:/...'``); only STL,
  OBJ and MSH meshes load. A user has to make the paths absolute; both readings here resolve them
  as urdfdyn does (:func:`urdfdyn.model.meshes.resolve_mesh`) and drop geometry MuJoCo cannot read,
  with a warning. The as-intended reading drops every ``<visual>`` and ``<collision>``: with
  ``inertiafromgeom="false"`` and contacts off, geometry has no effect on the dynamics.
- The root link is welded to the world (a floating base needs a free joint, added through
  ``MjSpec``); ``fusestatic`` (on by default) fuses every body without a joint into its parent,
  dropping the tensor of a mass-0 body; ``inertiafromgeom="auto"`` gives a link without
  ``<inertial>`` the mass of its collision geometry (density 1000 kg/m³); ``<dynamics damping
  friction>`` become ``damping`` and ``frictionloss``; a moving body must have mass and every
  principal inertia >= mjMINVAL (1e-15), an inertia must satisfy A + B >= C.
"""

from __future__ import annotations

import copy
import os
from typing import Any

import numpy as np
from lxml import etree

from ..facts import WORLD, read_facts
from ._mujoco_rules import contact_cover, contact_pairs, mj_setting, user_settings

__all__ = ["INTENDED_COMPILER", "FIX_COMPILER", "prepared_text", "fix_text", "REGULARISE"]

#: The compiler options of the as-intended reading and of ``fix()``.
INTENDED_COMPILER = {"inertiafromgeom": "false", "fusestatic": "false",
                     "balanceinertia": "false", "discardvisual": "true"}

#: The mass [kg] and principal moment [kg·m²] ``fix()`` gives a moving body MuJoCo would refuse
#: (mass or a principal moment below mjMINVAL = 1e-15): M changes by at most
#: REGULARISE * (1 + r²) per entry (r: the distance [m] of the body's COM from the joint axes).
REGULARISE = 1e-12

_READABLE_MESHES = (".stl", ".obj", ".msh")


def _parse(text: str, path: str | None = None) -> Any:
    """A private copy of the screened URDF's parsed root (source lines kept)."""
    from ...model.urdf_text import parse_urdf_text
    return copy.deepcopy(parse_urdf_text(text, path=path).root)


def _set_compiler(root: Any, options: dict[str, str]) -> None:
    """Put one ``<mujoco><compiler .../></mujoco>`` extension with ``options`` into ``root``."""
    for old in root.findall("mujoco"):
        root.remove(old)
    ext = etree.SubElement(root, "mujoco")
    ext.tail = "\n"
    etree.SubElement(ext, "compiler", {k: options[k] for k in sorted(options)})


#: The compiler settings the ``--fix-for mujoco`` copy needs, and why.
FIX_COMPILER = {"inertiafromgeom": ("false", "no mass or inertia from geometry"),
                "fusestatic": ("false", "a mass-0 link fused away loses its tensor")}


def _merge_settings(root: Any, facts: Any, *, contacts_off: bool = False) -> list[str]:
    """Merge what the copy needs into the user's ``<mujoco>`` element (or a new one).

    Only :data:`FIX_COMPILER`, the user's settings that change the dynamics and, with
    ``contacts_off``, ``<option><flag contact="disable"/>`` are changed.
    """
    changes = []
    ext = root.find("mujoco")
    if ext is None:
        ext = etree.SubElement(root, "mujoco")
        ext.tail = "\n"
        changes.append("<mujoco> element added")
    compiler = ext.find("compiler")
    if compiler is None:
        compiler = etree.SubElement(ext, "compiler")
    for key, (want, why) in FIX_COMPILER.items():
        have = compiler.get(key)
        if (have or "").strip().lower() != want:
            compiler.set(key, want)
            was = "" if have is None else f" (was {have!r}, line {compiler.sourceline})"
            changes.append(f'<mujoco><compiler {key}="{want}">{was}: {why}')
    for key, value, line, _, what, fixed in user_settings(facts):
        tag, attr = key.split(".")
        if tag == "compiler" and attr in FIX_COMPILER:
            continue
        element = compiler if tag == "compiler" else ext.find("option")
        if tag == "flag":
            element = element.find("flag")
        if fixed is None:
            del element.attrib[attr]
        else:
            element.set(attr, fixed)
        todo = "removed" if fixed is None else f"-> {fixed!r}"
        changes.append(f"<mujoco> (line {line}): {tag} {attr}={value!r} {todo} ({what})")
    if contacts_off:
        option = ext.find("option")
        if option is None:
            option = etree.SubElement(ext, "option")
        flag = option.find("flag")
        if flag is None:
            flag = etree.SubElement(option, "flag")
        flag.set("contact", "disable")
    return changes


def prepared_text(text: str, urdf_path: str | None, reading: str,
                  package_dirs=()) -> tuple[str, list[str]]:
    """The URDF text handed to MuJoCo for ``reading``, and what was changed (warnings).

    Args:
        text: the URDF text.
        urdf_path: its file (mesh paths are relative to it), or ``None``.
        reading: ``"as-loaded"`` (meshes resolved, MuJoCo's defaults) or ``"as-intended"``
            (geometry dropped, :data:`INTENDED_COMPILER`).
        package_dirs: extra folders holding ``package://`` packages.
    """
    from ...model.meshes import package_dirs_for, resolve_mesh
    root = _parse(text, urdf_path)
    notes: list[str] = []
    if reading == "as-intended":
        dropped = 0
        for link in root.iterchildren("link"):
            for element in list(link.iterchildren("visual", "collision")):
                link.remove(element)
                dropped += 1
        if dropped:
            notes.append(f"as-intended: {dropped} <visual>/<collision> elements dropped (no "
                         "contacts, inertia from <inertial> only: geometry cannot change the "
                         "dynamics)")
        _set_compiler(root, INTENDED_COMPILER)
        return etree.tostring(root, encoding="unicode"), notes
    dirs = package_dirs_for(urdf_path, package_dirs)
    resolved = visuals = 0
    for link in root.iterchildren("link"):
        for element in list(link.iterchildren("visual", "collision")):
            for mesh in element.iter("mesh"):
                name = mesh.get("filename") or ""
                found = resolve_mesh(name, urdf_path, dirs) if name else None
                if found is None or os.path.splitext(found)[1].lower() not in _READABLE_MESHES:
                    why = "not found" if found is None else "a format MuJoCo cannot read"
                    link.remove(element)
                    if element.tag == "visual":   # MuJoCo's URDF default: discardvisual="true"
                        visuals += 1
                        break
                    notes.append(f"link {link.get('name')!r}: {element.tag} mesh {name!r} "
                                 f"(line {mesh.sourceline}) is {why}; that {element.tag} was "
                                 "dropped so MuJoCo compiles")
                    break
                if found != name:
                    mesh.set("filename", os.path.abspath(found))
                    resolved += 1
    if visuals:
        notes.append(f"{visuals} <visual> meshes MuJoCo cannot read or find dropped (no effect: "
                     "MuJoCo discards URDF visuals by default)")
    if resolved:
        notes.append(f"{resolved} mesh paths resolved to files as urdfdyn resolves them "
                     "(MuJoCo does not resolve package://)")
    return etree.tostring(root, encoding="unicode"), notes


def _inertia_matrix(inertia: Any) -> np.ndarray:
    get = {k: float(inertia.get(k, "0") or 0) for k in ("ixx", "ixy", "ixz", "iyy", "iyz",
                                                          "izz")}
    return np.array([[get["ixx"], get["ixy"], get["ixz"]], [get["ixy"], get["iyy"], get["iyz"]],
                     [get["ixz"], get["iyz"], get["izz"]]])


def _moving_links(root: Any, floating: bool) -> set[str]:
    """The MuJoCo bodies that may have degrees of freedom.

    The children of moving joints, and with a floating base the root link (free then; a fixed
    base's root, or a ``world`` link, is welded and may stay massless).
    """
    children = {j.find("child").get("link") for j in root.iterchildren("joint")
                if j.find("child") is not None}
    roots = [link.get("name") for link in root.iterchildren("link")
             if link.get("name") not in children][:1] if floating else []
    return set(roots) | {j.find("child").get("link") for j in root.iterchildren("joint")
                         if j.get("type") != "fixed" and j.find("child") is not None}


def _regularise(link: Any, inertial: Any, moving: bool) -> list[str]:
    """Raise a too-small mass or principal moment of a moving link to :data:`REGULARISE`."""
    name, changes = link.get("name"), []
    mass_el = inertial.find("mass")
    mass = float(mass_el.get("value", "0")) if mass_el is not None else 0.0
    tensor = inertial.find("inertia")
    I = _inertia_matrix(tensor) if tensor is not None else np.zeros((3, 3))
    line = inertial.sourceline
    if moving and mass < 1e-15:
        if mass_el is None:
            mass_el = etree.SubElement(inertial, "mass")
        mass_el.set("value", repr(REGULARISE))
        changes.append(f"link {name!r} (line {line}): mass {mass:g} -> {REGULARISE:g} kg (MuJoCo "
                       "refuses a moving body with mass < 1e-15; M changes by <= 1e-12·(1 + r²))")
    w, V = np.linalg.eigh(I)
    # a static body may keep an all-zero tensor; any body's non-zero tensor must be definite
    if w.min() >= 1e-15 or not (moving or np.any(I != 0)) or w.min() < -1e-12 * max(w.max(), 1):
        return changes
    w2 = np.maximum(w, REGULARISE)
    if w2[0] + w2[1] < w2[2] * (1 - 1e-12):
        return changes   # not a rod or point mass: A + B < C, reported by fix_text, not changed
    I2 = V @ np.diag(w2) @ V.T
    if tensor is None:
        tensor = etree.SubElement(inertial, "inertia")
    for key, (a, b) in {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1),
                        "iyz": (1, 2), "izz": (2, 2)}.items():
        tensor.set(key, repr(float(I2[a, b])))
    changes.append(f"link {name!r} (line {line}): principal moments {np.round(w, 15).tolist()} "
                   f"raised to >= {REGULARISE:g} kg·m² (MuJoCo refuses singular inertias: rods, "
                   "point masses of moving bodies; M changes by <= 1e-12 per entry)")
    return changes


def _drop_collision_meshes(root: Any) -> list[str]:
    """Remove the ``<collision>`` elements with a ``<mesh>`` of a copy whose contacts are off.

    MuJoCo compiles every mesh (volume, inertia) even with ``inertiafromgeom="false"`` and
    refuses a thin or open one ("mesh volume is too small"); with contacts off a collision mesh
    changes nothing else, so the copy drops them (primitive shapes are kept).
    """
    links = []
    count = 0
    for link in root.iterchildren("link"):
        meshes = [c for c in link.iterchildren("collision") if c.find(".//mesh") is not None]
        for col in meshes:
            link.remove(col)
        if meshes:
            links.append(f"{link.get('name')!r} (line {meshes[0].sourceline})")
            count += len(meshes)
    if not count:
        return []
    shown = ", ".join(links[:4]) + (", ..." if len(links) > 4 else "")
    return [f"{count} <collision> mesh(es) removed from {len(links)} link(s) ({shown}): with "
            "contacts off they change no dynamics, and MuJoCo compiles every mesh (volume, "
            "inertia) and refuses a thin or open one"]


def fix_text(text: str, floating: bool = False) -> tuple[str, list[str]]:
    """A copy of ``text`` MuJoCo reads as urdfdyn does, and the changes made (link and line).

    ``floating``: the robot has a floating base (its root link is then a moving body).

    - ``inertiafromgeom="false" fusestatic="false"`` in the ``<mujoco><compiler>`` element (a
      mass-0 link keeps its tensor, as in Pinocchio; no inertia from geometry);
    - ``<dynamics damping friction>`` set to 0 (MuJoCo's damping and frictionloss are forces
      urdfdyn's rigid-body dynamics does not have);
    - a link without ``<inertial>`` on a moving joint, mass or principal moments below 1e-15 of
      a moving link (or a floating root), a singular non-zero tensor of any link (a rod): raised to
      :data:`REGULARISE` (MuJoCo refuses them; URDF and Pinocchio read a massless link);
    - self-contacts, only if MuJoCo can collide a pair
      (:func:`~urdfdyn.audit.peers._mujoco_rules.contact_pairs`: parent-child pairs are
      filtered unless one is welded to the world) and the user's ``<mujoco>`` does not turn
      contacts off. MuJoCo's URDF importer reads no ``<contact><exclude>`` or contype, so a pair
      cannot be excluded in the file. When links welded to the world break every pair (a base
      touching the first link), their ``<collision>`` is removed: the moving links keep all
      their geometry and contacts. Otherwise ``<option><flag contact="disable"/>`` is merged
      in and every primitive ``<collision>`` kept (the change names the links whose geometry
      would have to go instead, for a model that must keep contacts with other objects); with
      contacts off (by the copy or the user), collision meshes are removed
      (:func:`_drop_collision_meshes`).

    The user's own ``<mujoco>`` element is kept: only the settings that change the dynamics are
    changed (:func:`~urdfdyn.audit.peers._mujoco_rules.user_settings`), each listed; their
    other settings (``<option timestep>``, flags, ...) stay.

    Inertias violating A + B >= C are reported, not changed (no physical body has them: fix the
    URDF).
    """
    root = _parse(text)
    changes: list[str] = []
    moving = _moving_links(root, floating)
    facts = read_facts(root, floating)
    pairs = contact_pairs(facts)
    cover = set(contact_cover(facts, pairs))
    group = facts.group()
    flag = bool(cover) and not all(group[n] == WORLD for n in cover)
    if flag:
        names = ", ".join(repr(n) for n in contact_cover(facts, pairs))
        shown = "; ".join(f"{a!r}-{b!r}" for a, b, _ in pairs[:3])
        changes.append(f'<mujoco><option><flag contact="disable"/>: MuJoCo can collide '
                       f"{len(pairs)} link pairs ({shown}{', ...' if len(pairs) > 3 else ''}) "
                       f"whose contacts change mj_inverse and mj_forward; primitive <collision> "
                       f"shapes kept "
                       f"(to keep contacts with other objects instead, remove the <collision> of "
                       f"{names}: a URDF's <mujoco> cannot exclude a pair)")
        cover = set()
    contacts_off = flag or any(mj_setting(facts, f"flag.{k}", "enable") == "disable"
                               for k in ("contact", "constraint"))
    if contacts_off:
        changes += _drop_collision_meshes(root)
    for link in root.iterchildren("link"):
        name = link.get("name")
        if name in cover:
            cols = list(link.iterchildren("collision"))
            others = "; ".join(f"{b if a == name else a!r} ({why})" for a, b, why in pairs
                               if name in (a, b))
            changes.append(f"link {name!r} (line {cols[0].sourceline}): {len(cols)} <collision> "
                           f"removed: MuJoCo can collide it with {others} (a URDF's <mujoco> "
                           "cannot exclude a pair)")
            for col in cols:
                link.remove(col)
        inertial = link.find("inertial")
        if inertial is None and name in moving:
            inertial = etree.SubElement(link, "inertial")
            inertial.sourceline = link.sourceline
            changes.append(f"link {name!r} (line {link.sourceline}): no <inertial>: an explicit "
                           "one added (MuJoCo refuses a massless moving body)")
        if inertial is not None:
            changes += _regularise(link, inertial, name in moving)
            tensor = inertial.find("inertia")
            if tensor is not None:
                w = np.linalg.eigvalsh(_inertia_matrix(tensor))
                if w.min() < -1e-12 * max(w.max(), 1.0):
                    changes.append(f"link {name!r} (line {tensor.sourceline}): principal moments "
                                   f"{w.tolist()}: the tensor is not positive semi-definite; "
                                   "MuJoCo refuses it and no body has it: NOT changed, fix the "
                                   "inertia")
                elif w[0] + w[1] < w[2] * (1 - 1e-12):
                    changes.append(f"link {name!r} (line {tensor.sourceline}): principal moments "
                                   f"{w.tolist()} violate A + B >= C; MuJoCo refuses them and no "
                                   "body has them: NOT changed, fix the inertia")
    off = {k for k in ("damper", "frictionloss", "constraint")
           if mj_setting(facts, f"flag.{k}", "enable") == "disable"}
    acting = {"damping": "damper" not in off,
              "friction": not off & {"frictionloss", "constraint"}}   # the user's flags
    for joint in root.iterchildren("joint"):
        dyn = joint.find("dynamics")
        if dyn is None:
            continue
        for key in ("damping", "friction"):
            if acting[key] and float(dyn.get(key, "0") or 0) != 0.0:
                changes.append(f"joint {joint.get('name')!r} (line {dyn.sourceline}): <dynamics "
                               f"{key}={dyn.get(key)!r}> -> 0 (MuJoCo's "
                               f"{'damping' if key == 'damping' else 'frictionloss'})")
                dyn.set(key, "0")
    for joint in root.iterchildren("joint"):
        mimic = joint.find("mimic")
        if mimic is not None:
            changes.append(f"joint {joint.get('name')!r} (line {mimic.sourceline}): <mimic> kept; "
                           "MuJoCo couples it by an equality constraint (Pinocchio's coupled "
                           "reading), not as the independent joint the audit compares by default")
    changes += _merge_settings(root, facts, contacts_off=flag)
    out = etree.tostring(root, encoding="unicode")
    head = '<?xml version="1.0"?>\n' if text.lstrip().startswith("<?xml") else ""
    return head + out + "\n", changes
