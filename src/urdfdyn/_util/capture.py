"""Capture what C++ libraries (urdfdom, assimp, coal) print on file descriptor 2.

urdfdom prints ``Error: ... is not a float`` through console_bridge straight to the process's
stderr, below Python's ``sys.stderr``; :func:`capture_stderr` points file descriptor 2 at a
temporary file for the duration of a ``with`` block (``os.dup``/``os.dup2``, restored in
``finally``) so urdfdyn can fold those lines into its own one-line message.

Caveat: file descriptor 2 belongs to the whole process. While a capture is active, anything any
thread writes to stderr lands in the capture; captures are serialised by a lock so they nest
and never restore a wrong descriptor. Fine for urdfdyn's short model builds, not for a
long-running multi-threaded program that logs to stderr meanwhile.
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

__all__ = ["Captured", "capture_stderr"]

_LOCK = threading.RLock()
_LIMIT = 64 * 1024  # bytes of captured text kept [bytes]
_LOCATION = re.compile(r"^\s*at line \d+ in \S+\s*$")
_ERROR = re.compile(r"^\s*Error:\s*")


@dataclass
class Captured:
    """What was written to file descriptor 2 inside :func:`capture_stderr`.

    Attributes:
        text: the raw text (decoded as UTF-8 with replacement; at most 64 KiB).
    """

    text: str = ""

    @property
    def messages(self) -> tuple[str, ...]:
        """The messages, one per line, whitespace runs made single spaces.

        console_bridge's ``at line N in file`` lines and its ``Error:`` prefix are left out.
        """
        out = []
        for line in self.text.splitlines():
            if not line.strip() or _LOCATION.match(line):
                continue
            out.append(" ".join(_ERROR.sub("", line).split()))
        return tuple(out)

    def one_line(self) -> str:
        """The messages joined by ``"; "`` (empty when nothing was printed)."""
        return "; ".join(self.messages)


@contextmanager
def capture_stderr() -> Iterator[Captured]:
    """Redirect file descriptor 2 to a temporary file; fill the yielded object on exit."""
    captured = Captured()
    with _LOCK:
        sys.stderr.flush()
        saved = os.dup(2)
        with tempfile.TemporaryFile() as sink:
            try:
                os.dup2(sink.fileno(), 2)
                yield captured
            finally:
                try:
                    sys.stderr.flush()
                finally:
                    os.dup2(saved, 2)
                    os.close(saved)
                sink.seek(0)
                captured.text = sink.read(_LIMIT).decode("utf-8", "replace")
