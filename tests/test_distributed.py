"""Batches split across a dask LocalCluster of two worker processes equal the in-process run.

One cluster for the module (two processes, one thread each, no dashboard); small batches except
the one 100,000-state forward-dynamics call the issue names; every cluster call has a timeout.
Equality is exact (``np.array_equal``): the workers rebuild the same model from the same URDF
text and run the same code on the same rows, so not one bit may differ.
"""

import copy
import time

import dask
import numpy as np
import pytest
from distributed import Client, LocalCluster

import urdfdyn as ud
from support.numerics import EXACT, rel_err
from urdfdyn.engines.registry import build_engine
from urdfdyn.engines.user import wrap_engine
from urdfdyn.errors import EngineError, InvalidInput
from urdfdyn.sim.cluster import chunk_bounds, map_batch, simulate_on

PLANAR = "urdf/planar_6dof.urdf"
WAIT = 120.0   # seconds for any cluster call (a shared 2-core machine; a hang fails, not blocks)


@pytest.fixture(scope="module")
def cluster():
    config = copy.deepcopy(dask.config.config)
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                      dashboard_address=None) as local:
        yield local, config


@pytest.fixture(scope="module")
def client(cluster):
    with Client(cluster[0], set_as_default=False, timeout=WAIT) as opened:
        yield opened


def forward(engine, q, dq, tau):
    """The batched call the cluster runs: ABA (or the engine's forward dynamics) per row."""
    return engine.forward_dynamics(q, dq, tau)


def fails(engine, q):
    raise ValueError(f"chunk of {len(q)} rows refused")


def _clients_on(client):
    return client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.clients))


def _settles(read, expected, seconds=20.0):
    """Poll ``read()`` until it equals ``expected`` (the scheduler hears of a close late)."""
    deadline = time.monotonic() + seconds
    while read() != expected and time.monotonic() < deadline:
        time.sleep(0.1)
    return read() == expected


def _states(n, rows, seed):
    return tuple(np.random.default_rng(seed).normal(size=(3, rows, n)))


def test_100000_states_on_two_workers_equal_the_in_process_call(client):
    engine = build_engine("pinocchio", ud.load(PLANAR, geometry=False))
    q, dq, tau = _states(6, 100_000, 1)
    spread = map_batch(client, forward, engine, (q, dq, tau), combine=np.concatenate,
                       timeout=WAIT)
    assert np.array_equal(spread, engine.forward_dynamics(q, dq, tau))   # the unsplit call
    here = map_batch(None, forward, engine, (q, dq, tau), chunks=2, combine=np.concatenate)
    assert np.array_equal(spread, here)


@pytest.mark.parametrize("name", ["lagrangian", "newton-euler", "tree"])
def test_every_engine_splits_bit_for_bit(client, name):
    engine = build_engine(name, ud.load(PLANAR, geometry=False))
    q, dq, tau = _states(6, 2_000, 2)
    chunks = [700, 800, 500]   # uneven on purpose
    spread = map_batch(client, forward, engine, (q, dq, tau), chunks=chunks, timeout=WAIT)
    here = map_batch(None, forward, engine, (q, dq, tau), chunks=chunks)
    assert [len(x) for x in spread] == chunks
    assert all(np.array_equal(a, b) for a, b in zip(spread, here, strict=True))
    # against the unsplit call: the planar engines pick their solve by batch size (LAPACK under
    # 32 states, their own Cholesky above), so another split may move the last bits only
    whole = engine.forward_dynamics(q, dq, tau)
    assert rel_err(np.concatenate(spread), whole) < EXACT


def test_a_user_file_engine_runs_on_the_workers(client):
    engine = build_engine("examples/mycode.py:MyDynamics",
                          ud.load("urdf/planar_2dof.urdf", geometry=False))
    q, dq, tau = _states(2, 40, 3)
    spread = map_batch(client, forward, engine, (q, dq, tau), combine=np.concatenate,
                       timeout=WAIT)
    here = map_batch(None, forward, engine, (q, dq, tau), chunks=2, combine=np.concatenate)
    assert np.array_equal(spread, here)   # two workers, two chunks: the same calls
    # unsplit, the derived solve sees 40 states instead of 20 (another algorithm, see above)
    assert rel_err(spread, engine.forward_dynamics(q, dq, tau)) < EXACT


