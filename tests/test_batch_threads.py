"""Threads of the batched forward dynamics: Newton–Euler's compiled kernel, Pinocchio's twin pool.

Tolerances. The compiled kernel (:mod:`urdfdyn.engines._planar_batch_kernels`) does the numpy
recursion's arithmetic in the same order, per state; only ``cos``/``sin`` may come from another
libm implementation (numpy's SIMD loops against the C library's), one ulp per angle. The
recursion has no solve, so that ulp reaches q̈ scaled by O(n) additions: 1e-12 of the batch's
largest |q̈| is ~1e3 ulps of margin (measured: equal bit for bit on this machine). Threads split
rows, never a row's arithmetic: any thread count gives the same bits. Pinocchio's twin model takes
the angles of continuous joints as revolute joints about the same axis; measured equal bit for
bit to the (cos, sin) path, allowed 1e-13 of the largest magnitude (the joint types' own
trigonometric calls could round apart by an ulp).
"""

from __future__ import annotations

import pathlib
import pickle

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.engines import _planar_batch_kernels as kernels
from urdfdyn.errors import InvalidInput, InvalidModel
from urdfdyn.sim.batch_simulator import simulate_batch
from urdfdyn.sim.trajectory_batch import TrajectoryBatch

ROOT = pathlib.Path(__file__).resolve().parent.parent
U6 = str(ROOT / "urdf" / "planar_6dof.urdf")
U3 = str(ROOT / "urdf" / "planar_3dof.urdf")


def random_arm(n: int, rng: np.random.Generator) -> ud.PlanarArm:
    """Masses 0.1–5 kg, lengths 0.1–2 m, inertias (0.02–0.5)·m·L², com ratios in [0, 1]."""
    links = [ud.Link(mass=m, length=L, inertia=k * m * L * L, com_ratio=c)
             for m, L, k, c in zip(rng.uniform(0.1, 5.0, n), rng.uniform(0.1, 2.0, n),
                                   rng.uniform(0.02, 0.5, n), rng.uniform(0.0, 1.0, n),
                                   strict=True)]
    return ud.PlanarArm("random_arm", links, gravity=float(rng.choice([9.81, 3.71, 0.0])))


