"""MuJoCo behaviours the adapter can explain itself: the compiled model compared with the URDF.

At load (:func:`explain`): links fused by ``fusestatic`` (a mass-0 link's tensor dropped, the
welded root's mass leaving ``body_mass``), inertia from geometry for links without
``<inertial>``, ``<dynamics>`` turned into damping and frictionloss. At a state
(:func:`state_notes`): active contacts (with the bodies in contact), joint-limit and frictionloss
constraints, which change ``mj_inverse`` and ``mj_forward``.
"""

from __future__ import annotations

from typing import Any

from ..peer import PeerExplanation

__all__ = ["explain", "state_notes", "state_explanation"]

_FIX = "urdfdyn audit FILE --fix-for mujoco -o FIXED.urdf"


def _links(root: Any) -> dict[str, dict[str, Any]]:
    """URDF link name -> mass [kg], whether its tensor is non-zero, has inertial/collision, line."""
    out = {}
    for link in root.iterchildren("link"):
        inertial = link.find("inertial")
        mass, tensor = 0.0, False
        if inertial is not None:
            m = inertial.find("mass")
            mass = float(m.get("value", "0") or 0) if m is not None else 0.0
            t = inertial.find("inertia")
            if t is not None:
                tensor = any(float(t.get(k, "0") or 0) != 0.0 for k in
                             ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
        out[link.get("name")] = {"mass": mass, "tensor": tensor, "inertial": inertial is not None,
                                 "collision": link.find("collision") is not None,
                                 "line": (inertial if inertial is not None else link).sourceline}
    return out


def _welded(root: Any) -> set[str]:
    """Links joined to the root link by fixed joints only (MuJoCo fuses them into the world)."""
    children: set[str] = set()
    fixed: dict[str, list[str]] = {}
    for j in root.iterchildren("joint"):
        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None:
            continue
        children.add(child.get("link"))
        if j.get("type") == "fixed":
            fixed.setdefault(parent.get("link"), []).append(child.get("link"))
    todo = [link.get("name") for link in root.iterchildren("link")
            if link.get("name") not in children][:1]
    out: set[str] = set()
    while todo:
        name = todo.pop()
        out.add(name)
        todo += [c for c in fixed.get(name, []) if c not in out]
    return out


def explain(mujoco: Any, model: Any, root: Any, reading: str) -> list[PeerExplanation]:
    """The load-time explanations for ``model`` (compiled from the URDF ``root``)."""
    bodies = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(model.nbody)}
    out: list[PeerExplanation] = []
    world = _welded(root)
    for name, info in _links(root).items():
        line = info["line"]
        if name not in bodies:
            if info["mass"] == 0.0 and info["tensor"]:
                out.append(PeerExplanation(
                    "mujoco-fusestatic-mass0",
                    f"link {name!r} (line {line}) has mass 0 and a non-zero inertia tensor: "
                    "MuJoCo's fusestatic fused it into its parent and dropped the tensor "
                    "(Pinocchio keeps it)", link=name,
                    remedy=f'<mujoco><compiler fusestatic="false"/></mujoco> ({_FIX})',
                    quantities=("M", "Cdq", "tau", "ddq")))
            elif name in world and info["mass"] > 0.0:
                out.append(PeerExplanation(
                    "mujoco-world-fused",
                    f"link {name!r} (line {line}) is welded to the world and fused into "
                    f"it: its {info['mass']:g} kg are not in MuJoCo's body_mass (no effect on a "
                    "fixed base's dynamics)", link=name,
                    remedy='<mujoco><compiler fusestatic="false"/></mujoco>',
                    quantities=("mass",)))
        if reading == "as-loaded" and not info["inertial"] and info["collision"]:
            out.append(PeerExplanation(
                "mujoco-inertiafromgeom",
                f"link {name!r} (line {line}) has no <inertial> (massless in URDF): MuJoCo's "
                "inertiafromgeom=\"auto\" gives it the mass and inertia of its collision geometry "
                "at 1000 kg/m³", link=name,
                remedy=f'<mujoco><compiler inertiafromgeom="false"/></mujoco> ({_FIX})',
                quantities=("M", "g", "Cdq", "tau", "ddq", "mass")))
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        for dof in range(model.jnt_dofadr[j], model.jnt_dofadr[j] + _ndof(mujoco, model, j)):
            if model.dof_damping[dof] > 0:
                out.append(PeerExplanation(
                    "mujoco-damping", f"joint {name!r}: <dynamics damping> became MuJoCo damping "
                    f"{model.dof_damping[dof]:g} N·m·s/rad, a passive force in mj_inverse and "
                    "mj_forward", joint=name,
                    remedy="damping 0 in the URDF or model.dof_damping[:] = 0",
                    quantities=("tau", "ddq")))
            if model.dof_frictionloss[dof] > 0:
                out.append(PeerExplanation(
                    "mujoco-frictionloss", f"joint {name!r}: <dynamics friction> became MuJoCo "
                    f"frictionloss {model.dof_frictionloss[dof]:g} N·m (a constraint force)",
                    joint=name, remedy="friction 0 in the URDF or mjDSBL_FRICTIONLOSS",
                    quantities=("tau", "ddq")))
            break
    out += _equalities(mujoco, model, reading)
    return out


