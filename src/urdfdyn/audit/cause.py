"""A known importer behaviour found in a URDF (:class:`Cause`) and the quantity groups it names."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from urdfdyn.audit.facts import LinkFacts

__all__ = ["Cause", "ALL", "INERTIAL", "BOTH", "REFUSE", "JOINTS", "where", "principal"]

ALL = ("M", "g", "Cdq", "tau", "ddq", "mass")
INERTIAL = ("M", "Cdq", "tau", "ddq")        # a rotational inertia change: mass and COM kept
BOTH = ("as-loaded", "as-intended")
REFUSE = "refuse"                              # the peer refuses to load or to compute
JOINTS = "joints"                              # the peer's joint set differs


@dataclass(frozen=True)
class Cause:
    """A known importer behaviour found in the file.

    Attributes:
        code: the behaviour's identifier, e.g. ``"drake-zero-mass-sphere"``.
        peer: the peer it concerns.
        readings: the readings in which the peer behaves so.
        quantities: what it changes (keys of :data:`~urdfdyn.audit.compare.QUANTITIES`, or
            ``"refuse"``: the peer refuses; ``"joints"``: the joint sets differ).
        message: what the peer does and why it changes the dynamics.
        link: the link at fault, or ``None``.
        joint: the joint at fault, or ``None``.
        line: the URDF line at fault (1-based), or ``None``.
        remedy: the peer option or file change that removes it.
    """

    code: str
    peer: str
    readings: tuple[str, ...]
    quantities: tuple[str, ...]
    message: str
    link: str | None = None
    joint: str | None = None
    line: int | None = None
    remedy: str = ""


def where(link: LinkFacts) -> int:
    """The line of a link's inertia (else its mass, its ``<inertial>``, the link itself)."""
    return link.inertia_line or link.mass_line or link.inertial_line or link.line


def principal(link: LinkFacts) -> np.ndarray:
    """The link's principal moments [kg·m²], ascending, shape (3,) (zeros without a tensor)."""
    return np.linalg.eigvalsh(link.inertia if link.inertia is not None else np.zeros((3, 3)))