def test_simulation_per_row_equals_the_in_process_runs(client):
    engine = build_engine("pinocchio", ud.load(PLANAR, geometry=False))
    rng = np.random.default_rng(4)
    q0, dq0 = rng.normal(scale=0.3, size=(2, 5, 6))
    runs = simulate_on(client, engine, q0, dq0, 0.05, 1e-3, integrator="rk4",
                       controller=ud.controllers.pd_gravity(engine, np.zeros(6)), timeout=WAIT)
    local = simulate_on(None, engine, q0, dq0, 0.05, 1e-3, integrator="rk4",
                        controller=ud.controllers.pd_gravity(engine, np.zeros(6)))
    assert len(runs) == 5
    for far, near, q, dq in zip(runs, local, q0, dq0, strict=True):
        alone = ud.simulate(engine, q, dq, 0.05, 1e-3, integrator="rk4",
                            controller=ud.controllers.pd_gravity(engine, np.zeros(6)))
        for run in (far, near):
            for key in ("t", "q", "dq", "ddq", "tau", "work", "total_energy"):
                assert np.array_equal(getattr(run, key), getattr(alone, key)), key
        assert far.metadata == alone.metadata


def test_an_address_is_connected_and_closed(client, cluster):
    engine = build_engine("lagrangian", ud.load(PLANAR, geometry=False))
    q, dq, tau = _states(6, 30, 5)
    before = _clients_on(client)
    spread = map_batch(cluster[0].scheduler_address, forward, engine, (q, dq, tau), chunks=3,
                       combine=np.concatenate, timeout=WAIT)
    assert np.array_equal(spread, engine.forward_dynamics(q, dq, tau))
    assert _settles(lambda: _clients_on(client), before)


def test_an_error_closes_the_client_it_opened_and_releases_the_tasks(client, cluster):
    engine = build_engine("lagrangian", ud.load(PLANAR, geometry=False))
    q = np.zeros((10, 6))
    before = _clients_on(client)
    with pytest.raises(ValueError, match="chunk of 5 rows refused"):
        map_batch(cluster[0].scheduler_address, fails, engine, (q,), chunks=2, timeout=WAIT)
    assert _settles(lambda: _clients_on(client), before)
    with pytest.raises(ValueError, match="refused"):
        map_batch(client, fails, engine, (q,), timeout=WAIT)
    assert not client.status == "closed"   # a client the caller gave stays open
    assert _settles(lambda: client.run_on_scheduler(
        lambda dask_scheduler: len(dask_scheduler.tasks)), 0)


class _Locked:
    """A user's engine holding a lock (unpicklable)."""

    def __init__(self):
        import threading
        self.lock = threading.Lock()

    def forward_dynamics(self, q, dq, tau):
        return np.asarray(tau, float)


def test_an_unpicklable_engine_is_named_before_anything_is_sent(client):
    engine = wrap_engine(_Locked(), ud.load("urdf/planar_2dof.urdf", geometry=False))
    q = np.zeros((4, 2))
    with pytest.raises(EngineError, match=r"cannot be sent.*wrapped\.lock"):
        map_batch(client, forward, engine, (q, q, q), timeout=WAIT)
    # an address nobody listens on: the engine is refused before any connection is tried
    with pytest.raises(EngineError, match=r"wrapped\.lock"):
        map_batch("tcp://127.0.0.1:9", forward, engine, (q, q, q), timeout=2)


def test_an_address_nobody_listens_on_fails_within_its_timeout():
    engine = build_engine("lagrangian", ud.load("urdf/planar_2dof.urdf", geometry=False))
    with pytest.raises(OSError, match="Timed out trying to connect"):
        map_batch("tcp://127.0.0.1:9", forward, engine, (np.zeros((3, 2)),) * 3, timeout=1)


