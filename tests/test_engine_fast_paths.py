"""The engines' fast formulations equal the textbook ones they replace.

- Lagrangian ``coriolis_matrix`` (``Σ mᵢ Jᵢᵀ J̇ᵢ``, O(n³)) equals the explicit contraction of the
  analytic Christoffel tensor ``Σ_p Γ_jkp dq_p`` (O(n⁴)) entry by entry, not only in C·dq.
- ``solve_spd`` (Cholesky over the batch axis) equals ``np.linalg.solve``.
- Batches split into blocks give the same numbers as one block.
Tolerances: EXACT (1e-10 relative) as in conftest; these are exact rewritings, differing by
rounding only.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import urdfdyn as ud
from support.numerics import EXACT, rel_err, states
from support.strategies import arms, reference_for
from urdfdyn.engines import _planar
from urdfdyn.engines.batching import solve_spd

PROPERTY = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1))
def test_coriolis_matrix_is_the_christoffel_tensor_contraction(arm, seed):
    rng = np.random.default_rng(seed)
    lag = ud.LagrangianDynamics(arm)
    q, dq, _ = states(rng, arm.n_dof, batch=6)
    Gamma = lag.christoffel_symbols(q)                      # [b, j, k, p]
    C_tensor = np.einsum("bjkp,bp->bjk", Gamma, dq)
    C = lag.coriolis_matrix(q, dq)
    scale = np.max(np.abs(lag.mass_matrix(q))) * np.max(np.abs(dq))  # C can vanish (1 link)
    assert rel_err(C, C_tensor, scale) < EXACT
    # and both give the fast inverse dynamics' C·dq
    cdq = lag.bias_forces(q, dq) - lag.gravity_vector(q)
    assert rel_err(np.einsum("bjk,bk->bj", C, dq), cdq, scale * np.max(np.abs(dq))) < EXACT


def test_newton_euler_coriolis_is_the_same_christoffel_matrix(arm6):
    rng = np.random.default_rng(11)
    q, dq, _ = states(rng, 6, batch=20)
    C_ne = ud.NewtonEulerDynamics(arm6).coriolis_matrix(q, dq)
    C_lag = ud.LagrangianDynamics(arm6).coriolis_matrix(q, dq)
    assert rel_err(C_ne, C_lag) < EXACT


@pytest.mark.parametrize("n", [2, 3, 6, 12, 13])
def test_solve_spd_matches_lapack(n):
    rng = np.random.default_rng(n)
    X = rng.normal(size=(200, n, n))
    M = X @ np.swapaxes(X, 1, 2) + 0.1 * np.eye(n)
    b = rng.normal(size=(200, n))
    expected = np.linalg.solve(M, b[..., None])[..., 0]
    assert rel_err(solve_spd(M, b), expected) < 1e-9  # cond(M) up to ~1e4 here


def test_solve_spd_singular_matrix_still_raises():
    M = np.tile(np.eye(3), (64, 1, 1))
    M[5] = 0.0
    with pytest.raises(np.linalg.LinAlgError):
        solve_spd(M, np.ones((64, 3)))


@pytest.mark.parametrize("Engine", [ud.LagrangianDynamics, ud.NewtonEulerDynamics],
                         ids=lambda E: E.name)
def test_batched_forward_dynamics_matches_aba(Engine, arm6, ref6):
    """B >= 32 takes the batched Cholesky path (the property tests use smaller batches)."""
    rng = np.random.default_rng(5)
    q, dq, tau = states(rng, 6, batch=300)
    assert rel_err(Engine(arm6).forward_dynamics(q, dq, tau),
                   ref6.forward_dynamics(q, dq, tau)) < EXACT


@pytest.mark.parametrize("Engine", [ud.LagrangianDynamics, ud.NewtonEulerDynamics],
                         ids=lambda E: E.name)
def test_blocks_give_the_same_numbers(Engine, arm6, monkeypatch):
    rng = np.random.default_rng(2)
    q, dq, ddq = states(rng, 6, batch=50)
    eng = Engine(arm6)
    methods = {"mass_matrix": (q,), "coriolis_matrix": (q, dq), "gravity_vector": (q,),
               "inverse_dynamics": (q, dq, ddq), "forward_dynamics": (q, dq, ddq),
               "kinetic_energy": (q, dq)}
    whole = {name: getattr(eng, name)(*args) for name, args in methods.items()}
    monkeypatch.setattr(_planar, "block_states", lambda n: 7)
    for name, args in methods.items():
        assert np.array_equal(getattr(eng, name)(*args), whole[name]) or \
            rel_err(getattr(eng, name)(*args), whole[name]) < EXACT, name


def test_large_arm_against_pinocchio():
    """n = 24 (beyond the property tests' 8): M, τ, ddq and C·dq agree with Pinocchio."""
    arm = ud.PlanarArm.uniform(24)
    ref = reference_for(arm)
    rng = np.random.default_rng(0)
    q, dq, ddq = states(rng, 24, batch=40)
    tau = ref.inverse_dynamics(q, dq, ddq)
    for eng in (ud.LagrangianDynamics(arm), ud.NewtonEulerDynamics(arm)):
        assert rel_err(eng.mass_matrix(q), ref.mass_matrix(q)) < EXACT
        assert rel_err(eng.inverse_dynamics(q, dq, ddq), tau) < EXACT
        assert rel_err(eng.forward_dynamics(q, dq, tau), ddq) < 1e-8  # through cond(M)
        cdq = np.einsum("bij,bj->bi", eng.coriolis_matrix(q, dq), dq)
        ref_cdq = np.einsum("bij,bj->bi", ref.coriolis_matrix(q, dq), dq)
        assert rel_err(cdq, ref_cdq, np.max(np.abs(tau))) < EXACT


@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1))
def test_newton_euler_mass_paths_agree(arm, seed):
    """The three evaluations of the unit-acceleration RNEA (one state / a few / many)."""
    rng = np.random.default_rng(seed)
    ne = ud.NewtonEulerDynamics(arm)
    q, _, _ = states(rng, arm.n_dof, batch=5)
    small, columns = ne._mass_small(q), ne._mass_columns(q)
    one = np.array([ne._mass_one(x) for x in q])
    assert rel_err(small, columns) < EXACT
    assert rel_err(one, columns) < EXACT
    assert np.array_equal(one, np.swapaxes(one, 1, 2))
    assert np.array_equal(small, np.swapaxes(small, 1, 2))
    assert rel_err(columns, reference_for(arm).mass_matrix(q)) < EXACT


