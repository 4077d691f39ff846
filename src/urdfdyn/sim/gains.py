"""Default controller gains: the one place they are written.

No numerical imports, so that the CLI's help can show them without loading numpy.

The controllers (:mod:`urdfdyn.sim.controllers`) use them when a gain is not given; the registry
(:mod:`urdfdyn.sim.controller_registry`) shows them in the CLI's help.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["DEFAULT_GAINS", "default_gains"]

DEFAULT_GAINS: dict[str, tuple[float, float]] = {
    "pd": (50.0, 10.0),                 # the article's PD + gravity: kp [N·m/rad], kd [N·m·s/rad]
    "computed-torque": (100.0, 20.0),   # error dynamics ë + kd ė + kp e = 0: kp [1/s²], kd [1/s]
}
"""``(kp, kd)`` by controller name."""


def default_gains(name: str, kp: ArrayLike | None = None,
                  kd: ArrayLike | None = None) -> tuple[ArrayLike, ArrayLike]:
    """``(kp, kd)`` with ``None`` replaced by the defaults of controller ``name``."""
    default_kp, default_kd = DEFAULT_GAINS[name]
    return (default_kp if kp is None else kp), (default_kd if kd is None else kd)
