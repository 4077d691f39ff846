"""One link of a planar arm (:class:`Link`): mass, length, inertia, COM, limits, damping.

A Link's ``inertia`` is its moment of inertia about its centre of mass, about the joint axis
[kg·m²]; its centre of mass sits ``com_ratio * length`` along the link.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..errors import InvalidModel

__all__ = ["Link", "finite_number"]


def finite_number(value, what: str, link: int | None) -> float:
    """``float(value)``, or :class:`InvalidModel` naming ``what`` and ``link``.

    Booleans, text and non-finite numbers are refused.
    """
    if isinstance(value, bool):  # float(True) is 1.0: almost certainly a mistake
        raise InvalidModel(f"{what} must be a number, got {value!r}", link=link,
                           field=what.split()[-1])
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InvalidModel(f"{what} must be a number, got {value!r}", link=link,
                           field=what.split()[-1]) from None
    if not math.isfinite(x):
        raise InvalidModel(f"{what} must be finite, got {x}", link=link, field=what.split()[-1])
    return x


@dataclass(frozen=True)
class Link:
    """One rigid link of a planar arm, hanging from its joint.

    Args:
        mass: link mass [kg], > 0.
        length: distance from this link's joint to the next joint (or the tip) [m], > 0.
        inertia: moment of inertia about the centre of mass, about the joint axis [kg·m²], > 0.
        com_ratio: centre of mass position along the link as a fraction of ``length``, in [0, 1].
        lower, upper: joint position limits [rad]; both ``None`` (the default) means a
            continuous joint (no position limit).
        effort: torque limit [N·m], > 0, or ``None`` for none.
        velocity: joint speed limit [rad/s], > 0, or ``None`` for none.
        damping: viscous joint damping [N·m·s/rad], >= 0.
        friction: Coulomb joint friction [N·m], >= 0.
        radius: visual half-thickness of the link [m], > 0 (geometry only, no effect on dynamics).
    """

    mass: float
    length: float
    inertia: float
    com_ratio: float = 0.5
    lower: float | None = None
    upper: float | None = None
    effort: float | None = None
    velocity: float | None = None
    damping: float = 0.0
    friction: float = 0.0
    radius: float = 0.03

    def validated(self, index: int | None = None) -> "Link":
        """Return a copy with float fields, or raise :class:`InvalidModel` naming ``index``."""
        where = f"link {index}" if index is not None else "link"
        values = {}
        for name in ("mass", "length", "inertia", "radius"):
            x = finite_number(getattr(self, name), f"{where} {name}", index)
            if x <= 0:
                raise InvalidModel(f"{where} {name} must be > 0, got {x}", link=index, field=name)
            values[name] = x
        ratio = finite_number(self.com_ratio, f"{where} com_ratio", index)
        if not 0.0 <= ratio <= 1.0:
            raise InvalidModel(f"{where} com_ratio must be in [0, 1], got {ratio}",
                               link=index, field="com_ratio")
        values["com_ratio"] = ratio
        for name in ("damping", "friction"):
            x = finite_number(getattr(self, name), f"{where} {name}", index)
            if x < 0:
                raise InvalidModel(f"{where} {name} must be >= 0, got {x}", link=index, field=name)
            values[name] = x
        for name in ("effort", "velocity"):
            if getattr(self, name) is not None:
                x = finite_number(getattr(self, name), f"{where} {name}", index)
                if x <= 0:
                    raise InvalidModel(f"{where} {name} limit must be > 0 (or None for no limit), "
                                       f"got {x}", link=index, field=name)
                values[name] = x
        if (self.lower is None) != (self.upper is None):
            raise InvalidModel(f"{where}: give both lower and upper joint limits, or neither "
                               "(a continuous joint)", link=index, field="lower")
        if self.lower is not None:
            lo = finite_number(self.lower, f"{where} lower", index)
            hi = finite_number(self.upper, f"{where} upper", index)
            if not lo < hi:
                raise InvalidModel(f"{where}: lower limit {lo} must be < upper limit {hi}",
                                   link=index, field="lower")
            values["lower"], values["upper"] = lo, hi
        return replace(self, **values)

    @property
    def continuous(self) -> bool:
        """True when the joint has no position limits (a URDF ``continuous`` joint)."""
        return self.lower is None
