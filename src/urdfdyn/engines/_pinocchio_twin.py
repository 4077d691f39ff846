"""A Pinocchio model whose 1-DOF joints all take joint angles: the single-state fast path's model.

Pinocchio stores a continuous joint as (cos, sin) (nq = 2, nv = 1). :func:`twin_model` builds a
*twin* in which every continuous joint is replaced by a revolute joint about the same axis, with the
same placement and inertia. The dynamics are the same (a continuous joint is an unbounded revolute
one) and the twin takes joint angles directly (nq = nv), so one state costs one ``pin.aba`` on the
caller's arrays, with no angle conversion. The engine's own model is not touched.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["twin_model"]


def twin_model(model: Any) -> Any | None:
    """A copy of a Pinocchio model whose 1-DOF joints all take angles (continuous -> revolute).

    Args:
        model: a ``pinocchio.Model``.

    Returns:
        The twin ``pinocchio.Model`` (nq = nv), or ``None`` when the model has a joint that is
        neither a 1-DOF joint nor a continuous joint about a pure rotation axis.
    """
    import pinocchio as pin

    if all(j.nq == j.nv == 1 for j in model.joints[1:]):
        return model.copy()
    twin = pin.Model()
    twin.name = model.name
    twin.gravity = model.gravity
    for i in range(1, model.njoints):
        joint = model.joints[i]
        if joint.nq == joint.nv == 1:
            jm = joint
        elif joint.nq == 2 and joint.nv == 1:
            data = joint.createData()
            joint.calc(data, np.array([1.0, 0.0]))
            S = np.array(data.S).reshape(6)
            if np.linalg.norm(S[:3]) > 1e-12:  # not a pure rotation
                return None
            jm = pin.JointModelRevoluteUnaligned(S[3:].copy())
        else:
            return None
        jid = twin.addJoint(model.parents[i], jm, model.jointPlacements[i], model.names[i])
        twin.appendBodyToJoint(jid, model.inertias[i], pin.SE3.Identity())
    return twin
