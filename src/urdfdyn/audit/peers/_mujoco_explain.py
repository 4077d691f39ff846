"""MuJoCo behaviours the adapter can explain itself: the compiled model compared with the URDF.

At load (:func:`explain`): links fused by ``fusestatic`` (a mass-0 link's tensor dropped, the
welded root's mass leaving ``body_mass``), inertia from geometry for links without
``<inertial>``, ``<dynamics>`` turned into damping and frictionloss. At a state
(:func:`state_notes`): active contacts, joint-limit and frictionloss constraints, which change
``mj_inverse`` and ``mj_forward``. A contact is named by the URDF links of its two geoms
(:func:`name_geoms` names each geom after its link before ``fusestatic`` moves it into the parent
body) and by why MuJoCo's filters let the pair through
(:func:`~urdfdyn.audit.peers._mujoco_rules.contact_pairs`).
"""

from __future__ import annotations

from typing import Any

from ..facts import read_facts, read_mujoco
from ..peer import PeerExplanation
from ._mujoco_rules import contact_pairs

__all__ = ["explain", "state_notes", "state_explanations", "states_text", "name_geoms",
           "contact_reasons"]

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


def name_geoms(spec: Any) -> dict[str, str]:
    """Name every unnamed geom of ``spec`` (before compiling) after its URDF link.

    Returns:
        geom name -> URDF link (the body holding it before ``fusestatic`` moves it).
    """
    out: dict[str, str] = {}
    taken = {g.name for b in spec.bodies for g in b.geoms if g.name}
    for body in spec.bodies:
        for k, geom in enumerate(body.geoms):
            if not geom.name:
                name, n = f"{body.name}/geom{k}", 0
                while name in taken:
                    name, n = f"{body.name}/geom{k}.{n}", n + 1
                geom.name = name
                taken.add(name)
            out[geom.name] = body.name
    return out


def contact_reasons(root: Any, floating: bool) -> dict[frozenset[str], str]:
    """{link a, link b} -> why MuJoCo's filters let the pair collide (the URDF ``root``)."""
    return {frozenset((a, b)): why for a, b, why in contact_pairs(read_facts(root, floating))}


def explain(mujoco: Any, model: Any, root: Any, reading: str) -> list[PeerExplanation]:
    """The load-time explanations for ``model`` (compiled from the URDF ``root``)."""
    user = read_mujoco(root).get("compiler.inertiafromgeom", ("auto", 0))[0].strip().lower()
    geometry = user if reading == "as-loaded" else "false"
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
        if info["collision"] and (geometry == "true" or (geometry == "auto"
                                                         and not info["inertial"])):
            what = "has no <inertial> (massless in URDF)" if not info["inertial"] else \
                "has an <inertial> that the user's inertiafromgeom=\"true\" ignores"
            out.append(PeerExplanation(
                "mujoco-inertiafromgeom",
                f"link {name!r} (line {line}) {what}: MuJoCo's inertiafromgeom="
                f"\"{geometry}\" gives it the mass and inertia of its collision geometry at "
                "1000 kg/m³", link=name,
                remedy=f'<mujoco><compiler inertiafromgeom="false"/></mujoco> ({_FIX})',
                quantities=("M", "g", "Cdq", "tau", "ddq", "mass")))
    bit, flags = mujoco.mjtDisableBit, int(model.opt.disableflags)
    damper = not flags & int(bit.mjDSBL_DAMPER)   # the user's flags
    friction = not flags & int(bit.mjDSBL_FRICTIONLOSS | bit.mjDSBL_CONSTRAINT)
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        for dof in range(model.jnt_dofadr[j], model.jnt_dofadr[j] + _ndof(mujoco, model, j)):
            if damper and model.dof_damping[dof] > 0:
                out.append(PeerExplanation(
                    "mujoco-damping", f"joint {name!r}: <dynamics damping> became MuJoCo damping "
                    f"{model.dof_damping[dof]:g} N·m·s/rad, a passive force in mj_inverse and "
                    "mj_forward", joint=name,
                    remedy="damping 0 in the URDF or model.dof_damping[:] = 0",
                    quantities=("tau", "ddq")))
            if friction and model.dof_frictionloss[dof] > 0:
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


