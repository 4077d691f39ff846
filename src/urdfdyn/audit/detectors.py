"""Static checks of a URDF's text: the known importer behaviours of MuJoCo, PyBullet and Drake.

Each detector reads the URDF (lxml, with line numbers) and returns :class:`Cause` objects: a
behaviour of one peer in some readings, the quantities it changes, the link or joint and line at
fault, and the option or file change that removes it. :mod:`urdfdyn.audit.explain` ties them to
the disagreements the comparison measured; a detector never runs a peer.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from urdfdyn.audit.cause import (
    ALL,
    BOTH,
    INERTIAL,
    JOINTS,
    REFUSE,
    Cause,
)
from urdfdyn.audit.cause import principal as _principal
from urdfdyn.audit.cause import where as _where
from urdfdyn.audit.detectors_mujoco import mujoco_massless as _mujoco_massless
from urdfdyn.audit.detectors_mujoco import mujoco_meshes as _mujoco_meshes
from urdfdyn.audit.detectors_mujoco import mujoco_passive as _mujoco_passive
from urdfdyn.audit.detectors_mujoco import mujoco_user as _mujoco_user
from urdfdyn.audit.facts import UrdfFacts, read_facts
from urdfdyn.audit.peers._mujoco_rules import mj_setting

__all__ = ["Cause", "UrdfFacts", "read_facts", "detect", "DETECTORS", "ALL", "INERTIAL", "BOTH",
           "REFUSE", "JOINTS"]

def _zero_mass_tensor(f: UrdfFacts) -> list[Cause]:
    out = []
    fused = {j.child for j in f.joints.values() if j.kind == "fixed"}
    for link in f.links.values():
        if link.inertial_line is None or link.mass != 0.0 or link.inertia is None \
                or not np.any(link.inertia):
            continue
        out.append(Cause(
            "drake-zero-mass-sphere", "drake", BOTH, ALL,
            f"link {link.name!r} has mass 0 and a non-zero inertia tensor; Drake replaces it "
            "with a 1 kg sphere of water density (with a warning)", link=link.name,
            line=_where(link), remedy="zero the tensor where the mass is 0 (--fix-for drake)"))
        if link.name in fused and mj_setting(f, "compiler.fusestatic", "true") != "false":
            out.append(Cause(
                "mujoco-fusestatic-drops-tensor", "mujoco", ("as-loaded",), INERTIAL,
                f"link {link.name!r} (mass 0, non-zero tensor) hangs on a fixed joint; MuJoCo's "
                "default fusestatic merges it into its parent and drops the tensor",
                link=link.name, line=_where(link),
                remedy='<compiler fusestatic="false"/> or zero the tensor (--fix-for mujoco)'))
    return out


def _triangle(f: UrdfFacts) -> list[Cause]:
    out = []
    for link in f.links.values():
        if link.inertia is None or not np.any(link.inertia):
            continue
        a, b, c = _principal(link)
        tol = 1e-12 * max(abs(c), 1e-300)
        if a >= -tol and a + b >= c - tol:
            continue
        where = dict(link=link.name, line=_where(link))
        what = f"the inertia of link {link.name!r} violates the triangle inequality " \
               f"(principal moments {a:.6g}, {b:.6g}, {c:.6g})"
        fix = "a physical tensor (principal moments with I1 + I2 >= I3) in the file"
        if link.mass != 0.0:   # mass 0: drake-zero-mass-sphere (1 kg) takes precedence
            out.append(Cause("drake-triangle-sphere", "drake", BOTH, INERTIAL,
                             f"{what}; Drake replaces it with a solid sphere of the same mass",
                             remedy=fix, **where))  # type: ignore[arg-type]
        out += [Cause("pybullet-triangle-zero", "pybullet", BOTH, INERTIAL,
                      f"{what}; PyBullet sets the tensor to zero", remedy=fix,
                      **where),  # type: ignore[arg-type]
                Cause("mujoco-triangle-refuses", "mujoco", BOTH, (REFUSE,),
                      f"{what}; MuJoCo refuses to compile the model", remedy=fix,
                      **where)]  # type: ignore[arg-type]
    return out


def _missing_inertial(f: UrdfFacts) -> list[Cause]:
    out = []
    for link in f.links.values():
        if link.inertial_line is not None:
            continue
        if f.floating or link.name != f.root:
            out.append(Cause(
                "pybullet-default-inertial", "pybullet", BOTH, ALL,
                f"link {link.name!r} has no <inertial> (the URDF spec: massless); PyBullet gives "
                "it 1 kg and a unit inertia", link=link.name, line=link.line,
                remedy="an explicit zero <inertial> (--fix-for pybullet)"))
        if link.collisions and mj_setting(f, "compiler.inertiafromgeom", "auto") == "auto":
            out.append(Cause(
                "mujoco-inertiafromgeom", "mujoco", ("as-loaded",), ALL,
                f"link {link.name!r} has no <inertial> but has collision geometry; MuJoCo's "
                "default inertiafromgeom=\"auto\" computes its mass and inertia from it",
                link=link.name, line=link.line,
                remedy='<compiler inertiafromgeom="false"/>'))
    return out


def _products(f: UrdfFacts) -> list[Cause]:
    out = []
    for link in f.links.values():
        if link.inertia is None or link.mass == 0.0:
            continue
        off = link.inertia[np.triu_indices(3, 1)]
        if not np.any(off):
            continue
        out.append(Cause(
            "pybullet-jacobi-diagonalisation", "pybullet", BOTH, INERTIAL,
            f"the inertia of link {link.name!r} has products of inertia; PyBullet diagonalises "
            "it by Jacobi sweeps that stop at off-diagonal <= 1e-6 x trace (up to 1e-6 relative "
            "error)",
            link=link.name, line=_where(link),
            remedy="pre-diagonalised tensors (principal axes in the inertial rpy): "
                   "--fix-for pybullet"))
    return out


def _pybullet_collision_inertia(f: UrdfFacts) -> list[Cause]:
    links = [link for link in f.links.values() if link.inertia is not None and link.mass > 0.0]
    if not links:
        return []
    first = links[0]
    names = ", ".join(repr(link.name) for link in links[:4]) + (", ..." if len(links) > 4 else "")
    return [Cause(
        "pybullet-inertia-from-collision", "pybullet", ("as-loaded",), INERTIAL,
        f"PyBullet's default loadURDF ignores the <inertia> tensors ({len(links)} links: "
        f"{names}) and computes each from the link's collision shape (its bounding box; a "
        "default for a link without one); the masses and COMs are kept", link=first.name,
        line=_where(first),
        remedy="loadURDF(..., flags=p.URDF_USE_INERTIA_FROM_FILE)")]


def _pybullet_fixed_base_mass(f: UrdfFacts) -> list[Cause]:
    root = f.links.get(f.root)
    if f.floating or root is None or root.mass <= 0.0:
        return []
    return [Cause(
        "pybullet-fixed-base-mass", "pybullet", BOTH, ("mass",),
        f"PyBullet's useFixedBase gives the base mass 0: the {root.mass:g} kg of the root "
        f"link {root.name!r} are missing from its masses (no effect on a fixed base's dynamics)",
        link=root.name, line=root.mass_line or root.line,
        remedy="none needed (only the total mass reads differently)")]


def _pybullet_floating_gravity(f: UrdfFacts) -> list[Cause]:
    if not f.floating:
        return []
    root = f.links.get(f.root)
    return [Cause(
        "pybullet-floating-gravity", "pybullet", ("as-loaded",), ("g", "tau", "ddq"),
        "PyBullet's floating-base calculateInverseDynamics does not turn gravity with the base "
        "orientation it is given: with the world's setGravity, the gravity torques are those of "
        "an upright base, not Pinocchio's", link=f.root, line=None if root is None else root.line,
        remedy="pass the identity orientation and setGravity(R^T g) per state (the as-intended "
               "reading)")]


def _root_rotation(f: UrdfFacts) -> list[Cause]:
    root = f.links.get(f.root)
    if f.floating or root is None or root.inertial_line is None or not any(root.rpy):
        return []
    return [Cause(
        "pybullet-root-inertial-rotation", "pybullet", BOTH, ("g", "tau", "ddq"),
        f"the fixed root link {root.name!r} has an inertial rotation rpy={list(root.rpy)}; "
        "PyBullet takes it as the base orientation, so the whole robot tilts",
        link=root.name, line=root.origin_line or root.inertial_line,
        remedy="a massless root link above it (--fix-for pybullet)")]


def _refusals(f: UrdfFacts) -> list[Cause]:
    out = []
    for link in f.links.values():
        if link.inertia is None or link.mass <= 0.0:
            continue
        if sum(1 for v in link.xyz if v != 0.0) >= 2:
            out.append(Cause(
                "pybullet-asymmetric-inertia", "pybullet", BOTH, (REFUSE,) + INERTIAL,
                f"link {link.name!r} has an off-axis COM {list(link.xyz)}; the parallel-axis "
                "shift can leave a 1e-15 asymmetry that makes PyBullet refuse inverse dynamics",
                link=link.name, line=link.origin_line or _where(link),
                remedy="pre-diagonalised tensors (--fix-for pybullet)"))
        a, b, c = _principal(link)
        tol = 1e-12 * max(c, 1e-300)
        # singular but physical (a rod, a point mass); a negative moment is not physical at all:
        # that is the triangle detector's finding, which no file change of the peer's fixes
        if -tol <= a <= tol:
            out.append(Cause(
                "mujoco-singular-inertia", "mujoco", BOTH, (REFUSE,) + INERTIAL,
                f"link {link.name!r} has a singular inertia (principal moments {a:.3g}, {b:.3g}, "
                f"{c:.3g}: a rod or point mass); MuJoCo refuses it or inflates it (mjMINVAL)",
                link=link.name, line=_where(link),
                remedy="a small positive principal moment in the file (--fix-for mujoco)"))
    return out


def _mimic(f: UrdfFacts) -> list[Cause]:
    out = []
    for joint in f.joints.values():
        if joint.mimic is None:
            continue
        if joint.mimic not in f.joints:
            out.append(Cause(
                "drake-unknown-mimic-refuses", "drake", ("as-loaded",), (REFUSE,),
                f"joint {joint.name!r} mimics {joint.mimic!r}, which is not a joint of the file; "
                "Drake refuses the file (urdfdyn reads the joints as independent)",
                joint=joint.name, line=joint.line,
                remedy="name an existing joint in <mimic joint=...> or remove the element"))
            continue
        if joint.kind == "fixed":
            out.append(Cause(
                "drake-fixed-mimic-refuses", "drake", BOTH, (REFUSE,),
                f"fixed joint {joint.name!r} has a <mimic> of {joint.mimic!r}; Drake refuses a "
                "mimic on a joint without degrees of freedom (urdfdyn and the others ignore it)",
                joint=joint.name, line=joint.line, remedy="remove that <mimic> element"))
            continue
        if not f.coupled:   # compared as independent joints: as the peers read them
            continue
        for peer, how in (("mujoco", "ignores <mimic>: the joint moves freely"),
                          ("pybullet", "ignores <mimic>: the joint moves freely")):
            out.append(Cause(
                f"{peer}-mimic-independent", peer, BOTH, ALL + (JOINTS, REFUSE),
                f"joint {joint.name!r} mimics {joint.mimic!r}; urdfdyn couples it (one degree "
                f"of freedom fewer) while {peer} {how}", joint=joint.name, line=joint.line,
                remedy="compare the joints as free: --mimic independent"))
    return out


def _drake_free_root(f: UrdfFacts) -> list[Cause]:
    if f.floating or f.root == "world":
        return []
    root = f.links.get(f.root)
    return [Cause(
        # the joint-space M, g and τ are the fixed base's; the free root shows in ddq (it falls)
        "drake-free-root", "drake", ("as-loaded",), ("tau", "ddq", JOINTS),
        f"the root link {f.root!r} is not welded; Drake leaves it free (a 6-DOF floating "
        "base), while urdfdyn reads this file with a fixed base",
        link=f.root, line=None if root is None else root.line,
        remedy="weld the root (plant.WeldFrames) or add a 'world' link with a fixed joint")]


def _drake_rotor_inertia(f: UrdfFacts) -> list[Cause]:
    return [Cause(
        "drake-rotor-inertia", "drake", BOTH, INERTIAL,
        f"transmission {r.transmission!r} (line {r.transmission_line}) gives joint "
        f"{r.joint!r} <drake:rotor_inertia value={r.inertia:g}> and gear ratio "
        f"{r.gear_ratio:g}; Drake adds the reflected rotor inertia "
        f"{r.inertia:g}·{r.gear_ratio:g}² = {r.reflected:g} kg·m² to that joint's diagonal "
        "of M (urdfdyn ignores transmissions)", joint=r.joint, line=r.line,
        remedy="remove the <drake:rotor_inertia> (--fix-for drake), or model the motors as "
               "armature in urdfdyn") for r in f.rotors if r.joint in f.joints]


DETECTORS: tuple[Callable[[UrdfFacts], list[Cause]], ...] = (
    _zero_mass_tensor, _triangle, _missing_inertial, _products, _pybullet_collision_inertia,
    _pybullet_fixed_base_mass, _pybullet_floating_gravity, _root_rotation, _refusals,
    _mujoco_meshes, _mujoco_massless, _mujoco_passive, _mujoco_user, _mimic, _drake_free_root,
    _drake_rotor_inertia)
"""Every detector, in report order."""


def detect(facts: UrdfFacts) -> list[Cause]:
    """Every known behaviour every detector finds in ``facts``."""
    out: list[Cause] = []
    for detector in DETECTORS:
        out += detector(facts)
    return out
