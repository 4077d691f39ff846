"""urdfdyn: rigid-body robot dynamics from URDF, cross-validated against Pinocchio.

Notation: ``M(q)`` joint-space inertia, ``C(q, dq)`` Coriolis/centrifugal matrix (only ``C·dq`` is
unique), ``g(q)`` generalized gravity, ``tau`` joint torques; ``nq``/``nv`` are Pinocchio's
configuration/velocity sizes. Public functions take joint angles (nv numbers).

Heavy submodules are imported on first use, so ``import urdfdyn`` and ``urdfdyn --help`` are fast.
"""

from __future__ import annotations

import importlib

from ._version import __version__
from .errors import (EngineError, InvalidInput, InvalidModel, InvalidTrajectory, InvalidUrdf,
                     SimulationDiverged, UnsupportedJoint, UrdfDynError)

_LAZY = {
    "Link": "model.arm", "PlanarArm": "model.arm", "PRESETS": "model.arm",
    "Robot": "model.robot", "load": "model.robot",
    "Dynamics": "engines.base", "PROTOCOL_METHODS": "engines.base",
    "PinocchioDynamics": "engines.pinocchio",
    "LagrangianDynamics": "engines.lagrangian",
    "NewtonEulerDynamics": "engines.newton_euler",
    "crosscheck": "check.crosscheck", "DEFAULT_TOLERANCES": "check.crosscheck",
    "CrosscheckReport": "check.report", "Row": "check.report",
    "read_urdf": "model.urdf_text",
    "simulate": "sim.simulator", "Trajectory": "sim.trajectory",
    "Integrator": "sim.integrators", "INTEGRATORS": "sim.integrators",
    "zero_torque": "sim.controllers", "gravity_compensation": "sim.controllers",
    "pd_gravity": "sim.controllers", "computed_torque": "sim.controllers", "min_jerk": "sim.controllers",
    "energy_audit": "sim.audits", "torque_audit": "sim.audits",
    "compare_controllers": "sim.compare", "run_demo": "demo",
    "build_frames": "viz", "Frames": "viz", "export_html": "viz", "play": "viz",
    "LiveViewer": "viz",
    "run_bench": "bench", "BenchResult": "bench",
    "TreeDynamics": "engines.tree", "RobotDescription": "engines.user",
    "inspect_urdf": "lint.inspect", "InspectReport": "lint.inspect", "Finding": "lint.inspect",
    "check_meshes": "model.meshes", "robot_entries": "model.robot_names",
}

__all__ = ["__version__", "UrdfDynError", "InvalidModel", "InvalidUrdf", "UnsupportedJoint",
           "InvalidInput", "EngineError", "InvalidTrajectory", "SimulationDiverged", *_LAZY]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'urdfdyn' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
