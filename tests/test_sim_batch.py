"""Batched (Monte-Carlo) simulation: ``simulate_batch`` equals ``simulate`` run by run.

Tolerances. The batched step rules do, per run, the arithmetic of the single-run rules (the same
``F·z`` and Runge–Kutta stage products over a wider array), but with the engine's batched calls
where a single run takes the engine's single-state path (the hand engines' jitted kernels,
``pin.aba`` on the angle twin against ``abaInParallel`` on the (cos, sin) model), which round
differently. Measured over these 100-step runs of planar_3dof: angles within 4e-15 rad, every
recorded quantity within 1.4e-13 of its magnitude (the implicit midpoint rule, solved to 1e-12
with batched M and C, the largest); the tests allow 1e-10 relative. Works are sums over joints
(``einsum`` here, a BLAS ``dot`` in the single loop): 1e-12 relative. Runs do not mix: with
Pinocchio's batched ABA (per state, whatever the batch size) a run is bit for bit the same in
any batch of two or more.
"""

from __future__ import annotations

import pathlib
import pickle

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import commands
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidInput, InvalidTrajectory
from urdfdyn.sim import batch_controllers as bc
from urdfdyn.sim.trajectory_batch import TrajectoryBatch

ROOT = pathlib.Path(__file__).resolve().parent.parent
U3 = str(ROOT / "urdf" / "planar_3dof.urdf")
INTEGRATORS = ("semi_implicit_euler", "explicit_euler", "rk4", "implicit_midpoint")
FIELDS = ("q", "dq", "ddq", "tau", "tau_cmd")


@pytest.fixture(scope="module")
def robot():
    return ud.load(U3)


@pytest.fixture(scope="module")
def engines(robot):
    return {name: ud.build_engine(name, robot)
            for name in ("lagrangian", "newton-euler", "pinocchio")}


def states(seed, B=3, n=3, spread=0.8):
    rng = np.random.default_rng(seed)
    return rng.uniform(-spread, spread, (B, n)), rng.uniform(-spread, spread, (B, n))


def close(a, b, rel):
    """|a − b| <= rel · (1 + max |b|), elementwise maximum (the module docstring's tolerances)."""
    return np.abs(a - b).max() <= rel * (1.0 + np.abs(b).max())


def assert_runs_equal(batch, singles, *, exact, rel=1e-10):
    for i, single in enumerate(singles):
        run = batch[i]
        assert len(run) == len(single)
        np.testing.assert_array_equal(run.t, single.t)
        np.testing.assert_array_equal(run.saturated, single.saturated)
        for key in FIELDS:
            a, b = getattr(run, key), getattr(single, key)
            if exact:
                np.testing.assert_array_equal(a, b, err_msg=key)
            else:
                assert close(a, b, rel), (key, np.abs(a - b).max())
        for key in ("work", "passive_work"):   # sums over joints: 1e-12 (see the docstring)
            assert close(getattr(run, key), getattr(single, key), max(rel, 1e-12)), key


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_each_run_equals_its_single_run_without_a_controller(engines, integrator):
    Q0, V0 = states(1)
    for engine in engines.values():
        batch = ud.simulate_batch(engine, Q0, V0, duration=0.1, dt=1e-3, integrator=integrator)
        singles = [ud.simulate(engine, Q0[i], V0[i], duration=0.1, dt=1e-3,
                               integrator=integrator) for i in range(len(Q0))]
        assert_runs_equal(batch, singles, exact=False)
        assert not batch.diverged.size


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_runs_are_independent_bit_for_bit(engines, integrator):
    """Pinocchio's batched ABA (``abaInParallel``) is per state whatever the batch size, so a
    run equals bit for bit the same run in another batch (here: twice, alone; a batch of one
    would take Pinocchio's single-state ``aba``, which rounds differently): the step rules mix
    no runs."""
    engine = engines["pinocchio"]
    Q0, V0 = states(12)
    law = ud.controllers.pd_gravity(engine, [0.3, -0.2, 0.1], kp=20.0, kd=2.0)
    kw = dict(duration=0.05, integrator=integrator, controller=law, damping=[0.2, 0.1, 0.05])
    batch = ud.simulate_batch(engine, Q0, V0, **kw)
    for i in range(len(Q0)):
        alone = ud.simulate_batch(engine, Q0[[i, i]], V0[[i, i]], **kw)
        for key in (*FIELDS, "work", "passive_work"):
            np.testing.assert_array_equal(getattr(batch, key)[i], getattr(alone, key)[0])


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_a_controller_limits_damping_and_record_every(engines, integrator):
    Q0, V0 = states(2)
    for name in ("lagrangian", "pinocchio"):
        engine = engines[name]
        law = ud.controllers.pd_gravity(engine, [0.3, -0.2, 0.1], kp=20.0, kd=2.0)
        kw = dict(duration=0.1, dt=1e-3, integrator=integrator, controller=law, record_every=3,
                  torque_limits=[5.0, 3.0, 1.0], damping=[0.2, 0.1, 0.05])
        batch = ud.simulate_batch(engine, Q0, V0, **kw)
        singles = [ud.simulate(engine, Q0[i], V0[i], **kw) for i in range(len(Q0))]
        assert batch.saturated.any()            # the limits were reached and recorded
        assert_runs_equal(batch, singles, exact=False)
        for i, single in enumerate(singles):   # extremes over every step, as the single run
            np.testing.assert_allclose(batch[i].metadata["step_extremes"]["q_max"],
                                       single.metadata["step_extremes"]["q_max"], rtol=1e-10)


