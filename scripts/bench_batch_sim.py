"""Batched (Monte-Carlo) simulation: urdfdyn's ``simulate_batch`` against MuJoCo's ``rollout``.

planar_6dof (``urdf/planar_6dof.urdf``), B initial states (default 1,000) x 1,000 steps at
dt = 1e-3 s, zero torque, semi-implicit Euler and RK4, on 1 thread and on ``--threads`` (default
2). urdfdyn runs ``simulate_batch`` with the engines named by ``--engines`` (Pinocchio's batched
ABA is ``abaInParallel`` over the engine's ``threads``; Newton–Euler's is its numpy recursion, or
with ``threads=k`` its compiled kernel on k threads); MuJoCo (imported if installed,
``pip install mujoco``; never a urdfdyn dependency) runs ``mujoco.rollout.rollout`` on the same
URDF (``MjModel.from_xml_string`` with a ``<mujoco><compiler/></mujoco>`` extension, contacts off,
no armature or damping) with one ``MjData`` per thread.

Before timing, both simulate the same model: one initial state is run 1,000 steps by each and the
largest difference of the final angles is printed (same scheme: MuJoCo's ``Euler`` is
semi-implicit Euler; ``RK4`` the classical one).

Timings: the candidates are interleaved, ``--repeats`` times, medians reported with the ratio
urdfdyn / MuJoCo (< 1: urdfdyn faster). The machine is shared: repeat and read ratios.

Usage::

    PYTHONPATH=src python scripts/bench_batch_sim.py [--runs 1000] [--steps 1000] [--repeats 3]
"""

from __future__ import annotations

import os

# OpenMP threads (Pinocchio's abaInParallel) sleep rather than spin while they wait: on a shared,
# oversubscribed machine spinning threads made 2 threads 3-4 x slower than 1 (set before
# pinocchio is imported; an explicit OMP_WAIT_POLICY in the environment wins)
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402

import urdfdyn as ud  # noqa: E402
from urdfdyn.sim.batch_simulator import simulate_batch  # noqa: E402

URDF = Path(__file__).resolve().parent.parent / "urdf" / "planar_6dof.urdf"
DT = 1e-3


def mujoco_model(threads: int) -> tuple[Any, Any, list[Any]] | None:
    """(mujoco module, MjModel of the URDF, one MjData per thread), or None if not installed."""
    try:
        import mujoco
        from mujoco import rollout  # noqa: F401
    except ImportError:
        return None
    text = URDF.read_text()
    extension = ('<mujoco><compiler discardvisual="true" fusestatic="false" '
                 'balanceinertia="false" autolimits="true"/></mujoco>')
    text = text.replace("</robot>", extension + "</robot>")
    model = mujoco.MjModel.from_xml_string(text)
    model.opt.timestep = DT
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    model.opt.gravity[:] = (0.0, 0.0, -9.81)
    model.dof_armature[:] = 0.0
    model.dof_damping[:] = 0.0
    model.dof_frictionloss[:] = 0.0
    return mujoco, model, [mujoco.MjData(model) for _ in range(threads)]


def mujoco_runner(mj: tuple[Any, Any, list[Any]], integrator: str, Q0: np.ndarray,
                  steps: int, threads: int) -> Callable[[], np.ndarray]:
    """A call that rolls the B states out ``steps`` steps; returns the final angles (B, n)."""
    mujoco, model, datas = mj
    from mujoco import rollout
    model.opt.integrator = int(mujoco.mjtIntegrator.mjINT_EULER if integrator == "semi"
                               else mujoco.mjtIntegrator.mjINT_RK4)
    spec = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
    size = mujoco.mj_stateSize(model, spec)
    init = np.zeros((len(Q0), size))
    data = datas[0]
    for i, q in enumerate(Q0):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = q
        mujoco.mj_getState(model, data, init[i], spec)
    use = datas[:threads]

    def run() -> np.ndarray:
        state, _ = rollout.rollout(model, use, init, nstep=steps)
        return state[:, -1, 1:1 + model.nq]   # FULLPHYSICS: time, qpos, qvel, ...
    return run