@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1), gravity=st.booleans())
def test_newton_euler_single_state_recursion_matches_the_batched_one(arm, seed, gravity):
    """One state takes the scalar (plain-Python) recursion; it equals the batched row."""
    rng = np.random.default_rng(seed)
    ne = ud.NewtonEulerDynamics(arm)
    q, dq, ddq = states(rng, arm.n_dof, batch=3)
    batched = ne._rnea(q, dq, ddq, gravity=gravity)
    one = np.array([ne._rnea(q[i:i + 1], dq[i:i + 1], ddq[i:i + 1], gravity=gravity)[0]
                    for i in range(3)])
    assert rel_err(one, batched, np.max(np.abs(batched)) + 1e-300) < EXACT
    assert rel_err(ne.inverse_dynamics(q[0], dq[0], ddq[0]),
                   reference_for(arm).inverse_dynamics(q[0], dq[0], ddq[0])) < EXACT


@pytest.mark.parametrize("Engine", [ud.LagrangianDynamics, ud.NewtonEulerDynamics],
                         ids=lambda E: E.name)
@pytest.mark.parametrize("name", ["planar_2dof", "planar_6dof", "uniform_12"])
def test_single_state_calls_match_batch_rows(Engine, name):
    """crosscheck calls an engine batched only if its first rows equal single-state calls
    (rtol 1e-12, no atol): the single-state fast paths must keep that, or crosscheck falls
    back to one call per state (correct, only slower). forward_dynamics is the exception: a
    batch is solved by the batched Cholesky, one state by LAPACK's LU, which differ by rounding
    amplified by cond(M) (~1e-12 relative at n = 12), so it is held to 1e-9."""
    arm = ud.PlanarArm.uniform(12) if name == "uniform_12" else ud.PlanarArm.preset(name)
    eng = Engine(arm)
    rng = np.random.default_rng(4)
    q, dq, ddq = states(rng, arm.n_dof, batch=50)
    for method, args in {"mass_matrix": (q,), "coriolis_matrix": (q, dq),
                         "gravity_vector": (q,), "inverse_dynamics": (q, dq, ddq),
                         "forward_dynamics": (q, dq, ddq), "kinetic_energy": (q, dq),
                         "potential_energy": (q,)}.items():
        fn = getattr(eng, method)
        batch = fn(*args)
        single = np.array([fn(*(a[i] for a in args)) for i in range(5)])
        rtol = 1e-9 if method == "forward_dynamics" else 1e-12
        assert np.allclose(batch[:5], single, rtol=rtol, atol=1e-300), method


@pytest.mark.parametrize("name", ["planar_2dof", "planar_6dof"])
def test_pinocchio_single_state_hook_equals_the_protocol_methods(name):
    """PinocchioDynamics.single_state() runs on a twin model (continuous -> revolute joints,
    angles in directly); its functions equal the engine's own protocol methods (the Engine
    default hook) on random states: 1e-12 relative (the twin's revolute joint and the
    continuous joint's (cos, sin) differ by rounding only)."""
    from urdfdyn.engines.base import Engine

    arm = ud.PlanarArm.preset(name)
    ref = reference_for(arm)
    assert ref.model.nq == 2 * arm.n_dof          # continuous joints: (cos, sin) pairs
    fast, default = ref.single_state(), Engine.single_state(ref)
    rng = np.random.default_rng(7)
    q, dq, tau = states(rng, arm.n_dof, batch=20)
    for i in range(20):
        for a, b in ((fast.forward_dynamics(q[i], dq[i], tau[i]),
                      default.forward_dynamics(q[i], dq[i], tau[i])),
                     (fast.mass_matrix(q[i]), default.mass_matrix(q[i])),
                     (fast.momentum_rate(q[i], dq[i], tau[i]),
                      default.momentum_rate(q[i], dq[i], tau[i]))):
            assert rel_err(a, b) < 1e-12
    for a, b in zip(fast.energies(q, dq), default.energies(q, dq), strict=True):
        assert a.shape == (20,) and rel_err(a, b) < 1e-12


def test_single_state_default_is_the_protocol(arm2):
    """An engine without its own hook gets the protocol methods, one state at a time."""
    lag = ud.LagrangianDynamics(arm2)
    functions = lag.single_state()
    rng = np.random.default_rng(8)
    q, dq, tau = (x[0] for x in states(rng, 2, batch=1))
    assert np.array_equal(functions.forward_dynamics(q, dq, tau), lag.forward_dynamics(q, dq, tau))
    assert np.array_equal(functions.mass_matrix(q), lag.mass_matrix(q))
    C, g = lag.coriolis_matrix(q, dq), lag.gravity_vector(q)
    assert np.allclose(functions.momentum_rate(q, dq, tau), tau - g + C.T @ dq, rtol=0,
                       atol=1e-12)   # the same sum, rounding only
