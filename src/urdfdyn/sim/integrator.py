"""The integrator base class.

A public :meth:`~Integrator.step` over a private step rule, and :meth:`~Integrator.run`, the loop
that steps a plant and records a run.

A *plant* (:class:`~urdfdyn.sim.plants.Plant`) is what a step rule calls: ``plant.ddq(q, dq)``
(forward dynamics with the held torque and passive joint torques), and for implicit schemes
``plant.mass(q)`` and ``plant.momentum_rate(q, dq)``.

Fast paths: a subclass may offer a leaner loop for runs of joint-angle states that record every
step (:meth:`Integrator._fast_run`), with or without a controller and passive torques: it asks a
:class:`FastLoop` for the torque of each step and the accelerations, writes the states straight
into the recorder's rows, and the FastLoop derives what the general loop tracks step by step
(saturation flags, work, passive work, the extremes of q and |dq|) from the recorded samples at
the end, with the same arithmetic. It must compute exactly what its own step rule computes, and is
used only while the instance's step rule *is* that class's rule: a subclass that overrides
``_step`` (or ``step``) always runs through :meth:`Integrator._general_run`, which calls
:meth:`step` once per step.

Controllers: :func:`loop_law` gives the callable the loops call: a urdfdyn controller's own
unchecked law (:meth:`~urdfdyn.sim.controllers.Controller.loop_law`: float (n,) arrays in, a new
float (n,) array out), or the controller with its output checked at every step
(:func:`control_torque`).
"""

from __future__ import annotations

import abc
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..engines._user_calls import real_output
from ..errors import InvalidInput, SimulationDiverged
from .controllers import Controller
from .plants import FRICTION_VELOCITY
from .recorder import CHECK_EVERY, PROGRESS_EVERY

if TYPE_CHECKING:
    from .configuration_space import ConfigurationSpace
    from .plants import Plant
    from .recorder import Recorder

__all__ = ["Integrator", "ControlLaw", "FastLoop", "control_torque", "loop_law",
           "base_free_torque"]

FloatArray = NDArray[np.float64]
ControlLaw = Callable[[FloatArray, FloatArray, float], Any]
"""``(q, dq, t) -> tau``: joint angles [rad], velocities [rad/s], time [s] -> torque [N·m]."""


def control_torque(controller: ControlLaw, q: FloatArray, dq: FloatArray, t: float,
                   n: int) -> FloatArray:
    """The controller's torque [N·m] at ``(q, dq, t)``, checked: a real float array of shape (n,).

    Called at every step (a shape and dtype test on the hot path): a scalar is not broadcast to
    every joint, and complex or object values are refused.

    Raises:
        InvalidInput: the controller returned another shape or non-real values (the message
            names the time of the step).
    """
    cmd = controller(q, dq, t)
    if type(cmd) is np.ndarray and cmd.dtype == np.float64 and cmd.shape == (n,):
        return cmd
    return real_output(cmd, "the controller", (n,), f" at t = {t:.6g} s", InvalidInput)


def loop_law(controller: ControlLaw, n: int) -> Callable[[FloatArray, FloatArray, float],
                                                          FloatArray]:
    """``controller`` as the loops call it: ``(q, dq, t) -> tau``, a float (n,) array [N·m].

    A urdfdyn :class:`~urdfdyn.sim.controllers.Controller` with a loop law is called as it is
    (its output is a float (n,) array by construction); any other callable through
    :func:`control_torque`, which checks its output at every call.
    """
    fast = controller.loop_law() if isinstance(controller, Controller) else None
    if fast is not None:
        return fast

    def checked(q: FloatArray, dq: FloatArray, t: float) -> FloatArray:
        return control_torque(controller, q, dq, t, n)

    return checked


def _row_dot(A: FloatArray, B: FloatArray) -> FloatArray:
    """``A[i] @ B[i]`` for every row, shape (m,): one batched matmul, the same sums as ``@``."""
    return np.matmul(A[:, None, :], B[:, :, None])[:, 0, 0]


