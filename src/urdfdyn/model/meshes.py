"""``package://`` and relative mesh paths -> files: :func:`check_meshes` and its parts.

Mesh resolution: ``package://pkg/rest`` is looked up as ``DIR/pkg/rest`` for every ``DIR`` in the
given package folders and, for a URDF file, every parent folder of the file (a parent *named*
``pkg`` counts too). Other paths are taken relative to the URDF file's folder (``file://`` is
stripped).

Meshes stay inside their package: after ``realpath`` (so symlinks count), a mesh file must lie
inside the URDF's folder, one of the package folders given, or the ROS package the URDF belongs to
(the nearest folder above it holding a ``package.xml``). ``package://pkg/../../../secret.obj``, an
absolute path or a ``file://`` URI elsewhere is refused, naming the mesh, its link and line,
unless the caller opts in (``allow_outside=True``; ``load(..., allow_outside_meshes=True)``,
``--allow-outside-meshes``). Otherwise a URDF from anywhere could inline any readable file of the
machine into an exported HTML page.
"""

from __future__ import annotations

import copy
import os
import stat
from dataclasses import dataclass

from lxml import etree

from .._util.inputs import file_kind
from ..errors import InvalidUrdf
from .urdf_text import UrdfText

__all__ = ["package_dirs_for", "mesh_roots", "MeshLocation", "locate_mesh", "resolve_mesh",
           "mesh_references", "check_meshes", "pinned_mesh_text"]


def package_dirs_for(urdf_path: str | None, package_dirs=()) -> list[str]:
    """The folders searched for ``package://`` packages.

    ``package_dirs``, then the parents of ``urdf_path`` (nearest first).
    """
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


def mesh_roots(urdf_path: str | None, package_dirs=()) -> list[str]:
    """The folders (real paths) mesh files must lie in.

    The package folders given, the URDF's folder (the current folder for URDF text) and the ROS
    package holding the URDF (the nearest folder above it with a ``package.xml``), if any.
    """
    roots = [os.path.realpath(os.fspath(d)) for d in (package_dirs or ())]
    base = os.path.dirname(os.path.abspath(urdf_path)) if urdf_path else os.getcwd()
    roots.append(os.path.realpath(base))
    if urdf_path is not None:
        folder = os.path.realpath(base)
        while True:
            if os.path.isfile(os.path.join(folder, "package.xml")):
                roots.append(folder)
                break
            parent = os.path.dirname(folder)
            if parent == folder:
                break
            folder = parent
    return list(dict.fromkeys(roots))


def _inside(real: str, roots) -> bool:
    return any(os.path.commonpath([real, root]) == root for root in roots)


@dataclass(frozen=True)
class MeshLocation:
    """Where a ``<mesh filename>`` points.

    Attributes:
        path: the file (normalised, symlinks kept), or ``None`` when nothing exists there.
        real: its real path (symlinks resolved), or ``None``.
        outside: the real path is outside every allowed root (:func:`mesh_roots`).
        kind: ``None`` for a regular file, else what it is ("a FIFO (named pipe)", ...).
    """

    path: str | None
    real: str | None = None
    outside: bool = False
    kind: str | None = None


def _candidates(filename: str, urdf_path: str | None, dirs) -> list[str]:
    if filename.startswith("package://"):
        package, _, inner = filename[len("package://"):].partition("/")
        out = []
        for d in dirs:
            out.append(os.path.join(d, package, inner))
            if os.path.basename(d) == package:
                out.append(os.path.join(d, inner))
        return [os.path.normpath(c) for c in out]
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if os.path.isabs(filename):
        return [os.path.normpath(filename)]
    base = os.path.dirname(os.path.abspath(urdf_path)) if urdf_path else os.getcwd()
    return [os.path.normpath(os.path.join(base, filename))]


def locate_mesh(filename: str, urdf_path: str | None, dirs, roots=None) -> MeshLocation:
    """Find the file a URDF mesh ``filename`` refers to, and whether it may be read.

    The first existing candidate inside ``roots`` wins; failing that, the first existing one
    (reported as ``outside``).

    Args:
        filename: the ``<mesh filename="...">`` value.
        urdf_path: the URDF file (relative paths are relative to its folder), or ``None``.
        dirs: package folders, as from :func:`package_dirs_for`.
        roots: allowed folders (real paths), default :func:`mesh_roots` of ``urdf_path`` and the
            given folders.
    """
    roots = mesh_roots(urdf_path) if roots is None else roots
    found = []
    for candidate in _candidates(filename, urdf_path, dirs):
        try:
            mode = os.stat(candidate).st_mode
        except OSError:
            continue
        real = os.path.realpath(candidate)
        kind = None if stat.S_ISREG(mode) else file_kind(mode)
        if kind == "a directory":
            continue
        location = MeshLocation(candidate, real, not _inside(real, roots), kind)
        if not location.outside:
            return location
        found.append(location)
    return found[0] if found else MeshLocation(None)


