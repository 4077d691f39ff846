"""Plants: what the integrators call, for one engine, a held torque and passive joint torques.

``plant.tau`` is the torque held over the current step [N·m], shape (n,). Passive torques are
``−damping·dq − friction·tanh(dq / FRICTION_VELOCITY)`` (viscous plus a regularised Coulomb
friction), evaluated at every stage.

:class:`PinocchioPlant` is the lean single-state path for :class:`PinocchioDynamics`: it builds a
*twin* Pinocchio model in which every continuous joint (nq = 2, stored as (cos, sin)) is replaced by
a revolute joint about the same axis with the same placement and inertia. The dynamics are the same
(a continuous joint is an unbounded revolute one), and the twin takes joint angles directly
(nq = nv), so each call is one ``pin.aba`` on preallocated arrays. The engine's own model is not
touched.
"""

from __future__ import annotations

import numpy as np

from ..errors import EngineError

__all__ = ["FRICTION_VELOCITY", "make_plant", "GenericPlant", "PinocchioPlant"]

FRICTION_VELOCITY = 1e-3
"""Velocity scale of the regularised Coulomb friction sign, tanh(dq / 1e-3 rad/s)."""


class _Passive:
    def __init__(self, n, damping, friction):
        self.tau = np.zeros(n)
        self.damping = None if damping is None or not np.any(damping) else np.asarray(damping)
        self.friction = None if friction is None or not np.any(friction) else np.asarray(friction)
        self.passive_active = self.damping is not None or self.friction is not None

    def passive(self, dq) -> np.ndarray:
        """Passive joint torques [N·m], shape (n,)."""
        out = np.zeros(len(dq))
        if self.damping is not None:
            out -= self.damping * dq
        if self.friction is not None:
            out -= self.friction * np.tanh(dq / FRICTION_VELOCITY)
        return out

    def total_tau(self, dq):
        return self.tau + self.passive(dq) if self.passive_active else self.tau


class GenericPlant(_Passive):
    """A plant over any engine of the Dynamics protocol (single states, shape (n,))."""

    def __init__(self, engine, damping=None, friction=None):
        super().__init__(engine.n_dof, damping, friction)
        self.engine = engine

    def ddq(self, q, dq):
        return np.asarray(self.engine.forward_dynamics(q, dq, self.total_tau(dq)), float)

    def mass(self, q):
        return np.asarray(self.engine.mass_matrix(q), float)

    def momentum_rate(self, q, dq):
        e = self.engine
        if not (hasattr(e, "coriolis_matrix") and hasattr(e, "gravity_vector")):
            raise EngineError(f"implicit_midpoint needs coriolis_matrix and gravity_vector; "
                              f"{type(e).__name__} lacks one")
        C = np.asarray(e.coriolis_matrix(q, dq), float)
        return self.total_tau(dq) - np.asarray(e.gravity_vector(q), float) + C.T @ dq

    def energies(self, Q, V):
        """Kinetic and potential energy [J] of a batch, shape (B,) each.

        Engines that only take one state at a time are called in a loop; without
        ``kinetic_energy`` the kinetic energy is ½ dqᵀ M dq from ``mass_matrix``.
        """
        e = self.engine
        if not hasattr(e, "potential_energy"):
            raise EngineError(f"{type(e).__name__} has no potential_energy(q): the energy audit "
                              "needs it")

        def batch(fn, *arrays):
            try:
                out = np.asarray(fn(*arrays), float)
                if out.shape == (len(arrays[0]),):
                    return out
            except Exception:  # a single-state engine: fall back to one call per state
                pass
            return np.array([float(fn(*row)) for row in zip(*arrays)])

        if hasattr(e, "kinetic_energy"):
            ke = batch(e.kinetic_energy, Q, V)
        else:
            ke = np.array([0.5 * v @ np.asarray(e.mass_matrix(q), float) @ v
                           for q, v in zip(Q, V)])
        return ke, batch(e.potential_energy, Q)


def twin_model(model):
    """A copy of a Pinocchio model whose 1-dof joints all take angles (continuous -> revolute).

    Returns ``None`` when the model has a joint that is neither a 1-dof joint nor continuous.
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


class PinocchioPlant(_Passive):
    """The lean path for :class:`~urdfdyn.engines.pinocchio.PinocchioDynamics` (see module doc)."""

    def __init__(self, engine, twin, damping=None, friction=None):
        import pinocchio as pin

        super().__init__(engine.n_dof, damping, friction)
        self._pin = pin
        self.engine = engine
        self.model = twin
        self.data = twin.createData()

    def ddq(self, q, dq):
        return self._pin.aba(self.model, self.data, q, dq, self.total_tau(dq))

    def mass(self, q):
        M = self._pin.crba(self.model, self.data, q)
        return np.triu(M) + np.triu(M, 1).T

    def momentum_rate(self, q, dq):
        pin, m, d = self._pin, self.model, self.data
        C = pin.computeCoriolisMatrix(m, d, q, dq)
        return self.total_tau(dq) - pin.computeGeneralizedGravity(m, d, q) + C.T @ dq

    def energies(self, Q, V):
        pin, m, d = self._pin, self.model, self.data
        ke = np.array([pin.computeKineticEnergy(m, d, q, v) for q, v in zip(Q, V)])
        pe = np.array([pin.computePotentialEnergy(m, d, q) for q in Q])
        return ke, pe


def make_plant(engine, damping=None, friction=None):
    """The fastest plant for ``engine``: :class:`PinocchioPlant` when possible, else generic."""
    from ..engines.pinocchio import PinocchioDynamics

    if isinstance(engine, PinocchioDynamics):
        twin = twin_model(engine.model)
        if twin is not None:
            return PinocchioPlant(engine, twin, damping, friction)
    return GenericPlant(engine, damping, friction)
