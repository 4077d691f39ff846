"""A user's floating-base engine (issue 11, part 2): the base convention, engines that take
Pinocchio configurations, ``in_base_convention`` for engines derived in another convention (each
checked against Pinocchio), and a diagnosis that names ``root_joint.*`` rows and recognises a
convention mismatch."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import urdfdyn as ud
from support.conventions import DEFINITIONS, PinocchioIn
from urdfdyn.engines.base_conventions import CONVENTIONS, BaseConvention, base_pose
from urdfdyn.engines.description import describe_robot
from urdfdyn.engines.user import wrap_engine
from urdfdyn.errors import EngineError, InvalidInput, UnsupportedJoint

SAMPLES = 20   # a wrong convention fails on any state; 20 keep these checks fast

# Exact engines agree to ~1e-12 here (the ddq row, through κ(M) ~ 1e3 of solo12's M); 1e-10 is the
# part's stated target and still far below anything a wrong convention gives (errors of order 1).
EXACT = 1e-10


@pytest.fixture(scope="module")
def solo():
    return ud.load("solo12", geometry=False)


@pytest.fixture(scope="module")
def reference(solo):
    return ud.PinocchioDynamics(solo)


def _worst(report):
    return max(row.max_rel for row in report.rows if row.kind == "reference")


def _hint(report):
    return [d for row in report.rows for d in row.diagnosis if d.startswith("base convention")]


def test_support_definitions_match_pinocchios_frames(solo):
    """The test's own convention engines (tests/support/conventions.py) read the base velocity
    as each convention defines it, checked against Pinocchio's LOCAL and LOCAL_WORLD_ALIGNED
    velocities of the root joint and a finite difference of the position."""
    rng = np.random.default_rng(3)
    model, data = solo.model, solo.model.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    v = rng.uniform(-2, 2, model.nv)
    pin.forwardKinematics(model, data, q, v)
    local = pin.getVelocity(model, data, 1, pin.LOCAL)
    aligned = pin.getVelocity(model, data, 1, pin.LOCAL_WORLD_ALIGNED)
    h = 1e-7
    p_dot = (pin.integrate(model, q, v * h)[:3] - pin.integrate(model, q, -v * h)[:3]) / (2 * h)
    # LOCAL_WORLD_ALIGNED's linear part is the velocity of the root frame's origin in the world
    np.testing.assert_allclose(aligned.linear, p_dot, atol=1e-7)   # central difference, h = 1e-7
    parts = {("local", "lin"): local.linear, ("local", "ang"): local.angular,
             ("world", "lin"): aligned.linear, ("world", "ang"): aligned.angular}
    for name, (linear, angular, angular_first, _) in DEFINITIONS.items():
        lin, ang = parts[(linear, "lin")], parts[(angular, "ang")]
        expected = np.concatenate([ang, lin] if angular_first else [lin, ang])
        T, _ = PinocchioIn(solo, name)._T(q)
        np.testing.assert_allclose((T @ v)[:6], expected, atol=1e-12, err_msg=name)  # rounding


@pytest.mark.parametrize("name", sorted(CONVENTIONS))
def test_each_convention_wrapped_passes_and_unwrapped_is_diagnosed(name, solo, reference):
    """Pinocchio re-expressed in convention X: wrapped by in_base_convention it passes to ~1e-10
    (every row: M, C·dq, g, tau, ddq, KE, PE); unwrapped it fails and the report names X."""
    engine = PinocchioIn(solo, name)
    wrapped = ud.crosscheck(ud.in_base_convention(engine, name, solo), reference,
                            samples=SAMPLES, seed=1)
    assert wrapped.passed, wrapped.to_text()
    assert _worst(wrapped) < EXACT
    assert {r.quantity for r in wrapped.rows} >= {"M", "C·dq", "g", "tau", "ddq", "KE", "PE"}
    if name == "pinocchio":   # that one is urdfdyn's own: it passes unwrapped too
        assert ud.crosscheck(engine, reference, samples=SAMPLES, seed=1).passed
        return
    plain = ud.crosscheck(engine, reference, samples=SAMPLES, seed=1)
    assert not plain.passed
    hint = _hint(plain)
    assert len(hint) == 1 and f"read in the {name!r} convention" in hint[0]
    assert f"ud.in_base_convention(engine, {name!r}, description)" in hint[0]


@pytest.mark.parametrize("name, layout", [("world-aligned", "angles"), ("pinocchio", "wxyz"),
                                          ("drake", "xyzw")])
def test_other_configuration_layouts(name, layout, solo, reference):
    """A layout other than the convention's own (angles, a w-first quaternion) is recognised,
    and the wrapping line says which (configuration=...)."""
    engine = PinocchioIn(solo, name, layout)
    plain = ud.crosscheck(engine, reference, samples=SAMPLES, seed=2)
    hint = _hint(plain)
    assert not plain.passed and len(hint) == 1
    assert f"configuration={layout!r}" in hint[0]
    wrapped = ud.in_base_convention(engine, name, solo, configuration=layout)
    report = ud.crosscheck(wrapped, reference, samples=SAMPLES, seed=2)
    assert report.passed and _worst(report) < EXACT


def test_engine_taking_configurations_gets_unit_quaternions(solo, reference):
    """accepts_configuration = True: every q the user's methods see is Pinocchio's nq-vector with
    a unit quaternion (x, y, z, w), in check and when called with angles or configurations."""
    seen = []

    class Spy:
        accepts_configuration = True

        def gravity_vector(self, q):
            seen.append(np.array(q))
            return reference.gravity_vector(q)

    report = ud.crosscheck(Spy(), reference, samples=5, seed=0)
    assert report.passed
    assert seen and all(x.shape[-1] == solo.nq for x in seen)   # one state or a batch
    # pinocchio.integrate keeps quaternions unit to rounding
    assert all(np.all(abs(np.linalg.norm(x[..., 3:7], axis=-1) - 1) < 1e-12) for x in seen)
    engine = wrap_engine(Spy(), solo)
    assert engine.accepts_configuration
    angles = np.random.default_rng(0).uniform(-1, 1, solo.nv)
    np.testing.assert_array_equal(engine.gravity_vector(angles),
                                  engine.gravity_vector(solo.q_from_angles(angles)))
    with pytest.raises(InvalidInput, match="accepts_configuration"):
        wrap_engine(Spy(), solo, joint_names=list(reversed(solo.dof_names)))


def test_base_pose_is_pinocchios_root_placement(solo):
    rng = np.random.default_rng(4)
    angles = rng.uniform(-2, 2, (3, solo.nv))
    p, R = base_pose(solo, angles)
    data = solo.model.createData()
    for i, q in enumerate(solo.q_from_angles(angles)):
        pin.forwardKinematics(solo.model, data, q)
        np.testing.assert_allclose(p[i], data.oMi[1].translation, atol=1e-14)   # copied
        np.testing.assert_allclose(R[i], data.oMi[1].rotation, atol=1e-14)  # same formula
    description = describe_robot(solo)
    assert description.nq == solo.nq and description.base_pose(angles)[0].shape == (3, 3)


def test_bad_conventions_are_refused(solo):
    with pytest.raises(InvalidInput, match="unknown base convention 'ros'.*drake"):
        ud.in_base_convention(object(), "ros", solo)
    with pytest.raises(InvalidInput, match="configuration must be one of"):
        ud.in_base_convention(object(), "drake", solo, configuration="zyx")
    with pytest.raises(EngineError, match="none of the protocol methods"):
        ud.in_base_convention(object(), "drake", solo)
    with pytest.raises(UnsupportedJoint, match="no free-flyer root joint"):
        ud.in_base_convention(object(), "drake", ud.load("ur5", geometry=False))
    assert set(CONVENTIONS) <= set(DEFINITIONS)


def test_wrong_base_entry_is_named_by_velocity(solo, reference):
    """A sign error in one base coupling of M is named M[root_joint.vx, root_joint.wy], not by
    index."""
    def mass_matrix(q):
        M = reference.mass_matrix(q).copy()
        M[..., 0, 4] *= -1
        M[..., 4, 0] *= -1
        return M

    report = ud.crosscheck(None, reference, samples=SAMPLES, mass_matrix=mass_matrix)
    text = report.to_text()
    assert "M[root_joint.vx, root_joint.wy]: sign flipped" in text
    assert "root_joint.vx ... root_joint.wz are the floating base's velocities" in text
    assert "M[root_joint.vx, root_joint.wy]" in report.to_markdown()
    assert "M[root_joint.vx, root_joint.wy]" in report.to_json()
    assert not _hint(report)   # no convention explains a wrong entry
    worst = report.row("M").worst_state   # reproducible in either form
    np.testing.assert_array_equal(worst["q_configuration"],
                                  solo.q_from_angles(np.array(worst["q"])))


def test_derived_methods_take_configurations_too(solo, reference):
    """A partial engine that takes configurations (M and τ only): the derived forward dynamics,
    gravity, kinetic and potential energy accept angles and configurations alike (a simulation
    hands such an engine its configuration state)."""
    class Partial:
        accepts_configuration = True

        def mass_matrix(self, q):
            return reference.mass_matrix(q)

        def inverse_dynamics(self, q, dq, ddq):
            return reference.inverse_dynamics(q, dq, ddq)

    engine = wrap_engine(Partial(), solo)
    rng = np.random.default_rng(5)
    angles = rng.uniform(-1, 1, (4, solo.nv))
    dq, tau = rng.uniform(-2, 2, (4, solo.nv)), rng.uniform(-5, 5, (4, solo.nv))
    configurations = solo.q_from_angles(angles)
    zero = np.zeros(solo.nv)
    for q in (angles, configurations):
        # exact engines agree to rounding; ddq goes through a solve with M (κ ~ 1e3)
        np.testing.assert_allclose(engine.forward_dynamics(q, dq, tau),
                                   reference.forward_dynamics(q, dq, tau), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(engine.gravity_vector(q), reference.gravity_vector(q),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(engine.kinetic_energy(q, dq),
                                   reference.kinetic_energy(q, dq), rtol=1e-12)
        # the derived V is zero at the neutral pose (Gauss-Legendre along the path exp(sξ),
        # exact to rounding: the body twist along it is ξ)
        expected = reference.potential_energy(q) - reference.potential_energy(zero)
        np.testing.assert_allclose(engine.potential_energy(q), expected, rtol=1e-9, atol=1e-9)


def test_a_convention_of_its_own_is_recognised(solo, reference):
    """Angular velocity in the world frame, linear in the body frame (no tool's convention): the
    hint names the frames and the BaseConvention that wraps it, and that wrapping passes."""
    engine = PinocchioIn(solo, "angular-in-world")
    plain = ud.crosscheck(engine, reference, samples=SAMPLES, seed=6)
    hint = _hint(plain)
    assert not plain.passed and len(hint) == 1
    assert "a convention of its own" in hint[0]
    assert "linear in the body frame, angular in the world frame" in hint[0]
    assert "BaseConvention('mine', linear='local', angular='world', angular_first=False" in hint[0]
    mine = BaseConvention("mine", linear="local", angular="world")
    report = ud.crosscheck(ud.in_base_convention(engine, mine, solo), reference,
                           samples=SAMPLES, seed=6)
    assert report.passed and _worst(report) < EXACT


def test_a_wrapped_engine_keeps_taking_both(solo, reference):
    """An Engine that takes configurations (Pinocchio's) keeps taking angles unchanged and
    configurations too once wrapped (no conversion its contract does not need)."""
    engine = wrap_engine(ud.PinocchioDynamics(solo), solo)
    assert engine.accepts_configuration
    angles = np.random.default_rng(7).uniform(-1, 1, (2, solo.nv))
    for q in (angles, solo.q_from_angles(angles)):
        np.testing.assert_array_equal(engine.gravity_vector(q), reference.gravity_vector(q))
