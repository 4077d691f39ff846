"""The tree engine with a floating base (free flyer) against Pinocchio, and its own identities.

Tolerances:
- ``TOL = 1e-10`` relative to the largest magnitude of each quantity (M, C·dq, g, τ, KE, PE):
  both sides are exact recursions in float64 and differ by rounding only (measured ≤ 1e-14 on
  every robot). C·dq and g can vanish identically, so their scale is at least τ's; KE and PE
  are held against the larger of the two energies (what ``urdfdyn check`` does too).
- ddq goes through a solve with M (Pinocchio's ABA, a dense solve here), whose condition number κ
  amplifies rounding: held to ``max(TOL, 1e-14·κ)`` (κ·eps ≈ 2e-16·κ, with a factor 50 for the
  two different factorizations); κ stays below 1e4 on most robots, so that is TOL there, but the
  hands of icub or human reach κ ≈ 1e9..1e12.
- Finite differences: central, step ``H = 1e-6``: truncation O(h²) ~ 1e-12, rounding
  O(eps/h) ~ 1e-10 of the quantity's scale, hence ``FD_REL = 1e-6`` relative (the issue's bound;
  measured ~1e-9).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import urdfdyn as ud
from support.floating import FLOATING_URDF, floating_states
from support.numerics import rel_err
from urdfdyn.engines.registry import auto_choice, build_engine
from urdfdyn.engines.tree import TreeDynamics
from urdfdyn.errors import InvalidInput, InvalidModel, InvalidUrdf
from urdfdyn.model.robot import from_text
from urdfdyn.model.robot_names import robot_entries

TOL = 1e-10      # exact recursions on both sides (module docstring)
H = 1e-6         # central-difference step [s]
FD_REL = 1e-6    # central differences with H (module docstring)

FLOATING = [e.name for e in robot_entries() if e.floating and e.urdf is not None]

_SINGULAR = {
    "bluevolta_bravo7_gripper": "finger links without <inertial>: their joints move no mass",
    "falcon_bravo7_gripper": "finger links without <inertial>: their joints move no mass",
    "romeo": "finger and hand links without <inertial>: 24 joints move no mass",
}
"""Floating-base robots whose M is singular (a physically invalid model, `urdfdyn inspect` says
why): forward dynamics is undefined, so ddq is not compared (the engine must refuse it)."""


@pytest.fixture(scope="module")
def loaded():
    """name -> (robot, tree engine, Pinocchio engine), each robot loaded once per module."""
    cache: dict[str, tuple] = {}

    def get(name):
        if name not in cache:
            try:
                robot = ud.load(name, geometry=False)
            except InvalidUrdf as exc:   # mimic joints Pinocchio cannot couple: compared freed
                assert "bad-mimic" in str(exc), exc
                robot = ud.load(name, geometry=False, mimic="independent")
            cache[name] = (robot, build_engine("tree", robot), ud.PinocchioDynamics(robot))
        return cache[name]
    return get


@pytest.fixture(scope="module")
def floater():
    robot = from_text(FLOATING_URDF, floating_base=True, geometry=False)
    return robot, TreeDynamics(robot), ud.PinocchioDynamics(robot)


def _agree(tree, ref, robot, q, dq, ddq, singular=False):
    """Every term of ``tree`` within TOL of ``ref``'s, q as angles and as a configuration."""
    for form, x in (("angles", q), ("configuration", robot.configuration(q))):
        tau = ref.inverse_dynamics(x, dq, ddq)
        size_tau = float(np.max(np.abs(tau)))
        ke, pe = ref.kinetic_energy(x, dq), ref.potential_energy(x)
        size_energy = float(max(np.max(np.abs(ke)), np.max(np.abs(pe))))
        M = ref.mass_matrix(x)
        errors = {
            "M": rel_err(tree.mass_matrix(x), M),
            "tau": rel_err(tree.inverse_dynamics(x, dq, ddq), tau),
            "g": rel_err(tree.gravity_vector(x), ref.gravity_vector(x), size_tau),
            "C·dq": rel_err(np.einsum("bij,bj->bi", tree.coriolis_matrix(x, dq), dq),
                            np.einsum("bij,bj->bi", ref.coriolis_matrix(x, dq), dq), size_tau),
            "KE": rel_err(tree.kinetic_energy(x, dq), ke, size_energy),
            "PE": rel_err(tree.potential_energy(x), pe, size_energy),
        }
        bad = {k: v for k, v in errors.items() if not v < TOL}
        assert not bad, f"{form}: {bad}"
        if singular:
            with pytest.raises(InvalidModel, match="singular"):
                tree.forward_dynamics(x, dq, tau)
            continue
        kappa = float(np.max(np.linalg.cond(M)))
        error = rel_err(tree.forward_dynamics(x, dq, tau), ref.forward_dynamics(x, dq, tau))
        assert error < max(TOL, 1e-14 * kappa), f"{form}: ddq {error:.2e} (κ(M) {kappa:.1e})"


