"""Pinocchio's dynamics re-expressed in another floating-base convention (a test's "user engine").

Written independently of :mod:`urdfdyn.engines.base_conventions`: one state at a time, with
Pinocchio's own quaternion and rotation types, from each convention's definition
(``v_X = T v_pin`` with T built from the base rotation R; ``a_X = T a_pin + Ṫ v_pin``;
generalized forces ``f_X = T f_pin``, T orthogonal).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

# convention -> (linear frame, angular frame, angular first, configuration layout)
DEFINITIONS = {
    "pinocchio": ("local", "local", False, "xyzw"),
    "local-angular-first": ("local", "local", True, "xyzw"),
    "world-aligned": ("world", "world", False, "xyzw"),
    "drake": ("world", "world", True, "wxyz-first"),
    "mujoco": ("world", "local", False, "wxyz"),
    # not a named convention: the body-frame linear velocity with a world-frame angular one
    "angular-in-world": ("local", "world", False, "xyzw"),
}


def to_pinocchio_q(q_user: np.ndarray, layout: str, robot) -> np.ndarray:
    """One user configuration -> Pinocchio's (x, y, z, qx, qy, qz, qw, joints)."""
    q_user = np.asarray(q_user, dtype=float)
    if layout == "angles":
        return robot.q_from_angles(q_user)
    if layout == "xyzw":
        return q_user.copy()
    if layout == "wxyz":
        p, (w, x, y, z), rest = q_user[:3], q_user[3:7], q_user[7:]
    else:   # wxyz-first
        (w, x, y, z), p, rest = q_user[:4], q_user[4:7], q_user[7:]
    return np.concatenate([p, [x, y, z, w], rest])


class PinocchioIn:
    """Pinocchio's M, C, g, τ, ddq, KE, PE in convention ``name``, one state at a time.

    Args:
        robot: a floating-base urdfdyn Robot.
        name: a key of :data:`DEFINITIONS`.
        layout: overrides the convention's configuration layout (e.g. ``"angles"``).
    """

    def __init__(self, robot, name: str, layout: str | None = None):
        self.robot, self.model = robot, robot.model
        self.data = self.model.createData()
        self.linear, self.angular, self.angular_first, own = DEFINITIONS[name]
        self.layout = layout or own
        self.accepts_configuration = self.layout != "angles"
        self.name = f"pinocchio-in-{name}"

    def _T(self, q_pin: np.ndarray, v_pin: np.ndarray | None = None):
        R = pin.Quaternion(q_pin[6], q_pin[3], q_pin[4], q_pin[5]).toRotationMatrix()
        n = self.model.nv
        T, Td = np.eye(n), np.zeros((n, n))
        T[:6, :6] = 0.0
        lin_row, ang_row = (3, 0) if self.angular_first else (0, 3)
        dR = R @ pin.skew(v_pin[3:6]) if v_pin is not None else np.zeros((3, 3))
        T[lin_row:lin_row + 3, 0:3] = R if self.linear == "world" else np.eye(3)
        T[ang_row:ang_row + 3, 3:6] = R if self.angular == "world" else np.eye(3)
        if self.linear == "world":
            Td[lin_row:lin_row + 3, 0:3] = dR
        if self.angular == "world":
            Td[ang_row:ang_row + 3, 3:6] = dR
        return T, Td

    def _q(self, q):
        return to_pinocchio_q(q, self.layout, self.robot)

    def mass_matrix(self, q):
        qp = self._q(q)
        T, _ = self._T(qp)
        M = pin.crba(self.model, self.data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        return T @ M @ T.T

    def gravity_vector(self, q):
        qp = self._q(q)
        T, _ = self._T(qp)
        return T @ pin.computeGeneralizedGravity(self.model, self.data, qp)

    def coriolis_matrix(self, q, dq):
        qp = self._q(q)
        T0, _ = self._T(qp)
        v = T0.T @ dq
        T, Td = self._T(qp, v)
        C = pin.computeCoriolisMatrix(self.model, self.data, qp, v)
        return T @ C @ T.T - self.mass_matrix(q) @ Td @ T.T

    def inverse_dynamics(self, q, dq, ddq):
        qp = self._q(q)
        T0, _ = self._T(qp)
        v = T0.T @ dq
        T, Td = self._T(qp, v)
        a = T.T @ (ddq - Td @ v)
        return T @ pin.rnea(self.model, self.data, qp, v, a)

    def forward_dynamics(self, q, dq, tau):
        qp = self._q(q)
        T0, _ = self._T(qp)
        v = T0.T @ dq
        T, Td = self._T(qp, v)
        a = pin.aba(self.model, self.data, qp, v, T.T @ tau)
        return T @ a + Td @ v

    def kinetic_energy(self, q, dq):
        qp = self._q(q)
        T, _ = self._T(qp)
        return float(pin.computeKineticEnergy(self.model, self.data, qp, T.T @ dq))

    def potential_energy(self, q):
        return float(pin.computePotentialEnergy(self.model, self.data, self._q(q)))
