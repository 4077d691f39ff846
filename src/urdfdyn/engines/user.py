"""Turning an ``--engine`` spec into an engine: built-in names or a user's ``MODULE:ATTR``."""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys
from dataclasses import dataclass, field

from .base import PROTOCOL_METHODS
from ..errors import EngineError, UnsupportedJoint, UrdfDynError

__all__ = ["build_engine", "import_attribute", "BUILTIN_ENGINES", "RobotDescription",
           "describe_robot"]

BUILTIN_ENGINES = ("auto", "lagrangian", "newton-euler", "tree")


@dataclass(eq=False)
class RobotDescription:
    """What a user's engine factory receives for a URDF that is not a urdfdyn planar arm.

    ``urdfdyn check SOURCE --engine MODULE:ATTR`` calls ``ATTR(description)``; a planar-chain URDF
    gives a :class:`~urdfdyn.model.arm.PlanarArm` instead (``links[i].mass``, ``.length``, ...).

    Attributes:
        robot: the loaded :class:`~urdfdyn.model.robot.Robot` (``robot.model`` is Pinocchio's model).
        urdf: the URDF as yourdfpy's data model (``urdf.robot.links``, ``urdf.robot.joints``:
            each joint's ``type``, ``parent``, ``child``, ``origin`` (4×4), ``axis``; each link's
            ``inertial.mass``, ``.inertia`` (3×3 about the COM), ``.origin`` (4×4)).
        joint_names: one name per velocity, in the reference's order (the joint names; a free
            flyer's six are ``root_joint.vx`` ... ``root_joint.wz``); the engine's arrays use this
            order, or the engine sets its own ``joint_names``, mapped by name.
        n_dof: number of joint velocities (nv).
        gravity: magnitude of gravity along −z [m/s²].
        floating_base: whether the robot has a free-flyer root joint (its first 6 velocities).
    """

    robot: object
    urdf: object
    joint_names: tuple[str, ...]
    n_dof: int
    gravity: float = 9.81
    floating_base: bool = False
    source: str = field(default="")

    def __repr__(self) -> str:
        return (f"RobotDescription({self.robot.name!r}, n_dof={self.n_dof}, "
                f"floating_base={self.floating_base})")


def describe_robot(robot, gravity: float = 9.81):
    """The description a factory receives: the :class:`~urdfdyn.model.arm.PlanarArm` for a planar
    chain, else a :class:`RobotDescription`."""
    from ..model.arm import PlanarArm

    if not robot.floating_base:
        try:
            return PlanarArm.from_urdf(robot.urdf, gravity=gravity)
        except UrdfDynError:
            pass
    return RobotDescription(robot=robot, urdf=robot.urdf.to_yourdfpy(),
                            joint_names=tuple(robot.dof_names), n_dof=int(robot.nv),
                            gravity=float(gravity), floating_base=bool(robot.floating_base),
                            source=str(robot.source))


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
    """The engine named by ``spec`` for ``robot`` (a :class:`~urdfdyn.model.robot.Robot`).

    ``auto`` picks ``lagrangian`` for a planar chain and ``tree`` otherwise;
    ``lagrangian`` and ``newton-euler`` are urdfdyn's planar engines, ``tree`` its general
    fixed-base tree engine (:class:`~urdfdyn.engines.tree.TreeDynamics`); ``MODULE:ATTR`` is a
    user's engine object, or a class/factory called with the robot description: the
    :class:`~urdfdyn.model.arm.PlanarArm` recovered from a planar-chain URDF, else a
    :class:`RobotDescription`.

    Raises:
        EngineError / InvalidUrdf / UnsupportedJoint: unknown engine, import failure, a robot the
            built-in engine cannot handle (non-planar for the planar engines, floating base).
    """
    from ..model.arm import PlanarArm
    from . import LagrangianDynamics, NewtonEulerDynamics

    if spec == "auto":   # the hand-written Lagrangian for a planar chain, the tree engine else
        try:
            if not robot.floating_base:
                return LagrangianDynamics(PlanarArm.from_urdf(robot.urdf))
        except UrdfDynError:
            pass
        spec = "tree"
    if spec == "tree":
        from .tree import TreeDynamics
        # the reference (Pinocchio built without mimic support) moves mimic joints freely; the
        # tree engine does the same so both read the URDF alike (`urdfdyn inspect` warns)
        return TreeDynamics(robot, mimic="independent")
    if spec in BUILTIN_ENGINES:
        if robot.floating_base:
            raise UnsupportedJoint(f"engine {spec!r} handles fixed-base planar chains only; "
                                   f"{robot.name} has a floating base (free-flyer root joint)",
                                   joint="root_joint", path=robot.urdf.path)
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
    description = describe_robot(robot)
    what = "arm" if isinstance(description, PlanarArm) else "description"
    try:
        engine = obj(description)
    except Exception as exc:
        raise EngineError(f"calling {spec}({what}) raised {type(exc).__name__}: {exc}") from None
    if not _is_engine(engine):
        raise EngineError(f"{spec}({what}) returned {type(engine).__name__}, which has none of "
                          f"the protocol methods ({', '.join(PROTOCOL_METHODS)})")
    return engine
