"""Batched (Monte-Carlo) simulation: B runs stepped at once through the engine's batched calls.

:func:`simulate_batch` is what :func:`urdfdyn.simulate` runs when ``q0`` has shape (B, n). Every
step makes one batched controller call and, per integrator stage, one
``engine.forward_dynamics(Q, V, T)`` with (B, n) arrays; timing, saturation, damping and
friction, ``record_every``, works and step extremes are those of the single run
(:mod:`urdfdyn.sim.simulator`), per run.

Controllers are called once per step with the whole batch: ``controller(Q, dQ, t)`` with Q, dQ of
shape (B, n) and must return (B, n) torques (or (n,), the same torque for every run). The
built-in laws of :mod:`urdfdyn.sim.batch_controllers` take per-run targets and gains; a law
written for one state is run per state by :func:`~urdfdyn.sim.batch_controllers.per_run`.

Divergence: the new state of every run is checked after every step; a run whose state is
non-finite or beyond ``max_state`` (or whose implicit solve fails) stops there: its status
(:class:`~urdfdyn.sim.trajectory_batch.RunStatus`) names the step, the time and the reason, its
samples from then on are NaN, and the other runs go on. Nothing is raised for a diverged run.

Fixed-base robots with joint angles only: a floating base is refused (its configuration lives on
a Lie group; run it per state with :func:`urdfdyn.simulate`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..engines._user_calls import real_output
from ..errors import InvalidInput
from .batch_steps import BatchPlant, BatchRule, batch_rule
from .integrators import get_integrator
from .recorder import PROGRESS_EVERY, run_timing
from .trajectory_batch import RunStatus, TrajectoryBatch

if TYPE_CHECKING:
    from ..engines.base import Engine
    from .integrator import Integrator

__all__ = ["simulate_batch", "batch_states"]

FloatArray = NDArray[np.float64]


def batch_states(q0: ArrayLike, dq0: ArrayLike | None, n: int) -> tuple[FloatArray, FloatArray]:
    """``q0`` (B, n) and ``dq0`` ((B, n), (n,) shared, or ``None``: zeros) as float arrays.

    Raises:
        InvalidInput: wrong shapes, an empty batch, or non-finite values.
    """
    Q = np.array(q0, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != n or len(Q) == 0:
        raise InvalidInput(f"a batch of initial states q0 must have shape (B, {n}) with B >= 1, "
                           f"got {Q.shape}")
    V = np.zeros_like(Q) if dq0 is None else np.array(dq0, dtype=float)
    if V.shape == (n,):
        V = np.broadcast_to(V, Q.shape).copy()
    if V.shape != Q.shape:
        raise InvalidInput(f"dq0 must have shape {Q.shape} (one per run) or ({n},) (shared) for "
                           f"a batch of {len(Q)} runs, got {V.shape}")
    for what, arr in (("q0", Q), ("dq0", V)):
        bad = ~np.isfinite(arr).all(axis=1)
        if bad.any():
            raise InvalidInput(f"{what} must be finite: run {int(np.argmax(bad))} has NaN or inf "
                               f"({int(bad.sum())} run(s) in all)")
    return Q, V


def _torque(controller: Any, Q: FloatArray, V: FloatArray, t: float) -> FloatArray:
    """The batched controller's torque at (Q, V, t), checked: (B, n) real (an (n,) broadcast)."""
    cmd = controller(Q, V, t)
    if type(cmd) is np.ndarray and cmd.dtype == np.float64 and cmd.shape == Q.shape:
        return cmd
    arr = np.asarray(cmd) if isinstance(cmd, (np.ndarray, list, tuple)) else None
    if arr is not None and arr.shape == Q.shape[1:]:
        cmd = np.broadcast_to(real_output(cmd, "the controller", Q.shape[1:],
                                          f" at t = {t:.6g} s", InvalidInput), Q.shape)
        return np.array(cmd)
    if arr is None or arr.shape != Q.shape:
        shape = None if arr is None else arr.shape
        raise InvalidInput(f"the controller returned shape {shape} at t = {t:.6g} s; a batched "
                           f"run calls it with (B, n) = {Q.shape} arrays and needs {Q.shape} "
                           "torques back (wrap a law of one state with "
                           "urdfdyn.sim.batch_controllers.per_run)")
    return real_output(cmd, "the controller", Q.shape, f" at t = {t:.6g} s", InvalidInput)