class FastLoop:
    """The per-step torque and accelerations of a fast loop, and what it derives at the end.

    For a vector state recorded at every step: sample k holds the state at the start of step k,
    so the general loop's step-by-step bookkeeping is a function of the samples. Arithmetic as in
    :meth:`Integrator._general_run`: the applied torque is the command clipped to the limits
    (``minimum(maximum(cmd, −lim), lim)``, what ``np.clip`` does), the work of step k is
    ``tau_k·(q_{k+1} − q_k)`` summed in step order, the passive work the trapezoid of
    ``passive(dq)·dq``.

    Args:
        plant: the run's plant (vector states).
        recorder: the run's recorder (``record_every == 1``).
        controller: the run's controller, or ``None`` (zero torque).

    Attributes:
        torque: ``(k, q, dq) -> tau``: the torque held over step ``k`` [N·m], shape (n,),
            recorded (commanded and applied), or ``None`` without a controller.
        accel: ``(q, dq, tau) -> ddq`` [rad/s²], shape (n,): forward dynamics with the passive
            torques at ``dq`` added to ``tau`` when the plant has any.
    """

    def __init__(self, plant: Plant, recorder: Recorder, controller: ControlLaw | None) -> None:
        s = recorder.settings
        self.recorder, self.plant = recorder, plant
        self.controlled = controller is not None
        self.limited = self.controlled and bool(np.isfinite(s.torque_limits).any())
        self.passive = plant.passive_active
        self.torque: Callable[[int, FloatArray, FloatArray], FloatArray] | None = None
        if controller is not None:
            self.torque = self._torque_fn(loop_law(controller, plant.n), s.torque_limits,
                                          float(recorder.t[0]), s.dt)
        forward = plant.forward
        if self.passive:
            passive = plant.passive

            def accel(q: FloatArray, dq: FloatArray, tau: FloatArray) -> FloatArray:
                return forward(q, dq, tau + passive(dq))
            self.accel: Callable[[FloatArray, FloatArray, FloatArray], FloatArray] = accel
        else:
            self.accel = forward

    def _torque_fn(self, law: Callable[[FloatArray, FloatArray, float], FloatArray],
                   lim: FloatArray, t0: float, dt: float
                   ) -> Callable[[int, FloatArray, FloatArray], FloatArray]:
        cmds, applied = self.recorder.tau_cmd, self.recorder.tau
        maximum, minimum, low = np.maximum, np.minimum, -lim

        if not self.limited:
            def unlimited(k: int, q: FloatArray, dq: FloatArray) -> FloatArray:
                cmd = law(q, dq, t0 + k * dt)
                cmds[k] = cmd
                return cmd
            return unlimited

        def clipped(k: int, q: FloatArray, dq: FloatArray) -> FloatArray:
            cmd = law(q, dq, t0 + k * dt)
            cmds[k] = cmd
            tau = applied[k]
            maximum(cmd, low, out=tau)
            return minimum(tau, lim, out=tau)
        return clipped

    def checkpoint(self, k: int, state: FloatArray) -> None:
        """:meth:`Recorder.checkpoint` after step ``k``; a bad ``state`` (2, n) finishes first.

        So the partial trajectory on the exception carries its torques, work and extremes.
        """
        if not (abs(state).max() <= self.recorder.settings.max_state):
            self.finish(k + 2)
        self.recorder.checkpoint(k, state)

    def finish(self, upto: int) -> None:
        """Derive the bookkeeping of samples ``[0, upto)`` (steps ``[0, upto − 1)``) from them.

        Nothing for a run without a controller and passive torques (the samples are all there
        is, as on the plain fast paths).
        """
        if not (self.controlled or self.passive):
            return
        rec, m = self.recorder, upto - 1
        Q, DQ = rec.q[:upto], rec.dq[:upto]
        if self.controlled:
            lim = rec.settings.torque_limits
            if self.limited:
                np.greater(np.abs(rec.tau_cmd[:m]), lim, out=rec.saturated[:m])
            else:
                rec.tau[:m] = rec.tau_cmd[:m]
            np.cumsum(_row_dot(rec.tau[:m], Q[1:] - Q[:-1]), out=rec.work[1:upto])
        if self.passive:
            plant = self.plant
            P = np.zeros(DQ.shape)
            if plant.damping is not None:
                P -= plant.damping * DQ
            if plant.friction is not None:
                P -= plant.friction * np.tanh(DQ / FRICTION_VELOCITY)
            e = _row_dot(P, DQ)
            np.cumsum(0.5 * rec.settings.dt * (e[:-1] + e[1:]), out=rec.passive_work[1:upto])
        rec.extremes = (Q.min(axis=0), Q.max(axis=0), np.abs(DQ).max(axis=0))


_CHECK_MASK = CHECK_EVERY - 1
_PROGRESS_MASK = PROGRESS_EVERY - 1


