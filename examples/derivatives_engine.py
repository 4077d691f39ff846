r"""An example of hand-derived derivatives of a planar 2-link arm, checked by urdfdyn.

    urdfdyn check urdf/planar_2dof.urdf --derivatives \
        --engine examples/derivatives_engine.py:MyDerivatives
    urdfdyn check urdf/planar_2dof.urdf --derivatives \
        --engine examples/derivatives_engine.py:MyDerivativesWithASlip

``MyDerivatives`` differentiates the textbook closed form of ``examples/mycode.py``
(τ = M(q) ddq + C(q, dq) dq + g(q)) by hand, one state at a time:
``rnea_derivatives(q, dq, ddq) -> (∂τ/∂q, ∂τ/∂dq, ∂τ/∂ddq = M)`` and
``aba_derivatives(q, dq, tau) -> (∂ddq/∂q, ∂ddq/∂dq, M⁻¹)`` from ∂ddq/∂x = −M⁻¹ ∂τ/∂x at τ
fixed. urdfdyn compares them with Pinocchio's ``computeRNEADerivatives`` and
``computeABADerivatives`` on random states. ``MyDerivativesWithASlip`` makes a classic mistake:
it differentiates C dq and g but forgets that M depends on q (the ∂M/∂q·ddq term), and the
report names the part and the entries.

``MyChainDerivatives`` is for a chain of any length (``urdf/planar_6dof.urdf``):

    urdfdyn check urdf/planar_6dof.urdf --derivatives \
        --engine examples/derivatives_engine.py:MyChainDerivatives

It writes the planar Newton–Euler recursion once with cos and sin only, and differentiates it by
the complex step, ∂f/∂x = Im f(x + i h) / h with h = 1e-30: exact to rounding (no difference of
nearly equal numbers), for any code made of analytic functions.
"""

import numpy as np


class MyDerivatives:
    """Planar 2-link arm: hand-derived ∂τ/∂q, ∂τ/∂dq, M and the forward dynamics' derivatives."""

    def __init__(self, arm):
        if arm.n_dof != 2:
            raise ValueError(f"MyDerivatives is a 2-link derivation, got {arm.n_dof} links")
        (self.m1, self.m2) = (link.mass for link in arm.links)
        (self.l1, _) = (link.length for link in arm.links)
        (self.lc1, self.lc2) = (link.com_ratio * link.length for link in arm.links)
        (self.I1, self.I2) = (link.inertia for link in arm.links)
        self.g = arm.gravity
        self.h = self.m2 * self.l1 * self.lc2

    def mass_matrix(self, q):
        c2, m2, l1, lc2 = np.cos(q[1]), self.m2, self.l1, self.lc2
        d11 = (self.m1 * self.lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2)
               + self.I1 + self.I2)
        d12 = m2 * (lc2**2 + l1 * lc2 * c2) + self.I2
        return np.array([[d11, d12], [d12, m2 * lc2**2 + self.I2]])

    def bias(self, q, dq):
        """C(q, dq) dq + g(q)."""
        s2, c1, c12 = np.sin(q[1]), np.cos(q[0]), np.cos(q[0] + q[1])
        h, g = self.h, self.g
        return np.array([
            -h * s2 * (2 * dq[0] * dq[1] + dq[1]**2)
            + g * ((self.m1 * self.lc1 + self.m2 * self.l1) * c1 + self.m2 * self.lc2 * c12),
            h * s2 * dq[0]**2 + g * self.m2 * self.lc2 * c12])

    def dM_dq2_times(self, q, ddq):
        """∂M/∂q2 · ddq (M does not depend on q1)."""
        s2 = np.sin(q[1])
        return -self.h * s2 * np.array([2 * ddq[0] + ddq[1], ddq[0]])

    def rnea_derivatives(self, q, dq, ddq):
        s1, s2, c2 = np.sin(q[0]), np.sin(q[1]), np.cos(q[1])
        s12 = np.sin(q[0] + q[1])
        h, g = self.h, self.g
        gm2 = g * self.m2 * self.lc2 * s12
        dtau_dq = np.array([
            [-g * (self.m1 * self.lc1 + self.m2 * self.l1) * s1 - gm2,
             -h * c2 * (2 * dq[0] * dq[1] + dq[1]**2) - gm2],
            [-gm2, h * c2 * dq[0]**2 - gm2]])
        dtau_dq[:, 1] += self.dM_dq2_times(q, ddq)
        dtau_dv = np.array([[-2 * h * s2 * dq[1], -2 * h * s2 * (dq[0] + dq[1])],
                            [2 * h * s2 * dq[0], 0.0]])
        return dtau_dq, dtau_dv, self.mass_matrix(q)

    def aba_derivatives(self, q, dq, tau):
        M = self.mass_matrix(q)
        ddq = np.linalg.solve(M, tau - self.bias(q, dq))
        dtau_dq, dtau_dv, _ = self.rnea_derivatives(q, dq, ddq)
        Minv = np.linalg.inv(M)
        return -Minv @ dtau_dq, -Minv @ dtau_dv, Minv