class _Record:
    """The preallocated samples of B runs (N samples each) and their per-run status.

    Stored sample-major, (N, B, n), so that writing one sample of every run is one contiguous
    copy; the attributes ``q`` ... ``passive_work`` are run-major views (B, N, n) / (B, N).
    """

    def __init__(self, Q0: FloatArray, V0: FloatArray, samples: int, driven: bool) -> None:
        B, n = Q0.shape
        N = samples
        # q, dq, ddq, tau, tau_cmd; the arrays the loop writes are touched once here, in one
        # sweep: faulting their pages in row by row from the loop was measured 4-8 x slower
        self.rows = [_touched((N, B, n)) for _ in range(3)]
        self.rows += [_touched((N, B, n)) if driven else np.zeros((N, B, n)) for _ in range(2)]
        self.sat_rows = np.zeros((N, B, n), bool)
        if driven:
            self.sat_rows.fill(False)
        self.work_rows, self.pwork_rows = _touched((N, B)), _touched((N, B))
        self.q, self.dq, self.ddq, self.tau, self.tau_cmd = (
            x.transpose(1, 0, 2) for x in self.rows)
        self.saturated = self.sat_rows.transpose(1, 0, 2)
        self.work, self.passive_work = self.work_rows.T, self.pwork_rows.T
        self.first_bad = np.full(B, -1)          # first sample that is not good (-1: none)
        self.bad_step = np.full(B, -1)
        self.reasons: dict[int, str] = {}

    def write(self, r: int, q: FloatArray, dq: FloatArray, a: FloatArray | None,
              work: FloatArray, pwork: FloatArray) -> None:
        rows = self.rows
        rows[0][r], rows[1][r] = q, dq
        if a is not None:
            rows[2][r] = a
        self.work_rows[r], self.pwork_rows[r] = work, pwork


def _touched(shape: tuple[int, ...]) -> FloatArray:
    """Zeros of ``shape`` whose memory is written once now (its pages faulted in one sweep)."""
    out = np.empty(shape)
    out.fill(0.0)
    return out


