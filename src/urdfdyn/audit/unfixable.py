"""Which importer behaviours no change of the URDF file can remove: :func:`why_unfixable`.

``urdfdyn audit --fix-for PEER`` rewrites the file so that the peer reads it as urdfdyn does. A
finding left on the audit of that copy is either a behaviour that lives in the peer's loading
options or solver (no file change reaches it, or only one that changes the robot), named here
with the reason, or a behaviour the copy should have removed: then ``--fix-for`` failed, and the
result says so loudly (exit 1).
"""

from __future__ import annotations

from urdfdyn.audit.explain import Finding

__all__ = ["why_unfixable", "UNFIXABLE"]

_TRIANGLE = ("the file's inertia is not physical (principal moments violating A + B >= C, or a "
             "negative one): no body has it, so every tensor the peer accepts is a different "
             "robot (correct the inertia; --fix-for drake lowers a violating largest moment to "
             "the sum of the other two)")
_COUPLING = ("keeping the <mimic> keeps the coupling the file states; removing it would make "
             "the joint free in the file too")

UNFIXABLE: dict[str, str] = {
    "pybullet-inertia-from-collision": (
        "PyBullet's default loadURDF computes every inertia from the collision shapes, whatever "
        "the <inertia> says; only the loading flag URDF_USE_INERTIA_FROM_FILE reads the file's "
        "tensors (collision boxes sized to the tensors would change the contacts)"),
    "pybullet-floating-gravity": (
        "PyBullet's floating-base inverse dynamics ignores the base orientation for gravity: a "
        "simulation setting (setGravity per state), not something the file says"),
    "pybullet-triangle-zero": _TRIANGLE,
    "mujoco-triangle-refuses": _TRIANGLE,
    "drake-triangle-sphere": _TRIANGLE,
    "mujoco-mimic-equality": (
        "MuJoCo couples a <mimic> joint by an equality constraint, which the audit's "
        "independent joints do not have; " + _COUPLING),
    "drake-mimic-continuous": (
        "Drake turns a <mimic> into a coupler constraint, which a continuous MultibodyPlant "
        "refuses in forward dynamics; " + _COUPLING),
    "mujoco-limit": (
        "MuJoCo's joint-limit constraint acts at a sampled state on the limit: a solver option "
        "(mjDSBL_LIMIT); removing the <limit> would change the file's joint range"),
}
"""Finding code -> why no file change removes it (whatever link it names)."""


def why_unfixable(finding: Finding, *, floating: bool, root: str | None) -> str | None:
    """Why ``finding`` (left on the audit of a ``--fix-for`` copy) cannot be fixed in the file.

    Args:
        finding: a finding of the copy's audit.
        floating: whether the robot has a floating base.
        root: the copy's root link.

    Returns:
        The reason, or ``None`` when a file change removes it (the copy should have: a failure
        of ``--fix-for``) or nothing explains it (an UNEXPLAINED finding).
    """
    if not finding.explained:
        return None
    if finding.code == "pybullet-default-inertial" and floating and finding.link == root:
        return ("a floating root without <inertial> gets 1 kg in PyBullet, and a massless root "
                "would be static: give the root its mass")
    return UNFIXABLE.get(finding.code)
