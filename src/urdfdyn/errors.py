"""The urdfdyn exception family.

Every error urdfdyn raises on bad input derives from :class:`UrdfDynError`, so a caller can catch one
type. Messages say what was wrong, where (file, line, link, joint) and, where there is a choice,
the valid choices.
"""

from __future__ import annotations

__all__ = [
    "UrdfDynError",
    "InvalidModel",
    "InvalidUrdf",
    "UnsupportedJoint",
    "InvalidInput",
    "EngineError",
    "InvalidTrajectory",
    "SimulationDiverged",
    "OutputError",
    "ViewerError",
]


class UrdfDynError(Exception):
    """Root of every error urdfdyn raises on purpose."""


class InvalidModel(UrdfDynError, ValueError):
    """A model parameter is out of range (e.g. a link with non-positive mass).

    Attributes:
        link: index (planar arms) or name of the offending link, or ``None``.
        field: name of the offending field, or ``None``.
        joint: name of the offending joint (e.g. one that moves no mass), or ``None``.
    """

    def __init__(self, message: str, *, link: int | str | None = None,
                 field: str | None = None, joint: str | None = None):
        super().__init__(message)
        self.link = link
        self.field = field
        self.joint = joint


class InvalidUrdf(UrdfDynError, ValueError):
    """A URDF file or text cannot be used: unreadable, malformed XML, unsafe, or inconsistent.

    Attributes:
        path: the file, or ``None`` for URDF text.
        line: 1-based line number of the problem, when known.
    """

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None):
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        elif line is not None:
            where = f"line {line}: "
        super().__init__(where + message)
        self.path = path
        self.line = line


class UnsupportedJoint(InvalidUrdf):
    """The URDF is valid but uses a joint this part of urdfdyn cannot handle.

    Attributes:
        joint: name of the offending joint.
    """

    def __init__(self, message: str, *, joint: str | None = None, path: str | None = None):
        super().__init__(message, path=path)
        self.joint = joint


class InvalidInput(UrdfDynError, ValueError):
    """An argument has the wrong shape, type or value (e.g. q of the wrong length)."""


class EngineError(UrdfDynError):
    """A user engine cannot be imported, built or called."""


class InvalidTrajectory(InvalidInput):
    """A trajectory file cannot be loaded: corrupt, truncated, or not a urdfdyn trajectory.

    Attributes:
        path: the file.
    """

    def __init__(self, message: str, *, path: str | None = None):
        super().__init__(f"{path}: {message}" if path is not None else message)
        self.path = path


class SimulationDiverged(UrdfDynError, RuntimeError):
    """A simulation produced a non-finite or exploding state (or an implicit solve failed).

    Attributes:
        step: index of the first bad step (0-based; the state after ``step`` steps).
        time: simulated time of that state [s].
        trajectory: the :class:`~urdfdyn.sim.trajectory.Trajectory` recorded up to the last good
            sample, or ``None``.
    """

    def __init__(self, message: str, *, step: int, time: float, trajectory=None):
        super().__init__(message)
        self.step = step
        self.time = time
        self.trajectory = trajectory


class OutputError(UrdfDynError, OSError):
    """An output file cannot be written (missing folder, no permission, a directory in the way).

    Attributes:
        path: the file that could not be written.
    """

    def __init__(self, path: str, reason: str):
        super().__init__(f"cannot write {path}: {reason}")
        self.path = path


class ViewerError(UrdfDynError, RuntimeError):
    """The meshcat server could not be started or stopped answering (the message includes the
    server's own log)."""