def simulate_batch(dynamics: Any, q0: ArrayLike, dq0: ArrayLike | None = None,
                   duration: float = 1.0, dt: float = 1e-3, controller: Any = None,
                   integrator: str | Integrator | type[Integrator] = "semi_implicit_euler",
                   record_every: int = 1, torque_limits: Any = "urdf", damping: Any = None, *,
                   t0: float = 0.0, max_state: float = 1e6,
                   progress: Callable[[int, int], Any] | None = None,
                   metadata: dict[str, Any] | None = None, client: Any = None,
                   chunks: Any = None) -> TrajectoryBatch:
    """Simulate B runs from the initial states ``q0`` (B, n) at once (see the module docstring).

    The arguments are those of :func:`urdfdyn.simulate`, per run: each run equals
    ``simulate(dynamics, q0[i], dq0[i], ...)`` with the same settings (to the rounding of the
    engine's batched calls; see the README's "Batched simulation").

    Args:
        dynamics: an engine of a fixed-base robot (its batched ``forward_dynamics`` is called
            with (B, n) arrays at every stage).
        q0: initial joint angles [rad], (B, n).
        dq0: initial velocities [rad/s], (B, n) per run, (n,) shared, or ``None`` (zeros).
        duration: simulated time [s], > 0.
        dt: step [s], > 0.
        controller: ``(Q, dQ, t) -> tau`` called once per step with (B, n) arrays, returning
            (B, n) torques [N·m] (or (n,) shared); :mod:`urdfdyn.sim.batch_controllers` has the
            built-in laws with per-run targets and gains and ``per_run`` for a law of one state.
            ``None``: zero torque.
        integrator: ``explicit_euler``, ``semi_implicit_euler`` (default), ``rk4``,
            ``implicit_midpoint`` (hyphens allowed), or an instance of one of their classes.
        record_every: record every k-th step (the final state is always recorded).
        torque_limits: ``"urdf"`` (default), ``None`` or a number / (n,) array [N·m], shared.
        damping: as for :func:`urdfdyn.simulate` (shared by the runs).
        t0: initial time [s].
        max_state: |q| or |dq| above this stops a run.
        progress: optional ``(steps_done, steps_total)``, called every 1024 steps.
        metadata: extra entries merged into the batch's metadata.
        client: a ``dask.distributed.Client`` or a scheduler address (``"tcp://host:8786"``):
            the runs are split into chunks, simulated on its workers by this same function and
            joined in order (:func:`urdfdyn.sim.cluster.map_batch`; the engine travels as its
            recipe). ``None`` (default): in this process. ``progress`` then counts runs done.
            A controller travels whole: its parameters must be shared by the runs (a controller
            built with per-run (B, n) targets or gains gives its chunk the wrong shape, which
            stops that chunk with an error).
        chunks: with ``client``: the number of chunks, or their sizes (default: one per worker
            thread). The same ``chunks`` in this process (``client=None`` with
            :func:`~urdfdyn.sim.cluster.map_batch`) gives the same results bit for bit.

    Returns:
        The :class:`~urdfdyn.sim.trajectory_batch.TrajectoryBatch` (``batch[i]`` is run i,
        ``batch.status[i]`` how it ended, ``batch.diverged`` the runs that diverged).

    Raises:
        InvalidInput: bad shapes or settings (as :func:`urdfdyn.simulate`), a floating base, an
            integrator with its own step rule, a controller returning another shape.
    """
    from ..engines.base import Engine as EngineBase
    from ..engines.user import wrap_engine
    from ..model.limits import require_movable
    from .configuration_space import space_for
    from .simulator import MAX_RECORD_BYTES, _metadata, _passive, _refuse_singular, _torque_limits

    engine = dynamics if isinstance(dynamics, EngineBase) else wrap_engine(dynamics, None)
    n = int(engine.n_dof)
    require_movable(n, engine.identity.name, "simulate_batch")
    if not space_for(engine, None).is_vector:
        raise InvalidInput(f"simulate_batch needs a fixed-base robot of joint angles; "
                           f"{engine.identity.name} has a floating base: call simulate once per "
                           "initial state (or weld the base: floating_base=False, --fixed-base)",
                           joint="root_joint")
    Q0, V0 = batch_states(q0, dq0, n)
    if client is not None:
        from .cluster import map_batch
        return cast(TrajectoryBatch, map_batch(
            client, simulate_batch, engine, (Q0, V0), chunks=chunks,
            combine=TrajectoryBatch.concatenate, progress=progress, duration=duration, dt=dt,
            controller=controller, integrator=integrator, record_every=record_every,
            torque_limits=torque_limits, damping=damping, t0=t0, max_state=max_state,
            metadata=metadata))
    duration, dt, every, steps = run_timing(duration, dt, record_every)
    N = steps // every + 1 + (1 if steps % every else 0)
    recorded = len(Q0) * N * n * 8 * 7
    if recorded > MAX_RECORD_BYTES:
        raise InvalidInput(f"{len(Q0)} runs of {steps} steps recorded every {every} would need "
                           f"{recorded / 2**30:.3g} GiB (more than the "
                           f"{MAX_RECORD_BYTES / 2**30:g} GiB allowed); raise record_every, use "
                           "fewer runs or split the batch")
    integ = get_integrator(integrator)
    rule = batch_rule(integ)
    limits = engine.limits()
    tau_lim, limits_desc = _torque_limits(torque_limits, limits, n)
    damp, fric = _passive(damping, limits, n)
    _refuse_singular(engine, Q0)
    meta = _metadata(engine, integ, dt, controller, steps, every, limits_desc,
                     "none" if damp is None else {"damping": damp.tolist(), "friction":
                                                  None if fric is None else fric.tolist()})
    meta.update(duration=duration, floating_base=False, gravity=_gravity(engine),
                batch_runs=len(Q0))
    source = getattr(engine, "robot", None)
    if source is not None and engine.identity.urdf_sha256 and \
            getattr(source, "sha256", None) == engine.identity.urdf_sha256:
        # what play --urdf compares
        from ..diff.fingerprint import dynamics_sha256
        meta["urdf_dynamics_sha256"] = dynamics_sha256(source.urdf)
    meta.update(metadata or {})
    return _run(engine, integ, rule, Q0, V0, steps, dt, every, controller, tau_lim, damp, fric,
                float(t0), float(max_state), progress, meta)


