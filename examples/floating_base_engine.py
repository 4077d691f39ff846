"""Floating-base derivations checked by urdfdyn: a free-floating box, and a humanoid.

With BOX="examples/floating_box.urdf --floating-base" and E=examples/floating_base_engine.py:

    urdfdyn check $BOX --engine $E:FloatingBody              # PASS
    urdfdyn check $BOX --engine $E:FloatingBodyWorldFrame    # FAIL: 'world-aligned' convention
    urdfdyn check $BOX --engine $E:FloatingBodyWrapped       # PASS, once wrapped
    urdfdyn check $BOX --engine $E:FloatingBodySignError     # FAIL: root_joint.vx ... vz
    urdfdyn check talos --engine $E:TalosFromDrake           # PASS

``FloatingBody`` is the textbook Newton–Euler dynamics of one rigid body in urdfdyn's
(Pinocchio's) base convention: the velocity ``dq = (v, ω)`` is the body frame's spatial velocity
in the body frame, linear first; with ``accepts_configuration = True`` every ``q`` it gets is
Pinocchio's configuration ``(x, y, z, qx, qy, qz, qw)``, and ``description.base_pose(q)`` turns
it into the position and the rotation matrix.

``FloatingBodyWorldFrame`` is a correct derivation in another convention: ``dq = (ṗ, ω)`` both in
the world frame (Pinocchio's LOCAL_WORLD_ALIGNED). ``urdfdyn check`` fails it and says so
("matches the reference ... read in the 'world-aligned' convention"); ``FloatingBodyWrapped``
wraps it with ``ud.in_base_convention`` and passes. ``FloatingBodySignError`` has the sign of
gravity's force wrong: the report names the rows ``root_joint.vx`` ... ``root_joint.vz``.

``DrakeStyleDynamics`` stands for an engine written in Drake's convention (``q = (qw, qx, qy, qz,
x, y, z, joints)``, ``dq = (ω, ṗ, joint rates)`` in the world frame): here it is Pinocchio itself
re-expressed that way, so it works for any floating-base robot; ``TalosFromDrake`` wraps it.
"""

import numpy as np
import pinocchio as pin

import urdfdyn as ud


