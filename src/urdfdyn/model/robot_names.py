"""example-robot-data names -> URDF files: :func:`robot_entries`, :func:`robot_entry`.

urdfdyn does not take the Pinocchio model that ``example_robot_data.load(name)`` builds: it only
asks the loader classes (``example_robot_data.robots_loader.ROBOTS``) where the robot's URDF is
and whether it has a floating base (``free_flyer``), then reads the file through urdfdyn's own
screened path like any user URDF. Nothing is cached.
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidUrdf

__all__ = ["RobotEntry", "robot_entries", "robot_entry", "is_robot_name", "did_you_mean"]

_CHANGED_IN_PYTHON = {
    "human": "the loader rescales the model in Python and forces its free-flyer orientation; "
             "urdfdyn loads the stock human.urdf as is",
    "panda_collision": "the loader turns collision cylinders into capsules in Python; urdfdyn "
                       "loads panda_collision.urdf as is",
}
"""Loaders that change the model read from their own URDF in Python (what urdfdyn loads differs;
noted). Any other loader with its own ``__init__`` gets a generic note."""


def _key(name: str) -> str:
    """``"UR3Loader"`` and ``"ur3"`` -> ``"ur3"``: a loader class's name as a robot name."""
    key = name.lower().replace("_", "")
    return key[:-len("loader")] if key.endswith("loader") else key


def _resolve(name: str, cls, robots_loader) -> tuple[object | None, str]:
    """The loader class whose URDF is robot ``name``'s own, and a note (or why there is none).

    example-robot-data's ``ROBOTS`` table may map a name to another robot's class (``ur3`` ->
    ``UR5Loader``, the UR5) or to a class that builds the model in Python from another robot's
    URDF (``talos_legs``: ``TalosLegsLoader`` cuts the legs out of Talos). urdfdyn never loads
    another robot's file under a name: it takes the class named after the robot when there is
    one, else refuses with the reason (``None``).
    """
    sharing = sorted(n for n, c in robots_loader.ROBOTS.items() if c is cls and n != name)
    if sharing and _key(cls.__name__) != _key(name):
        own: Any = next((c for c in vars(robots_loader).values() if isinstance(c, type)
                         and _key(c.__name__) == _key(name)
                         and bool(getattr(c, "urdf_filename", ""))), None)
        upstream = (f"example-robot-data-loaders maps {name!r} to {cls.__name__}, the robot "
                    f"of {', '.join(map(repr, sharing))} ({getattr(cls, 'urdf_filename', '')})")
        if own is None:
            return None, f"{upstream}; urdfdyn does not load another robot's file under a name"
        return own, f"{upstream}; urdfdyn loads {own.__name__}'s {own.urdf_filename}"
    base = getattr(robots_loader, "RobotLoader", object)
    builds = "__init__" in vars(cls) and cls.__init__ is not getattr(base, "__init__", None)
    inherited = "urdf_filename" not in vars(cls) and any(
        c is not cls and getattr(c, "urdf_filename", None) == getattr(cls, "urdf_filename", "")
        for c in robots_loader.ROBOTS.values())
    if builds and inherited:
        owner = next(n for n, c in sorted(robots_loader.ROBOTS.items())
                     if c is not cls and c.urdf_filename == cls.urdf_filename)
        return None, (f"the loader ({cls.__name__}) builds this model in Python from the URDF "
                      f"of {owner!r} ({cls.urdf_filename}); there is no URDF of it (load "
                      f"{owner!r} for the full robot)")
    if builds:
        return cls, _CHANGED_IN_PYTHON.get(name, f"the loader ({cls.__name__}) changes the model "
                                                 f"in Python; urdfdyn loads {cls.urdf_filename} "
                                                 "as is")
    return cls, ""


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
    if getattr(cls, "urdf_filename", ""):
        own, note = _resolve(name, cls, robots_loader)
        if own is None:
            return RobotEntry(name, cls.__name__, None, floating, (), note)
        cls, floating = own, bool(getattr(own, "free_flyer", False))
    else:
        note = ""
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
    return RobotEntry(name, cls.__name__, urdf, floating, dirs, note)


def robot_entries() -> list[RobotEntry]:
    """Every robot example-robot-data knows, sorted by name (no model is built)."""
    robots_loader = _robots()
    return [_entry(n, c, robots_loader) for n, c in sorted(robots_loader.ROBOTS.items())]


def did_you_mean(name: str, names) -> str:
    """The end of an unknown-name message: the close names, or a few examples.

    ``"; did you mean 'panda'? ..."`` for a mistyped robot name (case-insensitive: ``UR5``
    suggests ``ur5``); when none is close, a few example names (``urdfdyn robots`` lists all).
    """
    by_lower = {n.lower(): n for n in names}
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=3, cutoff=0.6)
    if close:
        return ("; did you mean " + " or ".join(repr(by_lower[c]) for c in close)
                + "? (`urdfdyn robots` lists them)")
    examples = [n for n in ("ur5", "panda", "solo12", "talos") if n in names]
    return (f"; no robot has a similar name (e.g. {', '.join(examples)}; `urdfdyn robots` "
            f"lists all {len(by_lower)})")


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
        raise InvalidUrdf(f"{name!r} is neither a URDF file nor an example-robot-data robot"
                          f"{did_you_mean(name, robots_loader.ROBOTS)}")
    entry = _entry(name, cls, robots_loader)
    if entry.urdf is None:
        raise InvalidUrdf(f"example-robot-data robot {name!r} cannot be loaded: {entry.note}")
    return entry
