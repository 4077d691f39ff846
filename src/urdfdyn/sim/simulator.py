"""The simulator: :func:`simulate` runs an engine forward in time with a controller.

(The module is ``simulator``, not ``simulate``, so that ``urdfdyn.simulate`` stays the function:
importing a submodule named like a package attribute would replace that attribute.)

Timing: ``steps = round(duration / dt)`` fixed steps (at most
:data:`~urdfdyn.sim.recorder.MAX_STEPS`, whatever ``record_every`` is). The controller is sampled
once per step at the step's start state and its torque is held over the step (a digital
controller running at 1/dt); joint damping and friction are physical and evaluated at every
integrator stage.

Limits: the commanded torque is clipped to the torque limits and every clip is recorded
(``Trajectory.saturated``); position- and velocity-limit violations are derived from the recorded
samples (``Trajectory.position_violation`` / ``velocity_violation``) and, with ``record_every > 1``
or a controller, from the extremes of q and |dq| over every step (metadata ``step_extremes``), so
a violation between samples is seen by the audits and sanity warnings.

Divergence: see :mod:`urdfdyn.sim.recorder`; ``exc.trajectory`` holds the samples up to the last
good one.

Floating bases (a robot whose configuration is not a vector,
:mod:`urdfdyn.sim.configuration_space`): the state is Pinocchio's configuration (nq) and the
velocity (nv); every integrator moves it on its manifold (``pin.integrate``). No contacts: the
robot falls freely under gravity, or floats without it. The base is not actuated (a controller's
torque on its six velocities must be 0) and the run gets a momentum audit
(:mod:`urdfdyn.sim.momentum`).

The simulator names no engine and no integrator class: the plant takes the engine's single-state
functions (:meth:`~urdfdyn.engines.base.Engine.single_state`), and the integrator runs its own
loop (:meth:`~urdfdyn.sim.integrator.Integrator.run`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._util.validate import joint_vector
from ..engines.base import Engine
from ..engines.user import wrap_engine
from ..errors import EngineError, InvalidInput, SimulationDiverged
from ..model.limits import require_movable
from .configuration_space import ConfigurationSpace, space_for
from .integrator import base_free_torque, control_torque
from .integrators import get_integrator
from .plants import Plant
from .recorder import Recorder, RunSettings, run_timing
from .trajectory import Trajectory

if TYPE_CHECKING:
    from ..engines.base import Engine, JointLimits
    from ..model.robot import Robot
    from .integrator import ControlLaw, Integrator

__all__ = ["simulate", "DEFAULT_INTEGRATOR", "MAX_RECORD_BYTES"]

FloatArray = NDArray[np.float64]

DEFAULT_INTEGRATOR = "semi_implicit_euler"

MAX_RECORD_BYTES = 4 * 2**30
"""Largest recorded trajectory a run may allocate [bytes] (about 4 GiB)."""


def _passive(damping: Any, limits: JointLimits,
             n: int) -> tuple[FloatArray | None, FloatArray | None]:
    if damping is None or damping is False:
        return None, None
    if damping is True or (isinstance(damping, str) and damping == "urdf"):
        return limits.damping, limits.friction
    if isinstance(damping, dict):
        unknown = set(damping) - {"damping", "friction"}
        if unknown:
            raise InvalidInput(f"damping dict keys must be 'damping'/'friction', got {unknown}")
        return (joint_vector(damping.get("damping", 0.0), n, "damping", nonnegative=True),
                joint_vector(damping.get("friction", 0.0), n, "friction", nonnegative=True))
    return joint_vector(damping, n, "damping", nonnegative=True), None


def _torque_limits(torque_limits: Any, limits: JointLimits, n: int) -> tuple[FloatArray, Any]:
    if torque_limits is None:
        return np.full(n, np.inf), "none"
    if isinstance(torque_limits, str):
        if torque_limits != "urdf":
            raise InvalidInput(f"torque_limits must be 'urdf', None or numbers, "
                               f"got {torque_limits!r}")
        return np.array(limits.effort), "urdf"
    tau_lim = joint_vector(torque_limits, n, "torque_limits", nonnegative=True, allow_inf=True)
    return tau_lim, tau_lim.tolist()


def _metadata(engine: Engine, integrator: Integrator, dt: float, controller: Any, steps: int,
              record_every: int, limits_desc: Any, damping: Any) -> dict[str, Any]:
    from .._version import __version__

    identity = engine.identity
    meta: dict[str, Any] = {
        "urdfdyn_version": __version__, "engine": engine.name,
        "integrator": integrator.describe(), "dt": dt, "steps": steps,
        "record_every": record_every, "torque_limits": limits_desc, "damping": damping,
        "urdf": identity.source if identity.urdf_sha256 else None,
        "urdf_sha256": identity.urdf_sha256}
    if identity.urdf_sha256 is not None:
        meta["robot"] = identity.name
    if identity.joint_units:
        # per velocity: "m" for prismatic joints (forces in N), "rad" otherwise (torques in N·m)
        meta["joint_units"] = list(identity.joint_units)
    if controller is None:
        meta["controller"] = "zero torque (no controller)"
    else:
        meta["controller"] = str(getattr(controller, "description", None)
                                 or getattr(controller, "__name__", None) or repr(controller))
    return meta


def _initial_configuration(space: ConfigurationSpace, q0: ArrayLike, n: int) -> FloatArray:
    """``q0`` as the run's state: joint angles (n,), or for a Lie group its configuration (nq,).

    On a Lie group ``q0`` may be joint angles (nv, the base as the tangent from the neutral
    pose) or Pinocchio's configuration (nq, unit quaternion checked, never normalised).
    """
    if space.is_vector or space.robot is None:
        return joint_vector(q0, n, "q0", scalar=False)
    arr = np.asarray(q0, dtype=float) if np.ndim(q0) == 1 else None
    if arr is not None and arr.shape == (space.nq,):
        if not np.all(np.isfinite(arr)):
            raise InvalidInput("q0 must be finite (NaN or inf found)")
        return space.robot.configuration(arr)
    if np.shape(q0) not in ((n,), (space.nq,)):
        raise InvalidInput(f"q0 needs {n} numbers (joint angles; a floating base's six the "
                           f"tangent vector of pin.integrate from its neutral pose) or "
                           f"{space.nq} (Pinocchio's configuration: x, y, z, qx, qy, qz, qw, "
                           f"then the joints) for {space.robot.name}, got shape {np.shape(q0)}")
    angles = joint_vector(q0, n, "q0", scalar=False)
    return space.robot.configuration(angles)


def _floating_metadata(engine: Engine, space: ConfigurationSpace, robot: Robot | None,
                       q0: FloatArray) -> dict[str, Any]:
    """``floating_base``, ``gravity`` and, for a floating base, its mass and inertia bound.

    ``gravity`` is :func:`~urdfdyn.sim.momentum.known_gravity` (``None`` when the engine says
    nowhere; ``metadata={"gravity": g}`` of :func:`simulate` then gives it).
    """
    from .momentum import inertia_facts, known_gravity

    meta: dict[str, Any] = {
        "floating_base": bool(robot is not None and robot.floating_base),
        "gravity": known_gravity(engine)}
    if not space.is_vector:
        meta["nq"] = space.nq   # the configuration's width, checked when the file is loaded
    if not space.is_vector and robot is not None and space.unactuated.size:
        meta["total_mass"], meta["inertia_bound"] = inertia_facts(robot.model, q0)
    return meta


def _refuse_base_passive(space: ConfigurationSpace, damping: FloatArray | None,
                         friction: FloatArray | None) -> None:
    """Refuse damping or friction on a free-flyer base's velocities (a force from the world)."""
    base = space.unactuated
    for what, values in (("damping", damping), ("friction", friction)):
        if values is not None and base.size and np.any(values[base]):
            raise InvalidInput(f"{what} on the floating base's six velocities would be a force "
                               "from the world, and none is modelled (no contacts, no air): "
                               f"give {what} per joint with 0 for the base", joint="root_joint")