def _gravity(engine: Engine) -> Any:
    from .momentum import known_gravity
    return known_gravity(engine)


def _run(engine: Engine, integ: Integrator, rule: BatchRule, Q0: FloatArray, V0: FloatArray,
         steps: int, dt: float, every: int, controller: Any, tau_lim: FloatArray,
         damping: FloatArray | None, friction: FloatArray | None, t0: float, max_state: float,
         progress: Callable[[int, int], Any] | None, meta: dict[str, Any]) -> TrajectoryBatch:
    """The loop of :func:`simulate_batch` over checked settings."""
    B, n = Q0.shape
    N = steps // every + 1 + (1 if steps % every else 0)
    plant = BatchPlant(engine, damping, friction, B)
    rec = _Record(Q0, V0, N, controller is not None)
    q, dq = Q0.copy(), V0.copy()
    q_min, q_max, dq_abs = q.copy(), q.copy(), np.abs(dq)
    limited = bool(np.isfinite(tau_lim).any())
    passive = plant.passive_active
    work, pwork = np.zeros(B), np.zeros(B)
    applied = cmd = np.zeros((B, n))
    sat: NDArray[np.bool_] | None = None
    alive = np.ones(B, bool)
    r = 0
    for k in range(steps):
        t = t0 + k * dt
        if controller is not None:
            cmd = _torque(controller, q, dq, t)
            if limited:
                applied = np.clip(cmd, -tau_lim, tau_lim)
                sat = np.abs(cmd) > tau_lim
            else:
                applied = cmd
            plant.tau = applied
        a, qn, dqn, failed = rule(plant, q, dq, dt)
        if k % every == 0:
            rec.write(r, q, dq, a, work, pwork)
            if controller is not None:
                rec.rows[3][r], rec.rows[4][r] = applied, cmd
                if sat is not None:
                    rec.sat_rows[r] = sat
            r += 1
        if controller is not None:
            work = work + np.einsum("bi,bi->b", applied, qn - q)
        if passive:
            pwork = pwork + 0.5 * dt * (np.einsum("bi,bi->b", plant.passive(dq), dq)
                                        + np.einsum("bi,bi->b", plant.passive(dqn), dqn))
        if failed is not None and failed.any() or not (abs(qn).max() <= max_state
                                                        and abs(dqn).max() <= max_state):
            _stop(rec, alive, failed, qn, dqn, max_state, k, r, Q0)
        if every > 1:   # recording every step, the samples hold the extremes
            np.minimum(q_min, qn, out=q_min)
            np.maximum(q_max, qn, out=q_max)
            np.maximum(dq_abs, np.abs(dqn), out=dq_abs)
        q, dq = qn, dqn
        if progress is not None and not k % PROGRESS_EVERY:
            progress(k, steps)
    rec.write(r, q, dq, None, work, pwork)
    if every == 1:
        q_min, q_max = rec.rows[0].min(0), rec.rows[0].max(0)
        dq_abs = np.abs(rec.rows[1]).max(0)
    last = N - 1
    if controller is not None:
        cmd = _torque(controller, q, dq, t0 + steps * dt)
        rec.tau_cmd[:, last] = cmd
        rec.tau[:, last] = np.clip(cmd, -tau_lim, tau_lim)
        rec.saturated[:, last] = np.abs(cmd) > tau_lim
    plant.tau = rec.tau[:, last].copy()
    rec.ddq[:, last] = plant.ddq(q, dq)
    if progress is not None:
        progress(steps, steps)
    return _batch(engine, integ, rec, plant, (q_min, q_max, dq_abs), alive, meta,
                  t0 + dt * np.minimum(np.arange(N) * every, steps), tau_lim)


