"""The engine registry: names -> factories, read by ``check``, ``simulate`` and every ``--engine``.

Adding an engine is one module plus one registry entry: write the engine (an
:class:`~urdfdyn.engines.base.Engine` subclass) in its own module under ``engines/`` and add one
:class:`EngineEntry` to :data:`ENGINES` below (or call :func:`register` at run time); the CLI's
choices and help texts follow.

A spec is a registered name (``auto``, ``lagrangian``, ``newton-euler``, ``tree``, ``pinocchio``)
or ``MODULE:ATTR``, a user's engine: an engine object, or a class or factory called with the
model description (the :class:`~urdfdyn.model.arm.PlanarArm` recovered from a planar-chain URDF,
else a :class:`~urdfdyn.engines.user.RobotDescription`), wrapped once into the contract
(:func:`~urdfdyn.engines.user.wrap_engine`). ``MODULE`` is a dotted name importable from the
current folder or a path to a ``.py`` file; neither changes ``sys.path`` nor leaves a module
behind in ``sys.modules`` for a file.

Engine modules (and numpy) are imported when an engine is built, not when this module is: the
CLI reads the names and help texts at start-up.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

from ..errors import EngineError, InvalidInput, UnsupportedJoint, UrdfDynError

if TYPE_CHECKING:
    from ..model.arm import PlanarArm
    from .base import Engine

__all__ = ["EngineEntry", "ENGINES", "build_engine", "engine_names", "engine_help", "register",
           "import_attribute", "auto_choice", "THREAD_ENGINES"]


@dataclass(frozen=True)
class EngineEntry:
    """One registered engine.

    Attributes:
        name: the ``--engine`` name.
        factory: ``(robot, **options) -> Engine`` for a :class:`~urdfdyn.model.robot.Robot`.
        help: one line for help texts.
        applies: ``robot -> bool``, whether the engine handles that robot (``None``: any).
    """

    name: str
    factory: Callable[..., Engine]
    help: str
    applies: Callable[[Any], bool] | None = None


# ---------------------------------------------------------------------------- the built-ins
def _pinocchio(robot: Any, **options: Any) -> Engine:
    from .pinocchio import PinocchioDynamics
    return PinocchioDynamics(robot, **options)


def _tree(robot: Any, **options: Any) -> Engine:
    from .tree import TreeDynamics  # mimic joints read as the robot was loaded (mimic=None)
    return TreeDynamics(robot, **options)


def _planar_arm(robot: Any, spec: str) -> PlanarArm:
    """The PlanarArm of ``robot``, or the reason it has none."""
    from ..model.arm import PlanarArm

    if robot.floating_base:
        raise UnsupportedJoint(f"engine {spec!r} handles fixed-base planar chains only; "
                               f"{robot.name} has a floating base (free-flyer root joint)",
                               joint="root_joint", path=robot.urdf.path)
    try:
        return PlanarArm.from_urdf(robot.urdf)
    except UrdfDynError as exc:   # the message has the place; the attributes keep it too
        error = type(exc)(f"engine {spec!r} handles planar chains only: {exc}")
        error.path, error.line, error.link, error.joint = exc.path, exc.line, exc.link, exc.joint
        raise error from None


def _is_planar(robot: Any) -> bool:
    try:
        _planar_arm(robot, "auto")
    except UrdfDynError:
        return False
    return True


def _planar_factory(spec: str, module: str, cls: str) -> Callable[..., Engine]:
    def factory(robot: Any, **options: Any) -> Engine:
        from .base import ModelIdentity
        arm = _planar_arm(robot, spec)
        engine_cls: Callable[..., Engine] = getattr(importlib.import_module(module, __package__),
                                                    cls)
        identity = ModelIdentity(name=robot.name, source=str(robot.source),
                                 urdf_sha256=robot.sha256,
                                 joint_units=tuple(robot.velocity_units))
        return engine_cls(arm, joint_names=tuple(robot.dof_names), identity=identity, **options)
    return factory


def auto_choice(robot: Any) -> tuple[str, str]:
    """The engine ``auto`` builds for ``robot``, and why.

    Returns:
        ``(name, reason)``: ``("lagrangian", "a planar chain")``, ``("tree", "a floating base")``
        or ``("tree", "not a planar chain (joint 'elbow' axis is (1, 0, 0); planar arms use
        (0, -1, 0))")``; the CLI prints
        it, so a model that stops being a planar chain (an unknown ``<axsi>`` element leaves the
        default axis) never switches engine silently.
    """
    from ..model.arm import PlanarArm

    if robot.floating_base:
        return "tree", "a floating base"
    try:
        PlanarArm.from_urdf(robot.urdf)
    except UrdfDynError as exc:
        text = str(exc)
        for prefix in (f"{exc.path}:{exc.line}: ", f"{exc.path}: ", f"line {exc.line}: ",
                       "not a urdfdyn planar chain: "):
            text = text.removeprefix(prefix)
        return "tree", f"not a planar chain ({text})"
    return "lagrangian", "a planar chain"


def _auto(robot: Any, **options: Any) -> Engine:
    """The hand-written Lagrangian for a planar chain, the tree engine otherwise."""
    name, _ = auto_choice(robot)
    return ENGINES[name].factory(robot, **options)


ENGINES: dict[str, EngineEntry] = {entry.name: entry for entry in (
    EngineEntry("auto", _auto, "lagrangian for a planar chain, tree otherwise (floating bases "
                "too)"),
    EngineEntry("lagrangian", _planar_factory("lagrangian", ".lagrangian", "LagrangianDynamics"),
                "urdfdyn's closed-form Lagrangian (planar chains)", _is_planar),
    EngineEntry("newton-euler", _planar_factory("newton-euler", ".newton_euler",
                                                "NewtonEulerDynamics"),
                "urdfdyn's recursive Newton-Euler (planar chains)", _is_planar),
    EngineEntry("tree", _tree, "urdfdyn's own tree engine (RNEA/CRBA), fixed or floating base"),
    EngineEntry("pinocchio", _pinocchio, "Pinocchio's CRBA/RNEA/ABA (the reference)"),
)}
"""The registered engines, in help order."""

USER_SPEC = "MODULE:ATTR"


def register(entry: EngineEntry) -> None:
    """Add (or replace) an engine; :func:`build_engine` and the CLI accept it from then on."""
    ENGINES[entry.name] = entry


def engine_names() -> tuple[str, ...]:
    """The registered engine names, in help order (``MODULE:ATTR`` is accepted besides)."""
    return tuple(ENGINES)


def engine_help() -> str:
    """The choices for ``--engine`` help texts and messages.

    For example ``"auto, lagrangian, newton-euler, tree, pinocchio, or MODULE:ATTR (a user's
    engine)"``.
    """
    return f"{', '.join(ENGINES)}, or {USER_SPEC} (a user's engine)"


THREAD_ENGINES = ("pinocchio", "newton-euler")
"""Engines built with a ``threads`` option (their batched forward dynamics on k threads)."""


def build_engine(spec: str, robot: Any, **options: Any) -> Engine:
    """The engine named by ``spec`` for ``robot`` (a :class:`~urdfdyn.model.robot.Robot`).

    Args:
        spec: a registered name (:func:`engine_names`) or ``MODULE:ATTR``.
        robot: the loaded robot.
        **options: passed to a registered engine's factory (e.g. ``gravity``).

    Raises:
        EngineError: unknown name, import failure, or a user object without protocol methods.
        InvalidInput: ``threads`` for an engine without that option (see
            :data:`THREAD_ENGINES`).
        InvalidUrdf / UnsupportedJoint: a robot the engine cannot handle (non-planar for the
            planar engines, floating base).
    """
    entry = ENGINES.get(spec)
    if entry is not None and "threads" in options:
        name, why = auto_choice(robot) if spec == "auto" else (spec, "")
        if name not in THREAD_ENGINES:
            picked = f" (what 'auto' builds for {robot.name}: {why})" if spec == "auto" else ""
            raise InvalidInput(f"threads= applies to the engines {', '.join(THREAD_ENGINES)}; "
                               f"engine {name!r}{picked} has no threads option")
    if entry is not None:
        return entry.factory(robot, **options)
    if ":" not in spec:
        raise EngineError(f"engine {spec!r} is not one of {engine_help()}")
    return _user_engine(spec, robot)


def _has_protocol(obj: object) -> bool:
    from .base import PROTOCOL_METHODS
    names = PROTOCOL_METHODS + ("compute_torques",)
    return not isinstance(obj, type) and any(callable(getattr(obj, n, None)) for n in names)


def _user_engine(spec: str, robot: Any) -> Engine:
    from ..model.arm import PlanarArm
    from .base import PROTOCOL_METHODS, Engine
    from .user import describe_robot, wrap_engine

    obj = import_attribute(spec)
    if not _has_protocol(obj):
        if not callable(obj):
            raise EngineError(f"{spec} is neither an engine (no "
                              f"{', '.join(PROTOCOL_METHODS[:3])}, ...) nor a class or factory "
                              "to call")
        description = describe_robot(robot)
        what = "arm" if isinstance(description, PlanarArm) else "description"
        from ._user_calls import call_user
        obj = call_user(obj, f"calling {spec}({what})", description)
        if not _has_protocol(obj):
            raise EngineError(f"{spec}({what}) returned {type(obj).__name__}, which has none of "
                              f"the protocol methods ({', '.join(PROTOCOL_METHODS)})")
    if isinstance(obj, Engine):
        return obj
    return wrap_engine(obj, robot)


# ---------------------------------------------------------------------------- MODULE:ATTR
def _load_file(path: str) -> ModuleType:
    """Execute a ``.py`` file as a fresh module.

    ``sys.modules`` holds it only while it runs (dataclasses and pickling look the module up
    there).
    """
    name = f"urdfdyn_user_{os.path.splitext(os.path.basename(path))[0]}_{id(path):x}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise EngineError(f"cannot import {path!r} as a Python module")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    finally:
        sys.modules.pop(name, None)
    return module


def _module_file_error(message: str, *, path: str) -> EngineError:
    return EngineError(f"engine module file {path!r}: {message}", path=path)


def _load_dotted(name: str) -> ModuleType:
    """Import ``name`` as installed, or else from the current folder (``sys.path`` untouched)."""
    top = name.partition(".")[0]
    if top in sys.modules or importlib.util.find_spec(top) is not None:
        return importlib.import_module(name)
    spec = importlib.machinery.PathFinder.find_spec(top, [os.getcwd()])
    if spec is None or spec.loader is None:
        raise ModuleNotFoundError(f"No module named {top!r} (looked in {os.getcwd()} and "
                                  "sys.path)")
    package = importlib.util.module_from_spec(spec)
    sys.modules[top] = package
    try:
        spec.loader.exec_module(package)
        return importlib.import_module(name)
    except BaseException:
        sys.modules.pop(top, None)
        raise


def import_attribute(spec: str) -> Any:
    """Import ``MODULE:ATTR`` and return the attribute (see the module docstring).

    Raises:
        EngineError: malformed spec, module not importable, or attribute missing.
    """
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise EngineError(f"engine {spec!r} is not one of {engine_help()} (e.g. "
                          "mycode:MyDynamics)")
    try:
        if module_name.endswith(".py") or os.sep in module_name:
            from .._util.inputs import require_regular
            # a FIFO or device would block the import: refused before it is opened
            require_regular(module_name, what="a Python (.py) engine module file",
                            error=_module_file_error)
            module = _load_file(module_name)
        else:
            module = _load_dotted(module_name)
    except (EngineError, KeyboardInterrupt):
        raise
    except BaseException as exc:  # ImportError, SyntaxError, sys.exit(), anything it raises
        from ._user_calls import user_location
        what = f"{type(exc).__name__}: {exc}"
        if isinstance(exc, SystemExit):
            what = (f"it called sys.exit({exc.code!r}) (SystemExit) while being imported; an "
                    "engine module must not exit the program")
        files = (os.path.abspath(module_name),) if module_name.endswith(".py") else ()
        raise EngineError(f"cannot import module {module_name!r}: {what}"
                          f"{user_location(exc, files)}") from exc
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            public = sorted(n for n in dir(module) if not n.startswith("_"))
            raise EngineError(f"module {module_name!r} has no attribute {attr!r}; it has: "
                              f"{', '.join(public[:20]) or 'nothing public'}")
        obj = getattr(obj, part)
    return obj
