"""The peer registry: peer name -> adapter module, imported only when a peer is asked for.

Each adapter module ``urdfdyn.audit.peers.<name>`` defines ``PEER``, an object implementing
:class:`urdfdyn.audit.peer.Peer`. Importing an adapter module imports no peer package (that
happens in its ``available``/``load``); an adapter registers by one line in :data:`PEERS`,
e.g. ``"mujoco": "urdfdyn.audit.peers.mujoco",`` (``"module:NAME"`` names another attribute).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence

from urdfdyn.audit.peer import Peer
from urdfdyn.errors import InvalidInput

__all__ = ["PEERS", "get_peers", "peer_names"]

#: Peer name -> the module that defines its adapter as ``PEER`` (one line per peer).
PEERS: dict[str, str] = {
    "mujoco": "urdfdyn.audit.peers.mujoco",
    "pybullet": "urdfdyn.audit.peers.pybullet",
    "drake": "urdfdyn.audit.peers.drake",
}


def peer_names() -> tuple[str, ...]:
    """The registered peer names, in registry order."""
    return tuple(PEERS)


def get_peers(names: Sequence[str] | None = None) -> list[Peer]:
    """The adapters for ``names`` (every registered peer if ``None``), imported lazily.

    Args:
        names: peer names, e.g. ``["mujoco", "pybullet"]``; ``None`` for all.

    Returns:
        The adapters, in the order asked for (duplicates dropped).

    Raises:
        InvalidInput: a name is not a registered peer (the message lists the valid choices).
    """
    wanted = list(PEERS) if names is None else list(dict.fromkeys(n.strip() for n in names))
    unknown = [n for n in wanted if n not in PEERS]
    if unknown:
        valid = ", ".join(PEERS) or "(none registered)"
        raise InvalidInput(f"unknown peer {', '.join(map(repr, unknown))}; valid choices: {valid}")
    out = []
    for name in wanted:
        module, _, attr = PEERS[name].partition(":")
        out.append(getattr(importlib.import_module(module), attr or "PEER"))
    return out
