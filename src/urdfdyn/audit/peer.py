"""The interface every peer adapter (MuJoCo, PyBullet, Drake) implements for the import audit.

A :class:`Peer` loads a URDF one way (a *reading*) into a :class:`PeerModel`, which gives
:class:`PeerQuantities` at a state in urdfdyn's joint order, units and floating-base convention.
Readings: ``"as-loaded"`` (the peer's defaults, as a user would load the file) and
``"as-intended"`` (the options that make the peer read the file literally).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["READINGS", "PeerQuantities", "PeerModel", "Peer", "PeerExplanation"]

#: The two readings of a URDF by a peer, in report order.
READINGS: tuple[str, ...] = ("as-loaded", "as-intended")


@dataclass(frozen=True)
class PeerQuantities:
    """A peer's dynamics at one state, in urdfdyn's joint order and units.

    Attributes:
        M: joint-space inertia [kg·m²], shape (nv, nv).
        g: gravity torques [N·m], shape (nv,).
        Cdq: C(q, dq)·dq [N·m], shape (nv,).
        tau: inverse dynamics at (q, dq, ddq) [N·m], shape (nv,).
        ddq: forward dynamics at (q, dq, tau) [rad/s²], shape (nv,); ``None`` if the peer has none.
    """

    M: np.ndarray
    g: np.ndarray
    Cdq: np.ndarray
    tau: np.ndarray
    ddq: np.ndarray | None


@dataclass(frozen=True)
class PeerExplanation:
    """A peer's own explanation of a difference (optional; merged into the audit's findings).

    Attributes:
        code: short identifier of the behaviour, e.g. ``"mujoco-fusestatic"``.
        message: what the peer did and why it changes the dynamics.
        link: the link concerned, or ``None``.
        joint: the joint concerned, or ``None``.
        remedy: the peer option or file change that removes it.
        quantities: the quantities it explains (``"M"``, ``"g"``, ...); empty means all.
        line: the URDF line at fault (1-based), or ``None``.
    """

    code: str
    message: str
    link: str | None = None
    joint: str | None = None
    remedy: str = ""
    quantities: tuple[str, ...] = field(default_factory=tuple)
    line: int | None = None


@runtime_checkable
class PeerModel(Protocol):
    """One URDF loaded one way by one peer.

    Attributes:
        peer: ``"mujoco"``, ``"pybullet"`` or ``"drake"``.
        reading: ``"as-loaded"`` or ``"as-intended"``.
        joint_names: the peer's 1-DOF joints, by URDF name.
        warnings: the peer's own warnings and messages on load.
        total_mass: the model's total mass [kg].
        floating: whether the peer's root is free.
    """

    peer: str
    reading: str
    joint_names: tuple[str, ...]
    warnings: tuple[str, ...]
    total_mass: float
    floating: bool

    def quantities(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                   tau: np.ndarray) -> PeerQuantities:
        """The peer's dynamics at one state.

        Args:
            q: configuration in urdfdyn/Pinocchio order (``Robot.dof_names``), shape (nq,); a
                floating base: Pinocchio's (x y z, quaternion x y z w, joints).
            dq: velocities [rad/s], shape (nv,); a floating base: (v, ω) in the root frame.
            ddq: accelerations for inverse dynamics [rad/s²], shape (nv,).
            tau: torques for forward dynamics [N·m], shape (nv,).

        Returns:
            The quantities, converted exactly to urdfdyn's convention and joint order.
        """
        ...


@runtime_checkable
class Peer(Protocol):
    """A simulator that reads URDF files (the adapter; importing it imports no peer package).

    Attributes:
        name: ``"mujoco"``, ``"pybullet"`` or ``"drake"``.
    """

    name: str

    def available(self) -> str | None:
        """``None`` if the peer package imports, else the reason and the install hint."""
        ...

    def load(self, urdf_path: str, reading: str, *, floating: bool) -> PeerModel:
        """Load ``urdf_path`` in ``reading`` (see :data:`READINGS`), fixed or floating base."""
        ...

    def fix(self, urdf_text: str) -> tuple[str, list[str]]:
        """A copy of ``urdf_text`` this peer reads as urdfdyn does, and the changes made."""
        ...


def peer_explanations(model: PeerModel) -> Sequence[PeerExplanation]:
    """The explanations a peer model offers for itself (an optional ``explanations`` attribute)."""
    found = getattr(model, "explanations", ())
    return tuple(e for e in found if isinstance(e, PeerExplanation))
