"""Turning an ``--engine`` spec into an engine: built-in names or a user's ``MODULE:ATTR``."""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys

from .engines.base import PROTOCOL_METHODS
from .errors import EngineError, UrdfDynError

__all__ = ["build_engine", "import_attribute", "BUILTIN_ENGINES"]

BUILTIN_ENGINES = ("lagrangian", "newton-euler")


def _is_engine(obj) -> bool:
    names = PROTOCOL_METHODS + ("compute_torques",)
    return not isinstance(obj, type) and any(callable(getattr(obj, n, None)) for n in names)


def import_attribute(spec: str):
    """Import ``MODULE:ATTR`` (MODULE a dotted name importable from the current folder, or a path
    to a ``.py`` file) and return the attribute.

    Raises:
        EngineError: malformed spec, module not importable, or attribute missing.
    """
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise EngineError(f"engine {spec!r} is not one of {', '.join(BUILTIN_ENGINES)} nor "
                          "MODULE:ATTR (e.g. mycode:MyDynamics)")
    try:
        if module_name.endswith(".py") or os.sep in module_name:
            if not os.path.isfile(module_name):
                raise EngineError(f"engine module file {module_name!r} does not exist")
            name = "urdfdyn_user_" + os.path.splitext(os.path.basename(module_name))[0]
            loc = importlib.util.spec_from_file_location(name, module_name)
            module = importlib.util.module_from_spec(loc)
            sys.modules[name] = module
            loc.loader.exec_module(module)
        else:
            if os.getcwd() not in sys.path and "" not in sys.path:
                sys.path.insert(0, os.getcwd())
            module = importlib.import_module(module_name)
    except EngineError:
        raise
    except Exception as exc:  # ImportError, SyntaxError, anything the user's module raises
        raise EngineError(f"cannot import module {module_name!r}: {type(exc).__name__}: "
                          f"{exc}") from None
    obj = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            public = sorted(n for n in dir(module) if not n.startswith("_"))
            raise EngineError(f"module {module_name!r} has no attribute {attr!r}; it has: "
                              f"{', '.join(public[:20]) or 'nothing public'}")
        obj = getattr(obj, part)
    return obj


def build_engine(spec: str, robot):
    """The engine named by ``spec`` for ``robot`` (a :class:`~urdfdyn.robot.Robot`).

    ``lagrangian`` and ``newton-euler`` are urdfdyn's planar engines; ``MODULE:ATTR`` is a user's
    engine object, or a class/factory called with the robot description: the
    :class:`~urdfdyn.arm.PlanarArm` recovered from the URDF.

    Raises:
        EngineError / InvalidUrdf: unknown engine, import failure, or a non-planar URDF.
    """
    from .arm import PlanarArm
    from .engines import LagrangianDynamics, NewtonEulerDynamics

    if spec in BUILTIN_ENGINES:
        try:
            arm = PlanarArm.from_urdf(robot.urdf)
        except UrdfDynError as exc:
            raise type(exc)(f"engine {spec!r} handles planar chains only: {exc}") from None
        return (LagrangianDynamics if spec == "lagrangian" else NewtonEulerDynamics)(arm)
    obj = import_attribute(spec)
    if _is_engine(obj):
        return obj
    if not callable(obj):
        raise EngineError(f"{spec} is neither an engine (no {', '.join(PROTOCOL_METHODS[:3])}, "
                          "...) nor a class or factory to call")
    description = PlanarArm.from_urdf(robot.urdf)
    try:
        engine = obj(description)
    except Exception as exc:
        raise EngineError(f"calling {spec}(arm) raised {type(exc).__name__}: {exc}") from None
    if not _is_engine(engine):
        raise EngineError(f"{spec}(arm) returned {type(engine).__name__}, which has none of the "
                          f"protocol methods ({', '.join(PROTOCOL_METHODS)})")
    return engine
