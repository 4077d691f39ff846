r"""The Coriolis matrix, forward dynamics and energies of a coupled mimic model, for Pinocchio.

:class:`~urdfdyn.engines.pinocchio.PinocchioDynamics` computes them here, without Pinocchio's
mimic support.

Pinocchio 4.1's coupled mimic model (``buildModelFromXML(..., mimic=True)``, see
:mod:`urdfdyn.model.mimic`) supports CRBA, RNEA, ``nonLinearEffects``,
``computeGeneralizedGravity`` and the kinematics, but ``aba``, ``computeMinverse``,
``computeKineticEnergy``, ``computePotentialEnergy`` and the derivatives raise "This algorithm
does not support Joint Mimic type", and ``computeCoriolisMatrix`` returns a matrix whose
``C·dq`` differs from ``nonLinearEffects − g`` (it leaves out the mimic joints' terms, checked
here on a gripper: 1e-2 relative). :class:`MimicTwin` computes those four on Pinocchio's
*independent* model of the same URDF (every mimic joint free, ``q_full``) through the coupling

.. math::
    q_{full} = \phi(q),\quad \dot q_{full} = G \dot q,\quad
    C(q, \dot q) = G^T C_{full}(q_{full}, G \dot q)\, G,

``G`` constant (``G[mimic, master] = multiplier``), so ``Ṁ − 2C = Gᵀ(Ṁ_full − 2C_full)G`` stays
skew; the energies are those of the full state; forward dynamics solves ``M ddq = τ − h`` with
the coupled CRBA and ``nonLinearEffects``.

CRBA of a coupled model runs in Pinocchio's WORLD convention (:meth:`MimicTwin.mass`): the
default LOCAL one of Pinocchio 4.1 adds into ``data.Fcrb`` what the previous call left there when
a mimic joint has a moving child, so a reused ``pin.Data`` gives a different (wrong) M at every
call (a fresh ``Data`` is right); the WORLD convention keeps nothing between calls (checked by
the tests: repeated calls bitwise identical, equal to the tree engine and to the independent
model through the coupling).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .base import FloatArray, SingleState

__all__ = ["MimicTwin"]


class MimicTwin:
    """Pinocchio's independent model of a coupled robot and the maps between the two.

    Args:
        model: the engine's coupled ``pinocchio.Model`` (its gravity is copied).
        text: the URDF text it was built from.
        floating: the model has a free-flyer root joint.

    Attributes:
        full: the independent ``pinocchio.Model`` (nq_full, nv_full).
        G: the velocity map ``dq_full = G dq``, shape (nv_full, nv).
    """

    def __init__(self, model: Any, text: str, floating: bool):
        import pinocchio as pin

        self._pin = pin
        self.model = model
        full = (pin.buildModelFromXML(text, pin.JointModelFreeFlyer()) if floating
                else pin.buildModelFromXML(text))
        full.gravity = model.gravity
        self.full, self.data, self._data = full, full.createData(), model.createData()
        G = np.zeros((full.nv, model.nv))
        source = np.zeros(full.nq, int)     # q_full[k] = scale[k] · q[source[k]] + shift[k]
        scale, shift = np.ones(full.nq), np.zeros(full.nq)
        for jf in range(1, full.njoints):
            jf_model = full.joints[jf]
            joint = model.joints[model.getJointId(full.names[jf])]
            if joint.nv == 0:                # coupled mimic joint (revolute or prismatic)
                mimic = joint.extract()
                G[jf_model.idx_v, joint.idx_v] = mimic.scaling
                source[jf_model.idx_q] = joint.idx_q
                scale[jf_model.idx_q], shift[jf_model.idx_q] = mimic.scaling, mimic.offset
                continue
            for k in range(jf_model.nv):
                G[jf_model.idx_v + k, joint.idx_v + k] = 1.0
            source[jf_model.idx_q:jf_model.idx_q + jf_model.nq] = np.arange(
                joint.idx_q, joint.idx_q + joint.nq)
        self.G = G
        self._source, self._scale, self._shift = source, scale, shift

    def full_configuration(self, Q: FloatArray) -> FloatArray:
        """Coupled configurations (..., nq) -> independent ones (..., nq_full)."""
        return Q[..., self._source] * self._scale + self._shift

    def coriolis(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """``Gᵀ C_full(q_full, G v) G`` for one state, shape (nv, nv)."""
        C = self._pin.computeCoriolisMatrix(self.full, self.data, self.full_configuration(q),
                                            self.G @ v)
        return self.G.T @ C @ self.G

    def kinetic(self, q: FloatArray, v: FloatArray) -> float:
        """Kinetic energy of the full state [J]."""
        return float(self._pin.computeKineticEnergy(self.full, self.data,
                                                    self.full_configuration(q), self.G @ v))

    def potential(self, q: FloatArray) -> float:
        """Potential energy of the full state [J] (zero at z = 0 of the base frame)."""
        return float(self._pin.computePotentialEnergy(self.full, self.data,
                                                      self.full_configuration(q)))

    def mass(self, data: Any, q: FloatArray) -> FloatArray:
        """M(q) of the coupled model: CRBA in the WORLD convention (no state kept in data).

        Args:
            data: a ``pin.Data`` of the coupled model (its content before the call is ignored).
            q: the coupled model's configuration (nq,).

        Returns:
            M [kg·m², kg·m, kg], both triangles filled, shape (nv, nv).
        """
        upper = np.triu(self._pin.crba(self.model, data, q, self._pin.Convention.WORLD))
        return upper + np.triu(upper, 1).T

    def mass_and_rhs(self, Q: FloatArray, V: FloatArray, T: FloatArray
                     ) -> tuple[FloatArray, FloatArray]:
        """``(M, τ − nonLinearEffects)`` of the coupled model, shapes (B, nv, nv), (B, nv)."""
        pin, model, data = self._pin, self.model, self._data
        M = np.empty((len(Q), model.nv, model.nv))
        rhs = np.empty((len(Q), model.nv))
        for b, (q, v, tau) in enumerate(zip(Q, V, T, strict=True)):
            M[b] = self.mass(data, q)
            rhs[b] = tau - pin.nonLinearEffects(model, data, q, v)
        return M, rhs

    def single_state(self, configuration: Callable[[FloatArray], FloatArray],
                     singular: Callable[[FloatArray], Exception]) -> SingleState:
        """One state at a time, on this object's own ``pin.Data``.

        Args:
            configuration: the state ``q`` as the simulator keeps it (joint angles (nv,), or a
                free-flyer base's configuration (nq,)) -> the coupled model's configuration.
            singular: M -> the exception to raise when the solve finds M singular.
        """
        pin, model, data = self._pin, self.model, self.model.createData()

        def mass(q: FloatArray) -> FloatArray:
            return self.mass(data, configuration(q))

        def forward(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
            x = configuration(q)
            M = self.mass(data, x)
            rhs = tau - pin.nonLinearEffects(model, data, x, dq)
            try:
                return np.linalg.solve(M, rhs)
            except np.linalg.LinAlgError:
                raise singular(M) from None

        def momentum_rate(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
            x = configuration(q)
            gravity = pin.computeGeneralizedGravity(model, data, x)
            return tau - gravity + self.coriolis(x, dq).T @ dq

        def energies(Q: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
            X = [configuration(q) for q in Q]
            return (np.array([self.kinetic(x, v) for x, v in zip(X, V, strict=True)]),
                    np.array([self.potential(x) for x in X]))

        return SingleState(forward_dynamics=forward, mass_matrix=mass,
                           momentum_rate=momentum_rate, energies=energies)
