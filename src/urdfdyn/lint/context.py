"""The one object every lint rule reads and writes: :class:`LintContext`.

A rule is a function ``rule(ctx) -> None`` (see :mod:`urdfdyn.lint.registry`); it reads the
screened URDF and the link/joint tables from the context and reports with :meth:`LintContext.add`.
Numbers are parsed here (:meth:`LintContext.numbers`) with urdfdom's own grammar
(:func:`urdfdyn.model.urdfdom_numbers.read_numbers`), not Python's ``float``, so a number urdfdom
would not read (and would silently drop its element for) is reported with its line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.urdf_text import UrdfText
from ..model.urdf_tree import UrdfTree
from ..model.urdfdom_numbers import consequence, read_numbers
from .findings import Finding

__all__ = ["LintContext", "Row"]


@dataclass
class Row:
    """One ``<link>`` or ``<joint>``: its XML element and its table entry.

    Attributes:
        el: the lxml element (``sourceline`` is its line).
        info: the entry that goes into the report (``InspectReport.links`` / ``.joints``).
        parsed: what rules of one family hand to later rules of the same family (for a link
            with a complete ``<inertial>``: ``mass``, ``moments``, ``mass_line``,
            ``inertia_line``; for a joint of a known type: ``ok``).
    """

    el: Any
    info: dict
    parsed: dict = field(default_factory=dict)


@dataclass
class LintContext:
    """What one lint run knows.

    Attributes:
        urdf: the screened URDF (text, lxml tree with line numbers, path).
        package_dirs: extra folders containing the packages of ``package://`` meshes.
        floating: the robot gets a free-flyer root joint.
        mimic: how mimic joints are read, ``"coupled"`` or ``"independent"``
            (:mod:`urdfdyn.model.mimic`).
        links: one :class:`Row` per named ``<link>``, in file order.
        joints: one :class:`Row` per ``<joint>``, in file order.
        link_names: the distinct link names.
        tree: the kinematic tree (set by the tree rules; ``None`` before).
        findings: what the rules reported, in order.
    """

    urdf: UrdfText
    package_dirs: Sequence[str] = ()
    floating: bool = False
    mimic: str = "coupled"
    links: list[Row] = field(default_factory=list)
    joints: list[Row] = field(default_factory=list)
    link_names: set[str] = field(default_factory=set)
    tree: UrdfTree | None = None
    findings: list[Finding] = field(default_factory=list)

    @classmethod
    def of(cls, urdf: UrdfText, package_dirs: Sequence[str] = (),
           floating: bool = False, mimic: str = "coupled") -> "LintContext":
        """A context with the tables' rows (names, parents, children) and nothing checked yet."""
        ctx = cls(urdf, tuple(package_dirs), bool(floating), mimic)
        root = urdf.root
        for el in root.iterchildren("link"):
            if el.get("name"):
                ctx.links.append(Row(el, {
                    "name": el.get("name"), "line": el.sourceline, "mass": 0.0,
                    "com": [0.0, 0.0, 0.0], "inertia": np.zeros((3, 3)).tolist(),
                    "principal_moments": [0.0, 0.0, 0.0], "has_inertial": False}))
        ctx.link_names = {row.info["name"] for row in ctx.links}
        for el in root.iterchildren("joint"):
            parent_el, child_el = el.find("parent"), el.find("child")
            ctx.joints.append(Row(el, {
                "name": el.get("name"), "type": el.get("type"),
                "parent": parent_el.get("link") if parent_el is not None else None,
                "child": child_el.get("link") if child_el is not None else None,
                "line": el.sourceline, "xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0],
                "axis": None, "limit": None, "mimic": None}))
        return ctx

    def add(self, severity: str, code: str, message: str, *, link: str | None = None,
            joint: str | None = None, line: int | None = None) -> None:
        """Report a :class:`~urdfdyn.lint.findings.Finding`."""
        self.findings.append(Finding(severity, code, message, link, joint, line))

    @property
    def has_errors(self) -> bool:
        """True when an ``error`` was reported."""
        return any(f.severity == "error" for f in self.findings)

    def numbers(self, element: Any, attr: str, count: int, default: Sequence[float], what: str,
                *, link: str | None = None, joint: str | None = None) -> np.ndarray | None:
        """Parse ``count`` numbers from ``element.get(attr)``.

        Args:
            element: the lxml element, or ``None`` (then ``default``).
            attr: the attribute.
            count: how many numbers it must hold.
            default: the value when the element or attribute is absent.
            what: how findings name it (``"inertial origin"``).
            link: the link findings point to.
            joint: the joint findings point to.

        Returns:
            The numbers, shape (count,); ``None`` (after reporting ``bad-number``, or
            ``non-finite`` for NaN/inf spellings) when urdfdom would not read them.
        """
        if element is None or element.get(attr) is None:
            return np.array(default, float)
        text = self.urdf.raw_value(attr, element.get(attr))
        line = element.sourceline
        values, reason = read_numbers(text, count)
        if values is not None:
            return np.array(values, float)
        try:
            lenient = [float(x) for x in text.split()]
        except ValueError:
            lenient = []
        code = "non-finite" if lenient and not np.all(np.isfinite(lenient)) else "bad-number"
        self.add("error", code, f"{what}: <{element.tag} {attr}={text!r}>: {reason}; "
                 f"{consequence(element)}", link=link, joint=joint, line=line)
        return None
