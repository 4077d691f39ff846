"""example-robot-data names -> URDF files: :func:`robot_entries`, :func:`robot_entry`.

urdfdyn does not take the Pinocchio model that ``example_robot_data.load(name)`` builds: it only
asks the loader classes (``example_robot_data.robots_loader.ROBOTS``) where the robot's URDF is
and whether it has a floating base (``free_flyer``), then reads the file through urdfdyn's own
screened path like any user URDF. Nothing is cached.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from ..errors import InvalidUrdf

__all__ = ["RobotEntry", "robot_entries", "robot_entry", "is_robot_name"]

_LOADER_BUILT = {
    "talos_legs": "the loader cuts the legs out of talos's Pinocchio model in Python; there is "
                  "no URDF of that model (load 'talos' for the full robot)",
    "human": "the loader rescales the model in Python and forces its free-flyer orientation; "
             "urdfdyn loads the stock human.urdf as is",
    "panda_collision": "the loader turns collision cylinders into capsules in Python; urdfdyn "
                       "loads panda_collision.urdf as is",
}


def _upstream_note(name: str, cls) -> str:
    """Mappings in example-robot-data-loaders that look wrong (reported, not changed)."""
    if name == "ur3" and getattr(cls, "urdf_filename", "") == "ur5_robot.urdf":
        return ("example-robot-data-loaders maps 'ur3' to UR5Loader: this is the UR5 "
                "(ur5_robot.urdf); ur3_limited and ur3_gripper are UR3s")
    return ""
"""Loaders that change the model after reading the URDF: what urdfdyn loads differs (noted)."""


@dataclass(frozen=True)
class RobotEntry:
    """One example-robot-data robot, as urdfdyn sees it.

    Attributes:
        name: the example-robot-data name (``ROBOTS`` key).
        loader: the loader class name.
        urdf: absolute path of its URDF, or ``None`` (an SDF-only robot such as cassie).
        floating: whether the loader gives it a free-flyer root joint.
        package_dirs: folders containing the ``package://`` packages of its meshes.
        note: why urdfdyn's model differs from the loader's or cannot be built, or ``""``.
    """

    name: str
    loader: str
    urdf: str | None
    floating: bool
    package_dirs: tuple[str, ...]
    note: str = ""


def _robots():
    try:
        from example_robot_data import robots_loader
    except Exception as exc:  # not installed, or its import fails (it imports pinocchio)
        raise InvalidUrdf(f"example-robot-data-loaders is not importable ({type(exc).__name__}: "
                          f"{exc}); install it or give a URDF path") from None
    return robots_loader


def _entry(name: str, cls, robots_loader) -> RobotEntry:
    floating = bool(getattr(cls, "free_flyer", False))
    if not getattr(cls, "urdf_filename", ""):
        sdf = getattr(cls, "sdf_filename", "") or "no URDF"
        return RobotEntry(name, cls.__name__, None, floating, (),
                          f"described by an SDF file ({sdf}), not a URDF; urdfdyn reads URDF only")
    sub = os.path.join(cls.path, cls.urdf_subpath, cls.urdf_filename)
    try:
        model_path = robots_loader.getModelPath(sub)
    except OSError:
        return RobotEntry(name, cls.__name__, None, floating, (),
                          f"its URDF {sub} is not installed")
    urdf = os.path.normpath(os.path.join(model_path, sub))
    dirs = (os.path.normpath(os.path.join(model_path, "..", "..")),)
    note = _LOADER_BUILT.get(name, "") or _upstream_note(name, cls)
    return RobotEntry(name, cls.__name__, urdf, floating, dirs, note)


def robot_entries() -> list[RobotEntry]:
    """Every robot example-robot-data knows, sorted by name (no model is built)."""
    robots_loader = _robots()
    return [_entry(n, c, robots_loader) for n, c in sorted(robots_loader.ROBOTS.items())]


def is_robot_name(source) -> bool:
    """True when ``source`` looks like a robot name.

    That is: no path separator, no ``.urdf``, and no such file.
    """
    if not isinstance(source, str) or not source or os.path.exists(source):
        return False
    return os.sep not in source and "/" not in source and not source.lower().endswith(
        (".urdf", ".xml", ".xacro"))


def robot_entry(name: str) -> RobotEntry:
    """The :class:`RobotEntry` of example-robot-data robot ``name``.

    Raises:
        InvalidUrdf: unknown name (the valid names are listed), or a robot without a URDF.
    """
    robots_loader = _robots()
    cls = robots_loader.ROBOTS.get(name)
    if cls is None:
        raise InvalidUrdf(f"{name!r} is neither a URDF file nor an example-robot-data robot; "
                          f"robots: {', '.join(sorted(robots_loader.ROBOTS))}")
    entry = _entry(name, cls, robots_loader)
    if entry.urdf is None:
        raise InvalidUrdf(f"example-robot-data robot {name!r} cannot be loaded: {entry.note}")
    return entry
