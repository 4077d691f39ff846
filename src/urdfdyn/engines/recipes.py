"""urdfdyn's engines pickled as recipes: the class and what it was built from, rebuilt on arrival.

A process that unpickles an engine (a dask worker, :mod:`urdfdyn.sim.cluster`) builds it again by
calling its class with the arguments it was built from, never from its C++ objects or caches:

* :class:`~urdfdyn.engines.pinocchio.PinocchioDynamics`: the robot (pickled as its URDF text and
  load options, :mod:`urdfdyn.model.robot_recipe`), ``gravity`` and ``threads``; the SHA-256 of
  the engine's ``pin.Model`` travels too, so a model changed after it was built is refused on
  arrival (``pin.ModelPool`` does not pickle; ``pin.Model`` does, but is not sent);
* :class:`~urdfdyn.engines.tree.TreeDynamics`: the robot, ``gravity``, its mimic choice;
* the coupled-mimic tree engine: the tree engine of every joint and the robot;
* the planar engines (Lagrangian, Newton–Euler): the arm, its joint names and identity (and
  Newton–Euler's ``threads``).

A class defined outside urdfdyn that derives from one of these with its own ``__init__`` is
pickled the default way (its ``__dict__``). :func:`check_sendable` tells, before anything is sent,
whether an engine (a user's ``MODULE:ATTR`` too) pickles, and names what does not.

Each engine class names its recipe in one line at its end: ``__reduce_ex__ = rebuilt_from(...)``.
"""

from __future__ import annotations

import pickle
from collections.abc import Callable
from typing import Any, SupportsIndex

from ..errors import EngineError, InvalidModel

__all__ = ["rebuilt_from", "pinocchio_arguments", "tree_arguments", "coupled_arguments",
           "planar_arguments", "pinocchio_digest", "check_sendable", "portable_dumps"]

Arguments = tuple[tuple[Any, ...], dict[str, Any]]
"""Positional and keyword arguments of the engine's class."""

Reduced = str | tuple[Any, ...]
"""What ``__reduce_ex__`` returns."""


def rebuilt_from(arguments: Callable[[Any], Arguments | None],
                 digest: Callable[[Any], str] | None = None
                 ) -> Callable[[Any, SupportsIndex], Reduced]:
    """A ``__reduce_ex__`` that pickles an engine as ``(class, arguments(engine))``.

    Args:
        arguments: ``engine -> (args, kwargs)`` to call the class with, or ``None`` for the
            default pickling (e.g. a tree engine built from URDF text, which keeps no robot).
        digest: ``engine -> str``, a fingerprint compared after the rebuild (a mismatch raises
            :class:`~urdfdyn.errors.InvalidModel`).
    """
    def __reduce_ex__(self: Any, protocol: SupportsIndex) -> Reduced:
        cls = type(self)
        recipe = arguments(self) if _own_constructor(cls, __reduce_ex__) else None
        if recipe is None:   # object's own reduction: __dict__ as state
            return object.__reduce_ex__(self, protocol)
        args, kwargs = recipe
        return _construct, (cls, args, kwargs, None if digest is None else digest(self), digest)
    return __reduce_ex__


def _own_constructor(cls: type, hook: object) -> bool:
    """Whether every ``__init__`` from ``cls`` up to the class that set ``hook`` is urdfdyn's."""
    for klass in cls.__mro__:
        if "__init__" in vars(klass) and not klass.__module__.startswith("urdfdyn."):
            return False
        if vars(klass).get("__reduce_ex__") is hook:
            return True
    return False


def _construct(cls: type, args: tuple[Any, ...], kwargs: dict[str, Any], expected: str | None,
               digest: Callable[[Any], str] | None) -> Any:
    """``cls(*args, **kwargs)``, its fingerprint checked against the sender's."""
    engine = cls(*args, **kwargs)
    if digest is not None and digest(engine) != expected:
        raise InvalidModel(f"{cls.__name__} of {engine.identity.name!r}: its model was changed "
                           "after the engine was built (or this process runs another "
                           "Pinocchio), so it cannot be rebuilt from its robot; build a new "
                           "engine from the changed URDF")
    return engine


