"""Atomic file writes: a temporary file in the target folder, fsync, then rename.

An interrupted write never leaves a half-written file under the final name.
"""

from __future__ import annotations

import os
import secrets
from contextlib import contextmanager
from typing import IO, Iterator

from ..errors import OutputError

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_open", "check_writable"]

_CREATE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)


def _temporary(path: str, folder: str) -> tuple[int, str]:
    """A new file next to ``path``, created with mode 0o666.

    The process umask then gives it the usual permissions (``tempfile.mkstemp`` would make it
    0600).
    """
    for _ in range(100):
        tmp = os.path.join(folder, f".{os.path.basename(path)}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, _CREATE, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name next to {path}")


def check_writable(path: str | os.PathLike | None) -> None:
    """Raise :class:`OutputError` now if ``path`` cannot be written later.

    A missing or read-only folder, or a directory in the way, is found before a long run rather
    than at its end. ``None`` passes.
    """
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
        fd, tmp = _temporary(path, folder)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    try:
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
