"""The engines' fast formulations equal the textbook ones they replace.

- Lagrangian ``coriolis_matrix`` (``Σ mᵢ Jᵢᵀ J̇ᵢ``, O(n³)) equals the explicit contraction of the
  analytic Christoffel tensor ``Σ_p Γ_jkp dq_p`` (O(n⁴)) entry by entry, not only in C·dq.
- ``solve_spd`` (Cholesky over the batch axis) equals ``np.linalg.solve``.
- Batches split into blocks give the same numbers as one-block pieces and single states.
- Newton–Euler's size-dependent paths (one state / few / many) agree with each other.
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
from urdfdyn.engines._planar import block_states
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


# block_states(n) is documented as clamped to [64, 8192] states: a batch of 8192 + 50 states is
# split into blocks for every n (here a full block and a short last one of 50 states).
MULTI_BLOCK = 8192 + 50
PIECE = 50     # a batch this small is one block for every n


@pytest.mark.parametrize("Engine", [ud.LagrangianDynamics, ud.NewtonEulerDynamics],
                         ids=lambda E: E.name)
def test_blocks_give_the_same_numbers(Engine, arm6):
    """A batch larger than one block equals the same states in one-block pieces and one by one.

    EXACT (1e-10 relative): pieces and single states may take other (exact) formulations than a
    full block (e.g. Newton–Euler's mass matrix by another recursion, LU for one state's
    forward dynamics instead of the batched Cholesky), so they agree to rounding, not bitwise.
    """
    assert MULTI_BLOCK > block_states(arm6.n_dof)      # the batch really spans blocks
    rng = np.random.default_rng(2)
    q, dq, ddq = states(rng, 6, batch=MULTI_BLOCK)
    eng = Engine(arm6)
    methods = {"mass_matrix": (q,), "coriolis_matrix": (q, dq), "gravity_vector": (q,),
               "inverse_dynamics": (q, dq, ddq), "forward_dynamics": (q, dq, ddq),
               "kinetic_energy": (q, dq)}
    edge = block_states(arm6.n_dof)
    singles = [0, edge - 1, edge, MULTI_BLOCK - 1]     # either side of the block boundary
    for name, args in methods.items():
        fn = getattr(eng, name)
        whole = fn(*args)
        pieces = np.concatenate([fn(*(a[s:s + PIECE] for a in args))
                                 for s in range(0, MULTI_BLOCK, PIECE)])
        assert whole.shape == pieces.shape == (MULTI_BLOCK, *whole.shape[1:]), name
        assert np.array_equal(whole, pieces) or rel_err(whole, pieces) < EXACT, name
        one = np.array([fn(*(a[i] for a in args)) for i in singles])
        assert rel_err(whole[singles], one) < EXACT, name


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


# Newton–Euler evaluates M(q) three ways, chosen by the call's size (newton_euler.py): one state
# of an arm with n <= 10 links in plain floats; B·n < 1024 by running sums over links; larger
# batches by a loop over links with the columns as an axis. arms() has n <= 8.
FEW_STATES = 5          # 5·n <= 40 < 1024
MANY_STATES = 1024      # 1024·n >= 1024 for every n >= 1


@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1))
def test_newton_euler_mass_paths_agree(arm, seed):
    """The three evaluations of the unit-acceleration RNEA (one state / a few / many) agree
    with each other and with Pinocchio's CRBA to EXACT (1e-10 relative to max|M|: all are exact
    algorithms, differing by rounding only), and each is exactly symmetric."""
    rng = np.random.default_rng(seed)
    ne = ud.NewtonEulerDynamics(arm)
    q, _, _ = states(rng, arm.n_dof, batch=FEW_STATES)
    many = np.resize(q, (MANY_STATES, arm.n_dof))      # the same states, repeated
    small = ne.mass_matrix(q)
    columns = ne.mass_matrix(many)[:FEW_STATES]
    one = np.array([ne.mass_matrix(x) for x in q])
    assert small.shape == columns.shape == one.shape == (FEW_STATES, arm.n_dof, arm.n_dof)
    assert rel_err(small, columns) < EXACT
    assert rel_err(one, columns) < EXACT
    assert np.array_equal(one, np.swapaxes(one, 1, 2))
    assert np.array_equal(small, np.swapaxes(small, 1, 2))
    assert np.array_equal(columns, np.swapaxes(columns, 1, 2))
    assert rel_err(columns, reference_for(arm).mass_matrix(q)) < EXACT


@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1), gravity=st.booleans())
def test_newton_euler_single_state_recursion_matches_the_batched_one(arm, seed, gravity):
    """One state (n <= 24) takes the scalar (plain-Python) recursion; it equals the batched row.

    ``gravity=False`` runs the same arm without gravity. EXACT (1e-10) relative to the largest
    entry of the batch's τ = RNEA(q, dq, ddq): bias forces and g are parts of it and can vanish
    identically (a gravity-free arm; one link, whose C·dq is 0), leaving only rounding.
    """
    if not gravity:
        arm = ud.PlanarArm(arm.name, arm.links, gravity=0.0)
    rng = np.random.default_rng(seed)
    ne = ud.NewtonEulerDynamics(arm)
    q, dq, ddq = states(rng, arm.n_dof, batch=3)
    scale = np.max(np.abs(ne.inverse_dynamics(q, dq, ddq))) + 1e-300
    for name, args in {"inverse_dynamics": (q, dq, ddq), "bias_forces": (q, dq),
                       "gravity_vector": (q,)}.items():
        fn = getattr(ne, name)
        batched = fn(*args)
        one = np.array([fn(*(a[i] for a in args)) for i in range(3)])
        assert rel_err(one, batched, scale) < EXACT, name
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
