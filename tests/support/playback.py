"""Helpers of the playback tests (frames, HTML export, live viewer, browser, play CLI, demo)."""

from __future__ import annotations

import base64
import os
import pathlib
import re
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Traj", "sine", "commands", "gone", "ERD"]


@dataclass
class Traj:
    """The duck-typed trajectory the viewer accepts (what urdfdyn.Trajectory provides)."""
    t: np.ndarray
    q: np.ndarray
    metadata: dict = field(default_factory=dict)


def sine(nv, duration=2.0, rate=100.0, amplitude=0.8, t0=0.0):
    """A sine trajectory of ``nv`` joints sampled at ``rate`` [1/s] from ``t0`` [s]."""
    t = t0 + np.arange(int(round(duration * rate)) + 1) / rate
    return Traj(t, np.sin(t - t0)[:, None] * amplitude * np.linspace(1.0, 0.4, nv),
                {"controller": "sine", "integrator": "analytic"})


def commands(html: str) -> list:
    """The meshcat commands an exported page runs, decoded."""
    import umsgpack
    block = html.split("var commands = [", 1)[1].split("];", 1)[0]
    return [umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'"([A-Za-z0-9+/=]+)"',
                                                                       block)]


def gone(pid: int) -> bool:
    """True when no process ``pid`` exists any more."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def _ur5_urdf() -> pathlib.Path | None:
    try:
        import example_robot_data
        rel = "ur_description/urdf/ur5_robot.urdf"
        return pathlib.Path(example_robot_data.getModelPath(rel)) / rel
    except Exception:  # example-robot-data not installed: the UR5 tests skip
        return None


ERD = _ur5_urdf()
"""The UR5 URDF of example-robot-data (DAE meshes), or None when it is not installed."""