def test_per_run_targets_and_gains_equal_single_runs(engines):
    engine = engines["lagrangian"]
    Q0, V0 = states(3)
    rng = np.random.default_rng(4)
    targets, kp = rng.uniform(-1, 1, (3, 3)), rng.uniform(5, 30, (3, 3))
    batch = ud.simulate_batch(engine, Q0, V0, duration=0.1, torque_limits=None,
                              controller=bc.pd_gravity(engine, targets, kp, 2.0, runs=3))
    singles = [ud.simulate(engine, Q0[i], V0[i], duration=0.1, torque_limits=None,
                           controller=ud.controllers.pd_gravity(engine, targets[i], kp[i], 2.0))
               for i in range(3)]
    assert_runs_equal(batch, singles, exact=False)


def test_computed_torque_along_each_runs_min_jerk_path(engines):
    engine = engines["newton-euler"]
    Q0, V0 = states(5)
    goal = np.array([0.5, 0.2, -0.1])
    batch = ud.simulate_batch(engine, Q0, V0, duration=0.1, integrator="rk4", torque_limits=None,
                              controller=bc.make_batch_controller(
                                  "computed-torque", engine, q0=Q0, target=goal, ramp=0.05))
    singles = []
    for i in range(3):
        law = ud.controllers.computed_torque(engine, (path := ud.controllers.min_jerk(
            Q0[i], goal, 0.05)), path.velocity, path.acceleration)
        singles.append(ud.simulate(engine, Q0[i], V0[i], duration=0.1, integrator="rk4",
                                   torque_limits=None, controller=law))
    assert_runs_equal(batch, singles, exact=False)


def test_a_law_of_one_state_runs_per_run(engines):
    engine = engines["lagrangian"]
    Q0, V0 = states(6)

    def law(q, dq, t):
        assert q.shape == (3,)
        return -1.5 * dq - 0.5 * q * np.cos(t)

    batch = ud.simulate_batch(engine, Q0, V0, duration=0.05, controller=bc.per_run(law))
    singles = [ud.simulate(engine, Q0[i], V0[i], duration=0.05, controller=law)
               for i in range(3)]
    assert_runs_equal(batch, singles, exact=False)
    with pytest.raises(InvalidInput, match="per_run"):
        ud.simulate_batch(engine, Q0, V0, duration=0.05, controller=lambda q, dq, t: q[:2])