# ---------------------------------------------------------------------- every floating robot
@pytest.mark.parametrize("name", FLOATING)
def test_every_floating_base_robot_agrees_with_pinocchio(name, loaded):
    robot, tree, ref = loaded(name)
    assert tree.joint_names == ref.joint_names == robot.dof_names   # term by term
    assert tree.joint_names[:6] == tuple(f"root_joint.{c}" for c in
                                         ("vx", "vy", "vz", "wx", "wy", "wz"))
    q, dq, ddq = floating_states(np.random.default_rng(11), robot.nv, 3)
    singular = name in _SINGULAR
    if singular:   # the listed reason still holds (else the list is stale)
        assert np.linalg.matrix_rank(ref.mass_matrix(q[0])) < robot.nv
    _agree(tree, ref, robot, q, dq, ddq, singular)


def test_the_robot_list_has_floating_bases():
    assert len(FLOATING) >= 30 and "solo12" in FLOATING and "talos" in FLOATING
    assert set(_SINGULAR) <= set(FLOATING)


# ---------------------------------------------------------------------- the small robot
def test_small_floating_robot_agrees_with_pinocchio(floater):
    robot, tree, ref = floater
    assert robot.nq == 7 + 1 + 2 + 1 and robot.nv == tree.n_dof == 9   # the wrist is (cos, sin)
    assert tree.base.links == ["torso", "head"] and tree.base.mass == pytest.approx(4.7)
    q, dq, ddq = floating_states(np.random.default_rng(1), robot.nv, 8)
    _agree(tree, ref, robot, q, dq, ddq)


def test_the_comparison_sees_the_base_convention(floater):
    """Guard against a vacuous agreement: the base's linear and angular parts swapped (a
    world-aligned or angular-first convention) is far off."""
    robot, tree, ref = floater
    q, dq, _ = floating_states(np.random.default_rng(2), robot.nv, 4)
    swapped = np.concatenate([dq[:, 3:6], dq[:, :3], dq[:, 6:]], axis=1)
    assert rel_err(tree.kinetic_energy(q, swapped), ref.kinetic_energy(q, dq)) > 1e-3
    assert rel_err(tree.potential_energy(q), ref.potential_energy(np.zeros_like(q))) > 1e-3


def test_angles_and_configurations_give_the_same_numbers(floater):
    robot, tree, _ = floater
    q, dq, ddq = floating_states(np.random.default_rng(3), robot.nv, 5)
    Q = robot.configuration(q)
    # the angles go through the same configuration: identical up to the atan2 of (cos, sin)
    assert rel_err(tree.inverse_dynamics(q, dq, ddq), tree.inverse_dynamics(Q, dq, ddq)) < 1e-14
    assert tree.mass_matrix(Q.reshape(5, 1, -1)).shape == (5, 1, 9, 9)
    assert tree.potential_energy(Q[0]).shape == ()
    one = tree.single_state()   # what a simulation calls, one configuration at a time
    assert rel_err(one.forward_dynamics(Q[0], dq[0], np.zeros(9)),
                   tree.forward_dynamics(Q, dq, np.zeros_like(dq))[0]) < 1e-14   # rounding only
    assert one.mass_matrix(Q[0]).shape == (9, 9)
    assert type(tree).accepts_configuration


