"""The Drake peer: a URDF read by ``pydrake``'s ``Parser`` into a continuous ``MultibodyPlant``.

Readings:

* ``"as-loaded"``: ``Parser(plant).AddModels(path)`` and ``plant.Finalize()``, as a user would.
  Drake leaves the root link free unless something welds it (a URDF ``world`` link with a fixed
  joint does), so a fixed-base URDF becomes a floating robot; its joint quantities are then taken
  with the free root at the world origin, at rest (``M``, ``g``, ``C·dq``, ``τ`` equal the
  fixed-base ones) while forward dynamics lets the root move (``ddq`` differs). URDF
  ``<dynamics damping>`` stays as Drake's joint damping.
* ``"as-intended"``: the root link welded to the world for a fixed-base robot
  (``plant.WeldFrames``), a floating robot left free, joint damping set to zero.

The plant has no ``SceneGraph``, so Drake reads no geometry (``package://`` meshes need no
``PackageMap``; Drake's dynamics never depend on geometry). Drake's warnings (logged to the Python
logger ``drake``) are captured into ``warnings``. Quantities: ``M`` = ``CalcMassMatrix``,
``g`` = −``CalcGravityGeneralizedForces`` (Drake's is the force of gravity, urdfdyn's the torque
that holds it), ``C·dq`` = ``CalcBiasTerm``, ``τ`` = ``CalcInverseDynamics`` with the plant's
force elements (gravity, joint damping) and no external force, ``ddq`` from Drake's own
``EvalTimeDerivatives`` (or, with mimic joints, which a continuous plant does not couple, by
solving ``M ddq = τ − h`` with Drake's ``h``), total mass ``CalcTotalMass``; all converted to
urdfdyn's coordinates by :mod:`urdfdyn.audit.peers._drake_convert`.
"""

from __future__ import annotations

import logging
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from urdfdyn.audit.peer import READINGS, PeerExplanation, PeerQuantities
from urdfdyn.audit.peers._drake_convert import CoordinateMap
from urdfdyn.audit.peers._drake_fix import (
    drop_refused_elements,
    explain_warnings,
    fix_for_drake,
    root_link,
)
from urdfdyn.errors import InvalidInput, InvalidModel

__all__ = ["DrakePeer", "DrakeModel", "PEER"]

_INSTALL = "drake not installed: pip install urdfdyn[peers]"


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@contextmanager
def _drake_messages():
    """Collect what Drake logs (spdlog, forwarded to the Python logger ``drake``) meanwhile."""
    logger = logging.getLogger("drake")
    handler = _Collect()
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield handler.messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


