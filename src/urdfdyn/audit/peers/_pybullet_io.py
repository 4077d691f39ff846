"""PyBullet's imports and loads with its C output captured; its singular M and missing meshes.

PyBullet prints from C (``pybullet build time: ...``, ``b3Warning[...]: Bad inertia tensor
properties ...``) straight to the process's stdout and stderr, below Python's ``sys.stdout``.
:func:`quiet` points both descriptors at a temporary file for a ``with`` block (``os.dup2``,
restored in ``finally``) and hands the lines back, so the adapter reports them as the peer's
warnings instead of printing. Every import of ``pybullet`` happens inside a function.
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from ..peer import PeerExplanation

__all__ = ["quiet", "import_pybullet", "INSTALL_HINT", "messages", "meshes_pinned",
           "singular_explanation", "missing_mesh"]

INSTALL_HINT = "pybullet not installed: pip install urdfdyn[peers]"
_LOCK = threading.RLock()
_LIMIT = 64 * 1024  # bytes of captured text kept [bytes]
_NOISE = ("pybullet build time", "argv[0]=")
_HEADER = re.compile(r"b3(?:Warning|Error|Printf)\[[^]]*\]:")


def messages(text: str) -> tuple[str, ...]:
    """PyBullet's printed text as messages, one per ``b3Warning[file,line]:`` chunk.

    PyBullet prints a header line then the message without a newline, and names a link in a
    chunk of its own (``No inertial data for link, ...`` then ``base_link``): a chunk without
    spaces is joined to the message before it (``...: base_link``). The build-time banner and
    blank lines are left out.
    """
    out: list[str] = []
    for chunk in _HEADER.split(text):
        for raw in chunk.splitlines():
            line = " ".join(raw.split())
            if not line or line.startswith(_NOISE):
                continue
            if out and " " not in line and not out[-1].endswith(")"):
                out[-1] = f"{out[-1]} (link {line})"
            else:
                out.append(line)
    return tuple(out)


def _flush_c_stdio() -> None:
    """Flush every C stdio stream (``fflush(NULL)``).

    C's stdout is block-buffered on a pipe: without this, PyBullet's lines would reach the
    real descriptor after it is restored (at exit).
    """
    import ctypes

    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask (not Linux/macOS)
        pass


@contextmanager
def quiet() -> Iterator[list[str]]:
    """Capture file descriptors 1 and 2; the yielded list receives the messages on exit."""
    found: list[str] = []
    with _LOCK:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = (os.dup(1), os.dup(2))
        with tempfile.TemporaryFile() as sink:
            try:
                os.dup2(sink.fileno(), 1)
                os.dup2(sink.fileno(), 2)
                yield found
            finally:
                try:
                    sys.stdout.flush()
                    sys.stderr.flush()
                    _flush_c_stdio()
                finally:
                    for fd, old in zip((1, 2), saved, strict=True):
                        os.dup2(old, fd)
                        os.close(old)
                sink.seek(0)
                found.extend(messages(sink.read(_LIMIT).decode("utf-8", "replace")))


def import_pybullet() -> tuple[Any, Any]:
    """``(pybullet, BulletClient)``, imported quietly.

    Raises:
        ImportError: pybullet is not installed.
    """
    with quiet():
        import pybullet
        from pybullet_utils.bullet_client import BulletClient
    return pybullet, BulletClient


@contextmanager
def meshes_pinned(robot: Any) -> Iterator[str]:
    """The path PyBullet should read for ``robot`` (a :class:`~urdfdyn.model.robot.Robot`).

    PyBullet resolves ``package://`` by searching the folders above the URDF: a copy elsewhere
    (the audit's temporary files) or a package found through ``package_dirs`` makes
    ``loadURDF`` fail ("Cannot load URDF file"). When urdfdyn resolves the meshes, PyBullet
    reads a temporary copy whose ``<mesh filename>`` are those files (removed on exit);
    otherwise the file itself.
    """
    from ...errors import InvalidUrdf
    from ...model.meshes import check_meshes, pinned_mesh_text

    try:
        found = check_meshes(robot, allow_outside=True)
    except InvalidUrdf:
        found = {}
    found = {name: path for name, path in found.items() if name != path}
    if not found:
        yield robot.urdf.path
        return
    fd, tmp = tempfile.mkstemp(suffix=".urdf", prefix="urdfdyn-pybullet-")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(pinned_mesh_text(robot.urdf, found))
        yield tmp
    finally:
        os.unlink(tmp)


def singular_explanation(M: np.ndarray, nb: int, joint_names: tuple[str, ...],
                         root: Any) -> PeerExplanation:
    """Why ``ddq`` cannot be solved from PyBullet's singular joint-space inertia ``M``.

    Args:
        M: PyBullet's M in urdfdyn's order, shape (nv, nv) [kg·m²].
        nb: the base's velocities first (6 floating, else 0).
        joint_names: the joints after them.
        root: the URDF's lxml root (for the links and their ``<inertia>`` lines).

    Returns:
        A ``pybullet-singular-mass-matrix`` explanation of ``ddq`` naming the joints along M's
        null direction and the first one's child link (its ``<inertia>`` line).
    """
    w, V = np.linalg.eigh(M)
    names = ["base"] * nb + list(joint_names)
    joints = [names[k] for k in np.flatnonzero(np.abs(V[:, 0]) > 1e-6) if k >= nb]
    child = {j.get("name"): j.find("child").get("link")
             for j in root.iterchildren("joint") if j.find("child") is not None}
    links = [child[j] for j in joints if child.get(j)]
    line = next((el.find("inertial/inertia").sourceline for el in root.iterchildren("link")
                 if links and el.get("name") == links[0]
                 and el.find("inertial/inertia") is not None), None)
    at = (f"link {links[0]!r}" + (f" (<inertia> line {line})" if line else "")) if links \
        else "the model"
    why = (f"PyBullet's joint-space inertia is singular (smallest eigenvalue {w[0]:.2g}, along "
           f"joint(s) {', '.join(repr(j) for j in joints) or 'the base'}): nothing PyBullet "
           f"moves there has mass or inertia, from {at}; ddq = M⁻¹(τ − h) cannot be computed "
           "(M, g, C·dq and τ are still compared)")
    return PeerExplanation("pybullet-singular-mass-matrix", why, link=links[0] if links else None,
                           joint=joints[0] if joints else None, line=line,
                           remedy="mass and inertia on the link that moves with that joint",
                           quantities=("ddq",))


def missing_mesh(said: str, root: Any) -> tuple[str | None, str]:
    """The link and element of a mesh PyBullet said it cannot find, from its own text.

    Args:
        said: PyBullet's messages (``FILE:LINE: cannot find 'x' in any directory...``).
        root: the URDF's lxml root (the element is found by its file name: PyBullet may have
            read a copy with other lines).

    Returns:
        ``(link, "link 'l' <collision> <mesh filename='x'> (line n): PyBullet cannot find
        the mesh ...; ")``, or ``(None, "")`` when the text names no missing mesh.
    """
    found = re.search(r":(\d+): cannot find '([^']+)'", said)
    if not found:
        return None, ""
    name = os.path.basename(found.group(2))
    for link in root.iterchildren("link"):
        for kind in ("collision", "visual"):
            for mesh in link.iterfind(f"{kind}/geometry/mesh"):
                if os.path.basename(mesh.get("filename", "")) == name:
                    return link.get("name"), (
                        f"link {link.get('name')!r} <{kind}> <mesh filename="
                        f"{mesh.get('filename')!r}> (line {mesh.sourceline}): PyBullet cannot "
                        "find the mesh and refuses the whole file (urdfdyn reads no geometry "
                        "for dynamics); ")
    return None, ""
