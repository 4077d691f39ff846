"""Two versions of a URDF compared: :func:`diff_urdfs` -> :class:`~urdfdyn.diff.report.DiffReport`.

First the structure, link by link and joint by joint matched by name
(:mod:`urdfdyn.diff.structure`), then the dynamics at seeded random states of the common joints
(:mod:`urdfdyn.diff.numeric`). Each side is loaded like every urdfdyn input (:func:`urdfdyn.load`:
a URDF file, a xacro file, a robot name), without geometry (meshes are not needed).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ..errors import InvalidInput
from .numeric import common_dofs, numeric_rows, sample_states
from .props import read_props
from .report import DiffReport
from .structure import ATOL, RTOL, structural_changes

__all__ = ["diff_urdfs", "DEFAULT_SAMPLES"]

DEFAULT_SAMPLES = 100
"""Random states drawn by default."""


def _load(source: Any, xacro: bool | None, xacro_args: list[str], **options: Any):
    from ..model.robot import Robot, load
    from ..model.xacro import wants_xacro

    if isinstance(source, Robot):
        return source
    is_xacro = wants_xacro(source, xacro, None) if isinstance(source, (str, os.PathLike)) \
        else False
    return load(source, geometry=False, xacro=xacro,
                xacro_args=xacro_args if is_xacro else None, **options)


def diff_urdfs(a: Any, b: Any, *, samples: int = DEFAULT_SAMPLES, seed: int = 0,
               package_dirs=None, floating_base: bool | None = None, mimic: str = "coupled",
               xacro: bool | None = None, xacro_args=None) -> DiffReport:
    """The dynamics difference from robot ``a`` to robot ``b``.

    Args:
        a: the old version: a URDF or xacro file, a robot name or a
            :class:`~urdfdyn.model.robot.Robot`.
        b: the new version (the same kinds).
        samples: how many random states [count, >= 0].
        seed: the seed of ``numpy.random.default_rng``.
        package_dirs: as in :func:`urdfdyn.load`, for both.
        floating_base: as in :func:`urdfdyn.load`, for both.
        mimic: as in :func:`urdfdyn.load`, for both.
        xacro: read both as xacro (``None``: a file whose name ends in ``.xacro``).
        xacro_args: xacro arguments, given to the side(s) read as xacro.

    Returns:
        The report: structural changes with both lines, and the numeric rows.

    Raises:
        InvalidUrdf: either side cannot be loaded (its file and line).
        InvalidInput: ``samples`` negative, or xacro arguments but no side is xacro.
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise InvalidInput(f"samples must be a whole number >= 0, got {samples!r}")
    args = list(xacro_args or [])
    if isinstance(xacro_args, dict):
        args = [f"{k}:={v}" for k, v in xacro_args.items()]
    sides = [s for s in (a, b) if isinstance(s, (str, os.PathLike))]
    from ..model.xacro import wants_xacro
    if args and not any(wants_xacro(s, xacro, None) for s in sides):
        raise InvalidInput("xacro arguments (--xacro-arg) were given but neither side is read as "
                           "a xacro file; add --xacro (xacro=True) if they are")
    options = {"package_dirs": package_dirs, "floating_base": floating_base, "mimic": mimic}
    robot_a = _load(a, xacro, args, **options)
    robot_b = _load(b, xacro, args, **options)
    props_a, props_b = read_props(robot_a.urdf), read_props(robot_b.urdf)
    common = common_dofs(robot_a, robot_b)
    notes: list[str] = []
    if common.only_a or common.only_b:
        notes.append("the models have different degrees of freedom: compared on the "
                     f"{len(common.names)} common one(s); held at 0: "
                     + "; ".join(f"only in {side}: {', '.join(names)}" for side, names in
                                 (("A", common.only_a), ("B", common.only_b)) if names))
    if robot_a.floating_base != robot_b.floating_base:
        notes.append("one model has a floating base and the other does not")
    q, dq = sample_states(common, props_a, props_b, samples, np.random.default_rng(seed), notes)
    return DiffReport(
        a=str(getattr(a, "source", a)), b=str(getattr(b, "source", b)),
        changes=structural_changes(props_a, props_b),
        rows=numeric_rows(robot_a, robot_b, common, q, dq),
        common=list(common.names), only_a=list(common.only_a), only_b=list(common.only_b),
        samples=samples, seed=seed, tolerance={"rtol": RTOL, "atol": ATOL}, notes=notes)
