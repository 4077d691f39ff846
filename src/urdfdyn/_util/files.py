"""Atomic file writes: a temporary file in the target folder, fsync, then rename.

An interrupted write never leaves a half-written file under the final name.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from typing import IO, Iterator

from ..errors import OutputError

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_open", "check_writable"]

_UMASK = os.umask(0)
os.umask(_UMASK)  # read once, at import (reading it means setting it: not thread-safe later)


def check_writable(path: str | os.PathLike | None) -> None:
    """Raise :class:`OutputError` now if ``path`` cannot be written later (a missing or read-only
    folder, a directory in the way), so a long run is not lost at its end. ``None`` passes."""
    if path is None:
        return
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise OutputError(path, "it is a directory")
    if not os.path.isdir(folder):
        raise OutputError(path, f"folder {os.path.dirname(path) or folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise OutputError(path, f"folder {os.path.dirname(path) or folder} is not writable")


@contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "wb") -> Iterator[IO]:
    """Open a temporary file next to ``path``; on success rename it onto ``path``.

    On any exception the temporary file is removed and ``path`` is left as it was.

    Raises:
        OutputError: the folder is missing or not writable, or a directory is in the way.
    """
    path = os.fspath(path)
    check_writable(path)
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp",
                                   dir=folder)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        with os.fdopen(fd, mode) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.replace(tmp, path)
        except OSError as exc:
            raise OutputError(path, exc.strerror or str(exc)) from None
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))
