"""urdfdyn's own tree engine against Pinocchio: random trees, example-robot-data sweep, batching.

Tolerances: both sides are exact O(n) / O(n²) algorithms in float64, so M, τ, g, C·dq and the
energies differ by rounding only (measured ≤ 2e-15 relative); the issue's bound is 1e-9 relative
to the largest magnitude of the quantity. ddq goes through a solve with M (ABA in Pinocchio, a
dense solve here), which amplifies rounding by M's condition number: measured ≤ 2e-10 on the
stock robots, still under the issue's 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import urdfdyn as ud
from support.numerics import rel_err
from support.urdfgen import VALID_URDF, random_tree_urdf
from urdfdyn.engines.tree import TreeDynamics
from urdfdyn.errors import InvalidUrdf, UnsupportedJoint
from urdfdyn.model.robot import from_text
from urdfdyn.model.robot_names import robot_entries
from urdfdyn.model.urdf_text import parse_urdf_text

TOL = 1e-9   # the bound, relative to the quantity's magnitude (see module docstring)


def _pair(text):
    robot = from_text(text, geometry=False)
    return TreeDynamics(robot), ud.PinocchioDynamics(robot)


def _states(rng, n, batch=8):
    return (rng.uniform(-np.pi, np.pi, (batch, n)), rng.uniform(-2, 2, (batch, n)),
            rng.uniform(-5, 5, (batch, n)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n_moving=st.integers(1, 7), n_fixed=st.integers(0, 3))
def test_random_trees_agree_with_pinocchio(seed, n_moving, n_fixed):
    """Random origins (xyz, rpy), inertial frames, non-unit axes, prismatic/continuous/fixed."""
    rng = np.random.default_rng(seed)
    tree, ref = _pair(random_tree_urdf(rng, n_moving, n_fixed))
    assert tree.joint_names == ref.joint_names       # the same depth-first order as urdfdom
    q, dq, ddq = _states(rng, tree.n_dof)
    tau = ref.inverse_dynamics(q, dq, ddq)
    assert rel_err(tree.mass_matrix(q), ref.mass_matrix(q)) < TOL
    assert rel_err(tree.inverse_dynamics(q, dq, ddq), tau) < TOL
    assert rel_err(tree.gravity_vector(q), ref.gravity_vector(q), np.max(np.abs(tau))) < TOL
    Cdq = np.einsum("bij,bj->bi", tree.coriolis_matrix(q, dq), dq)
    Cdq_ref = np.einsum("bij,bj->bi", ref.coriolis_matrix(q, dq), dq)
    assert rel_err(Cdq, Cdq_ref, np.max(np.abs(tau))) < TOL
    energy = max(np.max(np.abs(ref.kinetic_energy(q, dq))), np.max(np.abs(ref.potential_energy(q))))
    assert rel_err(tree.kinetic_energy(q, dq), ref.kinetic_energy(q, dq), energy) < TOL
    assert rel_err(tree.potential_energy(q), ref.potential_energy(q), energy) < TOL
    # ddq through M⁻¹: condition numbers of random trees reach ~1e4; 1e-8 leaves that room
    assert rel_err(tree.forward_dynamics(q, dq, tau), ddq) < 1e-8


def test_structure_identities():
    """KE = ½ dqᵀ M dq, RNEA(q, dq, 0) = C dq + g, Ṁ = C + Cᵀ (central differences, step 1e-6:
    truncation ~1e-12, rounding ~1e-10, so 1e-7 relative)."""
    rng = np.random.default_rng(1)
    tree = TreeDynamics(parse_urdf_text(random_tree_urdf(rng, 5, 2)))
    q, dq, _ = _states(rng, tree.n_dof, 6)
    M, C = tree.mass_matrix(q), tree.coriolis_matrix(q, dq)
    assert rel_err(tree.kinetic_energy(q, dq), 0.5 * np.einsum("bi,bij,bj->b", dq, M, dq)) < 1e-12
    assert rel_err(tree.bias_forces(q, dq),
               np.einsum("bij,bj->bi", C, dq) + tree.gravity_vector(q)) < 1e-12
    h = 1e-6
    Mdot = (tree.mass_matrix(q + h * dq) - tree.mass_matrix(q - h * dq)) / (2 * h)
    assert rel_err(C + np.swapaxes(C, 1, 2), Mdot) < 1e-7


def test_batches_keep_their_shape_and_match_single_states():
    rng = np.random.default_rng(2)
    tree = TreeDynamics(parse_urdf_text(VALID_URDF))
    n = tree.n_dof
    q, dq, ddq = (rng.uniform(-1, 1, (3, 4, n)) for _ in range(3))
    assert tree.mass_matrix(q).shape == (3, 4, n, n)
    assert tree.coriolis_matrix(q, dq).shape == (3, 4, n, n)
    assert tree.inverse_dynamics(q, dq, ddq).shape == (3, 4, n)
    assert tree.kinetic_energy(q, dq).shape == (3, 4)
    assert tree.potential_energy(q[0, 0]).shape == ()
    single = tree.inverse_dynamics(q[1, 2], dq[1, 2], ddq[1, 2])
    assert single.shape == (n,)
    # batched and single calls differ by rounding only
    assert rel_err(single, tree.inverse_dynamics(q, dq, ddq)[1, 2]) < 1e-14


def test_fixed_joint_merging_and_mass():
    tree = TreeDynamics(parse_urdf_text(VALID_URDF))
    assert tree.joint_names == ("j1", "j2")
    assert tree.bodies[1].links == ["l2", "tip"]       # the fixed tip merged into j2's body
    assert tree.bodies[1].mass == pytest.approx(1.0, rel=1e-15)


def test_non_unit_axis_is_normalised_like_pinocchio():
    text = VALID_URDF.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 3"/>')
    tree, ref = _pair(text)
    q = np.array([0.3, 0.1])
    assert rel_err(tree.mass_matrix(q), ref.mass_matrix(q)) < TOL


def test_mimic_and_planar_are_refused_clearly():
    # a floating base is a free-flyer body now (tests/test_tree_floating.py)
    assert TreeDynamics(ud.load("solo12", geometry=False)).n_dof == 18
    mimic = VALID_URDF.replace('<limit lower="-0.5"', '<mimic joint="j1"/><limit lower="-0.5"')
    with pytest.raises(UnsupportedJoint, match="mimic"):
        TreeDynamics(parse_urdf_text(mimic), mimic="error")
    assert TreeDynamics(parse_urdf_text(mimic), mimic="independent").n_dof == 2
    assert TreeDynamics(parse_urdf_text(mimic)).n_dof == 1   # coupled, as load() reads it
    planar = VALID_URDF.replace('type="prismatic"', 'type="planar"')
    with pytest.raises(UnsupportedJoint, match="planar"):
        TreeDynamics(parse_urdf_text(planar))
    zero = VALID_URDF.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>')
    with pytest.raises(InvalidUrdf, match="no direction"):
        TreeDynamics(parse_urdf_text(zero))


# ---------------------------------------------------------------------- example-robot-data sweep
_SINGULAR = {
    "bravo7_gripper": "its finger links have no <inertial> (lint: no-inertial): M is singular, "
                      "ABA gives NaN, so ddq is not compared",
}
"""Robots whose forward dynamics is undefined (found by `urdfdyn inspect`)."""

_ENTRIES = [e for e in robot_entries()]
_FIXED = [e.name for e in _ENTRIES if e.urdf is not None and not e.floating]
SKIPPED = {e.name: (e.note if e.urdf is None else "floating base: tests/test_tree_floating.py")
           for e in _ENTRIES if e.urdf is None or e.floating}
"""Robots the sweep skips, with the reason (printed by test_sweep_lists_what_it_skips)."""


def _load_for_sweep(name):
    """Mimic joints coupled (the default) where Pinocchio can couple them; a robot whose URDF
    has mimics Pinocchio cannot couple (bad-mimic: a master missing or after its mimic) is
    swept with them independent, as `--mimic independent` loads it."""
    try:
        return ud.load(name, geometry=False)
    except InvalidUrdf as exc:
        if "bad-mimic" not in str(exc):
            raise
        return ud.load(name, geometry=False, mimic="independent")


@pytest.fixture(scope="session")
def fixed_robots():
    return {name: _load_for_sweep(name) for name in _FIXED}


@pytest.mark.slow
@pytest.mark.parametrize("name", _FIXED)
def test_example_robot_data_sweep(name, fixed_robots):
    """Every fixed-base robot: M, τ, g, C·dq and ddq within 1e-9 relative of Pinocchio."""
    robot = fixed_robots[name]
    tree = ud.build_engine("tree", robot)   # mimic joints read as the robot was loaded
    ref = ud.PinocchioDynamics(robot)
    assert set(tree.joint_names) == set(ref.joint_names)
    perm = [tree.joint_names.index(j) for j in ref.joint_names]
    rng = np.random.default_rng(0)
    q, dq, ddq = _states(rng, ref.n_dof, 10)
    Q, DQ, DDQ = (np.empty_like(x) for x in (q, dq, ddq))
    for src, dst in ((q, Q), (dq, DQ), (ddq, DDQ)):   # reference order -> engine order
        dst[:, perm] = src
    tau = ref.inverse_dynamics(q, dq, ddq)
    assert rel_err(tree.mass_matrix(Q)[:, perm][:, :, perm], ref.mass_matrix(q)) < TOL
    assert rel_err(tree.inverse_dynamics(Q, DQ, DDQ)[:, perm], tau) < TOL
    assert rel_err(tree.gravity_vector(Q)[:, perm], ref.gravity_vector(q),
                   np.max(np.abs(tau))) < TOL
    if name in _SINGULAR:
        assert np.linalg.matrix_rank(ref.mass_matrix(q[0])) < ref.n_dof
        return
    assert rel_err(tree.forward_dynamics(Q, DQ, tau[:, np.argsort(perm)])[:, perm], ddq) < TOL


def test_sweep_lists_what_it_skips():
    assert "cassie" in SKIPPED and "SDF" in SKIPPED["cassie"]
    assert "solo12" in SKIPPED and "test_tree_floating" in SKIPPED["solo12"]
    assert len(_FIXED) >= 25
    print("\nskipped by the tree-engine sweep:")
    for name, reason in sorted(SKIPPED.items()):
        print(f"  {name}: {reason}")


def test_check_engine_tree_on_a_stock_robot(capsys):
    from urdfdyn.cli.main import main
    assert main(["check", "ur5", "--engine", "tree", "--samples", "50"]) == 0
    assert "PASS: tree vs pinocchio, 6 DOF" in capsys.readouterr().out


@pytest.mark.parametrize("aspect,old,new", [
    ("inertial origin rpy", '<origin xyz="0.1 0 0" rpy="0 0.3 0"/>', '<origin xyz="0.1 0 0"/>'),
    ("inertial origin xyz", '<origin xyz="0.2 0 0.05" rpy="0.1 0 0"/>',
     '<origin xyz="0.2 0 0" rpy="0.1 0 0"/>'),
    ("joint origin rpy", 'rpy="0.2 0 0.1"', 'rpy="0 0 0.1"'),
    ("joint origin xyz", 'xyz="0.3 0 0" rpy="0.2 0 0.1"', 'xyz="0.3 0.1 0" rpy="0.2 0 0.1"'),
    ("axis direction", '<axis xyz="0 0 1"/>', '<axis xyz="0 0.1 1"/>'),
    ("fixed joint origin", '<origin xyz="0.4 0 0"/>', '<origin xyz="0.4 0.1 0"/>'),
    ("off-diagonal inertia", 'ixz="0"', 'ixz="0.002"'),     # l1's: its axes are tilted
])
def test_the_comparison_sees_each_interpretation_aspect(aspect, old, new):
    """Guard against a vacuous agreement: reading one aspect differently (here: giving Pinocchio
    the edited URDF) must show up far above the 1e-9 bound."""
    assert old in VALID_URDF
    tree = TreeDynamics(parse_urdf_text(VALID_URDF))
    ref = ud.PinocchioDynamics(from_text(VALID_URDF.replace(old, new, 1), geometry=False))
    q, dq, ddq = _states(np.random.default_rng(3), 2, 16)
    error = max(rel_err(tree.mass_matrix(q), ref.mass_matrix(q)),
                rel_err(tree.inverse_dynamics(q, dq, ddq), ref.inverse_dynamics(q, dq, ddq)))
    assert error > 1e-6, aspect


@pytest.mark.parametrize("limit", ['upper="2"', 'lower="-1"', '', 'lower="-1" upper="2"'])
def test_limits_follow_the_urdf_defaults_like_pinocchio(limit):
    """A missing ``lower`` or ``upper`` is 0 (the URDF spec, urdfdom): both readers agree."""
    text = ('<robot name="r"><link name="b"/><link name="a"><inertial><mass value="1"/>'
            '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<joint name="j" type="revolute"><parent link="b"/><child link="a"/>'
            f'<axis xyz="0 0 1"/><limit {limit} effort="1" velocity="1"/></joint></robot>')
    robot = from_text(text, geometry=False)
    tree, pin = TreeDynamics(robot).limits(), ud.PinocchioDynamics(robot).limits()
    assert np.array_equal(tree.lower, pin.lower) and np.array_equal(tree.upper, pin.upper)
