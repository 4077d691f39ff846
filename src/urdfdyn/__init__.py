"""urdfdyn: rigid-body robot dynamics from URDF, cross-validated against Pinocchio.

Notation: ``M(q)`` joint-space inertia, ``C(q, dq)`` Coriolis/centrifugal matrix (only ``C·dq`` is
unique), ``g(q)`` generalized gravity, ``tau`` joint torques; ``nq``/``nv`` are Pinocchio's
configuration/velocity sizes. Public functions take joint angles (nv numbers).

The public API is the names in ``__all__``; everything else lives in the subpackages
(:mod:`urdfdyn.model`, :mod:`urdfdyn.lint`, :mod:`urdfdyn.engines`, :mod:`urdfdyn.check`,
:mod:`urdfdyn.sim`, :mod:`urdfdyn.viz`; :mod:`urdfdyn.symbolic` needs sympy). Robots, runs and
reports display themselves in Jupyter (``_repr_html_``); ``show(robot, traj)`` asks for it.
Names are imported on first use, so ``import urdfdyn`` and ``urdfdyn --help`` stay fast; the
``TYPE_CHECKING`` block below lets type checkers and IDEs see them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from . import errors
from ._version import __version__
from .errors import UrdfDynError

if TYPE_CHECKING:
    from . import symbolic
    from .check.crosscheck import crosscheck
    from .check.formula_check import check_formula
    from .check.report import CrosscheckReport
    from .engines.base import Engine
    from .engines.base_conventions import in_base_convention
    from .engines.description import RobotDescription
    from .engines.lagrangian import LagrangianDynamics
    from .engines.newton_euler import NewtonEulerDynamics
    from .engines.pinocchio import PinocchioDynamics
    from .engines.registry import build_engine
    from .engines.tree import TreeDynamics
    from .lint.inspect import inspect_urdf
    from .model.arm import Link, PlanarArm
    from .model.robot import Robot, load
    from .sim import controllers
    from .sim.batch_simulator import simulate_batch
    from .sim.compare import compare_controllers
    from .sim.simulator import simulate
    from .sim.trajectory import Trajectory
    from .viz.html_export import export_html
    from .viz.live import play
    from .viz.show import show

_LAZY = {
    "load": "model.robot", "Robot": "model.robot",
    "Link": "model.arm", "PlanarArm": "model.arm",
    "inspect_urdf": "lint.inspect",
    "Engine": "engines.base", "build_engine": "engines.registry",
    "PinocchioDynamics": "engines.pinocchio", "LagrangianDynamics": "engines.lagrangian",
    "NewtonEulerDynamics": "engines.newton_euler", "TreeDynamics": "engines.tree",
    "RobotDescription": "engines.description", "in_base_convention": "engines.base_conventions",
    "crosscheck": "check.crosscheck", "CrosscheckReport": "check.report",
    "check_formula": "check.formula_check",
    "simulate": "sim.simulator", "simulate_batch": "sim.batch_simulator",
    "Trajectory": "sim.trajectory",
    "compare_controllers": "sim.compare", "controllers": "sim.controllers",
    "export_html": "viz.html_export", "play": "viz.live", "show": "viz.show",
    "symbolic": "symbolic",
}
"""Public name -> the module (relative to this package) that defines it."""

_SUBMODULES = {"controllers", "symbolic"}
"""Public names that are modules themselves (``ud.controllers.pd_gravity``, ``ud.symbolic``)."""

__all__ = [
    "__version__", "errors", "UrdfDynError",
    "load", "Robot", "Link", "PlanarArm", "inspect_urdf",
    "Engine", "build_engine", "PinocchioDynamics", "LagrangianDynamics", "NewtonEulerDynamics",
    "TreeDynamics", "RobotDescription", "in_base_convention",
    "crosscheck", "CrosscheckReport", "check_formula",
    "simulate", "simulate_batch", "Trajectory", "compare_controllers", "controllers",
    "export_html", "play", "show", "symbolic",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'urdfdyn' has no attribute {name!r}; the public names are: "
                             f"{', '.join(__all__)}")
    imported = importlib.import_module(f".{module}", __name__)
    value = imported if name in _SUBMODULES else getattr(imported, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
