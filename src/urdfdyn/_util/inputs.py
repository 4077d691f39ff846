"""Opening inputs: only regular files, refused at once otherwise (never a blocking open).

A FIFO given as a URDF, a trajectory, a mesh or a user module would block ``open()`` forever
(until some writer appears); a device node (``/dev/zero``) reads without end; a directory or a
socket cannot be read at all. :func:`require_regular` refuses them by ``os.stat`` before anything
is opened, and :func:`open_regular` opens with ``O_NONBLOCK`` (so even a FIFO swapped in after the
check cannot block) and checks the opened descriptor again with ``fstat`` (so what is read is what
was checked).
"""

from __future__ import annotations

import fcntl
import os
import stat
from typing import BinaryIO, Callable

from ..errors import UrdfDynError

__all__ = ["file_kind", "require_regular", "open_regular", "read_regular", "ErrorFactory"]

ErrorFactory = Callable[..., UrdfDynError]
"""An exception class (or factory) called as ``error(message, path=path)``."""

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))


def file_kind(mode: int) -> str:
    """What an ``st_mode`` is, for messages: ``"a regular file"``, ``"a FIFO (named pipe)"``..."""
    if stat.S_ISREG(mode):
        return "a regular file"
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def _refusal(shown: str, kind: str, what: str) -> str:
    if kind == "a directory":
        return f"is a directory, expected {what}"
    return (f"is {kind}, not a regular file; expected {what} (reading it could block or never "
            "end)")


def require_regular(path: str | os.PathLike, *, what: str = "a file",
                    error: ErrorFactory = UrdfDynError, shown: str | None = None) -> os.stat_result:
    """Refuse ``path`` unless it is (a symlink to) an existing regular file.

    Args:
        path: the input file.
        what: what it should be, for the message ("a URDF file").
        error: the exception to raise, called as ``error(message, path=shown)``.
        shown: the path as the user wrote it (default ``path``).

    Returns:
        Its ``os.stat`` (symlinks followed).

    Raises:
        The ``error`` given: no such file, not readable, or not a regular file (the message says
        which kind it is: FIFO, device, directory, socket).
    """
    shown = os.fspath(path) if shown is None else shown
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise error("no such file", path=shown) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", path=shown) from None
    if not stat.S_ISREG(info.st_mode):
        raise error(_refusal(shown, file_kind(info.st_mode), what), path=shown)
    return info


def open_regular(path: str | os.PathLike, *, what: str = "a file",
                 error: ErrorFactory = UrdfDynError, shown: str | None = None) -> BinaryIO:
    """Open the regular file ``path`` for reading in binary mode, never blocking.

    The file is checked with :func:`require_regular`, opened with ``O_NONBLOCK`` and checked again
    on the descriptor (``fstat``): a FIFO or device swapped in between is refused, not read. The
    descriptor is then set back to blocking (regular files ignore the flag anyway).

    Returns:
        A binary file object; the caller closes it (``with open_regular(...) as f:``).

    Raises:
        The ``error`` given, as :func:`require_regular`.
    """
    shown = os.fspath(path) if shown is None else shown
    require_regular(path, what=what, error=error, shown=shown)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags | getattr(os, "O_BINARY", 0))
    except FileNotFoundError:
        raise error("no such file", path=shown) from None
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", path=shown) from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise error(_refusal(shown, file_kind(mode), what), path=shown)
        fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~os.O_NONBLOCK)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path: str | os.PathLike, *, limit: int | None = None, what: str = "a file",
                 error: ErrorFactory = UrdfDynError, shown: str | None = None) -> bytes:
    """The bytes of the regular file ``path`` (see :func:`open_regular`).

    Args:
        path: the input file.
        limit: largest size accepted [bytes]; a larger file is refused before it is read.
        what: what it should be, for the message.
        error: the exception to raise, called as ``error(message, path=shown)``.
        shown: the path as the user wrote it (default ``path``).

    Raises:
        The ``error`` given: not a regular file, unreadable, or larger than ``limit``.
    """
    shown = os.fspath(path) if shown is None else shown
    with open_regular(path, what=what, error=error, shown=shown) as handle:
        if limit is not None:
            size = os.fstat(handle.fileno()).st_size
            if size > limit:
                raise error(f"file is {size} bytes, more than the {limit} accepted", path=shown)
        try:
            data = handle.read() if limit is None else handle.read(limit + 1)
        except OSError as exc:
            raise error(f"cannot read: {exc.strerror or exc}", path=shown) from None
    if limit is not None and len(data) > limit:
        raise error(f"file is more than the {limit} bytes accepted", path=shown)
    return data
