"""Lint a URDF: the kinematic tree, masses and inertias, and everything Pinocchio accepts silently.

:func:`inspect_urdf` reads the screened XML itself (lxml, with line numbers), so it can report
broken files that a parser would reject or quietly repair. The rules are functions registered in
:mod:`urdfdyn.lint.registry` by their family modules (names, links, joints, tree, files); the
result is an :class:`~urdfdyn.lint.findings.InspectReport`. The schema codes (unknown elements
and attributes) are explained in :mod:`urdfdyn.lint.rules_schema`, the plausibility estimates
(the last seven codes, from the geometry) in :mod:`urdfdyn.lint.rules_plausibility`.

Codes: ``duplicate-link``, ``duplicate-joint``, ``missing-name``, ``missing-element``,
``dangling-joint``, ``multiple-parents``, ``multiple-roots``, ``no-root``, ``unreachable-link``,
``bad-joint-type``, ``bad-number``, ``non-finite``, ``negative-mass``, ``zero-mass``,
``inertia-not-positive-definite``, ``triangle-inequality``, ``singular-inertia``,
``no-inertial``, ``massless-subtree``, ``zero-axis``, ``non-unit-axis``, ``missing-limit``,
``bad-limit``, ``continuous-joint``, ``mimic-joint``, ``bad-mimic``, ``unsupported-joint``,
``missing-mesh``, ``mesh-outside``, ``no-moving-joints``, ``root-inertia``,
``massless-floating-base``, ``size-limit``,
``pinocchio-rejects``, ``pinocchio-differs``, ``yourdfpy-rejects``, ``unknown-element``,
``unknown-attribute``, ``extra-shape``, ``version-feature``, ``com-outside-geometry``,
``inertia-box-too-large``, ``implausible-density``, ``inertia-vs-geometry``,
``twin-links-differ``, ``geometry-volume-unknown``, ``plausibility-skipped``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from ..model.mimic import check_mimic_choice
from ..model.robot_names import is_robot_name, read_entry_urdf, robot_entry
from ..model.urdf_text import UrdfText, read_urdf

# the rule families: importing one registers its rules (registry.ordered() sets the run order)
from . import (  # noqa: F401
    rules_files,
    rules_joints,
    rules_links,
    rules_names,
    rules_plausibility,
    rules_schema,
    rules_tree,
)
from .context import LintContext
from .findings import INERTIA_ATOL, INERTIA_RTOL, Finding, InspectReport
from .registry import ordered

__all__ = ["Finding", "InspectReport", "inspect_urdf", "lint_urdf", "INERTIA_RTOL",
           "INERTIA_ATOL"]


def lint_urdf(urdf: UrdfText, *, package_dirs: Sequence[str] = (), floating_base: bool = False,
              parsers: bool = True, meshes: bool = True,
              mimic: str = "coupled") -> InspectReport:
    """Lint a screened :class:`~urdfdyn.model.urdf_text.UrdfText`.

    Args:
        urdf: the screened URDF.
        package_dirs: extra folders with the packages of ``package://`` meshes.
        floating_base: the robot gets a free-flyer root joint.
        parsers: also ask yourdfpy and Pinocchio whether they accept the file (errors if not;
            only asked when no other error was found).
        meshes: also check that every mesh file exists.
        mimic: ``"coupled"`` (mimic joints follow their master, as :func:`urdfdyn.load` builds
            them by default: a mimic Pinocchio cannot couple is an error) or ``"independent"``.

    Returns:
        The report: tables of links and joints, the root, the total mass and the findings.
    """
    ctx = LintContext.of(urdf, package_dirs or (), floating_base, check_mimic_choice(mimic))
    skip = {"meshes"} if not meshes else set()
    for rule in ordered():
        if rule.needs in skip:
            continue
        if rule.needs == "parsers" and (not parsers or ctx.has_errors):
            continue
        rule.check(ctx)
    links = [row.info for row in ctx.links]
    return InspectReport(source=urdf.where, path=urdf.path, robot=urdf.root.get("name") or "",
                         root=ctx.tree.root if ctx.tree is not None else None, links=links,
                         joints=[row.info for row in ctx.joints],
                         total_mass=float(sum(max(link["mass"], 0.0) for link in links)),
                         findings=ctx.findings, floating_base=bool(floating_base), mimic=mimic)


def inspect_urdf(source: str | os.PathLike, *, package_dirs: Sequence[str] | None = None,
                 floating_base: bool | None = None, mimic: str = "coupled",
                 xacro: bool | None = None, xacro_args=None) -> InspectReport:
    """Inspect a URDF file, a xacro file or an example-robot-data robot name.

    Args:
        source: a URDF path, a xacro path, or a robot name (``urdfdyn robots`` lists them).
        package_dirs: extra folders with the packages of ``package://`` meshes (and of xacro's
            ``$(find pkg)``).
        floating_base: ``None`` means: as the robot data says for a name, fixed for a file.
        xacro: read ``source`` as a xacro file (``None``: when its name ends in ``.xacro``); it
            is expanded (:func:`urdfdyn.model.xacro.expand_xacro`), then linted like a URDF
            file, the report's lines referring to the expanded text (its ``path`` says
            ``"FILE (expanded)"``).
        xacro_args: xacro arguments, ``{"prefix": "left_"}`` or ``["prefix:=left_"]``.
        mimic: ``"coupled"`` (default) or ``"independent"``, as in :func:`lint_urdf`.

    Raises:
        InvalidUrdf: the file is missing, unsafe or malformed XML (with its line), the xacro
            expansion fails (with the xacro file and line), or the name is unknown; everything
            else is a finding in the report.
    """
    from ..model.xacro import read_xacro, wants_xacro

    check_mimic_choice(mimic)
    if wants_xacro(source, xacro, xacro_args):
        urdf, _ = read_xacro(source, xacro_args, package_dirs=package_dirs)
        report = lint_urdf(urdf, package_dirs=package_dirs or (),
                           floating_base=bool(floating_base), mimic=mimic)
        report.source = os.fspath(source)
        return report
    if isinstance(source, str) and is_robot_name(source):
        entry = robot_entry(source)   # raises for a robot without a URDF
        report = lint_urdf(read_entry_urdf(entry),
                           package_dirs=list(package_dirs or []) + list(entry.package_dirs),
                           floating_base=entry.floating if floating_base is None
                           else bool(floating_base), mimic=mimic)
        report.source, report.cut = str(source), entry.cut
        return report
    report = lint_urdf(read_urdf(source), package_dirs=package_dirs or (),
                       floating_base=bool(floating_base), mimic=mimic)
    report.source = os.fspath(source)
    return report
