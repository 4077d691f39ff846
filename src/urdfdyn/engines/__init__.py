"""Dynamics engines: the contract, the registry, the reference and urdfdyn's own engines.

The contract is :mod:`.base`, the registry :mod:`.registry`; then the Pinocchio reference,
urdfdyn's hand-written engines and the wrapper for a user's engine (:mod:`.user`).

The names are imported on first use (``urdfdyn --help`` reads the registry without numpy).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .base import PROTOCOL_METHODS, Dynamics, Engine, JointLimits, ModelIdentity
    from .lagrangian import LagrangianDynamics
    from .newton_euler import NewtonEulerDynamics
    from .pinocchio import PinocchioDynamics
    from .tree import TreeDynamics
    from .user import UserEngine, wrap_engine

_HOMES = {"Dynamics": "base", "Engine": "base", "JointLimits": "base", "ModelIdentity": "base",
          "PROTOCOL_METHODS": "base", "PinocchioDynamics": "pinocchio",
          "LagrangianDynamics": "lagrangian", "NewtonEulerDynamics": "newton_euler",
          "TreeDynamics": "tree", "UserEngine": "user", "wrap_engine": "user"}

__all__ = ["Dynamics", "Engine", "JointLimits", "ModelIdentity", "PROTOCOL_METHODS",
           "PinocchioDynamics", "LagrangianDynamics", "NewtonEulerDynamics", "TreeDynamics",
           "UserEngine", "wrap_engine"]


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value
    return value