def test_no_global_state_is_left(client, cluster):
    from distributed import default_client
    engine = build_engine("lagrangian", ud.load(PLANAR, geometry=False))
    q, dq, tau = _states(6, 8, 6)
    map_batch(cluster[0].scheduler_address, forward, engine, (q, dq, tau), timeout=WAIT)
    map_batch(client, forward, engine, (q, dq, tau), timeout=WAIT)
    assert dask.config.config == cluster[1]   # no dask setting changed
    with pytest.raises(ValueError, match="No clients found"):
        default_client()   # neither the fixture's nor map_batch's client became the default


def shifted(engine, q, *, offset, scale):
    return scale * q + offset


def test_per_row_keywords_are_split_with_the_rows(client):
    rng = np.random.default_rng(7)
    q, offset = rng.normal(size=(2, 9, 3))
    spread = map_batch(client, shifted, None, (q,), chunks=[2, 7], per_row={"offset": offset},
                       scale=2.0, combine=np.concatenate, timeout=WAIT)
    assert np.array_equal(spread, 2.0 * q + offset)   # each row got its own offset


def test_progress_counts_rows(client):
    q = np.zeros((9, 1))
    for where in (client, None):
        seen = []
        map_batch(where, shifted, None, (q,), chunks=[2, 3, 4], offset=0.0, scale=1.0,
                  progress=lambda done, total, seen=seen: seen.append((done, total)),
                  timeout=WAIT)
        assert seen == [(2, 9), (5, 9), (9, 9)]


def test_in_process_chunks_are_the_calls_made():
    calls = []

    def record(engine, q):
        calls.append(len(q))
        return q.sum()

    q = np.arange(10.0)[:, None]
    assert map_batch(None, record, None, (q,), chunks=3) == [6.0, 15.0, 24.0]
    assert calls == [4, 3, 3]


def test_chunk_bounds():
    assert chunk_bounds(10, 3) == [(0, 4), (4, 7), (7, 10)]
    assert chunk_bounds(2, 5) == [(0, 1), (1, 2)]   # never an empty chunk
    assert chunk_bounds(6, [1, 5]) == [(0, 1), (1, 6)]
    for size, chunks in ((0, 1), (5, 0), (5, [2, 2]), (5, [0, 5])):
        with pytest.raises(InvalidInput):
            chunk_bounds(size, chunks)


def test_bad_inputs_are_named():
    q = np.zeros((4, 2))
    with pytest.raises(InvalidInput, match="tuple or list"):
        map_batch(None, forward, None, q)
    with pytest.raises(InvalidInput, match="different batch sizes"):
        map_batch(None, forward, None, (q, q[:3]))
    with pytest.raises(InvalidInput, match="dask.distributed.Client, an address"):
        map_batch(42, forward, None, (q,))
    with pytest.raises(InvalidInput, match=r"shape \(B, n\)"):
        simulate_on(None, None, np.zeros(2))


def test_simulate_batch_on_the_cluster_equals_the_same_chunks_here(client):
    """`simulate_batch(..., client=)` splits the runs across the two workers and joins them in
    order: bit for bit the in-process batch of the same chunks (each chunk is one batched run;
    chunks are independent, so the split is the only thing that could change bits), and with
    Pinocchio (no split-dependent solver) equal to one in-process batch as well."""
    from urdfdyn.sim.batch_controllers import pd_gravity
    from urdfdyn.sim.trajectory_batch import TrajectoryBatch

    engine = ud.PinocchioDynamics(ud.load(PLANAR, geometry=False))
    rng = np.random.default_rng(11)
    q0 = rng.uniform(-0.5, 0.5, (6, engine.n_dof))
    settings = dict(duration=0.05, dt=1e-3, integrator="rk4",
                    controller=pd_gravity(engine, np.zeros(engine.n_dof)))
    remote = ud.simulate_batch(engine, q0, None, client=client, chunks=[2, 4], **settings)
    here = map_batch(None, ud.simulate_batch, engine, [q0, np.zeros_like(q0)], chunks=[2, 4],
                     combine=TrajectoryBatch.concatenate, **settings)
    whole = ud.simulate_batch(engine, q0, None, **settings)
    assert len(remote) == 6 and not remote.diverged.any()
    for name in ("q", "dq", "ddq", "tau"):
        np.testing.assert_array_equal(getattr(remote, name), getattr(here, name), err_msg=name)
        np.testing.assert_array_equal(getattr(remote, name), getattr(whole, name), err_msg=name)
