"""example-robot-data names -> URDF files: :func:`robot_entries`, :func:`robot_entry`.

urdfdyn does not take the Pinocchio model that ``example_robot_data.load(name)`` builds: it only
asks the loader classes (``example_robot_data.robots_loader.ROBOTS``) where the robot's URDF is
and whether it has a floating base (``free_flyer``), then reads the file through urdfdyn's own
screened path like any user URDF. Nothing is cached. Names are case-insensitive (``UR5`` is
``ur5``); a typo gets a did-you-mean. A variant the loader cuts out of another robot's model
(``talos_legs``) is that robot's URDF without the dropped subtrees, under the variant's name
(:func:`read_entry_urdf`).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from typing import Any

from ..errors import InvalidUrdf

__all__ = ["RobotEntry", "robot_entries", "robot_entry", "read_entry_urdf", "is_robot_name",
           "did_you_mean"]

_CHANGED_IN_PYTHON = {
    "human": "the loader rescales the model in Python and forces its free-flyer orientation; "
             "urdfdyn loads the stock human.urdf as is",
    "panda_collision": "the loader turns collision cylinders into capsules in Python; urdfdyn "
                       "loads panda_collision.urdf as is",
}
"""Loaders that change the model read from their own URDF in Python (what urdfdyn loads differs;
noted). Any other loader with its own ``__init__`` gets a generic note."""

_CUTS = {
    "talos_legs": (("torso_1_joint",),
                   "the loader keeps talos' base and legs (its first 12 joints) and drops the "
                   "torso, arms and head with their masses; urdfdyn loads talos_reduced.urdf "
                   "without the subtree of torso_1_joint: the same model, except that the "
                   "loader's counts the two sole links' 0.01 kg twice; load 'talos' for the "
                   "whole robot"),
}
"""Variants the loader cuts out of another robot's model in Python, as the joints whose subtrees
it drops: urdfdyn reads that robot's URDF without them (:func:`read_entry_urdf`), which gives the
loader's model (``tests/test_robot_names.py`` compares them)."""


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
    if name in _CUTS:
        return cls, _CUTS[name][1]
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
        cut: joints whose subtrees are left out of ``urdf`` (a variant the loader cuts out of
            another robot's model, e.g. ``talos_legs``), or ``()``.
    """

    name: str
    loader: str
    urdf: str | None
    floating: bool
    package_dirs: tuple[str, ...]
    note: str = ""
    cut: tuple[str, ...] = ()


def _robots():
    try:
        from example_robot_data import robots_loader
    except Exception as exc:  # not installed, or its import fails (it imports pinocchio)
        raise InvalidUrdf(f"example-robot-data-loaders is not importable ({type(exc).__name__}: "
                          f"{exc}); robot names need it (a dependency of urdfdyn: pip install "
                          "example-robot-data-loaders), or give a URDF path") from None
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
    return RobotEntry(name, cls.__name__, urdf, floating, dirs, note,
                      _CUTS[name][0] if name in _CUTS else ())


def robot_entries() -> list[RobotEntry]:
    """Every robot example-robot-data knows, sorted by name (no model is built)."""
    robots_loader = _robots()
    return [_entry(n, c, robots_loader) for n, c in sorted(robots_loader.ROBOTS.items())]


def did_you_mean(name: str, names) -> str:
    """The end of an unknown-name message: the close names, or a few examples.

    ``"; did you mean 'panda'? ..."`` for a mistyped robot name (case, ``-`` for ``_`` and
    spaces do not count: ``Talos-Leg`` suggests ``talos_legs``); when none is close, a few
    example names (``urdfdyn robots`` lists all).
    """
    import difflib  # imported here: only a mistyped name needs it

    by_lower = {n.lower(): n for n in names}
    typed = "_".join(name.lower().replace("-", "_").split())
    close = difflib.get_close_matches(typed, list(by_lower), n=3, cutoff=0.6)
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
    """The :class:`RobotEntry` of example-robot-data robot ``name`` (case-insensitive).

    Raises:
        InvalidUrdf: unknown name (close names are suggested), or a robot without a URDF.
    """
    robots_loader = _robots()
    by_lower = {n.lower(): n for n in robots_loader.ROBOTS}
    name = by_lower.get(name.lower(), name)
    cls = robots_loader.ROBOTS.get(name)
    if cls is None:
        raise InvalidUrdf(f"{name!r} is neither a URDF file nor an example-robot-data robot"
                          f"{did_you_mean(name, robots_loader.ROBOTS)}")
    entry = _entry(name, cls, robots_loader)
    if entry.urdf is None:
        raise InvalidUrdf(f"example-robot-data robot {name!r} cannot be loaded: {entry.note}")
    return entry


def read_entry_urdf(entry: RobotEntry) -> Any:
    """The screened URDF of ``entry``, without the subtrees of ``entry.cut``.

    A cut blanks the lines of the dropped ``<link>`` and ``<joint>`` elements, so every line
    number still refers to the file, and names the robot after the variant (``<robot
    name="talos_legs">``, so the model, ``Robot.name`` and the ``inspect`` header say which robot
    it is; ``inspect``'s header also says what was cut). Returns a
    :class:`~urdfdyn.model.urdf_text.UrdfText`.

    Raises:
        InvalidUrdf: the robot has no URDF, its file fails the screen, or the cut cannot be made
            line by line (then the reason names the robot to load instead).
    """
    from .urdf_text import parse_urdf_text, read_urdf

    if entry.urdf is None:
        raise InvalidUrdf(f"example-robot-data robot {entry.name!r} cannot be loaded: {entry.note}")
    urdf = read_urdf(entry.urdf)
    if not entry.cut:
        return urdf
    drop = _subtrees(urdf.root, entry.cut)
    elements = [el for el in urdf.root if isinstance(el.tag, str)]
    lines = urdf.text.split("\n")
    end_of_robot = urdf.text.count("\n", 0, urdf.text.rindex("</robot")) + 1
    for i, el in enumerate(elements):
        if (el.tag, el.get("name")) in drop:
            stop = elements[i + 1].sourceline if i + 1 < len(elements) else end_of_robot
            lines[el.sourceline - 1:stop - 1] = [""] * (stop - el.sourceline)
    text = _renamed("\n".join(lines), entry.name)
    cut = parse_urdf_text(text, path=urdf.path)
    kept = {(el.tag, el.get("name"), el.sourceline) for el in elements
            if (el.tag, el.get("name")) not in drop}
    if {(el.tag, el.get("name"), el.sourceline) for el in cut.root
            if isinstance(el.tag, str)} != kept:
        raise InvalidUrdf(f"example-robot-data robot {entry.name!r} cannot be loaded: its URDF "
                          "cannot be cut line by line (an element shares a line with a dropped "
                          f"one); {entry.note}", path=urdf.path)
    if cut.root.get("name") != entry.name:
        raise InvalidUrdf(f"example-robot-data robot {entry.name!r} cannot be loaded: the "
                          f"<robot> element of its URDF has no name to replace; {entry.note}",
                          path=urdf.path, line=urdf.root.sourceline)
    return cut


def _renamed(text: str, name: str) -> str:
    """``text`` with its ``<robot name="...">`` set to ``name`` (no line added or removed)."""
    tag = re.search(r"<robot\b[^>]*>", text)
    if tag is None:
        return text
    head = re.sub(r"""(\sname\s*=\s*)(["'])[^"']*\2""", lambda m: f"{m[1]}{m[2]}{name}{m[2]}",
                  tag[0], count=1)
    return text[:tag.start()] + head + text[tag.end():]


def _subtrees(root, joints: tuple[str, ...]) -> set[tuple[str, str | None]]:
    """``("joint", name)`` and ``("link", name)`` of the given joints and everything below them."""
    children: dict[str | None, list[tuple[str | None, str | None]]] = {}
    child_of = {}
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if joint.getparent() is not root or parent is None or child is None:
            continue
        children.setdefault(parent.get("link"), []).append((joint.get("name"), child.get("link")))
        child_of[joint.get("name")] = child.get("link")
    drop: set[tuple[str, str | None]] = set()
    todo: list[tuple[str | None, str | None]] = [(j, child_of.get(j)) for j in joints]
    while todo:
        joint, link = todo.pop()
        drop |= {("joint", joint), ("link", link)}
        todo += children.get(link, [])
    return drop
