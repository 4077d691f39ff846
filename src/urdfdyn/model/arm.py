"""Planar N-DOF arms: :class:`PlanarArm` (of :class:`~urdfdyn.model.link.Link`) and presets.

The planar convention (see the README): the arm moves in the vertical x–z plane, every joint
axis is ``(0, -1, 0)``, ``q = 0`` points the arm along +x, positive ``q`` raises it, gravity is −z.
Link ``i`` hangs from joint ``i``; its centre of mass sits ``com_ratio * length`` along the link and
``inertia`` is its moment of inertia about that centre of mass, about the joint axis [kg·m²].

The field names (``links``, ``mass``, ``length``, ``inertia``, ``com_ratio``, ``gravity``,
``n_dof``) are the article's ``RobotModel`` names, so code written against it runs on a PlanarArm.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields, replace
from functools import partial
from typing import Callable, Iterable, Sequence

from ..errors import InvalidModel
from .arm_urdf import arm_from_urdf_parts, arm_to_urdf
from .link import Link, finite_number

__all__ = ["Link", "PlanarArm", "PRESETS"]


@dataclass(frozen=True)
class PlanarArm:
    """A serial planar arm of revolute joints in the vertical x–z plane.

    Args:
        name: robot name (used as the URDF robot name).
        links: the links from the base outwards; ``links[i]`` hangs from joint ``i``.
        gravity: magnitude of gravity along −z [m/s²], >= 0.

    Raises:
        InvalidModel: a field is out of range; the message names the link index and the field.
    """

    name: str
    links: Sequence[Link]
    gravity: float = 9.81

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip() or any(
                ch.isspace() or ch in "<>&\"'" for ch in self.name):
            raise InvalidModel(f"arm name must be a non-empty word without spaces or markup, "
                               f"got {self.name!r}", field="name")
        links = list(self.links)
        if not links:
            raise InvalidModel("a PlanarArm needs at least one link", field="links")
        checked = []
        for i, link in enumerate(links):
            if not isinstance(link, Link):
                link = Link(**{f.name: getattr(link, f.name) for f in fields(Link)
                               if hasattr(link, f.name)})
            checked.append(link.validated(i))
        g = finite_number(self.gravity, "gravity", None)
        if g < 0:
            raise InvalidModel(f"gravity is a magnitude along -z and must be >= 0, got {g}",
                               field="gravity")
        object.__setattr__(self, "links", tuple(checked))
        object.__setattr__(self, "gravity", g)

    @property
    def n_dof(self) -> int:
        """Number of joints (= links)."""
        return len(self.links)

    # ------------------------------------------------------------------ construction
    @classmethod
    def uniform(cls, n_dof: int, mass: float = 1.0, length: float = 0.5, *,
                name: str | None = None, gravity: float = 9.81, **link_fields) -> "PlanarArm":
        """An arm of ``n_dof`` identical uniform rods (inertia m·L²/12, com_ratio 0.5).

        Args:
            n_dof: number of links, >= 1.
            mass: mass of each link [kg].
            length: length of each link [m].
            name: robot name; default ``uniform_{n_dof}dof``.
            gravity: [m/s²].
            **link_fields: further :class:`Link` fields applied to every link (e.g. ``effort``).
        """
        if isinstance(n_dof, bool) or not isinstance(n_dof, int) or n_dof < 1:
            raise InvalidModel(f"n_dof must be an integer >= 1, got {n_dof!r}", field="n_dof")
        inertia = float(mass) * float(length) ** 2 / 12.0
        links = [Link(mass=mass, length=length, inertia=inertia, **link_fields)
                 for _ in range(n_dof)]
        return cls(name or f"uniform_{n_dof}dof", links, gravity=gravity)

    @classmethod
    def preset(cls, name: str) -> "PlanarArm":
        """A named preset; :data:`PRESETS` lists the names (``planar_2dof`` … ``planar_6dof``)."""
        try:
            builder = PRESETS[name]
        except KeyError:
            raise InvalidModel(f"unknown preset {name!r}; choose one of: "
                               f"{', '.join(sorted(PRESETS))}", field="name") from None
        return builder()

    @classmethod
    def from_model(cls, model) -> "PlanarArm":
        """Convert any object with ``.links``, e.g. the article's ``RobotModel``.

        Each link has mass, length, inertia and optional com_ratio; ``.name`` and ``.gravity``
        are optional.
        """
        if isinstance(model, PlanarArm):
            return model
        if not hasattr(model, "links"):
            raise InvalidModel(f"{type(model).__name__} has no .links; expected a PlanarArm or an "
                               "object with .links of mass/length/inertia", field="links")
        return cls(str(getattr(model, "name", "arm")), list(model.links),
                   gravity=getattr(model, "gravity", 9.81))

    @classmethod
    def from_urdf(cls, source: str | os.PathLike, *, gravity: float = 9.81) -> "PlanarArm":
        """Recover the arm from a planar-chain URDF file (as :meth:`write_urdf` emits).

        Raises:
            InvalidUrdf: unreadable, unsafe or malformed file, or not a planar chain.
            UnsupportedJoint: a joint that is not revolute/continuous about (0, -1, 0).
        """
        name, links = arm_from_urdf_parts(source)
        return cls(name, links, gravity=gravity)

    # ------------------------------------------------------------------ URDF
    def to_urdf(self) -> str:
        """The arm as URDF text (built through yourdfpy's data model)."""
        return arm_to_urdf(self)

    def write_urdf(self, path: str | os.PathLike) -> str:
        """Write :meth:`to_urdf` to ``path`` atomically; return the path as a string."""
        from .._util.files import atomic_write_text
        atomic_write_text(path, self.to_urdf())
        return os.fspath(path)

    def with_links(self, links: Iterable[Link]) -> "PlanarArm":
        """A copy with other links."""
        return replace(self, links=tuple(links))


def _article_2dof() -> PlanarArm:
    # The article's arm; effort/velocity limits are plausible motor limits added for the audits.
    return PlanarArm("planar_2dof", [
        Link(mass=1.0, length=0.6, inertia=0.03, effort=20.0, velocity=10.0),
        Link(mass=0.8, length=0.5, inertia=0.02, effort=10.0, velocity=10.0),
    ])


def _tapered(n: int) -> PlanarArm:
    """An n-link arm whose links get lighter and shorter towards the tip (rods, m·L²/12)."""
    links = []
    for i in range(n):
        mass = round(1.2 * 0.8 ** i, 6)
        length = round(0.5 * 0.9 ** i, 6)
        links.append(Link(mass=mass, length=length, inertia=round(mass * length ** 2 / 12, 9),
                          effort=round(40.0 * 0.7 ** i, 6), velocity=10.0,
                          radius=round(0.035 * 0.9 ** i, 6)))
    return PlanarArm(f"planar_{n}dof", links)


PRESETS: dict[str, Callable[[], PlanarArm]] = {
    "planar_2dof": _article_2dof,
    **{f"planar_{n}dof": partial(_tapered, n) for n in range(3, 7)},
}
"""Preset builders by name: ``planar_2dof`` (the article's arm) and tapered arms of 3 … 6 links."""
