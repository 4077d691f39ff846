"""A hand-derived joint-torque regressor of the planar 2-link arm, checked by urdfdyn.

    urdfdyn check urdf/planar_2dof.urdf --regressor \
        --engine examples/regressor_engine.py:PlanarRegressor

τ = Y(q, dq, ddq)·π, derived on paper from the Lagrangian (relative angles, q = 0 along +x,
gravity −z). Per link i the parameters that enter a planar arm's torques are I_iyy (inertia about
the joint axis through the joint), m_i·c_ix (along the link), m_i·c_iz (across it, in the plane)
and m_i; ``parameter_names`` names the columns in urdfdyn's vocabulary, so the other columns of
Pinocchio's 20 (all zero for a planar arm) need not be written.

``PlanarRegressorWithATypo`` makes a classic mistake: the centre-of-mass offset across link 2 is
measured the other way, so its column has the wrong sign; urdfdyn names it
("column m2·c2z (mcz_link2): wrong sign"). ``PlanarBaseRegressor`` keeps only the six
identifiable columns (the base parameters, e.g. I1yy + m2·l1²): urdfdyn checks its columns and
that it still spans the torques.
"""

import numpy as np


class PlanarRegressor:
    """Y(q, dq, ddq), shape (2, 8), one state at a time."""

    parameter_names = ["Iyy_link1", "mcx_link1", "mcz_link1", "m_link1",
                       "Iyy_link2", "mcx_link2", "mcz_link2", "m_link2"]

    def __init__(self, arm):
        if arm.n_dof != 2:
            raise ValueError(f"PlanarRegressor is a 2-link derivation, got {arm.n_dof} links")
        self.l1 = arm.links[0].length
        self.g = arm.gravity

    def regressor(self, q, dq, ddq):
        l1, g = self.l1, self.g
        c1, s1 = np.cos(q[0]), np.sin(q[0])
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        c12, s12 = np.cos(q[0] + q[1]), np.sin(q[0] + q[1])
        a1, a12 = ddq[0], ddq[0] + ddq[1]
        x2 = (g * c12 + l1 * (2 * c2 * ddq[0] + c2 * ddq[1] - 2 * dq[0] * dq[1] * s2
                              - dq[1] ** 2 * s2))
        z2 = (-g * s12 - l1 * (2 * c2 * dq[0] * dq[1] + c2 * dq[1] ** 2 + 2 * ddq[0] * s2
                               + ddq[1] * s2))
        return np.array([
            [a1, g * c1, -g * s1, 0.0, a12, x2, z2, l1 * (g * c1 + l1 * ddq[0])],
            [0.0, 0.0, 0.0, 0.0, a12, g * c12 + l1 * (c2 * ddq[0] + dq[0] ** 2 * s2),
             -g * s12 + l1 * (c2 * dq[0] ** 2 - ddq[0] * s2), 0.0],
        ])


class PlanarRegressorWithATypo(PlanarRegressor):
    """The same, with link 2's centre-of-mass offset across the link measured the other way."""

    def regressor(self, q, dq, ddq):
        Y = super().regressor(q, dq, ddq)
        Y[:, 6] = -Y[:, 6]
        return Y


class PlanarBaseRegressor(PlanarRegressor):
    """The six base-parameter columns only (the masses are folded into link 1's columns)."""

    parameter_names = ["Iyy_link1", "mcx_link1", "mcz_link1",
                       "Iyy_link2", "mcx_link2", "mcz_link2"]

    def regressor(self, q, dq, ddq):
        return super().regressor(q, dq, ddq)[:, [0, 1, 2, 4, 5, 6]]
