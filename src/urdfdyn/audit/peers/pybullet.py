r"""The PyBullet peer: a URDF loaded by PyBullet 3.2, its dynamics in urdfdyn's convention.

Each model gets its own ``BulletClient(connection_mode=pybullet.DIRECT)`` (nothing global
leaks; :meth:`PyBulletModel.close` disconnects). PyBullet's C-level printing is captured and
kept as the model's ``warnings``.

Readings:

* ``"as-loaded"``: ``loadURDF`` with the default flags (PyBullet then computes link inertias
  from the collision shapes), ``setGravity(0, 0, -9.81)`` in the world, as a user would.
* ``"as-intended"``: ``URDF_USE_INERTIA_FROM_FILE``, and gravity
  given in the root's inertial frame (PyBullet's inverse dynamics and mass matrix take the
  root's inertial frame as the world frame: a fixed root whose ``<inertial>`` is rotated tilts
  the robot otherwise). Not ``URDF_MAINTAIN_LINK_ORDER``: PyBullet 3.2.7 segfaults with it on
  example-robot-data's ur5 (joints are mapped by name, so the order does not matter).

Quantities come from ``calculateMassMatrix`` and ``calculateInverseDynamics`` (g at zero
velocity and acceleration, C·dq = ID(q, dq, 0) − g). PyBullet has no forward-dynamics call
that returns accelerations, so ``ddq`` solves ``M ddq = τ − h`` with PyBullet's own M and
``h = ID(q, dq, 0)``. Joints are mapped by URDF name (``getJointInfo``).

Floating base (measured on PyBullet 3.2.7 against Pinocchio, tests/test_peer_pybullet.py):
PyBullet's base coordinates are those of the root's *inertial* frame I (origin at the root's
COM, axes the principal axes PyBullet chose; ``getDynamicsInfo(body, -1)`` gives ``c``, ``R_i``):
velocities ``(ω_I, v_I)`` in I, angular first; the returned generalised forces are ``(f, n)``,
force first; the base acceleration is the classical one, ``a_lin = v̇_I + ω_I × v_I``. With
urdfdyn's ``(v_B, ω_B)`` in the root link frame B:

.. math::
    \begin{pmatrix}ω_I\\ v_I\end{pmatrix} = T \begin{pmatrix}v_B\\ ω_B\end{pmatrix},\quad
    T = \begin{pmatrix}0 & R_i^T\\ R_i^T & -R_i^T[c]_×\end{pmatrix},\quad
    M = T^T M_{pb} T,\quad τ = T^T τ_{pb}(T v, T a + (0, ω_I × v_I))

(T is constant, so Ṫ = 0). In body coordinates nothing but gravity depends on the base pose;
PyBullet's quaternion argument of the floating-base inverse dynamics does not give Pinocchio's
gravity torques, so the as-intended reading passes the identity orientation and sets gravity
to ``R_Iᵀ g`` (exact); the as-loaded reading passes the root's pose as a user would.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from ...errors import EngineError, InvalidInput
from ..peer import READINGS, PeerExplanation, PeerQuantities
from . import _pybullet_io as io
from ._pybullet_io import INSTALL_HINT, import_pybullet, meshes_pinned, quiet

__all__ = ["PEER", "PyBulletPeer", "PyBulletModel", "GRAVITY"]

GRAVITY = np.array([0.0, 0.0, -9.81])
"""World gravity as a user sets it, ``setGravity(0, 0, -9.81)`` [m/s²]."""


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rotation(quat_xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = np.asarray(quat_xyzw, dtype=float) / np.linalg.norm(quat_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _quaternion(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    k = int(np.argmax([t, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + 2 * R[0, 0] - t)
        q = [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + 2 * R[1, 1] - t)
        q = [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + 2 * R[2, 2] - t)
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
    return np.array(q)


def _refused(call: str, exc: BaseException, printed: list[str]) -> str:
    cause = exc.__cause__ or exc
    return (f"PyBullet's {call} failed ({cause}; {'; '.join(printed) or 'no message'}); a "
            f"heavy link with a rotated inertia makes its inverse dynamics refuse the rounding "
            f"asymmetry of its own parallel-axis shift: try --fix-for pybullet")


_KNOWN = (
    ("No inertial data for link", "pybullet-default-inertial",
     "PyBullet gave link {link!r} (no <inertial>) 1 kg and a unit inertia",
     "an explicit zero <inertial> (--fix-for pybullet)", ()),
    ("Bad inertia tensor properties", "pybullet-triangle-zero",
     "PyBullet set link {link!r}'s inertia to zero (it violates the triangle inequality)",
     "a physical tensor in the file", ("M", "Cdq", "tau", "ddq")),
)


def explain_warnings(warnings: tuple[str, ...]) -> tuple[PeerExplanation, ...]:
    """PyBullet's own load messages as explanations, once each (the audit merges them in)."""
    out = []
    for line in warnings:
        for start, code, what, remedy, quantities in _KNOWN:
            if start in line:
                found = re.search(r"\(link ([^)]+)\)|for link: (\S+)", line)
                link = next((g for g in found.groups() if g), None) if found else None
                out.append(PeerExplanation(code, what.format(link=link), link=link,
                                           remedy=remedy, quantities=quantities))
    return tuple(dict.fromkeys(out))     # PyBullet repeats some messages


