"""``package://`` and relative mesh paths -> files: :func:`check_meshes` and its parts.

Mesh resolution: ``package://pkg/rest`` is looked up as ``DIR/pkg/rest`` for every ``DIR`` in the
given package folders and, for a URDF file, every parent folder of the file (a parent *named*
``pkg`` counts too). Other paths are taken relative to the URDF file's folder (``file://`` is
stripped).
"""

from __future__ import annotations

import os

from ..errors import InvalidUrdf
from .urdf_text import UrdfText

__all__ = ["package_dirs_for", "resolve_mesh", "mesh_references", "check_meshes"]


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


def check_meshes(urdf, package_dirs=(), *, kinds=("visual", "collision")) -> dict[str, str]:
    """Resolve every mesh of ``urdf``; raise naming the first one that does not exist.

    Args:
        urdf: a :class:`~urdfdyn.model.urdf_text.UrdfText`, or a
            :class:`~urdfdyn.model.robot.Robot` (its URDF and the package folders it was loaded
            with).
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
                              path=urdf.path, line=line, link=link)
        found[filename] = path
    return found