def state_notes(mujoco: Any, model: Any, data: Any, geom_links: dict[int, str] | None = None,
                reasons: dict[frozenset[str], str] | None = None) -> set[str]:
    """Constraints active after ``mj_forward``/``mj_inverse`` (contacts, limits, frictionloss).

    Args:
        mujoco: the ``mujoco`` module.
        model: the ``MjModel``.
        data: its ``MjData`` after ``mj_forward`` or ``mj_inverse``.
        geom_links: geom id -> URDF link (:func:`name_geoms`); without it, MuJoCo's bodies.
        reasons: {link a, link b} -> why the pair collides (:func:`contact_reasons`).
    """
    notes = set()
    body = mujoco.mjtObj.mjOBJ_BODY
    links, reasons = geom_links or {}, reasons or {}
    for i in range(data.ncon):
        con = data.contact[i]
        names = []
        for g in con.geom[:2]:
            mj_body = mujoco.mj_id2name(model, body, model.geom_bodyid[g])
            link = links.get(int(g), mj_body)
            names.append(f"{link!r}" + (f" (in MuJoCo's body {mj_body!r})" if link != mj_body
                                        else ""))
        pair = frozenset(links.get(int(g), "") for g in con.geom[:2])
        why = reasons.get(pair, "a pair MuJoCo's filters let through")
        notes.add(f"contact between links {names[0]} and {names[1]}: {why}")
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


def states_text(states: list[int]) -> str:
    """E.g. ``"0, 3, 7"`` (the first six, then ``"and N more"``)."""
    shown = ", ".join(str(i) for i in states[:6])
    return shown + (f" and {len(states) - 6} more" if len(states) > 6 else "")


def state_explanations(seen: dict[str, list[int]],
                       lines: dict[str, int] | None = None) -> tuple[PeerExplanation, ...]:
    """The explanations of the :func:`state_notes` seen at the sampled states.

    Args:
        seen: note -> the sampled states (0-based, in the order asked) it was seen at.
        lines: link -> its collision's line (unused: a contact finding names its pairs).

    Returns:
        One ``mujoco-contacts`` explanation for all the pairs seen (naming no element: the
        pairs are in its message), and one per joint limit or frictionloss seen.
    """
    out = []
    contacts = {n: s for n, s in sorted(seen.items()) if n.startswith("contact")}
    if contacts:
        pairs = "; ".join(f"{n.removeprefix('contact between links ')} (state(s) "
                          f"{states_text(s)})" for n, s in contacts.items())
        out.append(PeerExplanation(
            "mujoco-contacts", f"MuJoCo saw contact at the sampled states between "
            f"{len(contacts)} link pair(s): {pairs}; the contact force enters mj_inverse and "
            "mj_forward",
            remedy=f'<mujoco><option><flag contact="disable"/></option></mujoco>, or drop the '
                   f"<collision> of one link of each pair ({_FIX})",
            quantities=("tau", "ddq")))
    for note, states in sorted(seen.items()):
        if note.startswith("contact"):
            continue
        joint = note.rsplit("'", 2)[-2] if note.endswith("'") else None
        at = f"at sampled state(s) {states_text(states)}"
        if note.startswith("joint limit"):
            out.append(PeerExplanation(
                "mujoco-limit", f"MuJoCo {note} {at}: the state is at or past the URDF <limit> "
                "(within MuJoCo's margin), MuJoCo pushes back", joint=joint,
                remedy="mjDSBL_LIMIT", quantities=("tau", "ddq")))
        else:
            out.append(PeerExplanation("mujoco-frictionloss", f"MuJoCo {note} {at}", joint=joint,
                                       remedy="friction 0 in the URDF or mjDSBL_FRICTIONLOSS",
                                       quantities=("tau", "ddq")))
    return tuple(out)