def skew(w):
    """The cross-product matrix [w]×: ``skew(w) @ x == np.cross(w, x)``."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


class FloatingBody:
    """One free rigid body (the root link's inertial), single states, Pinocchio's convention.

    Body frame B at the link's origin: mass m, centre of mass c in B, inertia I_c about the
    centre of mass in B's axes. dq = (v, ω) in B; gravity g0 along −z of the world.
    """

    accepts_configuration = True   # q = (x, y, z, qx, qy, qz, qw): position + unit quaternion

    def __init__(self, description):
        inertial = description.urdf.robot.links[0].inertial
        if not description.floating_base or description.n_dof != 6:
            raise ValueError("FloatingBody is one free rigid body: load the box with "
                             "--floating-base")
        self.describe = description
        self.m = inertial.mass
        rotation, self.c = inertial.origin[:3, :3], inertial.origin[:3, 3]
        self.I_c = rotation @ inertial.inertia @ rotation.T
        self.g0 = description.gravity

    def pose(self, q):
        return self.describe.base_pose(q)          # (position in the world, R: body -> world)

    def mass_matrix(self, q):
        m, C = self.m, skew(self.c)
        return np.block([[m * np.eye(3), -m * C], [m * C, self.I_c - m * C @ C]])

    def gravity_vector(self, q):
        """∂V/∂q for V = m g0 (p + R c)·z: the weight's force and moment, in B."""
        _, R = self.pose(q)
        up = self.m * self.g0 * (R.T @ np.array([0.0, 0.0, 1.0]))
        return np.concatenate([up, np.cross(self.c, up)])

    def inverse_dynamics(self, q, dq, ddq):
        """M ddq + v ×* (M v) + g: Newton–Euler of one body in its own frame."""
        v, w = dq[:3], dq[3:]
        h = self.mass_matrix(q) @ dq                       # momentum (linear, angular about B)
        bias = np.concatenate([np.cross(w, h[:3]), np.cross(w, h[3:]) + np.cross(v, h[:3])])
        return self.mass_matrix(q) @ ddq + bias + self.gravity_vector(q)

    def kinetic_energy(self, q, dq):
        return 0.5 * dq @ self.mass_matrix(q) @ dq

    def potential_energy(self, q):
        p, R = self.pose(q)
        return self.m * self.g0 * (p + R @ self.c)[2]


class FloatingBodySignError(FloatingBody):
    """The same, with the weight's force pointing the wrong way (its moment kept)."""

    def gravity_vector(self, q):
        g = super().gravity_vector(q)
        return np.concatenate([-g[:3], g[3:]])


class FloatingBodyWorldFrame(FloatingBody):
    """One free rigid body derived in the world frame: dq = (ṗ, ω_W), forces (F, moment about p).

    Newton–Euler about the centre of mass at p + r, r = R c: F = m (a_com + g0 z) and the
    moment about the centre of mass I_W α + ω × I_W ω, with I_W = R I_c Rᵀ.
    """

    def mass_matrix(self, q):
        _, R = self.pose(q)
        m, Rr = self.m, skew(R @ self.c)
        return np.block([[m * np.eye(3), -m * Rr], [m * Rr, R @ self.I_c @ R.T - m * Rr @ Rr]])

    def gravity_vector(self, q):
        _, R = self.pose(q)
        weight = np.array([0.0, 0.0, self.m * self.g0])
        return np.concatenate([weight, np.cross(R @ self.c, weight)])

    def inverse_dynamics(self, q, dq, ddq):
        _, R = self.pose(q)
        r, I_W = R @ self.c, R @ self.I_c @ R.T
        w, alpha = dq[3:], ddq[3:]
        a_com = ddq[:3] + np.cross(alpha, r) + np.cross(w, np.cross(w, r))
        force = self.m * (a_com + np.array([0.0, 0.0, self.g0]))
        moment = np.cross(r, force) + I_W @ alpha + np.cross(w, I_W @ w)
        return np.concatenate([force, moment])


def FloatingBodyWrapped(description):
    """FloatingBodyWorldFrame read in its own convention: passes."""
    return ud.in_base_convention(FloatingBodyWorldFrame(description), "world-aligned",
                                 description)


class DrakeStyleDynamics:
    """Pinocchio's dynamics in Drake's convention, one state at a time (stands for your engine).

    q = (qw, qx, qy, qz, x, y, z, joints...), dq = (ω_W, ṗ, joint rates): v_drake = T v_pin with
    T = [[0, R], [R, 0]] on the base (R body -> world), identity on the joints.
    """

    def __init__(self, description):
        self.model = description.robot.model
        self.data = self.model.createData()

    def _pinocchio(self, q, dq=None):
        """Pinocchio's q, T and, with dq, Pinocchio's v and dT/dt."""
        qw, qx, qy, qz = q[:4]
        q_pin = np.concatenate([q[4:7], [qx, qy, qz, qw], q[7:]])
        R = pin.Quaternion(qw, qx, qy, qz).toRotationMatrix()
        T = np.eye(len(q) - 1)
        T[:6, :6] = np.block([[np.zeros((3, 3)), R], [R, np.zeros((3, 3))]])
        if dq is None:
            return q_pin, T
        v = T.T @ dq
        Rdot = R @ skew(v[3:6])
        T_dot = np.zeros_like(T)
        T_dot[:6, :6] = np.block([[np.zeros((3, 3)), Rdot], [Rdot, np.zeros((3, 3))]])
        return q_pin, T, v, T_dot

    def mass_matrix(self, q):
        q_pin, T = self._pinocchio(q)
        M = pin.crba(self.model, self.data, q_pin)
        return T @ (np.triu(M) + np.triu(M, 1).T) @ T.T

    def gravity_vector(self, q):
        q_pin, T = self._pinocchio(q)
        return T @ pin.computeGeneralizedGravity(self.model, self.data, q_pin)

    def inverse_dynamics(self, q, dq, ddq):
        q_pin, T, v, T_dot = self._pinocchio(q, dq)
        return T @ pin.rnea(self.model, self.data, q_pin, v, T.T @ (ddq - T_dot @ v))

    def forward_dynamics(self, q, dq, tau):
        q_pin, T, v, T_dot = self._pinocchio(q, dq)
        return T @ pin.aba(self.model, self.data, q_pin, v, T.T @ tau) + T_dot @ v


def TalosFromDrake(description):
    """DrakeStyleDynamics read in its own convention (any floating-base robot: talos, solo12)."""
    return ud.in_base_convention(DrakeStyleDynamics(description), "drake", description)
