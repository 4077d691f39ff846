"""The urdfdyn exception family: every exception urdfdyn raises on purpose lives here.

Every error derives from :class:`UrdfDynError`, so a caller can catch one type. Messages say what
was wrong, where (file, line, link, joint) and, where there is a choice, the valid choices. The
"where" is also kept as structured attributes, ``None`` when unknown, on every error:

* ``path``: the file (URDF, trajectory, output);
* ``line``: 1-based line in that file;
* ``link``: the link's name (or, for a :class:`~urdfdyn.model.arm.PlanarArm`, its index);
* ``joint``: the joint's name.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "UrdfDynError",
    "InvalidModel",
    "InvalidUrdf",
    "UnsupportedJoint",
    "InvalidInput",
    "InvalidFormula",
    "EngineError",
    "InvalidTrajectory",
    "SimulationDiverged",
    "OutputError",
    "ViewerError",
    "MissingDependency",
]


class UrdfDynError(Exception):
    """Root of every error urdfdyn raises on purpose.

    Args:
        message: what was wrong, where, and the valid choices.
        path, line, link, joint: where it was (see the module docstring).

    Attributes:
        path, line, link, joint: as given (``None`` when unknown).
    """

    def __init__(self, message: str = "", *, path: str | None = None, line: int | None = None,
                 link: int | str | None = None, joint: str | None = None):
        super().__init__(message)
        self.path = None if path is None else str(path)
        self.line = line
        self.link = link
        self.joint = joint


class InvalidModel(UrdfDynError, ValueError):
    """A model parameter is out of range, or the model is physically unusable.

    E.g. a link with non-positive mass, or a joint that moves no mass (M(q) is then singular).

    Attributes:
        field: name of the offending field, or ``None``.
    """

    def __init__(self, message: str, *, link: int | str | None = None,
                 field: str | None = None, joint: str | None = None, path: str | None = None):
        super().__init__(message, link=link, joint=joint, path=path)
        self.field = field


class InvalidUrdf(UrdfDynError, ValueError):
    """A URDF file or text cannot be used: unreadable, malformed XML, unsafe, or inconsistent.

    The message starts with ``path:line:`` when they are known.
    """

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None,
                 link: str | None = None, joint: str | None = None):
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        elif line is not None:
            where = f"line {line}: "
        super().__init__(where + message, path=path, line=line, link=link, joint=joint)


class UnsupportedJoint(InvalidUrdf):
    """The URDF is valid but uses a joint this part of urdfdyn cannot handle.

    ``joint`` names it.
    """


class InvalidInput(UrdfDynError, ValueError):
    """An argument has the wrong shape, type or value (e.g. q of the wrong length)."""


class InvalidFormula(InvalidInput):
    """A user's formulas (a ``.py`` or ``.tex`` file, or sympy objects) cannot be used.

    The message starts with ``path:line:`` when they are known and names the entry
    (``M_{12} (M[0,1])``), the unknown symbols and the accepted names.

    Attributes:
        entry: the entry's name, or ``None``.
    """

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None,
                 entry: str | None = None):
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(where + message, path=path, line=line)
        self.entry = entry


class EngineError(UrdfDynError):
    """A user engine cannot be imported, built or called."""


class InvalidTrajectory(InvalidInput):
    """A trajectory file cannot be loaded: corrupt, truncated, or not a urdfdyn trajectory."""

    def __init__(self, message: str, *, path: str | None = None):
        super().__init__(f"{path}: {message}" if path is not None else message, path=path)


class SimulationDiverged(UrdfDynError, RuntimeError):
    """A simulation produced a non-finite or exploding state (or an implicit solve failed).

    Attributes:
        step: index of the first bad step (0-based; the state after ``step`` steps).
        time: simulated time of that state [s].
        trajectory: the :class:`~urdfdyn.sim.trajectory.Trajectory` recorded up to the last good
            sample, or ``None``.
    """

    def __init__(self, message: str, *, step: int, time: float, trajectory: Any = None):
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
        super().__init__(f"cannot write {path}: {reason}", path=path)


class ViewerError(UrdfDynError, RuntimeError):
    """The meshcat server could not be started or stopped answering.

    The message includes the server's own log.
    """


class MissingDependency(UrdfDynError, ImportError):
    """An optional part a feature needs is not installed (the message says what to install).

    A package of an extra (``symbolic``, ``video``...: ``pip install "urdfdyn[video]"``) or a
    Chromium executable (``apt-get install chromium``).

    Attributes:
        module: the missing package (``"sympy"``); ``extra``: urdfdyn's extra that installs it.
    """

    def __init__(self, message: str, *, module: str = "", extra: str = ""):
        super().__init__(message)
        self.module, self.extra = module, extra
