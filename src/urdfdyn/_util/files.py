"""Safe output files: only regular files, never a run's inputs, written atomically.

* :func:`output_target` says where an output really goes: a missing or regular file is written in
  place; a symlink is written *through* to its target (the link stays a link); a FIFO, device
  node (``/dev/null``), directory or socket is refused, never replaced.
* :func:`check_outputs` refuses, before any work, an output that is one of the run's inputs or
  that two outputs share (real paths compared, ``os.path.samefile`` where both exist).
* :func:`atomic_open` writes a temporary file in the target's folder, fsyncs it, then renames it
  onto the target's real path: an interrupted write never leaves a half-written file.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable
from contextlib import contextmanager
from typing import IO, Iterator

from ..errors import OutputError
from .inputs import file_kind

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_open", "check_writable",
           "output_target", "check_outputs"]

_CREATE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)


def _temporary(path: str, folder: str) -> tuple[int, str]:
    """A new file next to ``path``, created with mode 0o666.

    The process umask then gives it the usual permissions (``tempfile.mkstemp`` would make it
    0600).
    """
    for _ in range(100):
        tmp = os.path.join(folder, f".{os.path.basename(path)}.{os.urandom(4).hex()}.tmp")
        try:
            return os.open(tmp, _CREATE, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name next to {path}")


def output_target(path: str | os.PathLike) -> str:
    """The real path an output ``path`` is written to; raise if it may not be written.

    A symlink (or a chain of them, or a path through linked folders) resolves to its final
    target, which gets the new content; the link itself is left as it is.

    Raises:
        OutputError: the target is a directory, FIFO, device node or socket (it is never replaced),
            its folder is missing or not writable, or the symlink chain cannot be resolved.
    """
    shown = os.fspath(path)
    if shown == "":
        raise OutputError(shown, "the output path is empty")
    real = os.path.realpath(shown)
    try:
        info = os.stat(real)
    except FileNotFoundError:
        info = None
    except OSError as exc:      # a symlink loop, a file used as a folder, no permission
        raise OutputError(shown, exc.strerror or str(exc)) from None
    if info is not None and not stat.S_ISREG(info.st_mode):
        kind = file_kind(info.st_mode)
        through = f" (through the symlink, {real})" if os.path.islink(shown) else ""
        if kind == "a directory":
            raise OutputError(shown, f"it is a directory{through}")
        raise OutputError(shown, f"it is {kind}{through}, not a regular file; outputs are "
                                 "written only to regular files (it is never replaced)")
    folder = os.path.dirname(real)
    if not os.path.isdir(folder):
        given = os.path.dirname(shown) or folder
        raise OutputError(shown, f"folder {given} does not exist")
    if not os.access(folder, os.W_OK):
        raise OutputError(shown, f"folder {os.path.dirname(shown) or folder} is not writable")
    return real


def check_writable(path: str | os.PathLike | None) -> None:
    """Raise :class:`OutputError` now if ``path`` cannot be written later.

    See :func:`output_target`: a missing or read-only folder, a directory, FIFO or device in the
    way is found before a long run rather than at its end. ``None`` passes.
    """
    if path is not None:
        output_target(path)


def _same(a: str, b: str) -> bool:
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)     # hard links, bind mounts, case-insensitive folders
    except OSError:                       # one of them does not exist (yet)
        return False


def check_outputs(outputs: Iterable[tuple[str, str | os.PathLike | None]],
                  inputs: Iterable[tuple[str, str | os.PathLike | None]] = ()) -> None:
    """Refuse, before any work, outputs that cannot be written or would clobber something.

    Every output must pass :func:`output_target`, must not be one of the run's inputs, and no two
    outputs may be one file.

    Args:
        outputs: ``(option, path)`` pairs, e.g. ``("-o", "run.npz")``; ``None`` paths are skipped.
        inputs: ``(what, path)`` pairs of the files the run reads, e.g. ``("the URDF", path)``.

    Raises:
        OutputError: naming the output, and the input or other output it collides with.
    """
    given = [(label, os.fspath(p)) for label, p in outputs if p is not None]
    sources = [(label, os.fspath(p)) for label, p in inputs if p is not None]
    for i, (label, path) in enumerate(given):
        output_target(path)
        for what, source in sources:
            if _same(path, source):
                raise OutputError(path, f"{label} is {what} this run reads ({source}); choose "
                                        "another output file")
        for other_label, other in given[:i]:
            if _same(path, other):
                raise OutputError(path, f"{label} and {other_label} name the same file; give "
                                        "each output its own file")


@contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "wb") -> Iterator[IO]:
    """Open a temporary file next to ``path``'s real target; on success rename it onto it.

    On any exception the temporary file is removed and ``path`` is left as it was. An existing
    target keeps its permission bits.

    Raises:
        OutputError: as :func:`output_target` (a FIFO, device, directory or socket is refused, a
            symlink is written through), or the rename fails.
    """
    shown = os.fspath(path)
    real = output_target(shown)
    folder = os.path.dirname(real)
    try:
        fd, tmp = _temporary(real, folder)
    except OSError as exc:
        raise OutputError(shown, exc.strerror or str(exc)) from None
    try:
        with os.fdopen(fd, mode) as handle:
            try:
                os.chmod(handle.fileno(), stat.S_IMODE(os.stat(real).st_mode))
            except FileNotFoundError:
                pass
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        output_target(shown)  # again just before the rename: nothing special swapped in
        try:
            os.replace(tmp, real)
        except OSError as exc:
            raise OutputError(shown, exc.strerror or str(exc)) from None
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