# ---------------------------------------------------------------------------- the recipes
def pinocchio_arguments(engine: Any) -> Arguments:
    """PinocchioDynamics: the robot, ``gravity`` [m/s²] and ``threads``."""
    return (engine.robot,), {"gravity": engine.gravity, "threads": engine.threads}


def pinocchio_digest(engine: Any) -> str:
    """SHA-256 of the engine's ``pin.Model`` (its gravity included)."""
    from ..model.robot_recipe import model_digest
    return model_digest(engine.model)


def tree_arguments(engine: Any) -> Arguments | None:
    """TreeDynamics: the robot, ``gravity`` [m/s²], mimic joints free (``None``: no robot kept).

    A tree engine is coupled only through the coupled-mimic class, so a plain one always has
    its mimic joints (if any) free: ``mimic="independent"`` builds exactly it.
    """
    if engine.robot is None:
        return None
    return (engine.robot,), {"gravity": engine.gravity, "mimic": "independent"}


def coupled_arguments(engine: Any) -> Arguments:
    """The coupled-mimic tree engine: the tree engine of every joint, and the coupled robot."""
    return (engine.full,), {"robot": engine.robot}


def planar_arguments(engine: Any) -> Arguments:
    """A planar engine: its PlanarArm, joint names, identity (and Newton–Euler's ``threads``)."""
    kwargs = {"joint_names": engine._names, "identity": engine._identity}
    if getattr(engine, "threads", None) is not None:   # Newton–Euler's compiled batch
        kwargs["threads"] = engine.threads
    return (engine.arm,), kwargs


# ---------------------------------------------------------------------------- sending
def portable_dumps(obj: object) -> bytes:
    """``obj`` pickled as dask sends it: ``pickle``, else ``cloudpickle`` (classes by value).

    Raises:
        Exception: whatever both picklers raise (see :func:`check_sendable` for a clear one).
    """
    try:
        return pickle.dumps(obj, protocol=5)
    except Exception:
        import cloudpickle  # installed with dask: pickles functions and classes by value
        return bytes(cloudpickle.dumps(obj, protocol=5))


def check_sendable(engine: object, what: str = "the engine") -> None:
    """Pickle ``engine`` and unpickle it here, as a worker would; raise a clear error if not.

    Raises:
        EngineError: ``engine`` (or the part named in the message, e.g. ``wrapped.lock``) cannot
            be pickled, or cannot be rebuilt from what was pickled.
    """
    name = type(engine).__name__
    try:
        data = portable_dumps(engine)
    except Exception as exc:
        where = _unpicklable_part(engine)
        part = f": {where}" if where else ""
        raise EngineError(f"{what} ({name}) cannot be sent to the workers{part} cannot be "
                          f"pickled ({type(exc).__name__}: {exc}); give it picklable "
                          "attributes or a __reduce__ that rebuilds it") from exc
    try:
        pickle.loads(data)
    except Exception as exc:
        raise EngineError(f"{what} ({name}) pickles but cannot be rebuilt from its pickle: "
                          f"{type(exc).__name__}: {exc}") from exc


def _unpicklable_part(obj: object, depth: int = 3) -> str | None:
    """The dotted name and type of the first attribute of ``obj`` that does not pickle.

    Followed down at most ``depth`` attribute levels (a loop: the deepest such attribute found).
    """
    found, prefix = None, ""
    for _ in range(depth):
        state = getattr(obj, "__dict__", None)
        if not isinstance(state, dict):
            break
        bad = next(((key, value) for key, value in state.items() if not _pickles(value)), None)
        if bad is None:
            break
        key, obj = bad
        found = f"attribute {prefix}{key} ({type(obj).__name__})"
        prefix = f"{prefix}{key}."
    return found


def _pickles(value: object) -> bool:
    try:
        portable_dumps(value)
    except Exception:
        return False
    return True
