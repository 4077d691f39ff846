"""An example of a user's own hand derivation, checked by urdfdyn.

    urdfdyn check urdf/planar_2dof.urdf --engine examples/mycode.py:MyDynamics
    urdfdyn simulate urdf/planar_2dof.urdf --engine examples/mycode.py:MyDynamics --duration 0.5

``MyDynamics`` is the textbook closed form of a planar 2-link arm (Spong, *Robot Modeling and
Control*, §6.4), written one state at a time, the way people write it on paper. urdfdyn calls
the class with the ``PlanarArm`` recovered from the URDF and compares each method with Pinocchio.
To simulate it, urdfdyn derives what the class does not write: the forward dynamics by a solve
with its M and its C·dq + g, the kinetic energy ½ dqᵀ M dq and the potential energy from its g.
``MyDynamicsWithATypo`` makes a classic mistake (gravity of link 2 uses cos q2 instead of
cos(q1 + q2)); ``urdfdyn check ... --engine examples/mycode.py:MyDynamicsWithATypo`` names it.
"""

import numpy as np


class MyDynamics:
    """Planar 2-link arm: M(q), C(q, dq), g(q) and tau = M ddq + C dq + g, single states."""

    def __init__(self, arm):
        if arm.n_dof != 2:
            raise ValueError(f"MyDynamics is a 2-link derivation, got {arm.n_dof} links")
        (self.m1, self.m2) = (link.mass for link in arm.links)
        (self.l1, _) = (link.length for link in arm.links)
        (self.lc1, self.lc2) = (link.com_ratio * link.length for link in arm.links)
        (self.I1, self.I2) = (link.inertia for link in arm.links)
        self.g = arm.gravity

    def mass_matrix(self, q):
        c2 = np.cos(q[1])
        m2, l1, lc2 = self.m2, self.l1, self.lc2
        d11 = (self.m1 * self.lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2)
               + self.I1 + self.I2)
        d12 = m2 * (lc2**2 + l1 * lc2 * c2) + self.I2
        d22 = m2 * lc2**2 + self.I2
        return np.array([[d11, d12], [d12, d22]])

    def coriolis_matrix(self, q, dq):
        h = -self.m2 * self.l1 * self.lc2 * np.sin(q[1])
        return np.array([[h * dq[1], h * (dq[0] + dq[1])], [-h * dq[0], 0.0]])

    def gravity_vector(self, q):
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        return self.g * np.array([(self.m1 * self.lc1 + self.m2 * self.l1) * c1
                                  + self.m2 * self.lc2 * c12,
                                  self.m2 * self.lc2 * c12])

    def inverse_dynamics(self, q, dq, ddq):
        return (self.mass_matrix(q) @ ddq + self.coriolis_matrix(q, dq) @ dq
                + self.gravity_vector(q))


class MyDynamicsWithATypo(MyDynamics):
    """The same, with link 2's gravity written with cos q2 instead of cos(q1 + q2)."""

    def gravity_vector(self, q):
        c1, c2 = np.cos(q[0]), np.cos(q[1])
        return self.g * np.array([(self.m1 * self.lc1 + self.m2 * self.l1) * c1
                                  + self.m2 * self.lc2 * c2,
                                  self.m2 * self.lc2 * c2])