def _equalities(mujoco: Any, model: Any, reading: str) -> list[PeerExplanation]:
    """Joint equality constraints MuJoCo's importer made of ``<mimic>`` elements.

    They act in the as-loaded reading (the as-intended one disables constraints).
    """
    if reading != "as-loaded":
        return []
    out = []
    joint = mujoco.mjtObj.mjOBJ_JOINT
    for e in range(model.neq):
        if int(model.eq_type[e]) != int(mujoco.mjtEq.mjEQ_JOINT):
            continue
        a, b = (mujoco.mj_id2name(model, joint, int(i)) for i in (model.eq_obj1id[e],
                                                                   model.eq_obj2id[e]))
        out.append(PeerExplanation(
            "mujoco-mimic-equality",
            f"MuJoCo turned the <mimic> of joint {a!r} into an equality constraint coupling it to "
            f"{b!r}; compared with independent joints, its force changes mj_inverse and "
            "mj_forward", joint=a,
            remedy="mjDSBL_EQUALITY (the mimic joint then moves freely)",
            quantities=("tau", "ddq")))
    return out


def _ndof(mujoco: Any, model: Any, j: int) -> int:
    kind = model.jnt_type[j]
    return {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}.get(int(kind),
                                                                                         1)


def state_notes(mujoco: Any, model: Any, data: Any) -> set[str]:
    """Constraints active after ``mj_forward``/``mj_inverse`` (contacts, limits, frictionloss)."""
    notes = set()
    body = mujoco.mjtObj.mjOBJ_BODY
    for i in range(data.ncon):
        con = data.contact[i]
        a = mujoco.mj_id2name(model, body, model.geom_bodyid[con.geom[0]])
        b = mujoco.mj_id2name(model, body, model.geom_bodyid[con.geom[1]])
        notes.add(f"contact between {a!r} and {b!r}")
    kinds = {int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT): "joint limit",
             int(mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF): "frictionloss"}
    for i in range(data.nefc):
        kind = kinds.get(int(data.efc_type[i]))
        if kind is not None:
            joint = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(data.efc_id[i])) \
                if kind == "joint limit" else \
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT,
                                  int(model.dof_jntid[int(data.efc_id[i])]))
            notes.add(f"{kind} constraint active at joint {joint!r}")
    return notes


def state_explanation(note: str) -> PeerExplanation:
    """The explanation of a :func:`state_notes` line."""
    if note.startswith("contact"):
        return PeerExplanation(
            "mujoco-contacts", f"MuJoCo {note} (collision geometry of non-adjacent links): the "
            "contact force enters mj_inverse and mj_forward",
            remedy=f"mjDSBL_CONTACT, contype/conaffinity 0, or drop <collision> ({_FIX})",
            quantities=("tau", "ddq"))
    joint = note.rsplit("'", 2)[-2] if note.endswith("'") else None
    if note.startswith("joint limit"):
        return PeerExplanation(
            "mujoco-limit", f"MuJoCo {note}: the state is outside the URDF <limit>, MuJoCo "
            "pushes back", joint=joint, remedy="mjDSBL_LIMIT", quantities=("tau", "ddq"))
    return PeerExplanation("mujoco-frictionloss", f"MuJoCo {note}", joint=joint,
                           remedy="friction 0 in the URDF or mjDSBL_FRICTIONLOSS",
                           quantities=("tau", "ddq"))
