"""Benchmark: ``simulate`` with a controller against the same loop written with raw ``pin`` calls.

Target (issue 12, point 4): Pinocchio engine, planar_6dof, 10,000 steps at dt = 1 ms, the
registry's ``pd`` (PD + gravity) and ``computed-torque`` (along a min-jerk path) with their default
gains and the URDF's torque limits, semi-implicit Euler and RK4: ``simulate`` <= 1.5 x the hand
loop, same samples to 1e-12. UR5 (example-robot-data) is measured for information when its loader
is installed.

The reference is the loop a user writes by hand: ``pin.computeGeneralizedGravity`` (PD + gravity)
or ``pin.rnea`` (computed torque) for the controller, ``np.clip`` to the effort limits, ``pin.aba``
for the step, on preallocated arrays and a model whose continuous joints are read as revolute (so
it takes angles), recording what the simulator records (q, dq, ddq, applied tau per sample).
Semi-implicit Euler is written as one product ``(q', dq') = F·(q, dq, ddq)``; RK4 two ways, by its
textbook stages and by the tableau's products on a preallocated stage array, and the faster of the
two is the reference. The min-jerk reference is evaluated as ``urdfdyn.controllers.min_jerk`` does
(the same polynomials). planar_6dof starts hanging (q1 = −π/2), so gravity stays within its
torque limits; the fraction of saturated torque samples is printed.

Agreement: judged against the hand writing with the simulator's arithmetic (semi-implicit
Euler's product; RK4's tableau products): the same formulas in the same order on a model that
differs from the engine's only in reading continuous joints as revolute (the engine's gravity is
RNEA(q, 0, 0)), so the samples agree to rounding, bit for bit where Pinocchio's two models round
alike. The script prints the largest difference of q, dq, ddq and tau, each relative to its
largest magnitude (at least 1; accelerations reach 10³ rad/s² at the start), and fails above
1e-12. The textbook RK4 writing differs in the stage sums (~1e-16 relative per step); its
difference is printed for information: it stays at rounding level where the closed loop
contracts, but the article's PD gains (50, 10) with planar_6dof's URDF torque limits drive the
three light distal joints into a saturated limit cycle (about 40 % of torque samples clipped, a
chaotic regime in which rounding differences grow to ~1e-2).

Timing: ``--repeat`` rounds, each running the hand loop(s) and ``simulate`` back to back
(interleaved, so load from other processes hits both alike); the ratio of the medians is reported.

Usage: PYTHONPATH=src python scripts/bench_controller_loop.py [--steps 10000] [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np
import pinocchio as pin

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

import urdfdyn as ud  # noqa: E402
from urdfdyn.sim.controller_registry import make_controller  # noqa: E402

TARGET_RATIO = 1.5
TOLERANCE = 1e-12
DT = 1e-3
RAMP = 1.5   # seconds of the computed-torque's min-jerk path


def pd_law(model, data, target, kp, kd):
    """PD + gravity by hand: τ = g(q) + kp (target − q) − kd dq."""
    gravity = pin.computeGeneralizedGravity

    def law(q, dq, t):
        return gravity(model, data, q) + kp * (target - q) - kd * dq
    return law


def ct_law(model, data, start, goal, duration, kp, kd):
    """Computed torque along a min-jerk path by hand: τ = RNEA(q, dq, q̈_d + kp e + kd ė)."""
    rnea, delta = pin.rnea, goal - start

    def law(q, dq, t):
        x = min(max(t / duration, 0.0), 1.0)
        qd = start + delta * (10 * x**3 - 15 * x**4 + 6 * x**5)
        dqd = delta * (30 * x**2 - 60 * x**3 + 30 * x**4) / duration
        ddqd = delta * (60 * x - 180 * x**2 + 120 * x**3) / duration**2
        return rnea(model, data, q, dq, ddqd + kp * (qd - q) + kd * (dqd - dq))
    return law


def hand_loop(model, data, law, lim, q0, dq0, steps, h, scheme):
    """The hand-written run: Z[k] = (q, dq, ddq), TAU[k] applied torque, N = steps + 1 samples."""
    n = len(q0)
    Z, TAU = np.zeros((steps + 1, 3, n)), np.zeros((steps + 1, n))
    Z[0, 0], Z[0, 1] = q0, dq0
    aba, clip, dot = pin.aba, np.clip, np.dot
    F = np.array([[1.0, h, h * h], [0.0, 1.0, h]])
    half, sixth = 0.5 * h, h / 6.0
    for k in range(steps):
        z = Z[k]
        q, dq = z[0], z[1]
        tau = clip(law(q, dq, k * h), -lim, lim, out=TAU[k])
        a1 = aba(model, data, q, dq, tau)
        z[2] = a1
        if scheme == "semi_implicit_euler":
            dot(F, z, out=Z[k + 1, :2])
            continue
        q2, v2 = q + half * dq, dq + half * a1
        a2 = aba(model, data, q2, v2, tau)
        q3, v3 = q + half * v2, dq + half * a2
        a3 = aba(model, data, q3, v3, tau)
        q4, v4 = q + h * v3, dq + h * a3
        a4 = aba(model, data, q4, v4, tau)
        Z[k + 1, 0] = q + sixth * (dq + 2 * v2 + 2 * v3 + v4)
        Z[k + 1, 1] = dq + sixth * (a1 + 2 * a2 + 2 * a3 + a4)
    return _final(model, data, law, lim, Z, TAU, steps, h)


def _final(model, data, law, lim, Z, TAU, steps, h):
    """The last sample's torque and acceleration (as the simulator records them)."""
    z = Z[steps]
    TAU[steps] = np.clip(law(z[0], z[1], steps * h), -lim, lim)
    z[2] = pin.aba(model, data, z[0], z[1], TAU[steps])
    return Z, TAU