def states(B: int, n: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    return (rng.uniform(-np.pi, np.pi, (B, n)), rng.uniform(-3, 3, (B, n)),
            rng.uniform(-20, 20, (B, n)))


@pytest.mark.parametrize("n", [1, 2, 3, 6, 8])
@pytest.mark.parametrize("B", [2, 37, 1000])
def test_compiled_batch_equals_numpy_recursion_for_any_thread_count(n, B):
    rng = np.random.default_rng(100 * n + B)
    arm = random_arm(n, rng)
    Q, V, T = states(B, n, rng)
    reference = ud.NewtonEulerDynamics(arm).forward_dynamics(Q, V, T)
    one = ud.NewtonEulerDynamics(arm, threads=1).forward_dynamics(Q, V, T)
    scale = np.abs(reference).max()
    assert np.abs(one - reference).max() <= 1e-12 * scale
    for threads in (2, 3, 64):   # 64: capped at the machine's threads
        np.testing.assert_array_equal(
            ud.NewtonEulerDynamics(arm, threads=threads).forward_dynamics(Q, V, T), one)


def test_compiled_batch_keeps_the_batch_shape_and_non_contiguous_input():
    rng = np.random.default_rng(1)
    arm = random_arm(4, rng)
    Q, V, T = (x.reshape(5, 6, 4) for x in states(30, 4, rng))
    ref = ud.NewtonEulerDynamics(arm).forward_dynamics(Q, V, T)
    got = ud.NewtonEulerDynamics(arm, threads=2).forward_dynamics(
        Q.transpose(1, 0, 2).copy().transpose(1, 0, 2), V, T)   # a non-contiguous view
    assert got.shape == (5, 6, 4)
    assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()


def test_non_finite_states_give_what_the_numpy_recursion_gives():
    rng = np.random.default_rng(2)
    arm = random_arm(3, rng)
    Q, V, T = states(10, 3, rng)
    Q[3, 1], V[7, 0] = np.nan, np.inf
    ref = ud.NewtonEulerDynamics(arm).forward_dynamics(Q, V, T)
    got = ud.NewtonEulerDynamics(arm, threads=2).forward_dynamics(Q, V, T)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    good = np.isfinite(ref)
    assert np.abs(got[good] - ref[good]).max() <= 1e-12 * np.abs(ref[good]).max()


def test_a_massless_joint_raises_the_same_singular_error():
    arm = ud.PlanarArm("tip", [ud.Link(mass=1.0, length=0.5, inertia=0.02)] * 3
                       + [ud.Link(mass=5e-324, length=0.5, inertia=5e-324)])
    Q, V, T = states(40, 4, np.random.default_rng(7))
    with pytest.raises(InvalidModel) as numpy_error:
        ud.NewtonEulerDynamics(arm).forward_dynamics(Q, V, T)
    with pytest.raises(InvalidModel) as compiled_error:
        ud.NewtonEulerDynamics(arm, threads=2).forward_dynamics(Q, V, T)
    assert str(compiled_error.value) == str(numpy_error.value)
    assert compiled_error.value.joint == numpy_error.value.joint


def test_numbas_thread_setting_is_untouched_and_threads_are_capped():
    import numba
    rng = np.random.default_rng(3)
    engine = ud.NewtonEulerDynamics(random_arm(3, rng), threads=10**6)
    before = numba.get_num_threads()
    engine.forward_dynamics(*states(100, 3, rng))
    assert numba.get_num_threads() == before
    assert engine._row_threads._size <= kernels.max_threads() - 1   # k − 1 pool threads


def _forked_forward(conn, engine, Q, V, T):   # runs in a forked child
    conn.send(engine.forward_dynamics(Q, V, T))
    conn.close()


def test_a_process_forked_after_a_threaded_call_runs_its_own_threads():
    """No OpenMP and no numba pool behind threads=k: a fork after a call neither hangs nor aborts
    (numba's OpenMP layer would terminate the child), and gives the parent's bits."""
    import multiprocessing as mp
    rng = np.random.default_rng(8)
    engine = ud.NewtonEulerDynamics(random_arm(4, rng), threads=2)
    Q, V, T = states(400, 4, rng)
    expected = engine.forward_dynamics(Q, V, T)
    context = mp.get_context("fork")
    parent, child = context.Pipe()
    process = context.Process(target=_forked_forward, args=(child, engine, Q, V, T))
    process.start()
    assert parent.poll(60), "the forked child did not answer within 60 s"
    np.testing.assert_array_equal(parent.recv(), expected)
    process.join(10)
    assert process.exitcode == 0


def test_several_python_threads_may_share_one_threaded_engine():
    from concurrent.futures import ThreadPoolExecutor
    rng = np.random.default_rng(9)
    engine = ud.NewtonEulerDynamics(random_arm(5, rng), threads=2)
    batches = [states(300, 5, np.random.default_rng(s)) for s in range(6)]
    expected = [ud.NewtonEulerDynamics(engine.arm).forward_dynamics(*b) for b in batches]
    with ThreadPoolExecutor(3) as pool:
        got = list(pool.map(lambda b: engine.forward_dynamics(*b), batches * 4))
    for i, result in enumerate(got):   # the same kernel per row: equal to rounding, 1e-12
        ref = expected[i % len(batches)]
        assert np.abs(result - ref).max() <= 1e-12 * np.abs(ref).max()


def test_an_empty_batch_gives_an_empty_result():
    engine = ud.NewtonEulerDynamics(ud.PlanarArm.preset("planar_2dof"), threads=2)
    empty = np.zeros((0, 2))
    assert engine.forward_dynamics(empty, empty, empty).shape == (0, 2)
    assert ud.NewtonEulerDynamics(engine.arm).forward_dynamics(empty, empty, empty).shape == (0, 2)


def test_pinocchio_threads_may_change_after_the_first_call_and_are_capped():
    robot = ud.load(U6, geometry=False)
    rng = np.random.default_rng(10)
    Q, V, T = states(50, 6, rng)
    engine = ud.PinocchioDynamics(robot, threads=1)
    one = engine.forward_dynamics(Q, V, T)
    engine.threads = 10**6   # one Data per used thread: capped at the CPU count
    np.testing.assert_array_equal(engine.forward_dynamics(Q, V, T), one)
    assert all(k <= (__import__("os").cpu_count() or 1) for _, k in engine._pools)


@pytest.mark.parametrize("spec", ["auto", "lagrangian", "tree"])
def test_engines_without_threads_refuse_the_option_by_name(spec):
    with pytest.raises(InvalidInput, match=r"threads= applies to the engines pinocchio, "
                                           r"newton-euler; engine '(lagrangian|tree)'"):
        ud.build_engine(spec, ud.load(U3, geometry=False), threads=2)


def test_without_numba_the_numpy_recursion_serves_the_batch(monkeypatch):
    rng = np.random.default_rng(4)
    arm = random_arm(3, rng)
    engine = ud.NewtonEulerDynamics(arm, threads=2)
    monkeypatch.setattr(engine, "_batch_kernels", lambda: None)
    Q, V, T = states(50, 3, rng)
    np.testing.assert_array_equal(engine.forward_dynamics(Q, V, T),
                                  ud.NewtonEulerDynamics(arm).forward_dynamics(Q, V, T))


@pytest.mark.parametrize("bad", [0, -1, True, 1.5, "2"])
def test_threads_must_be_a_positive_int(bad):
    arm = ud.PlanarArm.preset("planar_2dof")
    with pytest.raises(InvalidInput, match="threads must be None or an int >= 1"):
        ud.NewtonEulerDynamics(arm, threads=bad)
    with pytest.raises(InvalidInput, match="threads must be an int >= 1"):
        ud.PinocchioDynamics(ud.load(U3, geometry=False), threads=bad)


def test_threads_travel_in_the_engines_recipe():
    engine = ud.build_engine("newton-euler", ud.load(U3, geometry=False), threads=2)
    copy = pickle.loads(pickle.dumps(engine))
    assert copy.threads == 2
    assert pickle.loads(pickle.dumps(ud.build_engine("newton-euler", ud.load(U3)))).threads is None


def test_pinocchio_batches_of_angles_equal_the_configuration_path():
    robot = ud.load(U6, geometry=False)
    assert robot.nq != robot.nv   # continuous joints: (cos, sin) in Pinocchio's configuration
    rng = np.random.default_rng(5)
    Q, V, T = states(300, 6, rng)
    X = robot.configuration(Q)
    for threads in (1, 2):
        engine = ud.PinocchioDynamics(robot, threads=threads)
        for name, args in (("forward_dynamics", (V, T)), ("inverse_dynamics", (V, T)),
                           ("bias_forces", (V,)), ("gravity_vector", ())):
            by_angles = getattr(engine, name)(Q, *args)
            by_config = getattr(engine, name)(X, *args)
            scale = np.abs(by_config).max()
            assert np.abs(by_angles - by_config).max() <= 1e-13 * scale, name
            one = getattr(engine, name)(Q[:1], *(a[:1] for a in args))   # a batch of one
            assert np.abs(one - by_config[:1]).max() <= 1e-13 * scale, name


def test_batched_simulation_on_threads_equals_one_thread():
    robot = ud.load(U6, geometry=False)
    rng = np.random.default_rng(6)
    Q0 = rng.uniform(-1, 1, (64, 6))
    runs = {}
    for label, engine in (("numpy", ud.build_engine("newton-euler", robot)),
                          ("compiled 2", ud.build_engine("newton-euler", robot, threads=2)),
                          ("pinocchio 2", ud.PinocchioDynamics(robot, threads=2))):
        runs[label] = simulate_batch(engine, Q0, None, duration=0.05, dt=1e-3,
                                     integrator="rk4")
    scale = np.abs(runs["numpy"].q).max()
    for label in ("compiled 2", "pinocchio 2"):   # 50 RK4 steps: rounding, 1e-10 relative
        assert np.abs(runs[label].q - runs["numpy"].q).max() <= 1e-10 * scale, label


def test_cli_threads_option(tmp_path, capsys):
    out = tmp_path / "runs.npz"
    assert main(["simulate", U3, "--engine", "newton-euler", "--samples", "6", "--threads", "2",
                 "--duration", "0.02", "-o", str(out), "--quiet"]) == 0
    assert TrajectoryBatch.load(out).q.shape[0] == 6
    for argv, message in (
            (["--threads", "2"], "--threads applies to a batch"),
            (["--samples", "4", "--threads", "2", "--engine", "lagrangian"],
             "--threads applies to the engines pinocchio, newton-euler"),
            (["--samples", "4", "--threads", "2", "--engine", "auto"],
             "engine 'lagrangian' (what 'auto' builds for planar_3dof: a planar chain)"),
            (["--samples", "4", "--threads", "0", "--engine", "pinocchio"],
             "--threads must be an int >= 1")):
        capsys.readouterr()
        code = main(["simulate", U3, "--duration", "0.01", *argv])
        assert code == 2
        assert message in capsys.readouterr().err
