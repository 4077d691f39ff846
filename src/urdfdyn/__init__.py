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
    "Link": "arm", "PlanarArm": "arm", "PRESETS": "arm",
    "Robot": "robot", "load": "robot",
    "Dynamics": "engines.base", "PROTOCOL_METHODS": "engines.base",
    "PinocchioDynamics": "engines.pinocchio",
    "LagrangianDynamics": "engines.lagrangian",
    "NewtonEulerDynamics": "engines.newton_euler",
    "crosscheck": "crosscheck", "DEFAULT_TOLERANCES": "crosscheck",
    "CrosscheckReport": "report", "Row": "report",
    "read_urdf": "urdf_io",
    "simulate": "simulator", "Trajectory": "trajectory",
    "Integrator": "integrators", "INTEGRATORS": "integrators",
    "zero_torque": "controllers", "gravity_compensation": "controllers",
    "pd_gravity": "controllers", "computed_torque": "controllers", "min_jerk": "controllers",
    "energy_audit": "energy", "torque_audit": "energy",
    "compare_controllers": "compare", "run_demo": "demo",
    "build_frames": "viewer", "Frames": "viewer", "export_html": "viewer", "play": "viewer",
    "LiveViewer": "viewer",
    "run_bench": "bench", "BenchResult": "bench",
    "TreeDynamics": "engines.tree", "RobotDescription": "user_engine",
    "inspect_urdf": "lint", "InspectReport": "lint", "Finding": "lint",
    "check_meshes": "robot_data", "robot_entries": "robot_data",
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
