"""The MuJoCo detectors (part of :data:`urdfdyn.audit.detectors.DETECTORS`).

Meshes MuJoCo compiles, massless moving bodies, passive forces and contacts, and the URDF's own
``<mujoco>`` settings.
"""

from __future__ import annotations

from urdfdyn.audit.cause import BOTH, INERTIAL, REFUSE, Cause
from urdfdyn.audit.facts import WORLD, UrdfFacts
from urdfdyn.audit.peers._mujoco_rules import (
    contact_cover,
    contact_pairs,
    mj_setting,
    user_settings,
)

__all__ = ["mujoco_meshes", "mujoco_massless", "mujoco_passive", "mujoco_user"]


def mujoco_meshes(f: UrdfFacts) -> list[Cause]:
    """MuJoCo compiles the meshes it keeps and refuses a thin or open one.

    It keeps collision meshes, and visual ones only with ``discardvisual="false"`` (its URDF
    default discards visuals); the meshes change the inertia only where ``inertiafromgeom`` lets
    geometry give it (not ``"false"``).
    """
    visuals = mj_setting(f, "compiler.discardvisual", "true") == "false"
    meshed = [link for link in f.links.values()
              if (link.meshes if visuals else link.collision_meshes)]
    if not meshed:
        return []
    inertial = mj_setting(f, "compiler.inertiafromgeom", "auto") != "false"
    which = "mesh" if visuals else "collision mesh"
    return [Cause(
        "mujoco-mesh-compile", "mujoco", ("as-loaded",),
        (REFUSE,) + (("mass",) + INERTIAL if inertial else ()),
        f"{len(meshed)} links have {which} geometry; MuJoCo's default reading compiles every "
        "mesh it keeps (volume, inertia) and refuses a thin or open one ('mesh volume is too "
        "small')", link=meshed[0].name, line=meshed[0].line,
        remedy='<compiler inertiafromgeom="false"/>, and no collision meshes with contacts off '
               '(--fix-for mujoco)')]


def mujoco_massless(f: UrdfFacts) -> list[Cause]:
    """A moving body of MuJoCo's (a joint's child and the links welded to it) without mass."""
    welded: dict[str, list[str]] = {}
    for j in f.joints.values():
        if j.kind == "fixed":
            welded.setdefault(j.parent, []).append(j.child)
    movers = [j.child for j in f.joints.values() if j.kind != "fixed"]
    out = []
    for name in ([f.root] if f.floating else []) + movers:
        group, todo = [], [name]
        while todo:
            group.append(todo.pop())
            todo += welded.get(group[-1], [])
        if name not in f.links or sum(f.links[n].mass for n in group if n in f.links) > 0.0:
            continue
        link = f.links[name]
        what = "has no <inertial>" if link.inertial_line is None else "has mass 0"
        out.append(Cause(
            "mujoco-massless-body", "mujoco", BOTH, (REFUSE,),
            f"link {name!r} moves (a joint's child) and {what}, and no link welded to it has "
            "mass: MuJoCo refuses a moving body with mass or inertia below mjMINVAL (URDF and "
            "Pinocchio accept it; as-loaded, inertiafromgeom may give it its geometry's)",
            link=name, line=link.mass_line or link.line,
            remedy="a small mass and inertia in the file (--fix-for mujoco raises them)"))
    return out


def mujoco_passive(f: UrdfFacts) -> list[Cause]:
    """Joint damping and friction MuJoCo applies, and the link pairs it can collide."""
    out = []
    off = {k for k in ("damper", "frictionloss", "constraint")
           if mj_setting(f, f"flag.{k}", "enable") == "disable"}
    for joint in f.joints.values():
        damping = joint.damping if "damper" not in off else 0.0
        friction = joint.friction if not off & {"frictionloss", "constraint"} else 0.0
        if damping or friction:
            out.append(Cause(
                "mujoco-damping-friction", "mujoco", ("as-loaded",), ("tau", "ddq"),
                f"joint {joint.name!r} has <dynamics damping={joint.damping:g} "
                f"friction={joint.friction:g}>; MuJoCo turns them into joint damping and "
                "frictionloss, which enter mj_inverse and mj_forward", joint=joint.name,
                line=joint.dynamics_line or joint.line,
                remedy='<mujoco><option><flag damper="disable" frictionloss="disable"/>'
                       "</option></mujoco>, or zero them (--fix-for mujoco)"))
    pairs = contact_pairs(f)
    if pairs:
        first = f.links[pairs[0][0]]
        shown = "; ".join(f"{a!r}-{b!r} ({why})" for a, b, why in pairs[:4])
        more = f"; and {len(pairs) - 4} more" if len(pairs) > 4 else ""
        links = contact_cover(f, pairs)
        cover = ", ".join(repr(n) for n in links)
        group = f.group()
        remedy = (f"drop the <collision> of {cover}, welded to the world (--fix-for mujoco)"
                  if all(group[n] == WORLD for n in links) else
                  '<mujoco><option><flag contact="disable"/></option></mujoco> (--fix-for '
                  f"mujoco), or drop the <collision> of {cover}")
        out.append(Cause(
            "mujoco-contacts", "mujoco", ("as-loaded",), ("tau", "ddq"),
            f"MuJoCo can collide {len(pairs)} link pairs: {shown}{more}; where their collision "
            "geometry touches, the contact force changes mj_inverse and mj_forward",
            link=first.name, line=first.line,
            remedy=remedy))
    return out


def mujoco_user(f: UrdfFacts) -> list[Cause]:
    """Each setting of the URDF's own ``<mujoco>`` element that changes the dynamics."""
    out = []
    for key, value, line, quantities, what, fixed in user_settings(f):
        tag, attr = key.split(".")
        element = "<option><flag" if tag == "flag" else f"<{tag}"
        todo = f"{attr}={fixed!r}" if fixed is not None else f"remove {attr}"
        out.append(Cause(
            "mujoco-user-setting", "mujoco", ("as-loaded",), quantities,
            f"the URDF's own <mujoco> element sets {element} {attr}={value!r}> (line {line}): "
            f"{what}", line=line, remedy=f"{todo} (--fix-for mujoco merges it)"))
    return out