def _stop(rec: _Record, alive: NDArray[np.bool_], failed: NDArray[np.bool_] | None,
          qn: FloatArray, dqn: FloatArray, max_state: float, k: int, r: int,
          Q0: FloatArray) -> None:
    """Stop the runs whose new state (after step ``k``) is bad; give them a finite state.

    A stopped run goes on being stepped from its initial angles at rest (so the batch's arrays
    stay finite for the engine); its samples from ``r`` (the first after its last good one) are
    made NaN when the batch is built.
    """
    bad = ~((np.abs(qn) <= max_state).all(1) & (np.abs(dqn) <= max_state).all(1))
    solve = np.zeros_like(bad) if failed is None else failed
    for i in np.flatnonzero((bad | solve) & alive):
        rec.first_bad[i], rec.bad_step[i] = r, k + 1
        rec.reasons[int(i)] = (
            "the implicit equation did not converge (reduce dt)" if solve[i] else
            f"non-finite or exploding state (NaN, Inf, or |q| or |dq| > {max_state:g})")
    alive &= ~(bad | solve)
    reset = bad | solve
    qn[reset], dqn[reset] = Q0[reset], 0.0


def _batch(engine: Engine, integ: Integrator, rec: _Record, plant: BatchPlant,
           extremes: tuple[FloatArray, FloatArray, FloatArray], alive: NDArray[np.bool_],
           meta: dict[str, Any], t: FloatArray, tau_lim: FloatArray) -> TrajectoryBatch:
    """The recorded runs as a TrajectoryBatch (stopped runs: NaN after their last good sample)."""
    limits = engine.limits()
    status = []
    for i in range(len(alive)):
        if alive[i]:
            status.append(RunStatus.ok())
            continue
        first, step = int(rec.first_bad[i]), int(rec.bad_step[i])
        for arr in (rec.q, rec.dq, rec.ddq, rec.tau, rec.tau_cmd, rec.work, rec.passive_work):
            arr[i, first:] = np.nan
        rec.saturated[i, first:] = False
        status.append(RunStatus(diverged=True, step=step, time=float(t[0] + step * meta["dt"]),
                                sample=first, reason=rec.reasons[i]))
    if integ.implicit:
        meta["integrator_stats_per_run"] = [int(x) for x in plant.iterations]
    q_min, q_max, dq_abs = extremes
    for j in np.flatnonzero(~alive):   # extremes of a stopped run: its good samples only
        good = slice(0, int(rec.first_bad[j]))
        q_min[j], q_max[j] = rec.q[j, good].min(0), rec.q[j, good].max(0)
        dq_abs[j] = np.abs(rec.dq[j, good]).max(0)
    return TrajectoryBatch(
        t=t, q=rec.q, dq=rec.dq, ddq=rec.ddq, tau=rec.tau, tau_cmd=rec.tau_cmd,
        saturated=rec.saturated, work=rec.work, passive_work=rec.passive_work,
        torque_limits=tau_lim, lower=limits.lower, upper=limits.upper,
        velocity_limits=limits.velocity, joint_names=engine.joint_names, metadata=meta,
        status=status, step_extremes=(q_min, q_max, dq_abs),
        energy_source=_energies(engine))


def _energies(engine: Engine) -> Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]:
    """Batched ``(Q, V) -> (KE, PE)`` [J] over (M, n) states, in chunks (bounded memory)."""
    def energies(Q: FloatArray, V: FloatArray) -> tuple[FloatArray, FloatArray]:
        ke, pe = np.empty(len(Q)), np.empty(len(Q))
        chunk = 1 << 15
        for s in range(0, len(Q), chunk):
            part = slice(s, s + chunk)
            ke[part] = np.asarray(engine.kinetic_energy(Q[part], V[part]), dtype=float)
            pe[part] = np.asarray(engine.potential_energy(Q[part]), dtype=float)
        return ke, pe
    return energies