class Integrator(abc.ABC):
    """A fixed-step scheme: one step of size ``h`` [s] from ``(q, dq)`` (shape (n,) each).

    For a floating base ``q`` is a configuration (nq,) on a Lie group (``plant.space``) and each
    scheme's step rule runs its group form (:mod:`urdfdyn.sim.group_steps`).

    Subclasses set ``name`` and ``order`` and implement ``_step``; they may add a fast path
    (``_fast_run``) for their own rule.
    """

    name: ClassVar[str] = ""
    order: ClassVar[int] = 0
    implicit: ClassVar[bool] = False

    def step(self, plant: Plant, q: FloatArray, dq: FloatArray, h: float, q_out: FloatArray,
             dq_out: FloatArray) -> FloatArray:
        """Advance one step, writing the new state into ``q_out``, ``dq_out`` (shape (n,)).

        Args:
            plant: see the module docstring.
            q: angles at the start of the step [rad], shape (n,); for a floating base, its
                Pinocchio configuration (nq,) (``plant.space``).
            dq: velocities at the start of the step [rad/s], shape (n,).
            h: step size [s], > 0.
            q_out: array to receive the new angles or configuration (may not alias ``q``/``dq``).
            dq_out: array to receive the new velocities (may not alias ``q``/``dq``).

        Returns:
            ddq at the start state [rad/s²], shape (n,) (recorded with the sample).
        """
        return self._step(plant, q, dq, h, q_out, dq_out)

    @abc.abstractmethod
    def _step(self, plant: Plant, q: FloatArray, dq: FloatArray, h: float, q_out: FloatArray,
              dq_out: FloatArray) -> FloatArray:
        """The step rule of the scheme (see :meth:`step`); each subclass supplies its own."""

    def describe(self) -> str:
        """A one-line description for metadata."""
        return self.name

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"

    # ------------------------------------------------------------------ running
    def run(self, plant: Plant, recorder: Recorder, controller: ControlLaw | None = None) -> None:
        """Step ``recorder.settings.steps`` times from sample 0 and record the run.

        Uses this class's fast path when there is one, the instance's step rule is this
        class's own, and the run records every step of joint-angle states (a :class:`FastLoop`
        gives it the torques and accelerations); otherwise :meth:`_general_run`. The final
        sample's state is written; its acceleration and torques are the caller's (they need the
        controller at the final state).

        Raises:
            SimulationDiverged: a non-finite or exploding state, or a failed implicit solve.
            InvalidInput: the controller returned the wrong shape or non-real values (at any
                step).
        """
        if recorder.settings.record_every == 1 and plant.space.is_vector:
            loop = FastLoop(plant, recorder, controller)
            if self._fast_run(plant, recorder, loop):
                loop.finish(recorder.count)
                return
        self._general_run(plant, recorder, controller)

    def _owns_rule(self, cls: type[Integrator]) -> bool:
        """Whether this instance steps by ``cls``'s rule: the condition for ``cls``'s fast path.

        True when no subclass overrides ``_step`` or ``step``.
        """
        kind = type(self)
        return kind._step is cls._step and kind.step is Integrator.step

    def _fast_run(self, plant: Plant, recorder: Recorder, loop: FastLoop) -> bool:
        """Run the fast path if this class has one for this instance; return whether it ran.

        Called only for runs of vector states that record every step; ``loop`` gives the
        torque of each step (``loop.torque``, ``None`` without a controller), the accelerations
        (``loop.accel``) and the periodic check (``loop.checkpoint``). The default has none.
        """
        return False

    def _general_run(self, plant: Plant, recorder: Recorder,
                     controller: ControlLaw | None) -> None:
        """The loop for every run; one :meth:`step` call per step.

        Controller sampled once per step and held, saturation, passive torques, work,
        ``record_every``. States whose ``q`` is a configuration (nq ≠ nv numbers, a floating
        base: ``plant.space`` is a Lie group) are stepped the same way; the controller then gets
        joint angles (``space.to_angles``), its torque on a free-flyer base must be zero (the base
        has no actuator), the work is ``τ·(q_k ⊖ q_{k+1})`` and the position extremes are
        tracked on the 1-DOF joints' coordinates only (never on quaternion entries).
        """
        s = recorder.settings
        space = plant.space
        vector = space.is_vector
        n, nq = len(recorder.dq0), len(recorder.q0)
        dt, steps, every, max_state = s.dt, s.steps, s.record_every, s.max_state
        tau_lim, progress = s.torque_limits, s.progress
        q, dq = recorder.q[0].copy(), recorder.dq[0].copy()
        qn, dqn = np.empty(nq), np.empty(n)
        # extremes of q and |dq| over every step (limit checks see what is not recorded)
        iq, iv = space.angle_indices()
        if vector:
            q_min, q_max = q.copy(), q.copy()
        else:   # nv layout; entries that are not 1-DOF joints (the base) stay 0: no limits
            q_min, q_max = np.zeros(n), np.zeros(n)
            q_min[iv] = q_max[iv] = q[iq]
        dq_abs = np.abs(dq)
        recorder.extremes = (q_min, q_max, dq_abs)
        limited = bool(np.isfinite(tau_lim).any())
        passive = plant.passive_active
        work = pwork = 0.0
        applied = np.zeros(n)
        cmd, sat = applied, None
        r = 0
        t0 = float(recorder.t[0])
        law = None if controller is None or not vector else loop_law(controller, n)
        for k in range(steps):
            if controller is not None:
                if law is not None:
                    cmd = law(q, dq, t0 + k * dt)
                else:
                    cmd = base_free_torque(controller, space, q, dq, t0 + k * dt)
                if limited:
                    applied = np.clip(cmd, -tau_lim, tau_lim)
                    sat = np.abs(cmd) > tau_lim
                else:
                    applied, sat = cmd, None
                plant.tau = applied
            try:
                a = self.step(plant, q, dq, dt, qn, dqn)
            except SimulationDiverged as exc:   # the implicit solve failed from a good state
                recorder.record(r, q, dq, plant.ddq(q, dq), work, pwork)
                recorder.check(r + 1)
                recorder.diverged(r + 1, str(exc))
            if k % every == 0:
                recorder.record(r, q, dq, a, work, pwork)
                if controller is not None:
                    recorder.record_torque(r, applied, cmd, sat)
                r += 1
            if vector:
                if controller is not None:
                    work += float(applied @ (qn - q))
                np.minimum(q_min, qn, out=q_min)
                np.maximum(q_max, qn, out=q_max)
            else:
                if controller is not None:
                    work += float(applied @ space.difference(q, qn))
                angles = qn[iq]
                q_min[iv] = np.minimum(q_min[iv], angles)
                q_max[iv] = np.maximum(q_max[iv], angles)
            np.maximum(dq_abs, np.abs(dqn), out=dq_abs)
            if passive:
                pwork += 0.5 * dt * float(plant.passive(dq) @ dq + plant.passive(dqn) @ dqn)
            q, qn = qn, q
            dq, dqn = dqn, dq
            if not k & _CHECK_MASK:
                if not (abs(dq).max() <= max_state and abs(q).max() <= max_state):
                    recorder.record(r, q, dq, None, work, pwork)
                    recorder.check(r + 1)
                if progress is not None and not k & _PROGRESS_MASK:
                    progress(k, steps)
        recorder.record(r, q, dq, None, work, pwork)


