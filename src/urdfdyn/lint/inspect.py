"""Lint a URDF: the kinematic tree, masses and inertias, and everything Pinocchio accepts silently.

:func:`inspect_urdf` reads the screened XML itself (lxml, with line numbers), so it can report
broken files that a parser would reject or quietly repair. Every finding is data
(:class:`Finding`: severity, code, message, link/joint, line); the :class:`InspectReport` holds the
tree (links, joints), per-link mass properties and the findings, and turns into JSON.

Inertia consistency (for a link with ``<inertial>``): mass > 0 and the rotational inertia about
the COM positive definite with principal moments satisfying the triangle inequality
``I₁ + I₂ ≥ I₃``, which together are equivalent to a positive-definite pseudo-inertia matrix
(Wensing et al., 2017). Violations beyond :data:`INERTIA_RTOL` (relative) and
:data:`INERTIA_ATOL` (absolute) are errors; a point mass or thin
rod (a zero principal moment, or equality in the triangle inequality) is a warning.

Codes: ``duplicate-link``, ``duplicate-joint``, ``missing-name``, ``missing-element``,
``dangling-joint``, ``multiple-parents``, ``multiple-roots``, ``no-root``, ``unreachable-link``,
``bad-joint-type``, ``bad-number``, ``non-finite``, ``negative-mass``, ``zero-mass``,
``inertia-not-positive-definite``, ``triangle-inequality``, ``singular-inertia``,
``no-inertial``, ``massless-subtree``, ``zero-axis``, ``non-unit-axis``, ``missing-limit``,
``bad-limit``, ``continuous-joint``, ``mimic-joint``, ``bad-mimic``, ``unsupported-joint``,
``missing-mesh``, ``no-moving-joints``, ``root-inertia``, ``pinocchio-rejects``,
``yourdfpy-rejects``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["Finding", "InspectReport", "inspect_urdf", "lint_urdf", "INERTIA_RTOL"]

INERTIA_RTOL = 1e-6
"""Relative slack (to the largest principal moment) before an inertia violation is an error:
URDF numbers are printed with 6-8 digits, so an exact limit case (a thin rod, a point mass)
rounds to either side of it."""

INERTIA_ATOL = 1e-12
"""Absolute slack [kg·m²]: moments below it are zero (a point mass written as 1e-20-ish noise,
as real models do), far below any physical part (a 1 g, 1 mm bead has ~1e-10 kg·m²)."""

SEVERITIES = ("error", "warning", "info")
"""Finding severities: an ``error`` makes ``urdfdyn inspect`` exit 1."""


@dataclass
class Finding:
    """One problem found. ``severity`` is ``error`` (exit 1), ``warning`` or ``info``."""

    severity: str
    code: str
    message: str
    link: str | None = None
    joint: str | None = None
    line: int | None = None

    def where(self) -> str:
        parts = []
        if self.link is not None:
            parts.append(f"link {self.link}")
        if self.joint is not None:
            parts.append(f"joint {self.joint}")
        if self.line is not None:
            parts.append(f"line {self.line}")
        return ", ".join(parts)


@dataclass
class InspectReport:
    """The result of :func:`inspect_urdf`.

    Attributes:
        source: what was inspected (path or robot name); ``path`` the URDF file.
        robot: the ``<robot name>``.
        root: the root link, or ``None``.
        links: per link: name, mass [kg], com [m] (link frame), inertia (3×3 about the COM in
            link-frame axes) [kg·m²], principal moments, line.
        joints: per joint: name, type, parent, child, origin xyz [m] / rpy [rad], axis, limits,
            mimic, line, depth in the tree.
        total_mass: sum of link masses [kg].
        findings: the :class:`Finding` list.
        floating_base: whether the robot is loaded with a free-flyer root (names only).
    """

    source: str
    path: str | None
    robot: str
    root: str | None = None
    links: list[dict] = field(default_factory=list)
    joints: list[dict] = field(default_factory=list)
    total_mass: float = 0.0
    findings: list[Finding] = field(default_factory=list)
    floating_base: bool = False

    @property
    def errors(self) -> list[Finding]:
        return [f for f in self.findings if f.severity == "error"]

    @property
    def warnings(self) -> list[Finding]:
        return [f for f in self.findings if f.severity == "warning"]

    @property
    def passed(self) -> bool:
        """True when there is no error (warnings allowed)."""
        return not self.errors

    def codes(self, severity: str | None = None) -> list[str]:
        return [f.code for f in self.findings if severity is None or f.severity == severity]

    def to_dict(self) -> dict:
        data = asdict(self)
        data["n_errors"], data["n_warnings"] = len(self.errors), len(self.warnings)
        data["passed"] = self.passed
        return _jsonable(data)

    def to_json(self, indent: int = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else str(x)  # NaN / inf as text: JSON has no such numbers
    if isinstance(x, np.integer):
        return int(x)
    return x


def lint_urdf(urdf, *, package_dirs=(), floating_base: bool = False,
              parsers: bool = True, meshes: bool = True) -> InspectReport:
    """Lint a screened :class:`~urdfdyn.model.urdf_text.UrdfText`.

    Args:
        urdf: the screened URDF.
        package_dirs: extra folders with the packages of ``package://`` meshes.
        floating_base: the robot gets a free-flyer root joint.
        parsers: also ask yourdfpy and Pinocchio whether they accept the file (errors if not).
        meshes: also check that every mesh file exists.
    """
    from .rules import _Linter

    linter = _Linter(urdf, package_dirs or (), floating_base)
    report = linter.run(meshes=meshes)
    if parsers and not report.errors:
        linter.parsers()
    report.findings = linter.findings
    return report


def inspect_urdf(source, *, package_dirs=None, floating_base: bool | None = None
                 ) -> InspectReport:
    """Inspect a URDF file or an example-robot-data robot name.

    ``floating_base`` ``None`` means: as the robot data says for a name, fixed for a file.

    Raises:
        InvalidUrdf: the file is missing, unsafe or malformed XML (with its line), or the name is
            unknown; everything else is a finding in the report.
    """
    from ..model.robot_data import is_robot_name, robot_entry
    from ..model.urdf_text import read_urdf

    if is_robot_name(source):
        entry = robot_entry(source)
        report = lint_urdf(read_urdf(entry.urdf),
                           package_dirs=list(package_dirs or []) + list(entry.package_dirs),
                           floating_base=entry.floating if floating_base is None
                           else bool(floating_base))
        report.source = source
        return report
    report = lint_urdf(read_urdf(source), package_dirs=package_dirs or (),
                       floating_base=bool(floating_base))
    report.source = os.fspath(source)
    return report
