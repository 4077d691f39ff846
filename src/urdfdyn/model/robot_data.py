"""example-robot-data names -> URDF files, and ``package://`` / relative mesh paths -> files.

urdfdyn does not take the Pinocchio model that ``example_robot_data.load(name)`` builds: it only
asks the loader classes (``example_robot_data.robots_loader.ROBOTS``) where the robot's URDF is
and whether it has a floating base (``free_flyer``), then reads the file through urdfdyn's own
screened path like any user URDF. Nothing is cached.

Mesh resolution: ``package://pkg/rest`` is looked up as ``DIR/pkg/rest`` for every ``DIR`` in the
given package folders and, for a URDF file, every parent folder of the file (a parent *named*
``pkg`` counts too). Other paths are taken relative to the URDF file's folder (``file://`` is
stripped).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from ..errors import InvalidUrdf

__all__ = ["RobotEntry", "robot_entries", "robot_entry", "is_robot_name", "package_dirs_for",
           "resolve_mesh", "mesh_references", "check_meshes"]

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
    """True when ``source`` looks like a robot name (no path separator, no ``.urdf``, no such
    file)."""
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


def package_dirs_for(urdf_path: str | None, package_dirs=()) -> list[str]:
    """The folders searched for ``package://`` packages: ``package_dirs``, then the parents of
    ``urdf_path`` (nearest first)."""
    dirs = [os.path.abspath(os.fspath(d)) for d in (package_dirs or ())]
    if urdf_path is not None:
        folder = os.path.dirname(os.path.abspath(urdf_path))
        while True:
            dirs.append(folder)
            parent = os.path.dirname(folder)
            if parent == folder:
                break
            folder = parent
    seen, out = set(), []
    for d in dirs:
        if d not in seen:
            seen.add(d)
            out.append(d)
    return out


def resolve_mesh(filename: str, urdf_path: str | None, dirs) -> str | None:
    """The file a URDF mesh ``filename`` refers to, or ``None`` when no candidate exists.

    Args:
        filename: the ``<mesh filename="...">`` value.
        urdf_path: the URDF file (relative paths are relative to its folder), or ``None``.
        dirs: package folders, as from :func:`package_dirs_for`.
    """
    if filename.startswith("package://"):
        rest = filename[len("package://"):]
        package, _, inner = rest.partition("/")
        for d in dirs:
            for candidate in (os.path.join(d, package, inner),
                              os.path.join(d, inner) if os.path.basename(d) == package else None):
                if candidate and os.path.isfile(candidate):
                    return os.path.normpath(candidate)
        return None
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if os.path.isabs(filename):
        return filename if os.path.isfile(filename) else None
    base = os.path.dirname(os.path.abspath(urdf_path)) if urdf_path else os.getcwd()
    candidate = os.path.normpath(os.path.join(base, filename))
    return candidate if os.path.isfile(candidate) else None


def mesh_references(urdf):
    """Every ``<mesh>`` of a :class:`~urdfdyn.model.urdf_text.UrdfText`: (link, kind, filename, line)."""
    out = []
    for link in urdf.root.iterchildren("link"):
        for kind in ("visual", "collision"):
            for element in link.iter(kind):
                for mesh in element.iter("mesh"):
                    out.append((link.get("name"), kind, mesh.get("filename") or "",
                                mesh.sourceline))
    return out


def check_meshes(urdf, package_dirs=(), *, kinds=("visual", "collision")) -> dict[str, str]:
    """Resolve every mesh of ``urdf``; raise naming the first one that does not exist.

    Args:
        urdf: a :class:`~urdfdyn.model.urdf_text.UrdfText`, or a :class:`~urdfdyn.model.robot.Robot` (its
            URDF and the package folders it was loaded with).
        package_dirs: extra folders containing ``package://`` packages.
        kinds: which geometry to check.

    Returns:
        ``{filename as written: absolute file}``.

    Raises:
        InvalidUrdf: a mesh file is missing (its name, link, line and the folders searched).
    """
    if hasattr(urdf, "urdf") and hasattr(urdf, "model"):  # a Robot
        package_dirs = list(package_dirs or ()) + list(getattr(urdf, "package_dirs", ()))
        urdf = urdf.urdf
    dirs = package_dirs_for(urdf.path, package_dirs)
    found = {}
    for link, kind, filename, line in mesh_references(urdf):
        if kind not in kinds or filename in found:
            continue
        path = resolve_mesh(filename, urdf.path, dirs) if filename else None
        if path is None:
            hint = ("; give the folder containing that package with --package-dir / "
                    "package_dirs=" if filename.startswith("package://") else "")
            raise InvalidUrdf(f"{kind} mesh {filename!r} of link {link!r} not found{hint} "
                              f"(searched {len(dirs)} folders from {dirs[0] if dirs else '-'})",
                              path=urdf.path, line=line)
        found[filename] = path
    return found