def test_bad_configurations_are_refused(floater):
    robot, tree, _ = floater
    Q = robot.configuration(np.zeros(robot.nv))
    bad = Q.copy()
    bad[3:7] = [0, 0, 0, 2.0]
    with pytest.raises(InvalidInput, match="root_joint") as info:
        tree.mass_matrix(bad)
    assert info.value.joint == "root_joint"
    with pytest.raises(InvalidInput, match="batch shape"):
        tree.inverse_dynamics(np.stack([Q, Q]), np.zeros(9), np.zeros(9))
    with pytest.raises(InvalidInput, match=r"\(\.\.\., 9\)"):
        tree.gravity_vector(np.zeros(8))


# ---------------------------------------------------------------------- finite differences
def _integrate(robot, Q, v):
    return np.array([pin.integrate(robot.model, x, w) for x, w in zip(Q, v, strict=True)])


def test_body_velocities_are_the_derivative_of_the_body_poses(floater):
    """Along q(t) = integrate(q, t·dq): Rᵀ Ṙ = ω× and Rᵀ ṗ = v for every body (the base's too)."""
    robot, tree, _ = floater
    q, dq, _ = floating_states(np.random.default_rng(4), robot.nv, 4)
    Q = robot.configuration(q)
    (Rp, pp), (Rm, pm) = (tree.body_poses(_integrate(robot, Q, s * H * dq)) for s in (1, -1))
    R, _ = tree.body_poses(Q)
    Rt = np.swapaxes(R, -1, -2)
    W = Rt @ (Rp - Rm) / (2 * H)                  # ω× in body coordinates
    omega = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)
    linear = np.einsum("bnij,bnj->bni", Rt, (pp - pm) / (2 * H))
    v = tree.body_velocities(Q, dq)
    assert v.shape == (4, len(tree.bodies) + 1, 6)
    assert rel_err(omega, v[..., :3]) < FD_REL
    assert rel_err(linear, v[..., 3:]) < FD_REL
    # the base body's velocity is dq[:6] itself, in Featherstone's order [ω; v]
    assert np.array_equal(v[:, 0], np.concatenate([dq[:, 3:6], dq[:, :3]], axis=1))


def test_gravity_is_the_gradient_of_the_potential(floater):
    """g_k = d/dt V(integrate(q, t·e_k)): base translations and rotations, and the joints."""
    robot, tree, _ = floater
    q, _, _ = floating_states(np.random.default_rng(5), robot.nv, 3)
    Q = robot.configuration(q)
    g = tree.gravity_vector(Q)
    grad = np.empty_like(g)
    for k in range(robot.nv):
        e = np.zeros_like(q)
        e[:, k] = H
        up, down = (tree.potential_energy(_integrate(robot, Q, s * e)) for s in (1, -1))
        grad[:, k] = (up - down) / (2 * H)
    assert rel_err(grad, g) < FD_REL


def test_energy_mass_matrix_and_fd_of_id(floater):
    robot, tree, _ = floater
    q, dq, ddq = floating_states(np.random.default_rng(6), robot.nv, 6)
    M = tree.mass_matrix(q)
    # both sides are sums of the same products: rounding only
    assert rel_err(tree.kinetic_energy(q, dq), 0.5 * np.einsum("bi,bij,bj->b", dq, M, dq)) < 1e-13
    assert rel_err(tree.bias_forces(q, dq), np.einsum("bij,bj->bi", tree.coriolis_matrix(q, dq),
                                                      dq) + tree.gravity_vector(q)) < 1e-13
    # through a solve with M: rounding times κ (< 1e5 here, the light hand): κ·eps < 1e-11
    assert np.max(np.linalg.cond(M)) < 1e5
    assert rel_err(tree.forward_dynamics(q, dq, tree.inverse_dynamics(q, dq, ddq)), ddq) < TOL


