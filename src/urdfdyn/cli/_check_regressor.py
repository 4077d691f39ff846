"""``urdfdyn check --regressor``: a user's joint-torque regressor against Pinocchio's.

``--engine MODULE:ATTR`` names the user's regressor (see
:mod:`urdfdyn.regressors.user_regressor` for the protocol); ``--engine auto`` (the default) or
``pinocchio`` checks Pinocchio's own (the identity Y·π = RNEA, and a planar chain's base
parameters); ``--samples``, ``--seed``,
``--json`` and ``--markdown`` mean what they mean for ``check``. Exit 0 when every column and
torque row passes, 1 on a mismatch, 2 on bad input.
"""

from __future__ import annotations

from typing import Any

__all__ = ["run_regressor"]


def run_regressor(args: Any) -> int:
    """Run ``urdfdyn check SOURCE --engine MODULE:ATTR --regressor``; returns the exit code."""
    import os

    from .._util.files import atomic_write_text, check_outputs
    from ..errors import InvalidInput
    from ..model.robot import load
    from ._model_options import model_options

    reference = args.engine in ("auto", "pinocchio")
    if ":" not in args.engine and not reference:
        raise InvalidInput(f"--regressor needs --engine MODULE:ATTR (a user's regressor, e.g. "
                           f"examples/regressor_engine.py:PlanarRegressor) or pinocchio, got "
                           f"{args.engine!r}")
    if getattr(args, "derivatives", False):
        raise InvalidInput("--regressor and --derivatives check different things; give one")
    if args.joint_names:
        raise InvalidInput("--joint-names is not supported with --regressor: the regressor "
                           "takes the URDF's joint order")
    module = args.engine.partition(":")[0] if not reference else ""
    inputs = [("the URDF", args.urdf if os.path.exists(args.urdf) else None),
              ("the engine module", module if module and os.path.exists(module) else None)]
    check_outputs([("--json", args.json), ("--markdown", args.markdown)], inputs)
    robot = load(args.urdf, geometry=False, **model_options(args))
    from ..check.regressor import check_regressor
    if reference:
        from ..regressors.reference import ReferenceRegressor
        report = check_regressor(ReferenceRegressor(robot), robot, samples=args.samples,
                                 seed=args.seed, name="pinocchio")
    else:
        report = check_regressor(args.engine, robot, samples=args.samples, seed=args.seed)
    if args.json:
        atomic_write_text(args.json, report.to_json() + "\n")
    if args.markdown:
        atomic_write_text(args.markdown, report.to_markdown() + "\n")
    print(report.to_text())
    return 0 if report.passed else 1