def rk4_matrices(h):
    """RK4's stages as products with S = (q, dq, a_1, ...).

    q_i = q + h c_i dq + h² (A²)_i a, dq_i = dq + h A_i a; the step q' = q + h dq + h² (BᵀA) a,
    dq' = dq + h Bᵀ a.
    """
    A = np.array([[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1.0, 0]])
    B, C = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0, np.array([0.0, 0.5, 0.5, 1.0])
    A2, BA = A @ A, B @ A
    stages = []
    for i in range(1, 4):
        M = np.zeros((2, 2 + i))
        M[0, 0], M[0, 1], M[1, 1] = 1.0, h * C[i], 1.0
        M[0, 2:], M[1, 2:] = h * h * A2[i, :i], h * A[i, :i]
        stages.append(M)
    final = np.zeros((2, 6))
    final[0, 0], final[0, 1], final[1, 1] = 1.0, h, 1.0
    final[0, 2:], final[1, 2:] = h * h * BA, h * B
    return stages, final


def hand_loop_rk4_products(model, data, law, lim, q0, dq0, steps, h):
    """RK4 by hand written as the tableau's products on a preallocated S (the leaner writing)."""
    n = len(q0)
    Z, TAU = np.zeros((steps + 1, 3, n)), np.zeros((steps + 1, n))
    Z[0, 0], Z[0, 1] = q0, dq0
    aba, clip, dot = pin.aba, np.clip, np.dot
    stages, final = rk4_matrices(h)
    S, Y = np.zeros((6, n)), np.empty((2, n))
    for k in range(steps):
        z = Z[k]
        q, dq = z[0], z[1]
        tau = clip(law(q, dq, k * h), -lim, lim, out=TAU[k])
        S[:2] = z[:2]
        S[2] = z[2] = aba(model, data, q, dq, tau)
        for i in range(3):
            dot(stages[i], S[:3 + i], out=Y)
            S[3 + i] = aba(model, data, Y[0], Y[1], tau)
        dot(final, S, out=Z[k + 1, :2])
    return _final(model, data, law, lim, Z, TAU, steps, h)


def hand_model(engine):
    """Pinocchio's model of the engine's URDF built by hand, taking joint angles.

    Continuous joints are read as revolute (same axis and inertia: the same dynamics).
    """
    text = engine.robot.urdf.text.replace('type="continuous"', 'type="revolute"')
    model = pin.buildModelFromXML(text)
    if model.nq != model.nv:
        raise SystemExit(f"{engine.robot.name}: not a chain of 1-DOF joints")
    model.gravity.linear = np.array(engine.model.gravity.linear)
    return model


