"""``urdfdyn check --derivatives``: the engine's derivatives against Pinocchio's analytical ones.

The engine is built as for ``check`` (a registered name, or ``MODULE:ATTR``: an object, or a
class or factory called with the PlanarArm recovered from a planar URDF, else a
:class:`~urdfdyn.RobotDescription`), except that it needs no protocol method: an object with
only derivative methods (:mod:`~urdfdyn.check.derivative_protocol`) is fine.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..check.report import CrosscheckReport
    from ..engines.pinocchio import PinocchioDynamics
    from ..model.robot import Robot

__all__ = ["HELP", "derivative_engine", "derivative_report"]

HELP = ("compare the engine's derivatives (rnea_derivatives, aba_derivatives, dtau_dq, dtau_dv, "
        "dtau_da, dddq_dq, dddq_dv, dddq_dtau, linearize) with Pinocchio's analytical "
        "computeRNEADerivatives/computeABADerivatives instead of its dynamics")


def derivative_engine(spec: str, robot: Robot) -> Any:
    """The object whose derivative methods are checked, built from ``--engine``.

    Raises:
        EngineError: the module cannot be imported, or calling the class or factory failed.
    """
    from ..check.derivative_protocol import ACCEPTED_METHODS
    from ..engines.registry import ENGINES, build_engine, import_attribute

    if spec in ENGINES or ":" not in spec:
        return build_engine(spec, robot)
    obj = import_attribute(spec)
    if isinstance(obj, type) or (callable(obj) and not any(
            callable(getattr(obj, m, None)) for m in ACCEPTED_METHODS)):
        from ..engines._user_calls import call_user
        from ..engines.user import describe_robot
        from ..model.arm import PlanarArm

        description = describe_robot(robot)
        what = "arm" if isinstance(description, PlanarArm) else "description"
        obj = call_user(obj, f"calling {spec}({what})", description)
    return obj


def derivative_report(spec: str, robot: Robot, reference: PinocchioDynamics, *, samples: int,
                      seed: int, joint_names: Sequence[str] | None) -> CrosscheckReport:
    """The derivative check's report for ``--engine spec`` (see :func:`check_derivatives`)."""
    from ..check.derivatives import check_derivatives

    engine = derivative_engine(spec, robot)
    name = spec.rpartition(":")[2] if ":" in spec else None
    return check_derivatives(engine, reference, samples=samples, seed=seed,
                             joint_names=joint_names, name=name)