def _mimics(root: Any) -> dict[str, tuple[str, float, float]]:
    """Each ``<mimic>`` joint of the URDF: (master, multiplier, offset [rad or m])."""
    out = {}
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and mimic.get("joint"):
            out[joint.get("name")] = (mimic.get("joint"), float(mimic.get("multiplier", "1")),
                                      float(mimic.get("offset", "0")))
    return out


class PyBulletModel:
    """One URDF loaded by PyBullet in one reading (see the module docstring).

    Attributes:
        peer: ``"pybullet"``.
        reading: ``"as-loaded"`` or ``"as-intended"``.
        joint_names: urdfdyn's 1-DOF joints (``Robot.dof_names`` without the base), the order
            of ``q``, ``dq``, ... in :meth:`quantities`.
        warnings: what PyBullet printed while loading.
        total_mass: the sum of ``getDynamicsInfo`` masses, root and links [kg], as PyBullet
            reports them: a fixed root has mass 0 there (PyBullet makes it static; its mass
            does not enter a fixed base's dynamics).
        floating: whether the root is free.
        explanations: PyBullet's load messages as :class:`PeerExplanation` (missing inertial,
            zeroed inertia), naming the link.
    """

    peer = "pybullet"

    def __init__(self, urdf_path: str, reading: str, *, floating: bool,
                 mimic: str = "independent", package_dirs: tuple[str, ...] = ()) -> None:
        from ...model.robot import load

        pb, BulletClient = import_pybullet()
        robot = load(urdf_path, floating_base=floating, geometry=False, mimic=mimic,
                     package_dirs=list(package_dirs))
        self.reading, self.floating = reading, floating
        self._nb = 6 if floating else 0
        self.joint_names = tuple(robot.dof_names[self._nb:])
        # Pinocchio's configuration of a continuous joint is (cos, sin): where each angle is
        model = robot.model
        self._cs = {model.joints[i].idx_v - self._nb: model.joints[i].idx_q
                    for i in range(1, model.njoints)
                    if model.joints[i].nq == 2 and model.joints[i].nv == 1}
        self._nq_pin = model.nq
        # not URDF_MAINTAIN_LINK_ORDER: PyBullet 3.2.7 segfaults with it on ur5 (joints are
        # mapped by name anyway)
        flags = 0 if reading == "as-loaded" else pb.URDF_USE_INERTIA_FROM_FILE
        self._pb = pb
        failure: BaseException | None = None
        with meshes_pinned(robot) as readable, quiet() as printed:
            self._client = BulletClient(connection_mode=pb.DIRECT)
            try:
                self._body = self._client.loadURDF(readable, useFixedBase=not floating,
                                                   flags=flags)
            except pb.error as exc:
                failure = exc
        if failure is not None:
            self.close()
            said = "; ".join(printed) or "no message"
            link, where = io.missing_mesh(said, robot.urdf.root)
            raise EngineError(f"{where}{urdf_path}: PyBullet cannot load the URDF "
                              f"({failure}): {said}", link=link) from failure
        self.warnings = tuple(printed)
        self.explanations = explain_warnings(self.warnings)
        self.uncomputed: dict[str, str] = {}
        self._root = robot.urdf.root
        c, body = self._client, self._body
        order: dict[str, int] = {}
        for j in range(c.getNumJoints(body)):
            info = c.getJointInfo(body, j)
            if info[2] != pb.JOINT_FIXED:
                order[info[1].decode()] = len(order)
        mimics = _mimics(robot.urdf.root)
        missing = [n for n in self.joint_names if n not in order]
        extra = [n for n in order if n not in self.joint_names
                 and mimics.get(n, ("",))[0] not in self.joint_names]
        if missing or extra:
            name = (missing or extra)[0]
            raise EngineError(f"{urdf_path}: PyBullet's movable joints differ from urdfdyn's "
                              f"(only in urdfdyn: {missing}; only in PyBullet: {extra})",
                              joint=name)
        n, nb = len(self.joint_names), self._nb
        # x_pb = P x + offset: a permutation, and each coupled mimic joint (PyBullet moves it
        # freely) follows its master: q = multiplier·q_master + offset; then M = Pᵀ M_pb P
        # and τ = Pᵀ τ_pb, which is Pinocchio's coupled mimic model
        self._P = np.zeros((nb + len(order), nb + n))
        self._offset = np.zeros(len(order))
        column = {name: k for k, name in enumerate(self.joint_names)}
        for name, row in order.items():
            if name in column:
                self._P[nb + row, nb + column[name]] = 1.0
            else:
                master, multiplier, offset = mimics[name]
                self._P[nb + row, nb + column[master]] = multiplier
                self._offset[row] = offset
        self.total_mass = float(sum(c.getDynamicsInfo(body, j)[0]
                                    for j in range(-1, c.getNumJoints(body))))
        info = c.getDynamicsInfo(body, -1)
        if floating and info[0] == 0.0:
            root = c.getBodyInfo(body)[0].decode()
            self.close()
            raise EngineError(f"{urdf_path}: PyBullet makes a root link of mass 0 static, so "
                              f"it has no floating base; give the root a mass (or audit the "
                              f"fixed base)", link=root)
        self._com, self._Ri = np.array(info[3]), _rotation(np.array(info[4]))
        if floating:
            Z, Rt = np.zeros((3, 3)), self._Ri.T
            self._P[:6, :6] = np.block([[Z, Rt], [Rt, -Rt @ _skew(self._com)]])

    def close(self) -> None:
        """Disconnect the model's PyBullet client (idempotent)."""
        client = getattr(self, "_client", None)
        if client is not None:
            self._client = None
            with quiet():
                client.disconnect()

    def __enter__(self) -> PyBulletModel:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _split(self, q: np.ndarray) -> tuple[np.ndarray | None, np.ndarray]:
        """Base pose (p, quaternion xyzw) or None, and the joint angles [rad or m] of ``q``."""
        q = np.asarray(q, dtype=float).reshape(-1)
        n, nb = len(self.joint_names), 7 if self.floating else 0
        if q.shape[0] == nb + n:
            angles = q[nb:]
        elif q.shape[0] == self._nq_pin:
            angles = np.empty(n)
            v_to_q = self._pin_q_index(nb)
            for k in range(n):
                i = v_to_q[k]
                angles[k] = np.arctan2(q[i + 1], q[i]) if k in self._cs else q[i]
        else:
            raise InvalidInput(f"q has {q.shape[0]} entries; PyBullet model of "
                               f"{n} joints takes {nb + n} (angles) or {self._nq_pin} "
                               f"(Pinocchio's configuration)")
        return (q[:7] if self.floating else None), angles

    def _pin_q_index(self, nb: int) -> list[int]:
        index, i = [], nb
        for k in range(len(self.joint_names)):
            index.append(i)
            i += 2 if k in self._cs else 1
        return index

    def _setup(self, base: np.ndarray | None, angles: np.ndarray) -> tuple[list, list]:
        """Gravity for this state; PyBullet's positions for ID and for the mass matrix."""
        Pj = self._P[self._nb:, self._nb:]
        joints = list(Pj @ angles + self._offset)
        if base is None:
            R_I = self._Ri
            id_q = joints
        else:
            R_I = _rotation(base[3:7]) @ self._Ri
            p_I = base[:3] + _rotation(base[3:7]) @ self._com
            quat = [0.0, 0.0, 0.0, 1.0] if self.reading == "as-intended" else list(_quaternion(R_I))
            id_q = list(p_I) + quat + joints
        gravity = R_I.T @ GRAVITY if self.reading == "as-intended" else GRAVITY
        self._client.setGravity(*gravity)
        return id_q, joints

    def _inverse(self, id_q: list, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        v, a = self._P @ dq, self._P @ ddq
        if self.floating:
            a[3:6] += np.cross(v[:3], v[3:6])
        with quiet() as printed:
            try:
                out = np.array(self._client.calculateInverseDynamics(self._body, id_q, list(v),
                                                                     list(a)))
            except (self._pb.error, SystemError) as exc:
                raise EngineError(_refused("calculateInverseDynamics", exc, printed)) from exc
        if self.floating:
            out = np.concatenate([out[3:6], out[:3], out[6:]])
        return self._P.T @ out

    def quantities(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                   tau: np.ndarray) -> PeerQuantities:
        """PyBullet's M, g, C·dq, τ and ddq at one state, in urdfdyn's convention.

        Args:
            q: angles in :attr:`joint_names` order, shape (n,) (a floating base: Pinocchio's
                ``(x y z, qx qy qz qw)`` first), or Pinocchio's configuration, shape (nq,).
            dq: velocities [rad/s], shape (nv,) (a floating base: ``(v, ω)`` in the root frame).
            ddq: accelerations for the inverse dynamics [rad/s²], shape (nv,).
            tau: torques for the forward dynamics [N·m], shape (nv,).

        Returns:
            The quantities; ``ddq`` solves ``M ddq = τ − h`` from PyBullet's own M and h
            (PyBullet has no forward-dynamics call that returns accelerations).

        Raises:
            EngineError: PyBullet refused (the model was closed, or its inverse dynamics
                rejected an inertia).
        """
        if self._client is None:
            raise EngineError("the PyBullet model was closed")
        base, angles = self._split(q)
        dq, ddq, tau = (np.asarray(x, dtype=float).reshape(-1) for x in (dq, ddq, tau))
        id_q, joints = self._setup(base, angles)
        zero = np.zeros_like(dq)
        with quiet() as printed:
            try:
                M_pb = np.array(self._client.calculateMassMatrix(self._body, joints))
            except (self._pb.error, SystemError) as exc:
                raise EngineError(_refused("calculateMassMatrix", exc, printed)) from exc
        M = self._P.T @ M_pb @ self._P
        M = 0.5 * (M + M.T)
        g = self._inverse(id_q, zero, zero)
        h = self._inverse(id_q, dq, zero)
        tau_id = self._inverse(id_q, dq, ddq)
        try:
            ddq_out: np.ndarray | None = np.linalg.solve(M, tau - h)
        except np.linalg.LinAlgError:   # M singular here: the other quantities still count
            ddq_out = None
            if "ddq" not in self.uncomputed:   # why, once: the joints M has no inertia along
                found = io.singular_explanation(M, self._nb, self.joint_names, self._root)
                self.uncomputed["ddq"] = found.message
                self.explanations = self.explanations + (found,)
        return PeerQuantities(M=M, g=g, Cdq=h - g, tau=tau_id, ddq=ddq_out)


class PyBulletPeer:
    """The PyBullet adapter (importing this module imports no pybullet)."""

    name = "pybullet"

    def available(self) -> str | None:
        """``None`` if pybullet imports, else the reason and the install hint."""
        try:
            import_pybullet()
        except ImportError:
            return INSTALL_HINT
        return None

    def load(self, urdf_path: str, reading: str, *, floating: bool,
             mimic: str = "independent", package_dirs: tuple[str, ...] = ()) -> PyBulletModel:
        """Load ``urdf_path`` in ``reading``, fixed base unless ``floating``.

        ``mimic``: ``"independent"`` (PyBullet's own reading, and the audit's: each mimic joint
        is a joint of its own) or ``"coupled"`` (each follows its master, as urdfdyn's default
        ``load``; the adapter projects PyBullet's dynamics onto the masters).
        ``package_dirs``: folders holding the packages of ``package://`` meshes (PyBullet then
        reads a copy with the meshes resolved, see :func:`._pybullet_io.meshes_pinned`).

        Raises:
            InvalidInput: an unknown reading (the message lists the valid ones).
            EngineError: PyBullet cannot load the file, or its joints differ from urdfdyn's.
        """
        if reading not in READINGS:
            raise InvalidInput(f"unknown reading {reading!r}; valid: {', '.join(READINGS)}")
        return PyBulletModel(urdf_path, reading, floating=floating, mimic=mimic,
                             package_dirs=tuple(package_dirs))

    def fix(self, urdf_text: str, *, floating: bool = False) -> tuple[str, list[str]]:
        """A copy PyBullet reads as urdfdyn does; see :mod:`._pybullet_fix`.

        ``floating``: the copy is for a floating base, whose root must keep its mass.
        """
        from ._pybullet_fix import fix_for_pybullet

        return fix_for_pybullet(urdf_text, floating=floating)

    def describe(self) -> dict[str, Any]:
        """The readings in words (for reports)."""
        return {"as-loaded": "loadURDF default flags, setGravity(0, 0, -9.81)",
                "as-intended": "URDF_USE_INERTIA_FROM_FILE, gravity in the root's inertial "
                               "frame"}


PEER = PyBulletPeer()
"""The registered adapter."""
