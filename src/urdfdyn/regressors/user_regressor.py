"""A user's regressor, loaded from ``MODULE:ATTR`` and called batched or one state at a time.

The protocol (what ``urdfdyn check --engine mycode.py:MyRegressor --regressor`` accepts):

* an object with a method ``regressor(q, dq, ddq)`` returning Y of shape (n, p) for one state
  (joint angles q [rad], dq [rad/s], ddq [rad/s²], each (n,), in the URDF's joint order), or
  (B, n, p) for a batch (B, n) (tried once, then one state at a time if it does not work);
* or a class or factory called with the model description (the
  :class:`~urdfdyn.model.arm.PlanarArm` of a planar chain, else a
  :class:`~urdfdyn.engines.description.RobotDescription`) that returns such an object;
* optionally ``parameter_names``: the p column names (a sequence of strings, or a method
  returning one), each a name or a label of
  :func:`~urdfdyn.regressors.parameter_vector.parameters` (``mcx_link2`` or ``m2·c2x``;
  the ASCII ``m2*c2x`` is read as ``m2·c2x``), no name twice. Without it, p must be Pinocchio's full
  layout (10 columns per moving body, in its order).

With names the columns may be any subset in any order: the full layout, a permutation of it, the
planar base regressor (:mod:`~urdfdyn.regressors.planar_base`: the columns named by
``PlanarBaseParameters.columns``), or any other subset of identifiable columns. A column that is
a combination of reference columns other than a scaled copy of one is not expressible.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..engines._user_calls import UserMethod, call_user, real_output
from ..engines.registry import import_attribute
from ..errors import EngineError, InvalidInput
from .parameter_vector import ParameterVector

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["UserRegressor", "load_user_regressor", "wrap_regressor"]


@dataclass
class UserRegressor:
    """A user's regressor under the protocol (build it with :func:`wrap_regressor`).

    Attributes:
        name: how to call it in reports (the spec or the class name).
        columns: the reference column index of each of the user's columns (p,).
        names: the user's columns as reference names (p,).
        named: whether the user gave ``parameter_names``.
        method: the batched caller of the user's ``regressor``.
    """

    name: str
    columns: tuple[int, ...]
    names: tuple[str, ...]
    named: bool
    method: UserMethod

    def __call__(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """The user's Y for states (B, n): shape (B, n, p)."""
        return self.method(q, dq, ddq)


def _names(obj: object, what: str) -> list[str] | None:
    raw = getattr(obj, "parameter_names", None)
    if raw is None:
        return None
    if callable(raw):
        raw = call_user(raw, f"{what}.parameter_names")
    if isinstance(raw, str) or not isinstance(raw, Sequence) \
            or not all(isinstance(x, str) for x in raw):
        raise InvalidInput(f"{what}.parameter_names must be a sequence of strings, got "
                           f"{type(raw).__name__}")
    return [x.replace("*", "·") for x in raw]


def _columns(names: list[str], reference: ParameterVector, what: str) -> tuple[int, ...]:
    out = []
    for name in names:
        try:
            out.append(reference.index(name))
        except ValueError:
            raise InvalidInput(
                f"{what}.parameter_names: {name!r} is not a parameter of this robot; valid: "
                f"m_<link>, mcx_, mcy_, mcz_, Ixx_, Ixy_, Iyy_, Ixz_, Iyz_, Izz_<link> for the "
                f"links {', '.join(reference.links)} (e.g. {reference.names[11]}), or labels "
                f"such as {reference.labels[11]}") from None
    seen: dict[int, str] = {}
    for name, k in zip(names, out, strict=True):
        if k in seen:
            raise InvalidInput(f"{what}.parameter_names names {reference.names[k]} twice "
                               f"({seen[k]!r} and {name!r})")
        seen[k] = name
    return tuple(out)


def wrap_regressor(obj: object, robot: Robot, reference: ParameterVector, name: str,
                   probe: tuple[np.ndarray, np.ndarray, np.ndarray]) -> UserRegressor:
    """Wrap an object with ``regressor(q, dq, ddq)`` (see the module docstring).

    Args:
        obj: the user's object.
        robot: the robot it is for.
        reference: the reference parameter vector (names and layout).
        name: the user's spec, for messages.
        probe: one state (q, dq, ddq), each (n,), called once to learn the column count.

    Raises:
        EngineError: no ``regressor`` method, a call that raises, a result of the wrong shape.
        InvalidInput: ``parameter_names`` of the wrong length, unknown or repeated names.
    """
    fn = getattr(obj, "regressor", None)
    if not callable(fn) or isinstance(obj, type):
        raise EngineError(f"{name} has no method regressor(q, dq, ddq)")
    n = robot.nv
    first = call_user(fn, f"{name}.regressor", *probe)
    arr = np.asarray(first) if not isinstance(first, np.ndarray) else first
    if arr.ndim != 2 or arr.shape[0] != n:
        raise EngineError(f"{name}.regressor returned shape {arr.shape} for one state; "
                          f"expected (n, p) = ({n}, p) with p columns")
    p = int(arr.shape[1])
    real_output(first, f"{name}.regressor", (n, p), " for one state")
    names = _names(obj, name)
    if names is None:
        if p != len(reference):
            raise EngineError(f"{name}.regressor returns {p} columns and has no parameter_names;"
                              f" without names only Pinocchio's full layout ({len(reference)} "
                              f"columns: 10 per moving body) is understood; give "
                              "parameter_names (e.g. ['Iyy_link1', 'mcx_link1', ...])")
        columns = tuple(range(p))
    else:
        if len(names) != p:
            raise InvalidInput(f"{name}.parameter_names has {len(names)} names for {p} columns")
        columns = _columns(names, reference, name)
    method = UserMethod(fn, f"{name}.regressor", (n, p))
    return UserRegressor(name=name, columns=columns,
                         names=tuple(reference.names[k] for k in columns),
                         named=names is not None, method=method)


def load_user_regressor(spec: str, robot: Robot, reference: ParameterVector,
                        probe: tuple[np.ndarray, np.ndarray, np.ndarray]) -> UserRegressor:
    """Import ``MODULE:ATTR`` and wrap it (a class or factory is called with the description).

    Raises:
        EngineError: import failure, no ``regressor`` method, a failing constructor.
    """
    from ..engines.description import describe_robot
    from ..model.arm import PlanarArm

    obj: Any = import_attribute(spec)
    if not callable(getattr(obj, "regressor", None)) or isinstance(obj, type):
        if not callable(obj):
            raise EngineError(f"{spec} has no method regressor(q, dq, ddq) and is not a class "
                              "or factory to call")
        description = describe_robot(robot)
        what = "arm" if isinstance(description, PlanarArm) else "description"
        obj = call_user(obj, f"calling {spec}({what})", description)
        if not callable(getattr(obj, "regressor", None)):
            raise EngineError(f"{spec}({what}) returned {type(obj).__name__}, which has no "
                              "method regressor(q, dq, ddq)")
    return wrap_regressor(obj, robot, reference, spec, probe)
