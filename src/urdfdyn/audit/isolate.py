"""Each peer compared in its own process, so that a peer that crashes is a finding, not the end.

MuJoCo, PyBullet and Drake are C++ libraries: a file they mishandle can abort or segfault the
interpreter. :func:`compare_isolated` runs :func:`~urdfdyn.audit.compare.compare_peer` in a
spawned child (a fresh interpreter: no state shared with the caller's peers) and turns a child
that dies, or does not finish in time, into ``"failed"`` results that say so.
"""

from __future__ import annotations

import signal
from collections.abc import Sequence
from typing import Any

from urdfdyn.audit.compare import ReadingResult, Reference, compare_peer
from urdfdyn.audit.peer import Peer

__all__ = ["compare_isolated", "PEER_TIMEOUT"]

PEER_TIMEOUT = 900.0
"""Longest wait for one peer's readings [s] (a large robot's states take seconds per peer)."""


def _child(conn: Any, peer: Peer, ref: Reference, path: str, readings: Sequence[str]) -> None:
    """The child's work: compare, send the results (or the exception's words) back."""
    try:
        conn.send(("ok", compare_peer(peer, ref, path, readings)))
    except BaseException as exc:   # anything the parent must hear about, with its words
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def _died(code: int | None) -> str:
    """How a child ended, in words."""
    if code is None:
        return f"did not finish within {PEER_TIMEOUT:g} s"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"crashed ({name})"
    return f"exited with code {code}"


def compare_isolated(peer: Peer, ref: Reference, path: str,
                     readings: Sequence[str]) -> list[ReadingResult]:
    """:func:`~urdfdyn.audit.compare.compare_peer` in a spawned child process.

    Args:
        peer: the adapter (picklable: the registry's adapters are module-level objects).
        ref: Pinocchio's values.
        path: the URDF file the peer reads.
        readings: the readings to compare.

    Returns:
        The child's results; if the child crashed or hung, one ``"failed"`` result per reading
        naming what happened.
    """
    import multiprocessing

    missing = peer.available()
    floating = bool(ref.robot.floating_base)
    if missing is not None:   # nothing to isolate
        return [ReadingResult(peer.name, r, floating, "absent", error=missing) for r in readings]
    ctx = multiprocessing.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    process = ctx.Process(target=_child, args=(child, peer, ref, path, tuple(readings)),
                          daemon=True)
    process.start()
    child.close()
    message: Any = None
    finished = False
    try:
        finished = parent.poll(PEER_TIMEOUT)
        if finished:
            message = parent.recv()
    except (EOFError, OSError):   # the child died before sending
        message = None
    finally:
        parent.close()
    process.join(5.0 if finished else 0.0)
    code = process.exitcode if finished else None
    if process.is_alive():
        process.kill()
        process.join()
    if message is not None and message[0] == "ok":
        return list(message[1])
    why = message[1] if message is not None else \
        f"{peer.name} {_died(code)} while loading the file or computing"
    return [ReadingResult(peer.name, r, floating, "failed", error=why) for r in readings]