def base_free_torque(controller: ControlLaw, space: ConfigurationSpace, q: FloatArray,
                     dq: FloatArray, t: float) -> FloatArray:
    """The controller's torque at configuration ``q`` (nq,), given joint angles; checked.

    The controller is called with ``space.to_angles(q)`` (nv joint angles, the base as the
    tangent from the neutral pose) and ``dq`` (nv,).

    Raises:
        InvalidInput: a wrong shape or non-real values (see :func:`control_torque`), or a
            non-zero torque on a free-flyer base's six velocities (nothing actuates them: weld
            the base, ``floating_base=False`` / ``--fixed-base``, or return 0 there).
    """
    n = len(dq)
    cmd = control_torque(controller, space.to_angles(q), dq, t, n)
    base = space.unactuated
    if base.size and np.any(cmd[base]):
        robot = space.robot
        names = robot.dof_names if robot is not None else ()
        which = ", ".join(f"{names[i] if i < len(names) else i} = {cmd[i]:.3g}"
                          for i in base if cmd[i])
        joint = names[int(base[0])].partition(".")[0] if names else None
        raise InvalidInput(f"the controller applies a torque to the floating base at t = {t:.6g} "
                           f"s ({which}): a floating base has no actuator and no contact holds "
                           "it; return 0 for its six velocities, or weld the base "
                           "(floating_base=False, --fixed-base)", joint=joint)
    return cmd