class MyDerivativesWithASlip(MyDerivatives):
    """The same, forgetting that M depends on q: ∂τ/∂q lacks ∂M/∂q·ddq."""

    def dM_dq2_times(self, q, ddq):
        return np.zeros(2)


class MyChainDerivatives:
    """Planar n-link arm: derivatives of a Newton–Euler recursion by the complex step."""

    STEP = 1e-30

    def __init__(self, arm):
        self.links = [(link.mass, link.length, link.com_ratio * link.length, link.inertia)
                      for link in arm.links]
        self.g = arm.gravity

    def torques(self, q, dq, ddq):
        """τ(q, dq, ddq) by the outward and inward passes; complex inputs welcome."""
        phi, omega, alpha = np.cumsum(q), np.cumsum(dq), np.cumsum(ddq)
        ax, az = 0.0 * phi[0], self.g + 0.0 * phi[0]   # gravity as an upward base acceleration
        outward = []
        for (m, L, r, _), p, w, a in zip(self.links, phi, omega, alpha, strict=True):
            ux, uz = np.cos(p), np.sin(p)
            sx, sz = -a * uz - w * w * ux, a * ux - w * w * uz   # d²u/dt²
            outward.append((ux, uz, a, m * (ax + r * sx), m * (az + r * sz)))
            ax, az = ax + L * sx, az + L * sz
        tau = [None] * len(self.links)
        fx = fz = moment = 0.0
        for i in range(len(self.links) - 1, -1, -1):
            _, L, r, inertia = self.links[i]
            ux, uz, a, Fx, Fz = outward[i]
            xx, xz = r * Fx + L * fx, r * Fz + L * fz
            moment = moment + inertia * a + ux * xz - uz * xx
            fx, fz = fx + Fx, fz + Fz
            tau[i] = moment
        return np.array(tau)

    def rnea_derivatives(self, q, dq, ddq):
        state = [np.asarray(x, dtype=complex) for x in (q, dq, ddq)]
        n = len(state[0])
        out = [np.empty((n, n)) for _ in range(3)]
        for k in range(3):
            for j in range(n):
                moved = [x.copy() for x in state]
                moved[k][j] += 1j * self.STEP
                out[k][:, j] = self.torques(*moved).imag / self.STEP
        return tuple(out)

    def aba_derivatives(self, q, dq, tau):
        zero = np.zeros(len(q))
        M = self.rnea_derivatives(q, dq, zero)[2]
        ddq = np.linalg.solve(M, tau - self.torques(q, dq, zero).real)
        dtau_dq, dtau_dv, _ = self.rnea_derivatives(q, dq, ddq)
        Minv = np.linalg.inv(M)
        return -Minv @ dtau_dq, -Minv @ dtau_dv, Minv