def urdfdyn_runner(engine: Any, integrator: str, Q0: np.ndarray,
                   steps: int) -> Callable[[], np.ndarray]:
    """A call that runs ``simulate_batch`` ``steps`` steps; returns the final angles (B, n).

    Every step is recorded, as ``rollout`` returns every step's state.
    """
    name = "semi_implicit_euler" if integrator == "semi" else "rk4"

    def run() -> np.ndarray:
        batch = simulate_batch(engine, Q0, None, duration=steps * DT, dt=DT, integrator=name)
        return batch.q[:, -1]
    return run


def main(argv: list[str] | None = None) -> int:
    """Time the candidates and print a table of medians and ratios."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--engines", default="newton-euler,pinocchio")
    ap.add_argument("--integrators", default="semi,rk4")
    args = ap.parse_args(argv)
    robot = ud.load(URDF)
    rng = np.random.default_rng(0)
    Q0 = rng.uniform(-1.0, 1.0, (args.runs, 6))
    mj1 = mujoco_model(max(1, args.threads))
    if mj1 is None:
        print("MuJoCo is not installed (pip install mujoco): urdfdyn timings only")
    engines: dict[str, Any] = {}
    for name in args.engines.split(","):
        if name == "pinocchio":
            engines["pinocchio (1 thread)"] = ud.PinocchioDynamics(robot, threads=1)
            engines[f"pinocchio ({args.threads} threads)"] = ud.PinocchioDynamics(
                robot, threads=args.threads)
        elif name == "newton-euler":
            engines["newton-euler numpy (1 thread)"] = ud.build_engine(name, robot)
            engines["newton-euler compiled (1 thread)"] = ud.build_engine(name, robot, threads=1)
            engines[f"newton-euler compiled ({args.threads} threads)"] = ud.build_engine(
                name, robot, threads=args.threads)
        else:
            engines[f"{name} (1 thread)"] = ud.build_engine(name, robot)
    zero = np.zeros_like(Q0)
    for eng in engines.values():   # warm-up: numba's kernels load, thread pools start
        eng.forward_dynamics(Q0, zero, zero)
    for integ in args.integrators.split(","):
        cands: dict[str, Callable[[], np.ndarray]] = {}
        for label, eng in engines.items():
            cands[f"urdfdyn {label}"] = urdfdyn_runner(eng, integ, Q0, args.steps)
        if mj1 is not None:
            cands["mujoco rollout (1 thread)"] = mujoco_runner(mj1, integ, Q0, args.steps, 1)
            cands[f"mujoco rollout ({args.threads} threads)"] = mujoco_runner(
                mj1, integ, Q0, args.steps, args.threads)
            # same model: one state, both simulators
            one = Q0[:1]
            a = urdfdyn_runner(next(iter(engines.values())), integ, one, args.steps)()
            b = mujoco_runner(mj1, integ, one, args.steps, 1)()
            print(f"{integ}: same model check, |q_urdfdyn - q_mujoco| after {args.steps} "
                  f"steps = {np.abs(a - b).max():.3e} rad (the angles moved by up to "
                  f"{np.abs(a - one).max():.3g} rad)")
        times: dict[str, list[float]] = {k: [] for k in cands}
        for _ in range(args.repeats):
            for k, run in cands.items():
                t0 = time.perf_counter()
                run()
                times[k].append(time.perf_counter() - t0)
        med = {k: statistics.median(v) for k, v in times.items()}
        print(f"\n{integ}: {args.runs} states x {args.steps} steps, dt {DT:g} s, "
              f"median of {args.repeats}")
        ref1 = med.get("mujoco rollout (1 thread)")
        refn = med.get(f"mujoco rollout ({args.threads} threads)")
        for k, v in med.items():
            ref = refn if f"({args.threads} threads)" in k else ref1
            ratio = f"{v / ref:6.2f} x MuJoCo (same threads)" if ref else ""
            print(f"  {k:40s} {v:8.3f} s  {ratio}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