def resolve_mesh(filename: str, urdf_path: str | None, dirs) -> str | None:
    """The file a URDF mesh ``filename`` refers to, or ``None`` when no candidate exists.

    No containment check (see :func:`locate_mesh` and :func:`check_meshes` for that).
    """
    return locate_mesh(filename, urdf_path, dirs, roots=["/"]).path


def mesh_references(urdf: UrdfText) -> list[tuple[str | None, str, str, int | None]]:
    """Every ``<mesh>`` of a screened URDF: ``(link, "visual" or "collision", filename, line)``."""
    out = []
    for link in urdf.root.iterchildren("link"):
        for kind in ("visual", "collision"):
            for element in link.iter(kind):
                for mesh in element.iter("mesh"):
                    out.append((link.get("name"), kind, mesh.get("filename") or "",
                                mesh.sourceline))
    return out


def check_meshes(urdf, package_dirs=(), *, kinds=("visual", "collision"),
                 allow_outside: bool = False) -> dict[str, str]:
    """Resolve every mesh of ``urdf``; raise naming the first one that may not be read.

    Args:
        urdf: a :class:`~urdfdyn.model.urdf_text.UrdfText`, or a
            :class:`~urdfdyn.model.robot.Robot` (its URDF and the package folders it was loaded
            with).
        package_dirs: extra folders containing ``package://`` packages.
        kinds: which geometry to check.
        allow_outside: accept mesh files outside the URDF's folder and the package folders.

    Returns:
        ``{filename as written: absolute file}``.

    Raises:
        InvalidUrdf: a mesh file is missing, not a regular file, or (without ``allow_outside``)
            outside the allowed folders: its name, link, line and the folders searched.
    """
    if hasattr(urdf, "urdf") and hasattr(urdf, "model"):  # a Robot
        package_dirs = list(package_dirs or ()) + list(getattr(urdf, "package_dirs", ()))
        urdf = urdf.urdf
    dirs = package_dirs_for(urdf.path, package_dirs)
    roots = mesh_roots(urdf.path, package_dirs)
    found: dict[str, str] = {}
    for link, kind, filename, line in mesh_references(urdf):
        if kind not in kinds or filename in found:
            continue
        spot = locate_mesh(filename, urdf.path, dirs, roots) if filename else MeshLocation(None)
        if spot.path is None:
            hint = ("; give the folder containing that package with --package-dir / "
                    "package_dirs=" if filename.startswith("package://") else "")
            raise InvalidUrdf(f"{kind} mesh {filename!r} of link {link!r} not found{hint} "
                              f"(searched {len(dirs)} folders from {dirs[0] if dirs else '-'})",
                              path=urdf.path, line=line, link=link)
        if spot.kind is not None:
            raise InvalidUrdf(f"{kind} mesh {filename!r} of link {link!r} is {spot.kind} "
                              f"({spot.path}), not a regular file",
                              path=urdf.path, line=line, link=link)
        if spot.outside and not allow_outside:
            raise InvalidUrdf(
                f"{kind} mesh {filename!r} of link {link!r} resolves to {spot.real}, outside "
                f"the URDF's folder and the package folders given ({', '.join(roots)}); give "
                "the folder that holds it with --package-dir / package_dirs=, or, if you mean "
                "it, --allow-outside-meshes / allow_outside_meshes=True",
                path=urdf.path, line=line, link=link)
        found[filename] = spot.path
    return found


def pinned_mesh_text(urdf: UrdfText, found: dict[str, str]) -> str:
    """The URDF text with every ``<mesh filename>`` in ``found`` replaced by its resolved file.

    Handing this text to Pinocchio's geometry builder makes it read exactly the files
    :func:`check_meshes` checked, not whatever its own search (``ROS_PACKAGE_PATH``, package
    folders) finds.
    """
    if not found:
        return urdf.text
    root = copy.deepcopy(urdf.root)
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename")
        if filename in found:
            mesh.set("filename", found[filename])
    return etree.tostring(root, encoding="unicode")