@dataclass(eq=False)
class DrakeModel:
    """One URDF in a Drake plant, one reading (see the module docstring).

    Attributes:
        peer: ``"drake"``.
        reading: ``"as-loaded"`` or ``"as-intended"``.
        joint_names: urdfdyn's 1-DOF joints (urdfdyn order), each found in Drake by name.
        warnings: Drake's own messages while parsing, one per entry.
        total_mass: Drake's total mass [kg].
        floating: whether Drake's root body is free.
        root_link: the URDF's root link.
        root_left_free: Drake left the root free while urdfdyn's robot is fixed-base.
        notes: what the adapter did that the user should know (mimic joints solved, ...).
        explanations: the Drake behaviours seen on load (:class:`PeerExplanation`).
        constrained: the plant has constraints (``<mimic>`` couplers), which a continuous
            plant's forward dynamics refuses: ``ddq`` is then solved from Drake's M and h.
        refusals: what Drake refused while computing quantities (then ``ddq`` is ``None``), e.g.
            forward dynamics of a tree whose articulated inertia is singular.
        coordinates: where urdfdyn's coordinates sit in Drake's.
        plant, context: the ``MultibodyPlant`` and its context.
        robot: urdfdyn's :class:`~urdfdyn.model.robot.Robot` of the same file (joint order).
    """

    reading: str
    joint_names: tuple[str, ...]
    warnings: tuple[str, ...]
    total_mass: float
    floating: bool
    root_link: str
    root_left_free: bool
    coordinates: CoordinateMap
    plant: Any = field(repr=False)
    context: Any = field(repr=False)
    robot: Any = field(repr=False)
    notes: tuple[str, ...] = ()
    explanations: tuple[PeerExplanation, ...] = ()
    refusals: list[str] = field(default_factory=list)
    constrained: bool = False
    peer: str = "drake"

    def quantities(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                   tau: np.ndarray) -> PeerQuantities:
        """Drake's dynamics at one state, in urdfdyn's coordinates (see the PeerModel protocol).

        Args:
            q: urdfdyn configuration, shape (nq,) (a floating base: x y z, qx qy qz qw, joints).
            dq: urdfdyn velocities [rad/s, m/s], shape (nv,) (a floating base: v, ω in the root
                frame first).
            ddq: accelerations for inverse dynamics [rad/s², m/s²], shape (nv,).
            tau: generalized forces for forward dynamics [N·m, N], shape (nv,).
        """
        from pydrake.multibody.tree import MultibodyForces

        plant, ctx, cmap = self.plant, self.context, self.coordinates
        q, dq, ddq, tau = (np.asarray(x, float).reshape(-1) for x in (q, dq, ddq, tau))
        n = cmap.n_urdfdyn
        if dq.size != n or ddq.size != n or tau.size != n:
            raise InvalidInput(f"dq, ddq and tau need {n} entries each (urdfdyn's nv), got "
                               f"{dq.size}, {ddq.size}, {tau.size}")
        q = self._urdfdyn_q(q)
        J, c = cmap.jacobian(q), cmap.bias(q, dq)
        plant.SetPositions(ctx, cmap.positions(q))
        plant.SetVelocities(ctx, J @ dq)
        Md = plant.CalcMassMatrix(ctx)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(ctx, forces)
        M = J.T @ Md @ J
        g = -J.T @ plant.CalcGravityGeneralizedForces(ctx)
        Cdq = J.T @ (plant.CalcBiasTerm(ctx) + Md @ c)
        tau_id = J.T @ plant.CalcInverseDynamics(ctx, J @ ddq + c, forces)
        acc: np.ndarray | None = None
        try:
            if cmap.orthonormal_columns and not self.constrained:   # Drake's own, forces by J
                plant.get_applied_generalized_force_input_port().FixValue(ctx, J @ tau)
                derivatives = plant.EvalTimeDerivatives(ctx).get_vector().CopyToVector()
                acc = J.T @ (derivatives[plant.num_positions():] - c)
            else:   # mimic joints (constraints): Drake's M and h, solved in urdfdyn's q
                h = J.T @ plant.CalcInverseDynamics(ctx, c, forces)
                acc = np.linalg.solve(M, tau - h)
        except (RuntimeError, np.linalg.LinAlgError) as exc:   # Drake refuses a singular tree
            message = f"forward dynamics refused: {str(exc).splitlines()[0]}"
            if message not in self.refusals:
                self.refusals.append(message)
                self.explanations = _refusal_explained(self.explanations, message)
        return PeerQuantities(M=M, g=g, Cdq=Cdq, tau=tau_id, ddq=acc)

    def _urdfdyn_q(self, q: np.ndarray) -> np.ndarray:
        """``q`` as (x y z qx qy qz qw if floating, joint angles), from any of three forms.

        Accepted: that form itself, urdfdyn's joint-angle vector (nv) and Pinocchio's
        configuration (nq, continuous joints as cos, sin).
        """
        robot, cmap = self.robot, self.coordinates
        n = len(cmap.joints) + (7 if cmap.urdfdyn_floating else 0)
        if q.size == n:
            return q
        if q.size == robot.nv:
            q = robot.q_from_angles(q)
        elif q.size != robot.nq:
            raise InvalidInput(f"q needs {n} entries ((x y z qx qy qz qw,) joint angles), "
                               f"{robot.nv} (joint angles) or {robot.nq} (Pinocchio's q), "
                               f"got {q.size}")
        angles = robot.angles_from_q(q)
        if cmap.urdfdyn_floating:
            return np.concatenate([q[:7], angles[6:]])
        return angles


