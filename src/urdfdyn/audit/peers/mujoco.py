"""The MuJoCo peer: a URDF loaded by ``mujoco`` (``pip install urdfdyn[peers]``) in two readings.

Readings (:mod:`urdfdyn.audit.peers._mujoco_text` prepares the text):

- ``"as-loaded"``: what ``MjModel.from_xml_path`` gives a user (mesh paths resolved, geometry
  MuJoCo cannot read dropped, with a warning): ``fusestatic``, ``inertiafromgeom="auto"``,
  contacts and joint limits on, ``<dynamics>`` as damping and frictionloss, gravity 9.81 −z.
- ``"as-intended"``: ``inertiafromgeom="false" fusestatic="false" balanceinertia="false"
  discardvisual="true"``, no geometry, constraints (contacts, limits, frictionloss) disabled,
  damping, stiffness and armature 0, gravity 9.81 −z.

MuJoCo's URDF importer welds the root link to the world (it has no joint; ``fusestatic`` then
fuses it into the world body, so its mass is not in ``body_mass``). A floating base gets a free
joint on the root body through ``MjSpec``. Conventions, converted exactly: MuJoCo's free joint has
qpos = (p, quaternion w x y z), qvel = (ṗ in the world frame, ω in the body frame); urdfdyn's
(Pinocchio's) q = (p, quaternion x y z w), dq = (v, ω) with v = Rᵀṗ. So qvel = A dq with
A = blockdiag(R, I) (orthogonal), generalized forces map by A (τ_mj = A τ), M_urdfdyn = Aᵀ M_mj A,
and qacc = A ddq + c with c = (R (ω × v), 0): the derivative of R·v.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from ...errors import EngineError, InvalidInput
from ..peer import READINGS, PeerExplanation, PeerQuantities
from ._mujoco_explain import (
    contact_reasons,
    explain,
    name_geoms,
    state_explanations,
    state_notes,
)
from ._mujoco_explain import states_text as _states
from ._mujoco_text import fix_text, prepared_text

__all__ = ["MujocoPeer", "MujocoModel", "PEER"]

INSTALL_HINT = "mujoco not installed: pip install urdfdyn[peers]"


def _rotation_xyzw(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quat
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class MujocoModel:
    """One URDF loaded one way by MuJoCo: a :class:`~urdfdyn.audit.peer.PeerModel`.

    See the module docstring for the readings and the conversions.

    Attributes:
        peer: ``"mujoco"``.
        reading: ``"as-loaded"`` or ``"as-intended"``.
        joint_names: MuJoCo's hinge and slide joints (URDF names), in MuJoCo's order.
        total_mass: sum of MuJoCo's ``body_mass`` [kg] (a welded root fused into the world
            is not counted: see :attr:`explanations`).
        floating: whether the root has a free joint.
        model, data: the ``MjModel`` and ``MjData``.
    """

    peer = "mujoco"

    def __init__(self, mujoco: Any, model: Any, robot: Any, reading: str, floating: bool,
                 notes: list[str], explanations: list[PeerExplanation],
                 geoms: dict[str, str] | None = None):
        self._mj, self.model, self.robot = mujoco, model, robot
        self._geom_links = {int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g)): link
                            for g, link in (geoms or {}).items()}
        self._reasons = contact_reasons(robot.urdf.root, floating)
        self._lines = {link.get("name"): link.find("collision").sourceline
                       for link in robot.urdf.root.iterchildren("link")
                       if link.find("collision") is not None}
        self.data = mujoco.MjData(model)
        self.reading, self.floating = reading, floating
        self._notes, self._explanations = list(notes), list(explanations)
        self._seen: dict[str, list[int]] = {}   # note -> the sampled states it was seen at
        self._state = 0
        obj = mujoco.mjtObj.mjOBJ_JOINT
        kinds = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        self.joint_names = tuple(mujoco.mj_id2name(model, obj, j) for j in range(model.njnt)
                                 if int(model.jnt_type[j]) in kinds)
        self.total_mass = float(np.sum(model.body_mass))
        # urdfdyn's 1-DOF joints -> (Pinocchio idx_q, its nq, MuJoCo qpos address, dof address)
        self._map: list[tuple[int, int, int, int]] = []
        self.missing: list[str] = []
        pm = robot.model
        for i in range(1, pm.njoints):
            joint = pm.joints[i]
            if joint.nv != 1:
                continue
            jid = mujoco.mj_name2id(model, obj, pm.names[i])
            if jid < 0:
                self.missing.append(pm.names[i])
                continue
            self._map.append((joint.idx_q, joint.nq, int(model.jnt_qposadr[jid]),
                              int(model.jnt_dofadr[jid])))
        self._free = None
        if floating:
            kind = int(mujoco.mjtJoint.mjJNT_FREE)
            free = [j for j in range(model.njnt) if int(model.jnt_type[j]) == kind]
            self._free = (int(model.jnt_qposadr[free[0]]), int(model.jnt_dofadr[free[0]]))
        extra = [n for n in self.joint_names if n not in robot.joint_names]
        for name in self.missing:
            self._notes.append(f"joint {name!r} of the URDF is not a MuJoCo joint (dropped or "
                               "renamed by MuJoCo's importer)")
        for name in extra:
            self._notes.append(f"MuJoCo joint {name!r} is not one of urdfdyn's joints")

    def _observe(self) -> None:
        """Record the constraints active now, at the current sampled state."""
        for note in state_notes(self._mj, self.model, self.data, self._geom_links,
                                self._reasons):
            states = self._seen.setdefault(note, [])
            if not states or states[-1] != self._state:
                states.append(self._state)

    @property
    def warnings(self) -> tuple[str, ...]:
        """What loading changed and what MuJoCo said (compile messages, per-state notes)."""
        return tuple(self._notes) + tuple(f"{n} (sampled state(s) {_states(s)})"
                                          for n, s in sorted(self._seen.items()))

    @property
    def explanations(self) -> tuple[PeerExplanation, ...]:
        """MuJoCo behaviours found in this model that change its dynamics.

        Those found at load, and the constraints seen active at the states asked for so far
        (:meth:`quantities`; the states counted from 0 in the order asked).
        """
        return tuple(self._explanations) + state_explanations(self._seen, self._lines)

    def _operator(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(MuJoCo qpos, A with qvel = A dq, R of the root or None) at urdfdyn's ``q``."""
        robot, nv = self.robot, self.model.nv
        q = np.asarray(q, dtype=float)
        n1 = sum(1 for _ in self._map) + len(self.missing)
        angles_len = (7 + n1) if self.floating else n1
        if q.shape == (angles_len,):
            cfg = robot.configuration(q if not self.floating else
                                      np.concatenate([np.zeros(6), q[7:]]))
            if self.floating:
                cfg = np.array(cfg, dtype=float)
                cfg[:7] = q[:7]
        elif q.shape == (robot.nq,):
            cfg = robot.configuration(q)
        else:
            base = ", after x y z and a quaternion x y z w" if self.floating else ""
            pin = f" or ({robot.nq},) (Pinocchio's configuration)" if robot.nq != angles_len \
                else ""
            raise InvalidInput(f"q must have shape ({angles_len},) (joint angles{base}){pin}, "
                               f"got {q.shape}")
        if self.missing:
            raise EngineError(f"MuJoCo has no joint {self.missing[0]!r} of the URDF: its "
                              "quantities cannot be mapped", joint=self.missing[0])
        qpos = np.array(self.model.qpos0, dtype=float)
        A = np.zeros((nv, robot.nv))
        pm = robot.model
        col = {pm.joints[i].idx_q: pm.joints[i].idx_v for i in range(1, pm.njoints)}
        for idx_q, nq, adr_q, adr_v in self._map:
            qpos[adr_q] = cfg[idx_q] if nq == 1 else np.arctan2(cfg[idx_q + 1], cfg[idx_q])
            A[adr_v, col[idx_q]] = 1.0
        R = None
        if self._free is not None:
            aq, av = self._free
            quat = cfg[3:7] / np.linalg.norm(cfg[3:7])
            R = _rotation_xyzw(quat)
            qpos[aq:aq + 3] = cfg[:3]
            qpos[aq + 3:aq + 7] = (quat[3], quat[0], quat[1], quat[2])
            A[av:av + 3, 0:3] = R
            A[av + 3:av + 6, 3:6] = np.eye(3)
        return qpos, A, R

    def _drift(self, A: np.ndarray, R: np.ndarray | None, dq: np.ndarray) -> np.ndarray:
        """The drift c = d(A)/dt·dq (MuJoCo qvel order): (R (ω × v), 0) at a free joint, else 0."""
        c = np.zeros(self.model.nv)
        if self._free is not None and R is not None:
            av = self._free[1]
            c[av:av + 3] = R @ np.cross(dq[3:6], dq[0:3])
        return c

    def _run(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        d = self.data
        self._mj.mj_resetData(self.model, d)
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        self._mj.mj_forward(self.model, d)

    def quantities(self, q, dq, ddq, tau) -> PeerQuantities:
        """M, g, C·dq, τ and ddq at one state, in urdfdyn's order and convention.

        Args:
            q: joint angles [rad or m], shape (n,), or for a floating base (x y z, quaternion
                x y z w, joint angles), shape (7 + n,); Pinocchio's configuration also works.
            dq: velocities, shape (nv,) (a floating base: (v, ω) in the root frame).
            ddq: accelerations for ``mj_inverse`` [rad/s²], shape (nv,).
            tau: generalized forces for ``mj_forward`` [N·m], shape (nv,).

        Returns:
            The quantities (``mj_fullM``; ``qfrc_bias`` at dq = 0 and dq; ``qfrc_inverse``;
            ``qacc`` with ``qfrc_applied``), each mapped back by Aᵀ.
        """
        mj, m, d = self._mj, self.model, self.data
        qpos, A, R = self._operator(q)
        dq, ddq, tau = (np.asarray(x, dtype=float) for x in (dq, ddq, tau))
        c = self._drift(A, R, dq)
        self._run(qpos, np.zeros(m.nv))
        M_mj = np.zeros((m.nv, m.nv))
        mj.mj_fullM(m, d, M_mj)
        g_mj = np.array(d.qfrc_bias)
        self._run(qpos, A @ dq)
        self._observe()
        Cdq_mj = np.array(d.qfrc_bias) - g_mj + M_mj @ c
        mj.mj_resetData(m, d)
        d.qpos[:], d.qvel[:], d.qacc[:] = qpos, A @ dq, A @ ddq + c
        mj.mj_inverse(m, d)
        tau_mj = np.array(d.qfrc_inverse)
        self._run(qpos, A @ dq)
        d.qfrc_applied[:] = A @ tau
        mj.mj_forward(m, d)
        self._observe()
        self._state += 1
        ddq_out = A.T @ (np.array(d.qacc) - c)
        return PeerQuantities(M=A.T @ M_mj @ A, g=A.T @ g_mj, Cdq=A.T @ Cdq_mj,
                              tau=A.T @ tau_mj, ddq=ddq_out)


_REFUSALS = (
    ("mjMINVAL", "MuJoCo refuses a moving body with mass or a principal moment below 1e-15 "
     "(URDF and Pinocchio accept a massless link); --fix-for mujoco raises them to 1e-12"),
    ("positive eigenvalues", "MuJoCo refuses a singular or indefinite inertia tensor; "
     "--fix-for mujoco regularises a rod or point mass (1e-12 kg·m²), an indefinite one must be "
     "fixed in the URDF"),
    ("A + B >= C", "the principal moments violate the triangle inequality (no rigid body has "
     "them); MuJoCo's balanceinertia would change them: fix the URDF's inertia"),
    ("mesh volume", "the link has no <inertial>, so MuJoCo computes one from its mesh "
     "(inertiafromgeom); --fix-for mujoco drops the collision geometry"),
)


def _float(text: str | None) -> float:
    try:
        return float(text or 0.0)
    except ValueError:
        return 0.0


def _compile_error(exc: Exception, root: Any) -> EngineError:
    """MuJoCo's compile error as one line naming the link, its line and why, when known."""
    text = " ".join(str(exc).split())
    found = re.search(r"Element name '([^']*)'", text)
    link = found.group(1) if found else None
    element = next((el for el in root.iterchildren("link") if el.get("name") == link), None)
    why = next((w for key, w in _REFUSALS if key in text), "")
    if element is not None:   # the element at fault: the <inertia>, a 0 <mass>, the <link>
        mass = element.find("inertial/mass")
        massless = mass is not None and _float(mass.get("value")) <= 0.0
        where = (mass if massless and "mjMINVAL" in text else element.find("inertial/inertia"))
        where = element if where is None else where
        bare = " (no <inertial>)" if element.find("inertial") is None else ""
        why = f"; link {link!r} (line {where.sourceline}){bare}: {why or 'see the message'}"
    elif why:
        why = f"; {why}"
    return EngineError(f"MuJoCo refused the model: {text}{why}", link=link)


class MujocoPeer:
    """The MuJoCo adapter (:class:`~urdfdyn.audit.peer.Peer`); importing it imports no mujoco."""

    name = "mujoco"

    def available(self) -> str | None:
        """``None`` if ``mujoco`` imports, else the install hint."""
        try:
            import mujoco  # noqa: F401
        except ImportError:
            return INSTALL_HINT
        return None

    def load(self, urdf_path: str, reading: str, *, floating: bool,
             package_dirs=()) -> MujocoModel:
        """Load ``urdf_path`` (a URDF file or an example-robot-data name) in ``reading``.

        Args:
            urdf_path: the URDF file (or a robot name urdfdyn knows).
            reading: ``"as-loaded"`` or ``"as-intended"``.
            floating: give the root link a free joint.
            package_dirs: extra folders holding ``package://`` packages.

        Raises:
            InvalidInput: an unknown reading.
            EngineError: mujoco is not installed, or MuJoCo refuses the model (its message, the
                link it names).
        """
        if reading not in READINGS:
            raise InvalidInput(f"unknown reading {reading!r}; valid choices: "
                               f"{', '.join(READINGS)}")
        if self.available() is not None:
            raise EngineError(INSTALL_HINT)
        import mujoco

        from ...model.robot import load
        # mimic joints independent: MuJoCo keeps a joint per URDF joint (the audit's default)
        robot = load(urdf_path, floating_base=floating, geometry=False, mimic="independent",
                     package_dirs=list(package_dirs) or None)
        text, notes = prepared_text(robot.urdf.text, robot.urdf.path, reading,
                                    robot.package_dirs)
        messages: list[str] = []
        previous = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(lambda msg: messages.append(" ".join(str(msg).split())))
        try:
            spec = mujoco.MjSpec.from_string(text)
            geoms = name_geoms(spec)
            if floating:
                spec.worldbody.first_body().add_freejoint()
            model = spec.compile()
        except ValueError as exc:
            raise _compile_error(exc, robot.urdf.root) from exc
        finally:
            mujoco.set_mju_user_warning(previous)
        notes += [f"MuJoCo: {m}" for m in messages]
        if reading == "as-intended":
            model.opt.gravity[:] = (0.0, 0.0, -9.81)
            off = mujoco.mjtDisableBit
            model.opt.disableflags |= int(off.mjDSBL_CONTACT | off.mjDSBL_CONSTRAINT
                                          | off.mjDSBL_DAMPER | off.mjDSBL_SPRING)
            for field in ("dof_damping", "dof_frictionloss", "dof_armature"):
                getattr(model, field)[:] = 0.0
            model.jnt_stiffness[:] = 0.0
        found = explain(mujoco, model, robot.urdf.root, reading)
        return MujocoModel(mujoco, model, robot, reading, floating, notes, found, geoms)

    def fix(self, urdf_text: str, floating: bool = False) -> tuple[str, list[str]]:
        """A copy of ``urdf_text`` MuJoCo reads as urdfdyn does, and the changes (link, line).

        ``floating``: a floating base (its root is then a moving body). See
        :func:`urdfdyn.audit.peers._mujoco_text.fix_text`.
        """
        return fix_text(urdf_text, floating)


PEER = MujocoPeer()
