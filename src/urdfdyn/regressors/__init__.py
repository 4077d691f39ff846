"""Parameter identification: torque regressors, the inertial parameter vector, base parameters.

* :mod:`~urdfdyn.regressors.parameter_vector`: the parameter vector π of a robot (10 numbers per
  moving body, Pinocchio's order) and its names (``m_<link>``, ``mcx_<link>``, ...).
* :mod:`~urdfdyn.regressors.reference`: the reference regressor Y(q, dq, ddq) with τ = Y·π
  (Pinocchio's ``computeJointTorqueRegressor``, batched, joint angles in).
* :mod:`~urdfdyn.regressors.user_regressor`: a user's regressor object, loaded and called.
* :mod:`~urdfdyn.regressors.planar_regressor`: the planar chain's regressor in sympy.
* :mod:`~urdfdyn.regressors.planar_base`: the planar chain's base parameters (the
  identifiable combinations), derived exactly with sympy.

Nothing here imports sympy until a symbolic function is called.
"""

from __future__ import annotations

__all__ = ["parameters", "regressor", "base_parameters", "ParameterVector"]

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .parameter_vector import ParameterVector, parameters
    from .planar_base import base_parameters
    from .reference import regressor

_WHERE = {"parameters": ".parameter_vector", "ParameterVector": ".parameter_vector",
          "regressor": ".reference", "base_parameters": ".planar_base"}


def __getattr__(name: str) -> Any:
    """Import the public names on first use (numpy, Pinocchio and sympy stay unloaded before)."""
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib
    return getattr(importlib.import_module(module, __name__), name)