def test_one_run_diverges_alone(engines):
    engine = engines["lagrangian"]
    Q0, V0 = states(7)

    def law(q, dq, t):   # a NaN torque on run 1 from t = 0.02 s
        tau = -dq
        if t >= 0.02 - 1e-12:
            tau = tau.copy()
            tau[1] = np.nan
        return tau

    batch = ud.simulate_batch(engine, Q0, V0, duration=0.05, controller=law,
                              torque_limits=None)
    assert batch.diverged.tolist() == [1]
    status = batch.status[1]
    assert status.step == 21 and abs(status.time - 0.021) < 1e-12   # the state after step 20
    assert "non-finite" in status.reason and status.to_text().startswith("diverged at step 21")
    assert np.isnan(batch.q[1, 21:]).all() and np.isfinite(batch.q[1, :21]).all()
    assert len(batch[1]) == 21
    with pytest.raises(ud.errors.SimulationDiverged) as exc:   # the single run says the same
        ud.simulate(engine, Q0[1], V0[1], duration=0.05, controller=lambda q, dq, t: law(
            np.stack([q] * 3), np.stack([dq] * 3), t)[1], torque_limits=None)
    assert exc.value.step == 21
    assert close(batch[1].q, exc.value.trajectory.q, 1e-10)
    for i in (0, 2):   # the others ran to the end, untouched
        single = ud.simulate(engine, Q0[i], V0[i], duration=0.05, torque_limits=None,
                             controller=lambda q, dq, t: -dq)
        assert close(batch[i].q, single.q, 1e-10)
    assert "1 diverged" in batch.summary().to_text()


def test_save_load_round_trip_and_concatenate(engines, tmp_path):
    engine = engines["lagrangian"]
    Q0, V0 = states(8, B=4)
    batch = ud.simulate_batch(engine, Q0, V0, duration=0.05, integrator="implicit_midpoint")
    path = batch.save(tmp_path / "runs.npz")
    back = TrajectoryBatch.load(path)
    assert len(back) == 4 and back.joint_names == batch.joint_names
    for key in (*FIELDS, "work", "kinetic_energy", "potential_energy"):
        np.testing.assert_array_equal(getattr(back, key), getattr(batch, key))
    assert [(s.diverged, s.step, s.sample, s.reason) for s in back.status] == [
        (s.diverged, s.step, s.sample, s.reason) for s in batch.status]
    assert back[2].metadata["integrator_stats"] == batch[2].metadata["integrator_stats"]
    assert back[2].energy_audit().max_drift == batch[2].energy_audit().max_drift
    halves = [ud.simulate_batch(engine, Q0[s], V0[s], duration=0.05,
                                integrator="implicit_midpoint") for s in (slice(0, 1),
                                                                           slice(1, 4))]
    joined = TrajectoryBatch.concatenate(halves)
    np.testing.assert_array_equal(joined.q, batch.q)   # each row is its own run
    assert joined.metadata["integrator_stats_per_run"] == batch.metadata[
        "integrator_stats_per_run"]
    copied = pickle.loads(pickle.dumps(batch))   # as a dask worker's result travels
    np.testing.assert_array_equal(copied.kinetic_energy, batch.kinetic_energy)
    np.testing.assert_array_equal(copied[1].q, batch[1].q)
    other = ud.simulate_batch(engine, Q0, V0, duration=0.06)
    with pytest.raises(InvalidInput, match="concatenate"):
        TrajectoryBatch.concatenate([batch, other])
    with pytest.raises(InvalidTrajectory, match="Trajectory.load"):
        TrajectoryBatch.load(batch[0].save(tmp_path / "one.npz"))


def test_a_crafted_batch_file_is_refused_before_loading(engines, tmp_path):
    engine = engines["lagrangian"]
    Q0, V0 = states(9)
    batch = ud.simulate_batch(engine, Q0, V0, duration=0.02)
    good = dict(np.load(batch.save(tmp_path / "runs.npz")))
    good["work"] = np.zeros((5, len(batch.t)))   # 5 rows for 3 runs
    np.savez(tmp_path / "bad.npz", **good)
    with pytest.raises(InvalidTrajectory, match="'work'"):
        TrajectoryBatch.load(tmp_path / "bad.npz")


