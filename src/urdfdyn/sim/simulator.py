"""The simulator: :func:`simulate` runs any Dynamics engine forward in time with a controller.

(The module is ``simulator``, not ``simulate``, so that ``urdfdyn.simulate`` stays the function:
importing a submodule named like a package attribute would replace that attribute.)

Timing: ``steps = round(duration / dt)`` fixed steps. The controller is sampled once per step at
the step's start state and its torque is held over the step (a digital controller running at
1/dt); joint damping and friction are physical and evaluated at every integrator stage.

Limits: the commanded torque is clipped to the torque limits and every clip is recorded
(``Trajectory.saturated``); position- and velocity-limit violations are derived from the recorded
samples (``Trajectory.position_violation`` / ``velocity_violation``; with ``record_every > 1`` a
violation between samples is not seen).

Divergence: every 64 steps and at the end the state is checked; a NaN/Inf or a state beyond
``max_state`` raises :class:`~urdfdyn.errors.SimulationDiverged` naming the first bad recorded
step and its time; ``exc.trajectory`` holds the samples up to the last good one.
"""

from __future__ import annotations

import math

import numpy as np

from .loops import general_loop, lean_runge_kutta, lean_semi_implicit
from .plants import PinocchioPlant, make_plant
from ..errors import InvalidInput, SimulationDiverged
from .integrators import ExplicitRungeKutta, SemiImplicitEuler, get_integrator
from .trajectory import Trajectory

__all__ = ["simulate", "engine_limits", "DEFAULT_INTEGRATOR"]

DEFAULT_INTEGRATOR = "semi_implicit_euler"
_CHECK_EVERY = 64


def engine_limits(engine) -> dict:
    """Limits and joint friction of an engine's model, each of shape (n,).

    Keys: ``effort`` [N·m], ``velocity`` [rad/s] (``inf`` where none; a URDF 0 means none),
    ``lower``/``upper`` [rad] (``∓inf`` where none), ``damping`` [N·m·s/rad], ``friction``
    [N·m]. Read from Pinocchio's model (``effortLimit``, ``velocityLimit``, ``damping``,
    ``friction``) or from a planar engine's ``arm.links``; an engine with neither has none.
    """
    n = engine.n_dof
    out = {"effort": np.full(n, np.inf), "velocity": np.full(n, np.inf),
           "lower": np.full(n, -np.inf), "upper": np.full(n, np.inf),
           "damping": np.zeros(n), "friction": np.zeros(n)}
    model = getattr(engine, "model", None)
    arm = getattr(engine, "arm", None)
    if model is not None and hasattr(model, "effortLimit"):
        for key, attr in (("effort", "effortLimit"), ("velocity", "velocityLimit")):
            value = np.array(getattr(model, attr), float)
            out[key] = np.where((value > 0) & np.isfinite(value), value, np.inf)
        out["damping"] = np.array(model.damping, float)
        out["friction"] = np.array(model.friction, float)
        if hasattr(engine, "position_limits"):
            out["lower"], out["upper"] = (np.array(x, float) for x in engine.position_limits)
    elif arm is not None and hasattr(arm, "links"):
        for i, link in enumerate(arm.links):
            out["effort"][i] = link.effort or np.inf
            out["velocity"][i] = link.velocity or np.inf
            if link.lower is not None:
                out["lower"][i], out["upper"][i] = link.lower, link.upper
            out["damping"][i], out["friction"][i] = link.damping, link.friction
    return out


def _vector(value, n, what, *, positive=False, allow_inf=False) -> np.ndarray:
    try:
        arr = np.broadcast_to(np.asarray(value, float), (n,)).copy()
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be a number or {n} numbers, got {value!r}") from None
    if np.isnan(arr).any() or (not allow_inf and not np.isfinite(arr).all()):
        raise InvalidInput(f"{what} must be finite, got {arr}")
    if positive and (arr < 0).any():
        raise InvalidInput(f"{what} must be >= 0, got {arr}")
    return arr


def _passive(damping, limits, n):
    if damping is None or damping is False:
        return None, None
    if damping is True or (isinstance(damping, str) and damping == "urdf"):
        return limits["damping"], limits["friction"]
    if isinstance(damping, dict):
        unknown = set(damping) - {"damping", "friction"}
        if unknown:
            raise InvalidInput(f"damping dict keys must be 'damping'/'friction', got {unknown}")
        return (_vector(damping.get("damping", 0.0), n, "damping", positive=True),
                _vector(damping.get("friction", 0.0), n, "friction", positive=True))
    return _vector(damping, n, "damping", positive=True), None


MAX_RECORD_BYTES = 4 * 2**30
"""Largest recorded trajectory a run may allocate [bytes] (about 4 GiB)."""


