"""The stepping loops behind :func:`urdfdyn.sim.simulator.simulate` (private).

Three loops: two lean ones for runs without a controller or passive torques that record every
step (semi-implicit Euler on the Pinocchio plant; any explicit Runge–Kutta tableau), which write
into the preallocated ``Z[k] = (q_k, dq_k, ddq_k)`` rows with one small matrix product per stage;
and the general one (controllers, saturation, passive torques, work, ``record_every``).
"""

from __future__ import annotations

import numpy as np

from .plants import PinocchioPlant
from ..errors import InvalidInput, SimulationDiverged

__all__ = ["lean_semi_implicit", "lean_runge_kutta", "general_loop"]


def lean_semi_implicit(plant, Z, dt, steps, max_state, check, progress):
    """Semi-implicit Euler, no controller, no passive torques, every step recorded: one pin.aba
    and one product ``(q', dq') = F·(q, dq, ddq)``, ``F = [[1, h, h²], [0, 1, h]]``, per step."""
    aba, model, data = plant._pin.aba, plant.model, plant.data
    tau = np.zeros(Z.shape[2])
    F = np.array([[1.0, dt, dt * dt], [0.0, 1.0, dt]])
    dot = np.dot
    for k in range(steps):
        z = Z[k]
        z[2] = aba(model, data, z[0], z[1], tau)
        xn = Z[k + 1, :2]
        dot(F, z, out=xn)
        if not k & 63:
            if not (abs(xn).max() <= max_state):
                check(k + 2)
            if progress is not None and not k & 1023:
                progress(k, steps)


def lean_runge_kutta(plant, integ, Z, dt, steps, max_state, check, progress):
    """An explicit RK tableau, no controller, no passive torques, every step recorded: per stage
    one small matrix product (see :meth:`ExplicitRungeKutta.matrices`) and one dynamics call."""
    stages, final = integ.matrices(dt)
    s, n = len(stages), Z.shape[2]
    S = np.zeros((2 + s, n))
    Y = np.empty((s, 2, n))
    heads = [S[:2 + i] for i in range(s)]
    ins = [(Y[i, 0], Y[i, 1]) for i in range(s)]
    if isinstance(plant, PinocchioPlant):
        aba, model, data, tau = plant._pin.aba, plant.model, plant.data, np.zeros(n)

        def f(q, dq):
            return aba(model, data, q, dq, tau)
    else:
        f = plant.ddq
    dot = np.dot
    S0, S1, S2 = S[0], S[1], S[:2]
    for k in range(steps):
        z = Z[k]
        S2[...] = z[:2]
        a = f(S0, S1)
        z[2] = a
        S[2] = a
        for i in range(1, s):
            dot(stages[i], heads[i], out=Y[i])
            q_i, dq_i = ins[i]
            S[2 + i] = f(q_i, dq_i)
        xn = Z[k + 1, :2]
        dot(final, S, out=xn)
        if not k & 63:
            if not (abs(xn).max() <= max_state):
                check(k + 2)
            if progress is not None and not k & 1023:
                progress(k, steps)


def general_loop(plant, integ, controller, tau_lim, Q, DQ, A, TAU, CMD, SAT, W, PW, T, dt,
                  steps, record_every, max_state, check, diverged, progress):
    n = Q.shape[1]
    q, dq = Q[0].copy(), DQ[0].copy()
    qn, dqn = np.empty(n), np.empty(n)
    limited = bool(np.isfinite(tau_lim).any())
    passive = plant.passive_active
    work = pwork = 0.0
    applied = np.zeros(n)
    r = 0
    t0 = float(T[0])
    for k in range(steps):
        t = t0 + k * dt
        if controller is not None:
            cmd = np.asarray(controller(q, dq, t), float)
            if k == 0 and cmd.shape != (n,):
                raise InvalidInput(f"the controller returned shape {cmd.shape}, expected ({n},)")
            if limited:
                applied = np.clip(cmd, -tau_lim, tau_lim)
                sat = np.abs(cmd) > tau_lim
            else:
                applied, sat = cmd, None
            plant.tau = applied
        try:
            a = integ.step(plant, q, dq, dt, qn, dqn)
        except SimulationDiverged as exc:   # the implicit solve failed from a good state
            Q[r], DQ[r], A[r], W[r], PW[r] = q, dq, plant.ddq(q, dq), work, pwork
            check(r + 1)
            diverged(r + 1, str(exc))
        if k % record_every == 0:
            Q[r], DQ[r], A[r], W[r], PW[r] = q, dq, a, work, pwork
            if controller is not None:
                TAU[r], CMD[r] = applied, cmd
                if sat is not None:
                    SAT[r] = sat
            r += 1
        if controller is not None:
            work += float(applied @ (qn - q))
        if passive:
            pwork += 0.5 * dt * float(plant.passive(dq) @ dq + plant.passive(dqn) @ dqn)
        q, qn = qn, q
        dq, dqn = dqn, dq
        if not k & 63:
            if not (abs(dq).max() <= max_state and abs(q).max() <= max_state):
                Q[r], DQ[r] = q, dq
                check(r + 1)
            if progress is not None and not k & 1023:
                progress(k, steps)
    Q[r], DQ[r], W[r], PW[r] = q, dq, work, pwork
