"""Jupyter display of a robot and its runs: :func:`show`, and a trajectory's ``_repr_html_``.

A :class:`~urdfdyn.Trajectory` shown on its own finds its robot from its metadata (the URDF it
was simulated with, its base and mimic setting) and checks the URDF's SHA-256; when the file is
not found from here or changed, the summary is shown with a note saying to call
``ud.show(robot, traj)``.
"""

from __future__ import annotations

import os
from typing import Any

from .notebook import (
    MAX_NOTEBOOK_BYTES,
    Shown,
    _note,
    playback_iframe,
    robot_summary_html,
    trajectory_summary_html,
)

__all__ = ["show", "trajectory_html", "recorded_robot"]


def show(robot: Any, traj: Any = None, *, fps: float = 30.0,
         max_bytes: int = MAX_NOTEBOOK_BYTES, title: str | None = None) -> Shown:
    """An object that displays ``robot`` and its runs in Jupyter.

    Args:
        robot: a :class:`urdfdyn.Robot`, or what :func:`urdfdyn.load` takes (a path, a name).
        traj: ``None`` (the robot at q = 0), a trajectory (``.t`` (T,) [s], ``.q`` (T, nv)), a
            ``(t, q)`` tuple, or a ``{name: trajectory}`` dict of runs to overlay.
        fps: playback frame rate [1/s] (lowered when the page would exceed ``max_bytes``).
        max_bytes: largest embedded page [bytes] (default :data:`MAX_NOTEBOOK_BYTES`).
        title: legend heading.

    Returns:
        A :class:`~urdfdyn.viz.notebook.Shown`: the last value of a cell displays it; its
        ``html`` is the fragment and ``notes`` what was downsampled or left out.

    Raises:
        InvalidInput: trajectories that do not fit the robot (as :func:`urdfdyn.export_html`).
        InvalidUrdf: ``robot`` cannot be loaded.
    """
    from ..model.robot import load

    robot = load(robot)
    if traj is None:
        runs: Any = {"q = 0": _rest(robot)}
        parts, play = [robot_summary_html(robot)], False
    else:
        runs = traj
        one = traj if hasattr(traj, "torque_audit") else None
        parts = [trajectory_summary_html(one) if one is not None else robot_summary_html(robot)]
        play = True
    if robot.visual_model is None:
        notes = ["the robot was loaded with geometry=False: nothing to draw"]
        return Shown("".join(parts + [_note(n) for n in notes]), tuple(notes))
    frame, notes = playback_iframe(robot, runs, fps=fps, max_bytes=max_bytes, title=title,
                                   play=play)
    return Shown("".join(parts + [frame] + [_note(n) for n in notes]), tuple(notes))


def _rest(robot: Any) -> tuple:
    import numpy as np
    return np.zeros(1), np.zeros((1, robot.nv))


def recorded_robot(traj: Any) -> tuple[Any, str | None]:
    """The robot a trajectory was simulated with, from its metadata, or ``(None, why not)``."""
    from ..errors import UrdfDynError
    from ..model.robot import load
    from ..model.robot_names import is_robot_name

    meta = traj.metadata or {}
    urdf, source = meta.get("urdf"), meta.get("source")
    if not urdf and not (isinstance(source, str) and is_robot_name(source)):
        return None, "the run does not record its URDF; show it with ud.show(robot, traj)"
    if not (urdf and os.path.isfile(urdf)):
        if not (isinstance(source, str) and is_robot_name(source)):
            return None, (f"the run's URDF {urdf} is not found from here; show it with "
                          "ud.show(robot, traj)")
        urdf = source
    options: dict[str, Any] = {}
    if isinstance(meta.get("floating_base"), bool):
        options["floating_base"] = meta["floating_base"]
    if isinstance(meta.get("mimic"), str):
        options["mimic"] = meta["mimic"]
    if meta.get("xacro") is True:
        options["xacro"] = True
    dirs = [d for d in meta.get("package_dirs") or [] if isinstance(d, str) and os.path.isdir(d)]
    if dirs:
        options["package_dirs"] = dirs
    try:
        robot = load(urdf, **options)
    except UrdfDynError as exc:
        return None, f"the run's robot cannot be loaded ({exc}); show it with ud.show(robot, traj)"
    sha = meta.get("urdf_sha256")
    if sha and sha != robot.sha256:
        return None, (f"{urdf} changed since the run was simulated (sha256 differs); show it "
                      "with ud.show(robot, traj)")
    if robot.nv != traj.n_dof:
        return None, (f"{urdf} has {robot.nv} velocities, the run {traj.n_dof}; show it with "
                      "ud.show(robot, traj)")
    return robot, None


def trajectory_html(traj: Any, *, max_bytes: int = MAX_NOTEBOOK_BYTES) -> str:
    """A trajectory's summary and its playback (when :func:`recorded_robot` finds its robot)."""
    robot, why = recorded_robot(traj)
    if robot is None:
        return trajectory_summary_html(traj) + _note(why or "")
    return show(robot, traj, max_bytes=max_bytes).html