def _metadata(engine, integrator, dt, controller, steps, record_every, limits_desc, damping):
    from .._version import __version__
    meta = {"urdfdyn_version": __version__, "engine": getattr(engine, "name",
                                                              type(engine).__name__),
            "integrator": integrator.describe(), "dt": dt, "steps": steps,
            "record_every": record_every, "torque_limits": limits_desc,
            "damping": damping, "urdf": None, "urdf_sha256": None}
    robot = getattr(engine, "robot", None)
    if robot is not None and hasattr(robot, "sha256"):
        meta["urdf"], meta["urdf_sha256"] = robot.source, robot.sha256
        meta["robot"] = robot.name
        # per velocity: "m" for prismatic joints (forces in N), "rad" otherwise (torques in N·m)
        meta["joint_units"] = list(robot.velocity_units)
    elif getattr(engine, "arm", None) is not None and hasattr(engine.arm, "to_urdf"):
        import hashlib
        meta["robot"] = engine.arm.name
        meta["urdf_sha256"] = hashlib.sha256(engine.arm.to_urdf().encode()).hexdigest()
    if controller is None:
        meta["controller"] = "zero torque (no controller)"
    else:
        meta["controller"] = str(getattr(controller, "description", None)
                                 or getattr(controller, "__name__", None) or repr(controller))
    return meta