def case(engine, controller_name, scheme, steps, repeat):
    """(median hand time, median simulate time, largest difference) of one case."""
    model = hand_model(engine)
    data = model.createData()
    n = engine.n_dof
    rng = np.random.default_rng(0)
    q0 = rng.uniform(-0.3, 0.3, n)
    if engine.robot.name.startswith("planar"):   # hanging (q1 = −π/2): gravity within limits
        q0[0] -= np.pi / 2
    target = q0 + rng.uniform(-0.3, 0.3, n)
    lim = np.array(engine.limits().effort)
    if controller_name == "pd":
        kp, kd = ud.sim.gains.DEFAULT_GAINS["pd"]
        law = pd_law(model, data, target, kp, kd)
    else:
        kp, kd = ud.sim.gains.DEFAULT_GAINS["computed-torque"]
        law = ct_law(model, data, q0, target, RAMP, kp, kd)
    ctrl = make_controller(controller_name, engine, q0=q0, target=target, ramp=RAMP)
    dq0 = np.zeros(n)
    duration = steps * DT
    hands = [lambda: hand_loop(model, data, law, lim, q0, dq0, steps, DT, scheme)]
    if scheme == "rk4":
        hands.append(lambda: hand_loop_rk4_products(model, data, law, lim, q0, dq0, steps, DT))
    hand_t: list[list[float]] = [[] for _ in hands]
    sim_t = []
    diffs = [0.0] * len(hands)
    for _ in range(repeat):
        for i, hand in enumerate(hands):
            start = time.perf_counter()
            Z, TAU = hand()
            hand_t[i].append(time.perf_counter() - start)
            if len(hand_t[i]) == 1:
                diffs[i] = difference(Z, TAU, ctrl, engine, q0, dq0, duration, scheme)
        start = time.perf_counter()
        traj = ud.simulate(engine, q0, dq0, duration, DT, controller=ctrl, integrator=scheme)
        sim_t.append(time.perf_counter() - start)
    saturated = float(np.mean(traj.saturated))
    # the reference: the faster writing of the hand loop
    # the agreement is judged on the writing with the simulator's arithmetic (the last one);
    # the textbook RK4's difference is printed for information
    return (min(statistics.median(t) for t in hand_t), statistics.median(sim_t), diffs[-1],
            diffs[0], saturated)


def difference(Z, TAU, ctrl, engine, q0, dq0, duration, scheme):
    """Largest difference of q, dq, ddq and tau, each relative to its largest magnitude (≥ 1)."""
    traj = ud.simulate(engine, q0, dq0, duration, DT, controller=ctrl, integrator=scheme)
    return max(float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b)))) for a, b in
               ((traj.q, Z[:, 0]), (traj.dq, Z[:, 1]), (traj.ddq, Z[:, 2]), (traj.tau, TAU)))


def engines(names):
    out = {"planar_6dof": ud.PinocchioDynamics.from_urdf(
        os.path.join(ROOT, "urdf", "planar_6dof.urdf"))}
    if "ur5" in names:
        try:
            out["ur5 (information)"] = ud.PinocchioDynamics(ud.load("ur5"))
        except Exception as exc:   # the loaders are an optional extra
            print(f"ur5 skipped: {exc}")
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--robots", default="planar_6dof,ur5")
    args = parser.parse_args()
    print(f"{args.steps} steps, dt {DT:g} s, median of {args.repeat} interleaved rounds; "
          f"target simulate <= {TARGET_RATIO} x hand loop, difference <= {TOLERANCE:g}")
    ok = True
    for robot, engine in engines(args.robots.split(",")).items():
        for controller_name in ("pd", "computed-torque"):
            for scheme in ("semi_implicit_euler", "rk4"):
                t_hand, t_sim, diff, textbook, sat = case(engine, controller_name, scheme,
                                                          args.steps, args.repeat)
                ratio = t_sim / t_hand
                met = ratio <= TARGET_RATIO and diff <= TOLERANCE
                if robot == "planar_6dof":
                    ok &= met
                print(f"{robot:<18} {controller_name:<16} {scheme:<20} hand "
                      f"{t_hand * 1e3:7.1f} ms  simulate {t_sim * 1e3:7.1f} ms  ratio "
                      f"{ratio:5.2f}  max rel. diff {diff:.1e}  saturated {sat:4.0%}  "
                      f"{'met' if met else 'NOT met'}"
                      + (f"  (textbook RK4 writing: diff {textbook:.1e})"
                         if scheme == "rk4" else ""))
        for scheme in ("semi_implicit_euler", "rk4"):
            print(f"{robot:<18} zero-torque controller / no controller, {scheme:<20} "
                  f"{zero_overhead(engine, scheme, args.steps, args.repeat):5.2f} (information)")
    return 0 if ok else 1


def zero_overhead(engine, scheme, steps, repeat):
    """Median time of simulate with ``zero_torque`` over that without a controller."""
    ctrl, q0 = ud.controllers.zero_torque(engine), np.zeros(engine.n_dof)
    with_t, without_t = [], []
    for _ in range(repeat):
        for ctl, times in ((ctrl, with_t), (None, without_t)):
            start = time.perf_counter()
            ud.simulate(engine, q0, None, steps * DT, DT, controller=ctl, integrator=scheme)
            times.append(time.perf_counter() - start)
    return statistics.median(with_t) / statistics.median(without_t)


if __name__ == "__main__":
    sys.exit(main())
