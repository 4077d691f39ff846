"""The hand-written planar engines against Pinocchio, and the structural identities.

Tolerances: see conftest (EXACT = 1e-10 relative to magnitude; FD_TOL = 1e-7 for central
differences with step 1e-6).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import urdfdyn as ud
from support.numerics import EXACT, FD_TOL, rel_err, states
from support.strategies import arms, reference_for

ENGINES = [ud.LagrangianDynamics, ud.NewtonEulerDynamics]
PROPERTY = settings(suppress_health_check=[HealthCheck.too_slow])  # examples: conftest profile


def cdq(C, dq):
    return np.einsum("...ij,...j->...i", C, dq)


@pytest.mark.parametrize("Engine", ENGINES, ids=lambda E: E.name)
@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1))
def test_engine_matches_pinocchio(Engine, arm, seed):
    rng = np.random.default_rng(seed)
    ref, eng = reference_for(arm), Engine(arm)
    q, dq, ddq = states(rng, arm.n_dof)
    tau = ref.inverse_dynamics(q, dq, ddq)
    assert rel_err(eng.mass_matrix(q), ref.mass_matrix(q)) < EXACT
    size = np.max(np.abs(tau))  # C·dq and g are parts of tau; either can vanish identically
    assert rel_err(cdq(eng.coriolis_matrix(q, dq), dq), cdq(ref.coriolis_matrix(q, dq), dq),
                   size) < EXACT
    if arm.gravity > 0:
        assert rel_err(eng.gravity_vector(q), ref.gravity_vector(q), size) < EXACT
        # PE vanishes when every COM sits on the base-height line: floor at the energy's size
        energy = np.max(np.abs(ref.kinetic_energy(q, dq)))
        assert rel_err(eng.potential_energy(q), ref.potential_energy(q), energy) < EXACT
    else:
        assert np.max(np.abs(eng.gravity_vector(q))) == 0.0
    assert rel_err(eng.inverse_dynamics(q, dq, ddq), tau) < EXACT
    # Solving M ddq = b loses up to κ(M)·(a few eps) in any algorithm (Pinocchio's ABA too), so
    # ddq is held to 1e-10 while κ(M) <= 1e4 and to 1e-14·κ(M) for worse-conditioned arms.
    kappa = float(np.max(np.linalg.cond(ref.mass_matrix(q))))
    assert rel_err(eng.forward_dynamics(q, dq, tau), ref.forward_dynamics(q, dq, tau)) \
        < max(EXACT, 1e-14 * kappa)
    assert rel_err(eng.kinetic_energy(q, dq), ref.kinetic_energy(q, dq)) < EXACT


@pytest.mark.parametrize("Engine", ENGINES, ids=lambda E: E.name)
@PROPERTY
@given(arm=arms(), seed=st.integers(0, 2**32 - 1))
def test_structural_identities(Engine, arm, seed):
    """ABA(RNEA(a)) = a; M columns = RNEA(q, 0, e_i) − g; RNEA(q, dq, 0) = C·dq + g;
    KE = ½ dqᵀ M dq; M symmetric positive definite."""
    rng = np.random.default_rng(seed)
    eng = Engine(arm)
    n = arm.n_dof
    q, dq, ddq = states(rng, n, batch=8)
    M = eng.mass_matrix(q)
    g = eng.gravity_vector(q)
    tau = eng.inverse_dynamics(q, dq, ddq)
    kappa = float(np.max(np.linalg.cond(M)))  # see test_engine_matches_pinocchio
    assert rel_err(eng.forward_dynamics(q, dq, tau), ddq) < max(EXACT, 1e-14 * kappa)
    for i in range(n):
        e = np.zeros((len(q), n))
        e[:, i] = 1.0
        # a difference of two |g|-sized numbers: its rounding scales with |g|
        assert rel_err(eng.inverse_dynamics(q, 0 * dq, e) - g, M[:, :, i], np.max(np.abs(g))) \
            < EXACT
    assert rel_err(eng.inverse_dynamics(q, dq, 0 * ddq), cdq(eng.coriolis_matrix(q, dq), dq)
                   + g, np.max(np.abs(tau))) < EXACT
    assert rel_err(eng.kinetic_energy(q, dq), 0.5 * np.einsum("bi,bij,bj->b", dq, M, dq)) \
        < EXACT
    assert np.array_equal(M, np.swapaxes(M, 1, 2)) or rel_err(M, np.swapaxes(M, 1, 2)) < EXACT
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("Engine", ENGINES, ids=lambda E: E.name)
@PROPERTY
@given(arm=arms(max_dof=6), seed=st.integers(0, 2**32 - 1))
def test_finite_difference_identities(Engine, arm, seed):
    """Ṁ = C + Cᵀ; g = ∂V/∂q; d(KE + PE)/dt = dqᵀ τ (central differences, step 1e-6)."""
    rng = np.random.default_rng(seed)
    eng = Engine(arm)
    n, h = arm.n_dof, 1e-6
    q, dq, ddq = states(rng, n, batch=4)
    C = eng.coriolis_matrix(q, dq)
    Mdot = (eng.mass_matrix(q + h * dq) - eng.mass_matrix(q - h * dq)) / (2 * h)
    M = eng.mass_matrix(q)
    # Ṁ vanishes for a 1-link arm; its natural size is |M|·|dq|
    assert rel_err(C + np.swapaxes(C, 1, 2), Mdot, np.max(np.abs(M)) * np.max(np.abs(dq))) \
        < FD_TOL
    grad = np.stack([(eng.potential_energy(q + h * e) - eng.potential_energy(q - h * e)) / (2 * h)
                     for e in np.eye(n)], axis=-1)
    tau = eng.inverse_dynamics(q, dq, ddq)
    if arm.gravity > 0:  # g is part of tau; it is tiny when every COM sits on its joint
        assert rel_err(eng.gravity_vector(q), grad, np.max(np.abs(tau))) < FD_TOL

    def energy(s):
        qs, dqs = q + s * dq + 0.5 * s * s * ddq, dq + s * ddq
        return eng.kinetic_energy(qs, dqs) + eng.potential_energy(qs)

    power = (energy(h) - energy(-h)) / (2 * h)
    assert rel_err(power, np.einsum("bi,bi->b", dq, tau)) < FD_TOL


def test_textbook_two_link_closed_form(arm2):
    """An independent fixture: the classic 2-link formulas (Spong, Siciliano) with com ratios."""
    rng = np.random.default_rng(7)
    arm = arm2.with_links([ud.Link(mass=1.3, length=0.7, inertia=0.04, com_ratio=0.3),
                           ud.Link(mass=0.6, length=0.4, inertia=0.01, com_ratio=0.8)])
    (m1, L1, I1, c1r), (m2, L2, I2, c2r) = [(k.mass, k.length, k.inertia, k.com_ratio * k.length)
                                            for k in arm.links]
    g0 = arm.gravity
    for _ in range(20):
        q1, q2 = rng.uniform(-np.pi, np.pi, 2)
        dq1, dq2 = rng.uniform(-2, 2, 2)
        c2, s2 = np.cos(q2), np.sin(q2)
        M11 = m1 * c1r**2 + I1 + m2 * (L1**2 + c2r**2 + 2 * L1 * c2r * c2) + I2
        M12 = m2 * (c2r**2 + L1 * c2r * c2) + I2
        M22 = m2 * c2r**2 + I2
        h = -m2 * L1 * c2r * s2
        C = np.array([[h * dq2, h * (dq1 + dq2)], [-h * dq1, 0.0]])
        G = np.array([(m1 * c1r + m2 * L1) * g0 * np.cos(q1) + m2 * c2r * g0 * np.cos(q1 + q2),
                      m2 * c2r * g0 * np.cos(q1 + q2)])
        q, dq = np.array([q1, q2]), np.array([dq1, dq2])
        for eng in (ud.LagrangianDynamics(arm), ud.NewtonEulerDynamics(arm), reference_for(arm)):
            assert rel_err(eng.mass_matrix(q), [[M11, M12], [M12, M22]]) < EXACT
            assert rel_err(eng.coriolis_matrix(q, dq), C) < EXACT  # Christoffel C, entrywise
            assert rel_err(eng.gravity_vector(q), G) < EXACT


def test_christoffel_tensor_gives_the_fast_inverse_dynamics(arm6):
    """coriolis_matrix (Christoffel symbols from analytic ∂M/∂q) and the Jacobian-derivative
    C·dq inside inverse_dynamics are the same; ∂M/∂q matches finite differences."""
    rng = np.random.default_rng(3)
    lag = ud.LagrangianDynamics(arm6)
    q, dq, _ = states(rng, 6, batch=10)
    Gamma = lag.christoffel_symbols(q)
    assert rel_err(np.einsum("bjkp,bk,bp->bj", Gamma, dq, dq),
                   lag.bias_forces(q, dq) - lag.gravity_vector(q)) < EXACT
    assert rel_err(Gamma, np.swapaxes(Gamma, -1, -2)) < EXACT  # symmetric in the velocity slots
    h = 1e-6
    dM = lag.mass_matrix_derivative(q)
    for p in range(6):
        e = np.eye(6)[p]
        fd = (lag.mass_matrix(q + h * e) - lag.mass_matrix(q - h * e)) / (2 * h)
        # ∂M/∂q_1 vanishes (the first joint does not change M): floor at |M|
        assert rel_err(dM[..., p], fd, np.max(np.abs(lag.mass_matrix(q)))) < FD_TOL


@pytest.mark.parametrize("Engine", ENGINES + [None], ids=["lagrangian", "newton-euler", "pin"])
def test_batch_shapes(Engine, arm2, ref2):
    eng = ref2 if Engine is None else Engine(arm2)
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, (3, 4, 2))
    single = eng.mass_matrix(q[1, 2])
    assert single.shape == (2, 2)
    assert eng.mass_matrix(q).shape == (3, 4, 2, 2)
    assert np.allclose(eng.mass_matrix(q)[1, 2], single, rtol=0, atol=1e-15)
    assert eng.inverse_dynamics(q, q, q).shape == (3, 4, 2)
    assert eng.forward_dynamics(q[0, 0], q[0, 0], q[0, 0]).shape == (2,)
    assert eng.coriolis_matrix(q, q).shape == (3, 4, 2, 2)
    assert eng.kinetic_energy(q, q).shape == (3, 4)
    assert eng.potential_energy(q[0, 0]).shape == ()
    with pytest.raises(ud.errors.InvalidInput, match=r"shape \(\.\.\., 2\)"):
        eng.mass_matrix(np.zeros(3))
    with pytest.raises(ud.errors.InvalidInput, match="batch shape"):
        eng.inverse_dynamics(np.zeros((2, 2)), np.zeros((3, 2)), np.zeros((2, 2)))


def test_article_field_names_work_unchanged():
    """An object with the article's RobotModel fields (links of mass/length/inertia/com_ratio,
    gravity) drives the engines directly."""
    from dataclasses import dataclass

    @dataclass
    class L:
        mass: float
        length: float
        inertia: float
        com_ratio: float = 0.5

    @dataclass
    class Model:
        name: str
        links: list
        gravity: float = 9.81

    model = Model("m", [L(1.0, 0.6, 0.03), L(0.8, 0.5, 0.02, com_ratio=0.25)])
    q = np.array([0.3, -0.4])
    lag, arm = ud.LagrangianDynamics(model), ud.PlanarArm.from_model(model)
    assert arm.links[1].com_ratio == 0.25  # honoured, not replaced by 0.5
    assert rel_err(lag.gravity_vector(q), reference_for(arm).gravity_vector(q)) < EXACT
    assert ud.NewtonEulerDynamics(model).compute_torques(q, q, q).shape == (2,)


def test_pinocchio_reference_does_not_touch_the_callers_model(arm2):
    from urdfdyn.model.robot import from_text
    robot = from_text(arm2.to_urdf())
    before = robot.model.gravity.linear.copy()
    ud.PinocchioDynamics(robot, gravity=1.62)
    assert np.array_equal(robot.model.gravity.linear, before)