def test_coriolis_matrix_makes_mdot_minus_2c_skew(floater):
    """Ṁ along the motion (central differences on the configuration) equals C + Cᵀ."""
    robot, tree, _ = floater
    q, dq, _ = floating_states(np.random.default_rng(7), robot.nv, 4)
    Q = robot.configuration(q)
    C = tree.coriolis_matrix(Q, dq)
    Mdot = (tree.mass_matrix(_integrate(robot, Q, H * dq))
            - tree.mass_matrix(_integrate(robot, Q, -H * dq))) / (2 * H)
    assert rel_err(C + np.swapaxes(C, 1, 2), Mdot, float(np.max(np.abs(C)))) < FD_REL


def test_free_fall_of_the_whole_robot(floater):
    """No joint torques, no base wrench: the centre of mass falls at g, whatever the motion."""
    robot, tree, ref = floater
    q, dq, _ = floating_states(np.random.default_rng(8), robot.nv, 3)
    Q = robot.configuration(q)
    ddq = tree.forward_dynamics(Q, dq, np.zeros_like(dq))
    data = ref.model.createData()
    for x, v, a in zip(Q, dq, ddq, strict=True):
        # Pinocchio's COM acceleration for the tree engine's ddq: −9.81 e_z (1e-10: one solve)
        pin.centerOfMass(ref.model, data, x, v, a)
        assert np.allclose(data.acom[0], [0, 0, -9.81], rtol=0, atol=1e-10 * 9.81)


# ---------------------------------------------------------------------- registry and CLI
def test_auto_and_tree_take_floating_bases(loaded, capsys):
    robot, _, _ = loaded("solo12")
    assert auto_choice(robot) == ("tree", "a floating base")
    assert isinstance(build_engine("auto", robot), TreeDynamics)
    from urdfdyn.cli.main import main
    assert main(["check", "solo12", "--samples", "20"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("PASS: tree vs pinocchio, 18 DOF")
    assert "auto: a floating base: using the tree engine" in err


def test_fixed_base_continuous_joints_accept_configurations(loaded):
    robot, tree, ref = loaded("double_pendulum_continuous")
    assert (robot.nq, robot.nv) == (4, 2) and not tree.floating_base
    q = np.random.default_rng(9).uniform(-np.pi, np.pi, (3, 2))
    Q = robot.configuration(q)
    assert rel_err(tree.mass_matrix(Q), ref.mass_matrix(q)) < TOL
    # the same angles back through atan2(sin, cos): rounding of one angle only
    assert rel_err(tree.gravity_vector(Q), tree.gravity_vector(q)) < 1e-14


def test_a_free_flyer_has_no_limits_in_either_engine(loaded):
    """Pinocchio stores DBL_MAX as a free flyer's effort and velocity limits; both engines report
    none (inf) for the six base velocities, and the same limits for the joints (exact: both read
    the same URDF numbers)."""
    robot = loaded("solo12")[0]
    ref = ud.PinocchioDynamics(robot).limits()
    tree = TreeDynamics(robot).limits()
    for limits in (ref, tree):
        assert np.all(np.isinf(limits.effort[:6])) and np.all(np.isinf(limits.velocity[:6]))
        assert np.all(np.isinf(limits.lower[:6])) and np.all(np.isinf(limits.upper[:6]))
    for key, value in ref.as_dict().items():
        np.testing.assert_array_equal(value, tree.as_dict()[key], err_msg=key)