def test_refusals(engines):
    engine = engines["lagrangian"]
    Q0, _ = states(10)
    with pytest.raises(InvalidInput, match="simulate_batch"):
        ud.simulate(engine, Q0)
    with pytest.raises(InvalidInput, match=r"shape \(B, 3\)"):
        ud.simulate_batch(engine, Q0[:, :2])
    with pytest.raises(InvalidInput, match="dq0"):
        ud.simulate_batch(engine, Q0, np.zeros((2, 3)))
    bad = Q0.copy()
    bad[1, 0] = np.nan
    with pytest.raises(InvalidInput, match="run 1"):
        ud.simulate_batch(engine, bad)
    floating = ud.PinocchioDynamics(ud.load(U3, floating_base=True))
    with pytest.raises(InvalidInput, match="floating base"):
        ud.simulate_batch(floating, np.zeros((2, floating.n_dof)))


def test_cli_samples_summary_output_and_play(tmp_path, capsys):
    out, png, page = tmp_path / "runs.npz", tmp_path / "spread.png", tmp_path / "runs.html"
    code = main(["simulate", U3, "--samples", "12", "--q0-spread", "0.1", "--seed", "3",
                 "--duration", "0.1", "--engine", "lagrangian", "--controller", "pd",
                 "--target", "0.2,0.1,0", "--kp", "20", "--kd", "2", "-o", str(out),
                 "--plot", str(png), "--quiet"])
    text = capsys.readouterr().out
    assert code == 0
    assert "12 initial states: q0 + noise uniform in ±0.1 rad (seed 3)" in text
    assert "12 finished, 0 diverged" in text and "final q [rad]" in text and "p50" in text
    batch = TrajectoryBatch.load(out)
    rng = np.random.default_rng(3)   # the documented draw: q0 (zeros) + uniform noise
    np.testing.assert_array_equal(batch.q[:, 0], rng.uniform(-0.1, 0.1, (12, 3)))
    assert png.read_bytes().startswith(b"\x89PNG")
    assert main(["play", str(out), "--html", str(page), "--max-runs", "4"]) == 0
    assert "showing the first 4" in capsys.readouterr().out
    paths = {c["path"].split("/")[2] for c in commands(page.read_text())
             if c["type"] == "set_object" and c["path"].startswith("/urdfdyn/")}
    assert paths == {f"runs_run{i}" for i in range(4)}


def test_cli_initial_states_from_a_file(tmp_path, capsys):
    Q0, V0 = states(11, B=4, spread=0.3)
    np.save(tmp_path / "s.npy", np.hstack([Q0, V0]))
    np.savetxt(tmp_path / "s.csv", Q0, delimiter=",")
    for name in ("s.npy", "s.csv"):
        out = tmp_path / f"{name}.npz"
        code = main(["simulate", U3, "--initial-states", str(tmp_path / name), "--duration",
                     "0.05", "--engine", "lagrangian", "-o", str(out), "--quiet"])
        assert code == 0 and "4 runs" in capsys.readouterr().out
        batch = TrajectoryBatch.load(out)
        np.testing.assert_allclose(batch.q[:, 0], Q0, rtol=0, atol=1e-15)  # CSV: 18 digits
        if name == "s.npy":
            np.testing.assert_array_equal(batch.dq[:, 0], V0)
    np.save(tmp_path / "wrong.npy", np.zeros((4, 5)))
    assert main(["simulate", U3, "--initial-states", str(tmp_path / "wrong.npy")]) == 2
    assert "(B, 3)" in capsys.readouterr().err


def test_cli_names_a_diverged_run_and_exits_1(tmp_path, capsys):
    Q0 = np.zeros((3, 3))
    V0 = np.zeros((3, 3))
    V0[2] = 1e7   # beyond max_state from the start: run 2 stops at step 1
    np.savez(tmp_path / "s.npz", q0=Q0, dq0=V0)
    code = main(["simulate", U3, "--initial-states", str(tmp_path / "s.npz"), "--duration",
                 "0.01", "--engine", "lagrangian", "--quiet"])
    text = capsys.readouterr().out
    assert code == 1
    assert "2 finished, 1 diverged" in text and "run 2: diverged at step 1" in text
