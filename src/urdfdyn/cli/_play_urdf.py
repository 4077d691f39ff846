"""``urdfdyn play``: a trajectory recorded with another version of its URDF (sha256 differs).

Without ``--urdf`` the run is refused, naming the option; with ``--urdf PATH`` it is played with
that file and a warning says what changed: the joint count, the joint names, or whether the
dynamics differ: from urdfdyn's diff machinery (:func:`urdfdyn.diff.diff_urdfs`, structure only:
links and joints matched by name, within its tolerances) when the URDF the run was simulated with
is still at hand, unchanged; else from the dynamics hash the run recorded
(:func:`urdfdyn.diff.fingerprint.dynamics_sha256`: comments and formatting do not change it).
"""

from __future__ import annotations

import os

__all__ = ["refusal", "what_changed", "warning", "SHOWN"]

SHOWN = 4
"""Most joint names or changes listed in one warning."""


def refusal(path: str, urdf: str, count: int) -> str:
    """The error for a run whose recorded URDF hash is not ``urdf``'s (no ``--urdf`` given).

    Args:
        path: the trajectory file.
        urdf: the URDF loaded (the recorded one, or the first run's).
        count: how many trajectory files were given (1: "trajectory", more: "overlay").
    """
    hint = (f"to play the trajectory with {urdf} anyway, pass --urdf {urdf}" if count == 1 else
            f"an overlay shows one robot; to overlay it with {urdf} anyway, pass --urdf {urdf}")
    return (f"{path} was simulated with a different URDF than {urdf} (sha256 differs: the file "
            f"changed since the run, or it is another robot); {hint}")


def _listed(names) -> str:
    names = list(names)
    more = f" and {len(names) - SHOWN} more" if len(names) > SHOWN else ""
    return ", ".join(names[:SHOWN]) + more


def _recorded_urdf(meta: dict, trajectory_path: str) -> str | None:
    """The recorded URDF file, where it is found from here (as ``play`` looks for it)."""
    recorded = meta.get("urdf")
    if not isinstance(recorded, str) or not recorded:
        return None
    for candidate in (recorded, os.path.join(os.path.dirname(os.path.abspath(trajectory_path)),
                                             recorded)):
        if os.path.isfile(candidate):
            return candidate
    return None


SAME = "only the bytes differ (comments/whitespace/formatting), the dynamics are the same"


def _dynamics(meta: dict, trajectory_path: str, robot, urdf: str) -> str:
    """Same joints: do the dynamics differ?

    The recorded URDF, if it is still that file, is diffed link by link; else the run's
    recorded dynamics hash (``urdf_dynamics_sha256``, see :mod:`urdfdyn.diff.fingerprint`) is
    compared with ``robot``'s; a run without that hash cannot tell.
    """
    detailed, why = _diffed(meta, trajectory_path, robot, urdf)
    if detailed is not None:
        return detailed
    recorded_hash = meta.get("urdf_dynamics_sha256")
    if isinstance(recorded_hash, str):
        from ..diff.fingerprint import dynamics_sha256
        if dynamics_sha256(robot.urdf) == recorded_hash:
            return (f"{SAME} (links and joints as urdfdyn diff compares them, by the run's "
                    "recorded dynamics hash)")
        return ("the dynamics differ (by the run's recorded dynamics hash: a mass, inertia, "
                "centre of mass, joint origin, axis, limit, damping or friction changed; the old "
                "text is gone, so urdfdyn diff cannot say which)")
    return ("the joints are the same (count and names); whether the dynamics changed cannot be "
            f"told here: the URDF it was simulated with ({meta.get('urdf') or 'not recorded'}) "
            f"{why} and the run records no dynamics hash")


def _diffed(meta: dict, trajectory_path: str, robot, urdf: str) -> tuple[str | None, str]:
    """What urdfdyn diff says from the recorded URDF to ``robot``'s.

    Returns:
        ``(clause, "")`` when the recorded file is found unchanged (its sha256 is the run's),
        else ``(None, why not)``.
    """
    from ..errors import UrdfDynError
    from ..model.robot import load

    recorded = _recorded_urdf(meta, trajectory_path)
    if recorded is None:
        return None, "is not found here"
    try:
        old = load(recorded, geometry=False, floating_base=robot.floating_base,
                   mimic=robot.mimic, package_dirs=list(robot.package_dirs) or None)
    except UrdfDynError:
        return None, "no longer loads"
    if old.sha256 != meta.get("urdf_sha256"):
        return None, "has changed since the run"
    from ..diff import diff_urdfs
    report = diff_urdfs(old, robot, samples=0)
    if not report.changes:
        return f"{SAME} (urdfdyn diff {recorded} {urdf}: no link or joint change)", ""
    shown = "; ".join(c.describe("recorded", "here") for c in report.changes[:SHOWN])
    more = f"; and {len(report.changes) - SHOWN} more" if len(report.changes) > SHOWN else ""
    return (f"the dynamics differ ({len(report.changes)} change(s), urdfdyn diff {recorded} "
            f"{urdf} for all): {shown}{more}"), ""


def what_changed(trajectory, trajectory_path: str, robot, urdf: str) -> str:
    """What differs between the robot a run was recorded with and ``robot`` (loaded from ``urdf``).

    Compares the run's joint names (one per velocity) with ``robot.dof_names``: the count, then
    the names in order; with the same joints, the dynamics when the recorded URDF is at hand.

    Returns:
        One clause for the warning, e.g. ``the joint names differ: ...``.
    """
    meta = getattr(trajectory, "metadata", None) or {}
    recorded = list(getattr(trajectory, "joint_names", ()) or ())
    here = list(robot.dof_names)
    if len(recorded) != len(here):
        return (f"the joint count differs: {len(recorded)} recorded ({_listed(recorded)}), "
                f"{len(here)} in {urdf} ({_listed(here)})")
    pairs = [(a, b) for a, b in zip(recorded, here, strict=True) if a != b]
    if pairs:
        return (f"the joint names differ: {len(pairs)} of {len(here)}, "
                + _listed(f"{a!r} recorded is {b!r} here" for a, b in pairs))
    return _dynamics(meta, trajectory_path, robot, urdf)


def warning(trajectory, trajectory_path: str, robot, urdf: str) -> str:
    """The warning ``play --urdf`` prints for a run recorded with another URDF."""
    return (f"urdfdyn play: warning: {trajectory_path} was simulated with a different URDF "
            f"(sha256 differs); playing it with {urdf} as asked (--urdf): "
            f"{what_changed(trajectory, trajectory_path, robot, urdf)}")
