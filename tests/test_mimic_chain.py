"""Coupled mimic joints with moving children, and engines that keep no state between calls.

The chain (tests/support/gripper.py, ``chain_urdf``): j2 mimics j1 and j4 mimics j3, each with
moving joints below it, the case where Pinocchio 4.1's LOCAL-convention CRBA added the previous
call's ``data.Fcrb`` into M (three identical calls gave three different M).

Tolerances: ``EXACT`` (1e-10 relative, tests/support/numerics.py) between two exact algorithms
(Pinocchio, the tree engine, the independent model through the coupling) that differ by
rounding only; ddq goes through a solve with M (condition number of the chain's M < 1e4 on
these states), still far below it. Repeated calls are compared bitwise: the same inputs through
the same code must give the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.gripper import CHAIN_COUPLED, CHAIN_JOINTS, chain_mimics, chain_urdf, gripper_urdf
from support.numerics import EXACT, rel_err
from urdfdyn.engines._mimic import CoupledTreeDynamics
from urdfdyn.engines.registry import build_engine
from urdfdyn.errors import InvalidInput
from urdfdyn.model.robot import from_text

COUPLINGS = [(0.0, 0.2), (0.5, 0.1), (-1.5, -0.3)]
"""(multiplier, offset) of j2 (j4 gets −multiplier/2, −offset): a mimic that stands still, one
that follows at half the speed, one that turns the other way faster."""

METHODS = (("mass_matrix", 1), ("coriolis_matrix", 2), ("gravity_vector", 1),
           ("inverse_dynamics", 3), ("bias_forces", 2), ("forward_dynamics", 3),
           ("kinetic_energy", 2), ("potential_energy", 1))
"""Every protocol method and how many state arrays (q, dq, ddq/tau) it takes."""


def _robot(multiplier, offset, mimic="coupled", floating_base=False):
    return from_text(chain_urdf(multiplier, offset), geometry=False, mimic=mimic,
                     floating_base=floating_base)


def _coupling(multiplier, offset):
    """G (5, 3) and offset (5,) of the chain, built here from chain_mimics."""
    mimics = chain_mimics(multiplier, offset)
    G, shift = np.zeros((len(CHAIN_JOINTS), len(CHAIN_COUPLED))), np.zeros(len(CHAIN_JOINTS))
    for i, name in enumerate(CHAIN_JOINTS):
        if name in mimics:
            master, factor, c = mimics[name]
            G[i, CHAIN_COUPLED.index(master)], shift[i] = factor, c
        else:
            G[i, CHAIN_COUPLED.index(name)] = 1.0
    return G, shift


def _states(rng, n, batch=10):
    return tuple(rng.uniform(-1, 1, (batch, n)) for _ in range(3))


def _all_results(engine, q, dq, x):
    """Every protocol method on (q, dq, x), then every single-state function on state 0."""
    out = {name: getattr(engine, name)(*(q, dq, x)[:k]) for name, k in METHODS}
    one = engine.single_state()
    out["single.forward_dynamics"] = one.forward_dynamics(q[0], dq[0], x[0])
    out["single.mass_matrix"] = one.mass_matrix(q[0])
    out["single.momentum_rate"] = one.momentum_rate(q[0], dq[0], x[0])
    out["single.energies"] = np.array(one.energies(q, dq))
    return out


# ------------------------------------------------------------------ the reported case
def test_three_identical_mass_matrix_calls_agree_and_are_right():
    robot = _robot(0.5, 0.1)
    engine = ud.PinocchioDynamics(robot)
    q = np.zeros(3)
    first, second, third = (engine.mass_matrix(q) for _ in range(3))
    assert np.array_equal(first, second) and np.array_equal(first, third)
    assert rel_err(first, ud.TreeDynamics(robot).mass_matrix(q)) < EXACT


@pytest.mark.parametrize("multiplier,offset", COUPLINGS)
@pytest.mark.parametrize("floating", [False, True])
def test_pinocchio_equals_the_tree_engine_on_the_chain(multiplier, offset, floating):
    robot = _robot(multiplier, offset, floating_base=floating)
    ref, tree = ud.PinocchioDynamics(robot), ud.TreeDynamics(robot)
    assert isinstance(tree, CoupledTreeDynamics) and tree.joint_names == ref.joint_names
    rng = np.random.default_rng(5)
    q, dq, x = _states(rng, robot.nv)
    for _ in range(2):   # twice: a second call must not see what the first left behind
        for name, k in METHODS:
            args = (q, dq, x)[:k]
            a, b = getattr(ref, name)(*args), getattr(tree, name)(*args)
            if name == "coriolis_matrix" and floating:
                # a floating base's C is not unique (the base's velocities are no coordinate
                # rates): both engines' C·dq is RNEA's, their matrices differ (also unmimicked)
                a, b = np.einsum("bij,bj->bi", a, dq), np.einsum("bij,bj->bi", b, dq)
            assert rel_err(a, b) < EXACT, name


@pytest.mark.parametrize("multiplier,offset", COUPLINGS)
def test_pinocchio_coupled_equals_the_independent_model_through_the_coupling(multiplier, offset):
    coupled = ud.PinocchioDynamics(_robot(multiplier, offset))
    free = ud.PinocchioDynamics(_robot(multiplier, offset, mimic="independent"))
    G, shift = _coupling(multiplier, offset)
    rng = np.random.default_rng(8)
    q, dq, ddq = _states(rng, 3)
    qf, dqf, ddqf = q @ G.T + shift, dq @ G.T, ddq @ G.T
    for _ in range(2):
        assert rel_err(coupled.mass_matrix(q), G.T @ free.mass_matrix(qf) @ G) < EXACT
        tau = coupled.inverse_dynamics(q, dq, ddq)
        assert rel_err(tau, free.inverse_dynamics(qf, dqf, ddqf) @ G) < EXACT
        assert rel_err(coupled.coriolis_matrix(q, dq),
                       G.T @ free.coriolis_matrix(qf, dqf) @ G) < EXACT
        assert rel_err(coupled.forward_dynamics(q, dq, tau), ddq) < EXACT
        one = coupled.single_state()
        assert rel_err(one.mass_matrix(q[0]), G.T @ free.mass_matrix(qf[0]) @ G) < EXACT
        assert rel_err(one.forward_dynamics(q[0], dq[0], tau[0]), ddq[0]) < EXACT


# ------------------------------------------------------------------ no state between calls
def _engines():
    """(label, engine) for every built-in engine on a mimic and a non-mimic model."""
    out = []
    for label, robot in (("chain coupled", _robot(-1.5, -0.3)),
                         ("chain independent", _robot(-1.5, -0.3, mimic="independent")),
                         ("chain floating", _robot(0.5, 0.1, floating_base=True)),
                         ("chain floating independent",
                          _robot(0.5, 0.1, mimic="independent", floating_base=True)),
                         ("gripper", from_text(gripper_urdf(), geometry=False))):
        out += [(f"{label} pinocchio", ud.PinocchioDynamics(robot)),
                (f"{label} tree", ud.TreeDynamics(robot))]
    arm = ud.PlanarArm.preset("planar_3dof")
    planar = from_text(arm.to_urdf(), geometry=False)
    out += [(f"planar {name}", build_engine(name, planar))
            for name in ("pinocchio", "tree", "lagrangian", "newton-euler")]
    return out


@pytest.mark.parametrize("label,engine", _engines(), ids=lambda v: v if isinstance(v, str)
                         else "")
def test_repeated_calls_of_every_method_are_bitwise_identical(label, engine):
    """All methods once, then all again (each run after every other method): the same bits."""
    rng = np.random.default_rng(21)
    q, dq, x = _states(rng, engine.n_dof, batch=4)
    if engine.n_dof > 6 and engine.joint_names[0] == "root_joint.vx":
        q = engine.robot.configuration(q)   # q_pin for the single-state functions
    first, second = _all_results(engine, q, dq, x), _all_results(engine, q, dq, x)
    for name, value in first.items():
        assert np.array_equal(value, second[name]), (label, name)
    for name, k in METHODS:   # and a single state after a batch: the batch's row
        one = getattr(engine, name)(*(a[0] for a in (q, dq, x)[:k]))
        assert np.array_equal(np.asarray(one), np.asarray(first[name][0])) or rel_err(
            one, first[name][0]) < EXACT, (label, name)   # other kernels may round otherwise


# ------------------------------------------------------------------ simulation
def test_a_short_simulation_conserves_energy_like_the_tree_engine():
    """Zero torque, no damping: the total energy drifts only by the integrator's error, the
    same for both engines (they compute the same dynamics)."""
    robot = _robot(-1.5, -0.3)
    q0, dq0 = np.array([0.4, 0.05, -0.3]), np.array([0.5, -0.2, 1.0])
    drift = {}
    for engine in (ud.PinocchioDynamics(robot), ud.TreeDynamics(robot)):
        traj = ud.simulate(engine, q0, dq0, duration=0.2, dt=1e-3, integrator="rk4",
                           torque_limits=None)
        total = traj.total_energy
        drift[engine.name] = float(np.max(np.abs(total - total[0])))
        scale = float(np.max(np.abs(traj.kinetic_energy))) + 1.0
        # rk4 at dt = 1 ms on a ~1 s time scale: a local error ~dt⁵, far below 1e-6 of the
        # energy scale over 200 steps; the reported bug drifted by 60 %
        assert drift[engine.name] < 1e-6 * scale, engine.name
    assert abs(drift["pinocchio"] - drift["tree"]) < 1e-8   # the same trajectory to rounding


# ------------------------------------------------------------------ TreeDynamics(robot)
def test_tree_dynamics_follows_the_robot_mimic_choice():
    coupled, free = _robot(0.5, 0.1), _robot(0.5, 0.1, mimic="independent")
    assert isinstance(ud.TreeDynamics(coupled), CoupledTreeDynamics)
    assert ud.TreeDynamics(coupled).n_dof == ud.TreeDynamics(coupled, mimic="coupled").n_dof == 3
    assert isinstance(ud.TreeDynamics(free), ud.TreeDynamics) and ud.TreeDynamics(free).n_dof == 5
    assert ud.TreeDynamics(coupled, mimic="independent").n_dof == 5
    assert type(build_engine("tree", coupled)) is type(ud.TreeDynamics(coupled))
    with pytest.raises(InvalidInput, match="loaded with its mimic joints coupled"):
        ud.TreeDynamics(free, mimic="coupled")
    with pytest.raises(InvalidInput, match="'coupled', 'independent' or 'error'"):
        ud.TreeDynamics(coupled, mimic="yes")


def test_tree_dynamics_of_panda_by_name_and_robot():
    robot = ud.load("panda", geometry=False)
    for engine in (ud.TreeDynamics(robot), ud.TreeDynamics("panda")):
        assert engine.n_dof == robot.nv == 8 and engine.joint_names == robot.dof_names
    rng = np.random.default_rng(2)
    q = rng.uniform(-1, 1, (3, 8))
    assert rel_err(ud.TreeDynamics(robot).mass_matrix(q),
                   ud.PinocchioDynamics(robot).mass_matrix(q)) < EXACT