class DrakePeer:
    """The Drake adapter (importing this module imports no ``pydrake``)."""

    name = "drake"

    def available(self) -> str | None:
        """``None`` if ``pydrake`` imports, else why not and how to install it."""
        try:
            import pydrake.multibody.plant  # noqa: F401
        except ImportError as exc:
            return f"{_INSTALL} ({exc})"
        return None

    def load(self, urdf_path: str, reading: str, *, floating: bool,
             mimic: str = "independent") -> DrakeModel:
        """Read ``urdf_path`` into a Drake plant.

        Args:
            urdf_path: the URDF file.
            reading: ``"as-loaded"`` or ``"as-intended"``.
            floating: whether urdfdyn's robot has a free-flyer root (then Drake's root stays free
                in both readings).
            mimic: how urdfdyn's reference reads ``<mimic>`` joints: ``"independent"`` (the
                audit's choice: each is a joint of its own, as in Drake's continuous plant) or
                ``"coupled"`` (the adapter couples Drake's follower joints to their masters).

        Raises:
            InvalidInput: an unknown reading.
            InvalidModel: Drake rejects the file, or a urdfdyn joint has no 1-DOF Drake joint.
        """
        if reading not in READINGS:
            raise InvalidInput(f"unknown reading {reading!r}; valid choices: {', '.join(READINGS)}")
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant

        import urdfdyn as ud

        robot = ud.load(urdf_path, floating_base=floating, geometry=False, mimic=mimic)
        root = _root_link(robot)
        urdf, dropped = robot.urdf, list[str]()
        if reading == "as-intended":   # elements Drake refuses, which urdfdyn ignores
            urdf, dropped = _without_refused_elements(robot.urdf)
        plant = MultibodyPlant(time_step=0.0)
        with _drake_messages() as messages:
            try:
                if dropped:
                    instances = Parser(plant).AddModelsFromString(urdf.text, "urdf")
                else:
                    instances = Parser(plant).AddModels(Path(urdf_path))
            except RuntimeError as exc:
                raise InvalidModel(f"{urdf_path}: Drake cannot read it: "
                                   f"{str(exc).splitlines()[0]}") from None
        instance = instances[0]
        root_body = plant.GetBodyByName(root, instance) if root != "world" else plant.world_body()
        welded_by_file = root_body.index() == plant.world_body().index()
        if reading == "as-intended" and not floating and not welded_by_file:
            plant.WeldFrames(plant.world_frame(), root_body.body_frame())
        plant.Finalize()
        context = plant.CreateDefaultContext()
        damped = _damped_joints(plant, context, zero=reading == "as-intended")
        cmap, notes = _coordinates(plant, robot, instance, root_body, floating)
        free = cmap.base is not None
        left_free = free and not floating
        notes += dropped
        explanations = explain_warnings(urdf, messages)
        if left_free:
            explanations.append(PeerExplanation(
                "drake-free-root", f"Drake left the root link {root!r} free (a quaternion floating "
                "joint): the fixed-base robot floats and falls in forward dynamics", link=root,
                remedy=f"plant.WeldFrames(plant.world_frame(), plant.GetFrameByName({root!r})) "
                "before Finalize(), or a `world` link with a fixed joint to the root "
                "(urdfdyn audit --fix-for drake)", quantities=("ddq",),
                line=robot.urdf.line_of("link", root)))
        for joint, value in damped:
            explanations.append(PeerExplanation(
                "drake-joint-damping", f"Drake applies <dynamics damping=\"{value:g}\"> of joint "
                f"{joint!r} as joint damping (τ and ddq change with the joint velocity)",
                joint=joint, remedy="joint.SetDampingVector(context, [0]) (urdfdyn ignores "
                "damping)", quantities=("tau", "ddq"), line=robot.urdf.line_of("joint", joint)))
        constrained = plant.num_constraints() > 0
        if constrained:
            notes.append(f"{plant.num_constraints()} constraint(s) (<mimic> couplers): a "
                         "continuous plant's forward dynamics refuses them; ddq solved from "
                         "Drake's M and h, which ignore them")
            explanations.append(PeerExplanation(
                "drake-mimic-continuous", "Drake turns <mimic> into coupler constraints, which "
                "a continuous MultibodyPlant refuses in forward dynamics (and its M, h ignore)",
                remedy="a discrete plant with the SAP solver to couple the joints",
                quantities=("ddq",)))
        if reading == "as-intended" and not floating and not welded_by_file:
            notes.append(f"root link {root!r} welded to the world (plant.WeldFrames)")
        return DrakeModel(
            reading=reading,
            joint_names=tuple(robot.dof_names[6 if floating else 0:]), warnings=tuple(messages),
            total_mass=float(plant.CalcTotalMass(context)), floating=free, root_link=root,
            root_left_free=left_free, coordinates=cmap, plant=plant, context=context, robot=robot,
            notes=tuple(notes), explanations=tuple(explanations), constrained=constrained)

    def fix(self, urdf_text: str, *, floating: bool = False) -> tuple[str, list[str]]:
        """A copy of ``urdf_text`` Drake reads as urdfdyn does, and the changes (with lines).

        See :func:`urdfdyn.audit.peers._drake_fix.fix_for_drake`.
        """
        return fix_for_drake(urdf_text, floating=floating)


