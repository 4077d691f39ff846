"""One run's settings and its recorder: preallocated samples, divergence check, the trajectory.

An integrator's :meth:`~urdfdyn.sim.integrator.Integrator.run` steps a plant and writes every
``record_every``-th state into a :class:`Recorder`; :func:`~urdfdyn.sim.simulator.simulate`
builds both. Everything here belongs to one run: a second run gets a new recorder.

Divergence: every :data:`CHECK_EVERY` steps and at the end the recorded states are checked; a
NaN/Inf or a state beyond ``max_state`` raises :class:`~urdfdyn.errors.SimulationDiverged` naming
the first bad recorded step and its time, with the samples up to the last good one attached.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInput, SimulationDiverged
from .configuration_space import ConfigurationSpace
from .trajectory import Trajectory

__all__ = ["RunSettings", "Recorder", "CHECK_EVERY", "PROGRESS_EVERY", "MAX_STEPS",
           "step_count", "run_timing"]

FloatArray = NDArray[np.float64]

CHECK_EVERY = 64
"""Steps between divergence checks inside the loops (a power of two: checked as ``k & 63``)."""
PROGRESS_EVERY = 1024
"""Steps between calls of the progress callback (a power of two)."""
MAX_STEPS = 10**8
"""Most steps of one run, whatever is recorded: at a few microseconds per step (the fastest
engines and integrators) already several minutes, usually hours. A run that needs more is a
``dt`` far smaller than its dynamics need, or a duration typed with a wrong exponent."""


def step_count(duration: float, dt: float) -> int:
    """``round(duration / dt)`` steps (at least 1), bounded by :data:`MAX_STEPS`.

    Args:
        duration: simulated time [s], finite and > 0.
        dt: step [s], finite and > 0.

    Raises:
        InvalidInput: more than :data:`MAX_STEPS` steps (also when ``duration / dt`` overflows).
    """
    ratio = duration / dt
    if not ratio <= MAX_STEPS:   # also inf (1e300 / 1e-300) and NaN
        raise InvalidInput(f"duration {duration:g} s at dt {dt:g} s is {ratio:.3g} steps, more "
                           f"than the {MAX_STEPS:.0e} allowed in one run (whatever "
                           "record_every is); use a larger dt or a shorter duration")
    return max(1, int(round(ratio)))


def run_timing(duration: Any, dt: Any, record_every: Any) -> tuple[float, float, int, int]:
    """Validated ``(duration, dt, record_every, steps)`` of a run (:func:`step_count` steps).

    Raises:
        InvalidInput: non-numeric or non-positive ``duration``/``dt``, a ``record_every`` that is
            not an integer >= 1, or too many steps.
    """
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
    return duration, dt, int(record_every), step_count(duration, dt)


@dataclass(frozen=True)
class RunSettings:
    """How one run steps.

    Attributes:
        dt: step [s], > 0. steps: number of steps, >= 1.
        torque_limits: |τ| bound applied to the controller's torque [N·m], shape (n,), ``inf``
            where none.
        record_every: record every k-th step (the final state is always recorded).
        max_state: |q| or |dq| above this counts as exploding.
        t0: time of the first sample [s].
        progress: optional callable ``(steps_done, steps_total)``, called every
            :data:`PROGRESS_EVERY` steps.
    """

    dt: float
    steps: int
    torque_limits: FloatArray
    record_every: int = 1
    max_state: float = 1e6
    t0: float = 0.0
    progress: Callable[[int, int], Any] | None = None

    def __post_init__(self) -> None:
        if isinstance(self.steps, bool) or not 1 <= int(self.steps) <= MAX_STEPS:
            raise InvalidInput(f"steps must be an integer in [1, {MAX_STEPS:.0e}], got "
                               f"{self.steps!r}; use a larger dt or a shorter duration")

    @property
    def samples(self) -> int:
        """Recorded samples: every ``record_every``-th step, and the final state."""
        r = self.record_every
        return self.steps // r + 1 + (1 if self.steps % r else 0)


@dataclass(eq=False)
class Recorder:
    """Preallocated samples of one run (``N = settings.samples`` rows, ``n`` joints).

    Args:
        settings: the run's settings.
        q0, dq0: initial state [rad], [rad/s], shape (n,) (sample 0); with a Lie-group
            ``space`` (a floating base) ``q0`` is Pinocchio's configuration, shape (nq,).
        fields: the trajectory's other fields (limits, joint names, metadata, energy source),
            passed to :class:`~urdfdyn.sim.trajectory.Trajectory`.
        stats: per-run statistics of the step rule (the plant's ``stats``), stored in the
            trajectory's metadata as ``integrator_stats``.
        space: where ``q`` lives (default ``None``: joint angles, a vector space).

    Attributes:
        states: ``Z[k] = (q_k, dq_k, ddq_k)``, shape (N, 3, n); ``q``, ``dq``, ``ddq`` are views
            (vector states; with a Lie-group space ``q`` is its own (N, nq) array and ``states``
            holds ``dq``, ``ddq`` in rows 1, 2, row 0 unused).
        tau, tau_cmd: applied and commanded torque [N·m], (N, n). saturated: (N, n) bool.
        work, passive_work: cumulative work [J], (N,). t: sample times [s], (N,).
    """

    settings: RunSettings
    q0: FloatArray
    dq0: FloatArray
    fields: dict[str, Any] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    space: ConfigurationSpace | None = None

    def __post_init__(self) -> None:
        s = self.settings
        N, n = s.samples, len(self.dq0)
        self.count = N
        self.t = s.t0 + s.dt * np.minimum(np.arange(N) * s.record_every, s.steps)
        self.states = np.zeros((N, 3, n))
        self.q, self.dq, self.ddq = self.states[:, 0], self.states[:, 1], self.states[:, 2]
        if self.space is not None and not self.space.is_vector:
            self.q = np.zeros((N, len(self.q0)))
        self.tau, self.tau_cmd = np.zeros((N, n)), np.zeros((N, n))
        self.saturated = np.zeros((N, n), bool)
        self.work, self.passive_work = np.zeros(N), np.zeros(N)
        self.q[0], self.dq[0] = self.q0, self.dq0
        self.extremes: tuple[FloatArray, FloatArray, FloatArray] | None = None
        """(min q, max q, max |dq|) over every step, (n,) each, when the loop tracked them
        (the general loop; the fast paths record every step, so the samples hold them). With a
        floating base, q's extremes are those of the 1-DOF joints (0 at the base's entries)."""

    def record(self, r: int, q: FloatArray, dq: FloatArray, ddq: FloatArray | None,
               work: float, passive_work: float) -> None:
        """Write sample ``r``.

        State [rad], [rad/s], acceleration [rad/s²] (``None``: leave it) and the cumulative
        works [J].
        """
        self.q[r], self.dq[r] = q, dq
        if ddq is not None:
            self.ddq[r] = ddq
        self.work[r], self.passive_work[r] = work, passive_work

    def record_torque(self, r: int, applied: FloatArray, commanded: FloatArray,
                      saturated: NDArray[np.bool_] | None) -> None:
        """Write the torques of sample ``r`` [N·m], (n,) each, and the clip flags."""
        self.tau[r], self.tau_cmd[r] = applied, commanded
        if saturated is not None:
            self.saturated[r] = saturated

    def checkpoint(self, k: int, state: FloatArray) -> None:
        """The fast loops' periodic check after step ``k`` (every :data:`CHECK_EVERY` steps).

        Args:
            k: the step just taken (0-based); sample ``k + 1`` holds its result.
            state: that result, ``(q, dq)`` of shape (2, n): a value beyond ``max_state`` (or
                NaN) makes :meth:`check` raise over the samples so far.
        """
        if not (abs(state).max() <= self.settings.max_state):
            self.check(k + 2)
        progress = self.settings.progress
        if progress is not None and not k % PROGRESS_EVERY:
            progress(k, self.settings.steps)

    def check(self, upto: int) -> None:
        """Raise :class:`SimulationDiverged` if any of the first ``upto`` samples is bad."""
        limit = self.settings.max_state
        bad = ~(np.abs(self.q[:upto]) <= limit).all(1) | ~(np.abs(self.dq[:upto]) <= limit).all(1)
        if bad.any():
            self.diverged(int(np.argmax(bad)))

    def diverged(self, first_bad: int, reason: str | None = None) -> NoReturn:
        """Raise :class:`SimulationDiverged` at sample ``first_bad``, keeping the ones before."""
        s = self.settings
        good = max(first_bad, 1)
        step = min(first_bad * s.record_every, s.steps)
        time = float(self.t[first_bad])
        reason = reason or (f"non-finite or exploding state (NaN, Inf, or |q| or |dq| > "
                            f"{s.max_state:g})")
        raise SimulationDiverged(
            f"simulation diverged at step {step} (t = {time:.6g} s): {reason}; {good} good "
            f"samples kept on the exception", step=step, time=time,
            trajectory=self.trajectory(good))

    def trajectory(self, count: int | None = None) -> Trajectory:
        """The first ``count`` samples (default all) as a :class:`Trajectory`.

        With a Lie-group space the configurations are the trajectory's ``configuration`` and its
        ``q`` their joint angles (converted once, here).
        """
        c = self.count if count is None else count
        fields = dict(self.fields)
        q = self.q[:c]
        if self.space is not None and not self.space.is_vector:
            fields["configuration"] = q.copy()
            q = self.space.to_angles(q)
        metadata = dict(fields.pop("metadata", None) or {})
        metadata["integrator_stats"] = dict(self.stats)
        if self.extremes is not None:
            q_min, q_max, dq_abs = self.extremes
            metadata["step_extremes"] = {"q_min": q_min.tolist(), "q_max": q_max.tolist(),
                                         "dq_abs_max": dq_abs.tolist()}
        return Trajectory(t=self.t[:c], q=q, dq=self.dq[:c], ddq=self.ddq[:c],
                          tau=self.tau[:c], tau_cmd=self.tau_cmd[:c],
                          saturated=self.saturated[:c], work=self.work[:c],
                          passive_work=self.passive_work[:c], metadata=metadata, **fields)