def simulate(dynamics, q0, dq0=None, duration: float = 1.0, dt: float = 1e-3, controller=None,
             integrator=DEFAULT_INTEGRATOR, record_every: int = 1, torque_limits="urdf",
             damping=None, *, t0: float = 0.0, max_state: float = 1e6,
             progress=None, metadata: dict | None = None) -> Trajectory:
    """Simulate ``dynamics`` from ``(q0, dq0)`` for ``duration`` seconds.

    Args:
        dynamics: any engine of the Dynamics protocol (Pinocchio, Lagrangian, Newton–Euler, a
            user's). :class:`PinocchioDynamics` runs through a lean single-state ``pin.aba`` path.
        q0, dq0: initial joint angles [rad] and velocities [rad/s], shape (n,); dq0 default 0.
        duration: simulated time [s], > 0. dt: step [s], > 0.
        controller: callable ``(q, dq, t) -> tau`` [N·m] (see :mod:`urdfdyn.sim.controllers`), or
            ``None`` for zero torque.
        integrator: a name (``explicit_euler``, ``semi_implicit_euler`` (default, the article's),
            ``rk4``, ``implicit_midpoint``; hyphens allowed) or an Integrator instance.
        record_every: record every k-th step (the final state is always recorded).
        torque_limits: ``"urdf"`` (default: the model's effort limits; 0/inf means none), ``None``
            (no limits), or a number / (n,) array [N·m].
        damping: ``None``/``False`` (none), ``True`` (the URDF's ``<dynamics>`` damping and
            friction), an (n,) array or number of viscous coefficients [N·m·s/rad], or a dict
            ``{"damping": ..., "friction": ...}``. Friction is Coulomb with a regularised sign,
            ``−f·tanh(dq / 1e-3 rad/s)``.
        t0: initial time [s]. max_state: |q| or |dq| above this counts as exploding.
        progress: optional callable ``(steps_done, steps_total)``, called every 1024 steps.
        metadata: extra entries merged into the trajectory's metadata.

    Returns:
        The :class:`~urdfdyn.sim.trajectory.Trajectory`.

    Raises:
        InvalidInput: wrong vector length, non-finite values, dt <= 0, unknown integrator...
        SimulationDiverged: NaN/Inf or exploding state (``exc.trajectory`` is the partial run).
    """
    n = int(dynamics.n_dof)
    robot = getattr(dynamics, "robot", None)
    if getattr(robot, "is_fixed_base", True) is False:
        raise InvalidInput(f"simulate integrates joint angles: it supports fixed-base robots "
                           f"with 1-DOF (revolute, continuous, prismatic) joints; "
                           f"{robot.name} has a free-flyer, spherical or planar joint")
    for name, given in (("q0", q0), ("dq0", dq0)):
        if given is not None and np.shape(given) != (n,):
            raise InvalidInput(f"{name} must have {n} entries for this {n}-DOF model, "
                               f"got shape {np.shape(given)}")
    q0 = _vector(q0, n, "q0")
    dq0 = np.zeros(n) if dq0 is None else _vector(dq0, n, "dq0")
    try:
        duration, dt = float(duration), float(dt)
    except (TypeError, ValueError):
        raise InvalidInput("duration and dt must be numbers") from None
    if not (math.isfinite(dt) and dt > 0):
        raise InvalidInput(f"dt must be > 0, got {dt}")
    if not (math.isfinite(duration) and duration > 0):
        raise InvalidInput(f"duration must be > 0, got {duration}")
    if isinstance(record_every, bool) or int(record_every) != record_every or record_every < 1:
        raise InvalidInput(f"record_every must be an integer >= 1, got {record_every!r}")
    record_every = int(record_every)
    steps = max(1, int(round(duration / dt)))
    integ = get_integrator(integrator)
    limits = engine_limits(dynamics)
    if torque_limits is None:
        tau_lim, limits_desc = np.full(n, np.inf), "none"
    elif isinstance(torque_limits, str):
        if torque_limits != "urdf":
            raise InvalidInput(f"torque_limits must be 'urdf', None or numbers, "
                               f"got {torque_limits!r}")
        tau_lim, limits_desc = limits["effort"], "urdf"
    else:
        tau_lim = _vector(torque_limits, n, "torque_limits", positive=True, allow_inf=True)
        limits_desc = tau_lim.tolist()
    damp, fric = _passive(damping, limits, n)
    plant = make_plant(dynamics, damp, fric)
    meta = _metadata(dynamics, integ, dt, controller, steps, record_every, limits_desc,
                     "none" if damp is None else {"damping": damp.tolist(), "friction":
                                                  None if fric is None else fric.tolist()})
    meta.update(metadata or {})

    N = steps // record_every + 1 + (1 if steps % record_every else 0)
    recorded_bytes = N * n * 8 * 7   # q, dq, ddq, tau, tau_cmd, saturation flags, energies
    if recorded_bytes > MAX_RECORD_BYTES:
        raise InvalidInput(f"{steps} steps recorded every {record_every} would need "
                           f"{recorded_bytes / 2**30:.3g} GiB (more than the "
                           f"{MAX_RECORD_BYTES / 2**30:g} GiB allowed); raise record_every, "
                           "shorten the run or use a larger dt")
    T = t0 + dt * np.minimum(np.arange(N) * record_every, steps)
    # Z[k] = (q_k, dq_k, ddq_k): the lean loops write a whole step with one matrix product
    Z = np.zeros((N, 3, n))
    Q, DQ, A = Z[:, 0], Z[:, 1], Z[:, 2]
    TAU, CMD = np.zeros((N, n)), np.zeros((N, n))
    SAT = np.zeros((N, n), bool)
    W, PW = np.zeros(N), np.zeros(N)
    Q[0], DQ[0] = q0, dq0

    def trajectory(count):
        return Trajectory(t=T[:count], q=Q[:count], dq=DQ[:count], ddq=A[:count],
                          tau=TAU[:count], tau_cmd=CMD[:count], saturated=SAT[:count],
                          work=W[:count], passive_work=PW[:count], torque_limits=tau_lim,
                          lower=limits["lower"], upper=limits["upper"],
                          velocity_limits=limits["velocity"], joint_names=dynamics.joint_names,
                          metadata=meta, energy_source=plant.energies)

    def diverged(first_bad_record, reason=None):
        good = max(first_bad_record, 1)
        step = min(first_bad_record * record_every, steps)
        time = float(T[first_bad_record])
        reason = reason or f"non-finite or exploding state (NaN, Inf, or |q| or |dq| > " \
                           f"{max_state:g})"
        raise SimulationDiverged(
            f"simulation diverged at step {step} (t = {time:.6g} s): {reason}; {good} good "
            f"samples kept on the exception", step=step, time=time, trajectory=trajectory(good))

    def check(upto):
        bad = ~(np.abs(Q[:upto]) <= max_state).all(1) | ~(np.abs(DQ[:upto]) <= max_state).all(1)
        if bad.any():
            diverged(int(np.argmax(bad)))

    check(1)
    lean = controller is None and record_every == 1 and not plant.passive_active
    if lean and isinstance(plant, PinocchioPlant) and type(integ) is SemiImplicitEuler:
        lean_semi_implicit(plant, Z, dt, steps, max_state, check, progress)
    elif lean and isinstance(integ, ExplicitRungeKutta):
        lean_runge_kutta(plant, integ, Z, dt, steps, max_state, check, progress)
    else:
        general_loop(plant, integ, controller, tau_lim, Q, DQ, A, TAU, CMD, SAT, W, PW,
                      T, dt, steps, record_every, max_state, check, diverged, progress)
    check(N)
    # the last sample: the torque the controller would apply there, and the acceleration
    last = N - 1
    if controller is not None:
        cmd = np.asarray(controller(Q[last], DQ[last], float(T[last])), float)
        CMD[last] = cmd
        TAU[last] = np.clip(cmd, -tau_lim, tau_lim)
        SAT[last] = np.abs(cmd) > tau_lim
    plant.tau = TAU[last].copy()
    A[last] = plant.ddq(Q[last], DQ[last])
    if progress is not None:
        progress(steps, steps)
    return trajectory(N)