def _refusal_explained(explanations: tuple[PeerExplanation, ...],
                       message: str) -> tuple[PeerExplanation, ...]:
    """The free root's explanation (if any) saying that Drake's forward dynamics refused it.

    A free root with no mass or inertia of its own (urdfdyn's massless fixed root) has a
    singular articulated inertia: Drake's forward dynamics refuses it, so ddq is not computed.
    """
    import dataclasses

    short = message.split(". ")[0]
    return tuple(dataclasses.replace(
        e, message=f"{e.message}; with this massless free root Drake cannot compute ddq at all "
                   f"({short})") if e.code == "drake-free-root" and short not in e.message
        else e for e in explanations)


def _without_refused_elements(urdf: Any) -> tuple[Any, list[str]]:
    """``urdf`` without the elements Drake refuses (``<mimic>``, ``<transmission>``), and what."""
    from lxml import etree

    from urdfdyn.model.urdf_text import parse_urdf_text

    copy = parse_urdf_text(urdf.text, path=urdf.path)
    dropped = drop_refused_elements(copy.root)
    if not dropped:
        return urdf, []
    return parse_urdf_text(etree.tostring(copy.root, encoding="unicode"), path=urdf.path), dropped


def _root_link(robot: Any) -> str:
    found = root_link(robot.urdf.root)
    if found is None:
        raise InvalidModel(f"{robot.source}: no root link")
    return found


def _damped_joints(plant: Any, context: Any, *, zero: bool) -> list[tuple[str, float]]:
    """The joints with Drake damping (URDF ``<dynamics damping>``), zeroed if ``zero``."""
    from pydrake.multibody.tree import JointIndex

    found = []
    for i in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(i))
        if joint.num_velocities() == 0:
            continue
        damping = np.asarray(joint.GetDampingVector(context), float)
        if np.any(damping != 0):
            if zero:
                joint.SetDampingVector(context, np.zeros_like(damping))
            else:
                found.append((joint.name(), float(np.max(np.abs(damping)))))
    return found


def _coordinates(plant: Any, robot: Any, instance: Any, root_body: Any,
                 floating: bool) -> tuple[CoordinateMap, list[str]]:
    """Where urdfdyn's joints, mimic followers and free root sit in Drake's vectors."""
    from pydrake.multibody.tree import JointIndex

    notes: list[str] = []
    names = [n for n in robot.dof_names[6 if floating else 0:]]
    joints = []
    for name in names:
        if not plant.HasJointNamed(name, instance):
            raise InvalidModel(f"Drake has no joint {name!r}", joint=name)
        joint = plant.GetJointByName(name, instance)
        if joint.num_velocities() != 1:
            raise InvalidModel(f"Drake reads joint {name!r} as {joint.type_name()}, not a 1-DOF "
                               "joint", joint=name)
        joints.append((joint.position_start(), joint.velocity_start()))
    followers = []
    for mimic in robot.mimic_joints:
        if mimic.master not in names or not plant.HasJointNamed(mimic.name, instance):
            notes.append(f"mimic joint {mimic.name!r} left at 0: its master is not a joint here")
            continue
        joint = plant.GetJointByName(mimic.name, instance)
        followers.append((joint.position_start(), joint.velocity_start(),
                          names.index(mimic.master), mimic.multiplier, mimic.offset))
        notes.append(f"mimic joint {mimic.name!r} ({mimic.describe()}): coupled by the adapter "
                     "(Drake's continuous plant does not enforce <mimic>); ddq solved from "
                     "Drake's M and h")
    base = None
    for i in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(i))
        if joint.num_velocities() == 6 and joint.child_body().index() == root_body.index():
            if joint.type_name() != "quaternion_floating":
                raise InvalidModel(f"Drake's free root joint is {joint.type_name()}, expected "
                                   "quaternion_floating", link=root_body.name())
            base = (joint.position_start(), joint.velocity_start())
    if floating and base is None:
        raise InvalidModel("urdfdyn's robot floats but Drake welded its root (a `world` link?)",
                           link=root_body.name())
    cmap = CoordinateMap(plant.num_positions(), plant.num_velocities(), tuple(joints),
                         tuple(followers), base, floating)
    return cmap, notes


PEER = DrakePeer()
"""The adapter the registry (:mod:`urdfdyn.audit.peers`) hands out."""
