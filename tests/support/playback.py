"""Helpers of the playback tests (frames, HTML export, live viewer, browser, play CLI, demo)."""

from __future__ import annotations

import base64
import json
import os
import pathlib
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Traj", "sine", "commands", "packed_commands", "gone", "ERD"]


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


def packed_commands(html: str) -> list:
    """The packed meshcat commands an exported page runs (shared meshes spliced back in), as
    the page's script does before ``handle_command_bytearray``."""
    meshes = json.loads(html.split("var meshes = ", 1)[1].split(";\n", 1)[0])
    listed = json.loads(html.split("var commands = ", 1)[1].split(";\n", 1)[0])
    out = []
    for command in listed:
        pieces = [command] if isinstance(command, str) else command
        out.append(b"".join(base64.b64decode(meshes[p] if i % 2 else p)
                            for i, p in enumerate(pieces)))
    return out


def commands(html: str) -> list:
    """The meshcat commands an exported page runs, decoded."""
    import umsgpack
    return [umsgpack.unpackb(c) for c in packed_commands(html)]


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