def _refuse_singular(engine: Engine, q: FloatArray) -> None:
    """Raise the engine's singular-M error when M is singular at the states ``q`` (B, n).

    The error is an InvalidModel naming the joints that move no mass; engines whose M cannot be
    had (a user's engine without one) are skipped.
    """
    try:
        M = np.asarray(engine.mass_matrix(q), dtype=float)
    except EngineError:   # a user engine without mass_matrix (and nothing to derive it from)
        return
    engine.check_mass(M)


def simulate(dynamics: Engine, q0: ArrayLike, dq0: ArrayLike | None = None,
             duration: float = 1.0, dt: float = 1e-3, controller: ControlLaw | None = None,
             integrator: str | Integrator | type[Integrator] = DEFAULT_INTEGRATOR,
             record_every: int = 1, torque_limits: Any = "urdf", damping: Any = None, *,
             t0: float = 0.0, max_state: float = 1e6,
             progress: Callable[[int, int], Any] | None = None,
             metadata: dict[str, Any] | None = None, robot: Robot | None = None) -> Trajectory:
    """Simulate ``dynamics`` from ``(q0, dq0)`` for ``duration`` seconds.

    Args:
        dynamics: an engine (Pinocchio, Lagrangian, Newton–Euler, tree, a user's). Engines with a
            fast single-state path (Pinocchio: one ``pin.aba`` per stage) use it.
        q0: initial joint angles [rad], shape (n,) (a batch (B, n): :func:`~urdfdyn.sim.
            batch_simulator.simulate_batch`). For a floating base: joint angles (n = nv,
            the base's six numbers the tangent ξ with ``q = pin.integrate(neutral, ξ)``: with a
            zero rotation part, its first three are the base position [m]; otherwise they are
            not a position and a rotation vector) or Pinocchio's configuration (nq: position
            [m], unit quaternion x y z w, joints): the plain way to place the base.
        dq0: initial joint velocities [rad/s], shape (n,); default 0. For a floating base the
            first six are the base's spatial velocity in its own frame (vx, vy, vz [m/s], wx,
            wy, wz [rad/s]).
        duration: simulated time [s], > 0.
        dt: step [s], > 0.
        controller: callable ``(q, dq, t) -> tau`` [N·m] (see :mod:`urdfdyn.sim.controllers`), or
            ``None`` for zero torque. It gets joint angles (nv) also for a floating base, and
            must then return 0 for the base's six velocities (the base has no actuator: weld it
            with ``floating_base=False`` to hold it).
        integrator: a name (``explicit_euler``, ``semi_implicit_euler`` (default, the article's),
            ``rk4``, ``implicit_midpoint``; hyphens allowed), an Integrator class or instance.
        record_every: record every k-th step (the final state is always recorded).
        torque_limits: ``"urdf"`` (default: the model's effort limits; 0/inf means none), ``None``
            (no limits), or a number / (n,) array [N·m].
        damping: ``None``/``False`` (none), ``True`` (the URDF's ``<dynamics>`` damping and
            friction), an (n,) array or number of viscous coefficients [N·m·s/rad], or a dict
            ``{"damping": ..., "friction": ...}``. Friction is Coulomb with a regularised sign,
            ``−f·tanh(dq / 1e-3 rad/s)``.
        t0: initial time [s].
        max_state: |q| or |dq| above this counts as exploding.
        progress: optional callable ``(steps_done, steps_total)``, called every 1024 steps.
        metadata: extra entries merged into the trajectory's metadata; ``{"gravity": g}``
            [m/s²] gives the gravity the momentum audit judges the linear momentum with when
            the engine does not carry it (a user's engine that names no ``gravity`` and no
            description).
        robot: the robot simulated (default: the engine's ``robot``); a floating base needs it
            (its configuration is integrated on the robot's Lie group).

    Returns:
        The :class:`~urdfdyn.sim.trajectory.Trajectory`; its metadata's ``integrator_stats``
        holds this run's statistics of the step rule (e.g. ``max_iterations_used``),
        ``floating_base`` and ``gravity`` [m/s²]. A floating-base run also has
        ``configuration`` (N, nq) and ``momentum`` (N, 6) (:meth:`Trajectory.momentum_audit`;
        its maxima also in the metadata's ``momentum_drift``).

    Raises:
        InvalidInput: wrong vector length (for a floating base the message names both accepted
            lengths, nv and nq), a non-unit quaternion in q0, non-finite values, dt <= 0,
            unknown integrator, a controller torque on a floating base, a floating-base engine
            without its robot...
        SimulationDiverged: NaN/Inf or exploding state (``exc.trajectory`` is the partial run).
    """
    engine = dynamics if isinstance(dynamics, Engine) else wrap_engine(dynamics, None)
    n = int(engine.n_dof)
    require_movable(n, engine.identity.name, "simulate")
    if np.ndim(q0) == 2:
        raise InvalidInput(f"q0 has shape {np.shape(q0)}: a batch of initial states; "
                           "urdfdyn.simulate_batch runs batches (same arguments, q0 and dq0 of "
                           "shape (B, n))")
    space = space_for(engine, robot)
    robot = space.robot if robot is None else robot
    plant_functions = engine.single_state()
    q0 = _initial_configuration(space, q0, n)
    dq0 = np.zeros(n) if dq0 is None else joint_vector(dq0, n, "dq0", scalar=False)
    # steps bounded by MAX_STEPS, whatever record_every is
    duration, dt, record_every, steps = run_timing(duration, dt, record_every)
    integ = get_integrator(integrator)
    limits = engine.limits()
    tau_lim, limits_desc = _torque_limits(torque_limits, limits, n)
    damp, fric = _passive(damping, limits, n)
    _refuse_base_passive(space, damp, fric)
    settings = RunSettings(dt=dt, steps=steps, torque_limits=tau_lim, record_every=record_every,
                           max_state=float(max_state), t0=float(t0), progress=progress)
    recorded_bytes = settings.samples * n * 8 * 7   # q, dq, ddq, tau, tau_cmd, flags, energies
    if recorded_bytes > MAX_RECORD_BYTES:
        raise InvalidInput(f"{steps} steps recorded every {record_every} would need "
                           f"{recorded_bytes / 2**30:.3g} GiB (more than the "
                           f"{MAX_RECORD_BYTES / 2**30:g} GiB allowed); raise record_every, "
                           "shorten the run or use a larger dt")
    plant = Plant(engine, damp, fric, functions=plant_functions, space=space)
    meta = _metadata(engine, integ, dt, controller, steps, record_every, limits_desc,
                     "none" if damp is None else {"damping": damp.tolist(), "friction":
                                                  None if fric is None else fric.tolist()})
    meta["duration"] = duration   # as asked (steps * dt may differ): the sanity warnings read it
    meta.update(_floating_metadata(engine, space, robot, q0))
    source = robot if robot is not None else getattr(engine, "robot", None)
    if source is not None and engine.identity.urdf_sha256 and \
            getattr(source, "sha256", None) == engine.identity.urdf_sha256:
        # what play --urdf compares
        from ..diff.fingerprint import dynamics_sha256
        meta["urdf_dynamics_sha256"] = dynamics_sha256(source.urdf)
    meta.update(metadata or {})
    recorder = Recorder(settings, q0, dq0, stats=plant.stats, space=space, fields=dict(
        torque_limits=tau_lim, lower=limits.lower, upper=limits.upper,
        velocity_limits=limits.velocity, joint_names=engine.joint_names, metadata=meta,
        energy_source=plant.energies))

    recorder.check(1)
    as_engine_q = (lambda Q: Q) if engine.accepts_configuration else space.to_angles
    _refuse_singular(engine, as_engine_q(q0[None]))
    try:
        integ.run(plant, recorder, controller)
        recorder.check(recorder.count)
    except SimulationDiverged as exc:   # NaN from a singular M is a model error, not a dt one
        bad = q0[None]
        if exc.trajectory is not None:
            config = exc.trajectory.configuration
            bad = (exc.trajectory.q if config is None else config)[-1:]
        _refuse_singular(engine, as_engine_q(bad))
        raise
    # the last sample: the torque the controller would apply there, and the acceleration
    last = recorder.count - 1
    q_last, dq_last = recorder.q[last], recorder.dq[last]
    if controller is not None:
        t_last = float(recorder.t[last])
        cmd = (control_torque(controller, q_last, dq_last, t_last, n) if space.is_vector
               else base_free_torque(controller, space, q_last, dq_last, t_last))
        recorder.record_torque(last, np.clip(cmd, -tau_lim, tau_lim), cmd,
                               np.abs(cmd) > tau_lim)
    plant.tau = recorder.tau[last].copy()
    recorder.ddq[last] = plant.ddq(q_last, dq_last)
    if progress is not None:
        progress(steps, steps)
    traj = recorder.trajectory()
    if "total_mass" in meta and robot is not None and traj.configuration is not None:
        from .momentum import momentum_series
        traj.momentum = momentum_series(robot.model, traj.configuration, traj.dq)
        audit = traj.momentum_audit()
        if audit is not None:   # the drifts in the file's metadata too (the audit recomputes)
            drifts = {"linear": audit.max_linear, "linear_rel": audit.max_linear_rel,
                      "angular": audit.max_angular, "angular_rel": audit.max_angular_rel}
            traj.metadata["momentum_drift"] = {   # null where not judged (NaN) or infinite
                k: v if math.isfinite(v) else None for k, v in drifts.items()}
    return traj
