"""crosscheck: correct engines pass; deliberately wrong engines fail with the right diagnosis."""

from __future__ import annotations

import json

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.engines.base import PROTOCOL_METHODS


class Wrapped:
    """A correct Newton–Euler engine with one deliberate mistake in inverse dynamics.

    ``tau = M ddq + kv·C dq + kg·g`` for the factors given (1 is correct).
    """

    def __init__(self, arm, *, kg=1.0, kv=1.0, joint_scale=None):
        self.base = ud.NewtonEulerDynamics(arm)
        self.kg, self.kv, self.n_dof = kg, kv, arm.n_dof
        self.joint_scale = np.ones(arm.n_dof) if joint_scale is None else np.asarray(joint_scale)

    def inverse_dynamics(self, q, dq, ddq):
        b = self.base
        g = b.gravity_vector(q)
        v = b.bias_forces(q, dq) - g
        inertial = b.inverse_dynamics(q, 0 * dq, ddq) - g
        return inertial + self.kv * v + self.kg * g * self.joint_scale

    def gravity_vector(self, q):
        return self.kg * self.base.gravity_vector(q) * self.joint_scale


def test_correct_engines_pass(arm6, ref6):
    for engine in (ud.LagrangianDynamics(arm6), ud.NewtonEulerDynamics(arm6)):
        report = ud.crosscheck(engine, ref6, samples=200, seed=1)
        assert report.passed, report.to_text()
        assert report.skipped == {}
        assert {r.quantity for r in report.rows} == {
            "M", "C·dq", "g", "tau", "ddq", "KE", "PE", "M SPD", "FD(ID)", "Mdot-2C skew"}
        assert report.row("Mdot-2C skew").passed  # both give the Christoffel C


def test_sign_flipped_gravity_is_named(arm2, ref2):
    report = ud.crosscheck(Wrapped(arm2, kg=-1.0), ref2, samples=100, seed=0)
    assert not report.passed
    assert report.row("g").diagnosis == ["all joints: sign flipped (engine = −reference)"]
    tau = "\n".join(report.row("tau").diagnosis)
    assert "gravity part g(q) = tau(q, 0, 0): WRONG" in tau
    assert "inertial part M(q)·ddq = tau(q, 0, ddq) − tau(q, 0, 0): agrees" in tau
    assert "velocity part C(q, dq)·dq = tau(q, dq, 0) − tau(q, 0, 0): agrees" in tau
    assert "sign flipped" in tau


def test_missing_gravity_is_named(arm2, ref2):
    report = ud.crosscheck(Wrapped(arm2, kg=0.0), ref2, samples=100, seed=0)
    assert "missing" in report.row("g").diagnosis[0]
    assert "gravity part g(q) = tau(q, 0, 0): WRONG" in "\n".join(report.row("tau").diagnosis)


def test_dropped_coriolis_term_is_named(arm6, ref6):
    report = ud.crosscheck(Wrapped(arm6, kv=0.0), ref6, samples=100, seed=0)
    lines = report.row("tau").diagnosis
    assert "gravity part g(q) = tau(q, 0, 0): agrees" in lines
    assert "inertial part M(q)·ddq = tau(q, 0, ddq) − tau(q, 0, 0): agrees" in lines
    velocity = lines.index("velocity part C(q, dq)·dq = tau(q, dq, 0) − tau(q, 0, 0): WRONG")
    assert "missing" in lines[velocity + 1]
    assert report.row("g").passed


def test_scale_factor_on_one_joint_is_named(arm2, ref2):
    report = ud.crosscheck(Wrapped(arm2, joint_scale=[1.0, 2.0]), ref2, samples=100, seed=0)
    assert report.row("g").diagnosis == ["joint2: scaled by a constant factor 2 "
                                         "(engine = 2 × reference)"]


def test_wrong_inertia_shows_in_the_inertial_part_only(arm2, ref2):
    """Engine built with link 2's inertia about the joint instead of the COM (I + m r²)."""
    link = arm2.links[1]
    wrong = arm2.with_links([arm2.links[0], ud.Link(
        mass=link.mass, length=link.length, com_ratio=link.com_ratio,
        inertia=link.inertia + link.mass * (link.com_ratio * link.length) ** 2)])
    report = ud.crosscheck(ud.LagrangianDynamics(wrong), ref2, samples=100, seed=0)
    assert not report.row("M").passed and report.row("g").passed
    assert report.row("C·dq").passed  # I enters M as a constant: C does not see it
    lines = report.row("tau").diagnosis
    assert "gravity part g(q) = tau(q, 0, 0): agrees" in lines
    assert "inertial part M(q)·ddq = tau(q, 0, ddq) − tau(q, 0, 0): WRONG" in lines
    assert "velocity part C(q, dq)·dq = tau(q, dq, 0) − tau(q, 0, 0): agrees" in lines
    assert any(d.startswith("M[joint2, joint2]") for d in report.row("M").diagnosis)


def test_non_christoffel_C_is_a_property_not_a_failure(arm2, ref2):
    """C' = C + S with S·dq = 0 gives the right C·dq but Ṁ − 2C' is not skew."""
    lag = ud.LagrangianDynamics(arm2)

    class Other:
        n_dof = 2

        def coriolis_matrix(self, q, dq):
            C = lag.coriolis_matrix(q, dq)
            S = np.array([[dq[1], -dq[0]], [0.0, 0.0]])  # S @ dq = 0, one state at a time
            return C + S

        mass_matrix = staticmethod(lag.mass_matrix)

    report = ud.crosscheck(Other(), ref2, samples=50, seed=0)
    assert report.row("C·dq").passed
    skew = report.row("Mdot-2C skew")
    assert skew.kind == "property" and not skew.passed and skew.status == "no"
    assert report.passed


def test_single_state_engines_and_plain_functions(arm2, ref2):
    lag = ud.LagrangianDynamics(arm2)
    calls = []

    def gravity(q):
        q = np.asarray(q)
        if q.ndim != 1:
            raise TypeError("one state at a time")
        calls.append(1)
        return lag.gravity_vector(q)

    report = ud.crosscheck(None, ref2, samples=30, seed=0, gravity_vector=gravity)
    assert report.passed and [r.quantity for r in report.rows] == ["g"]
    assert len(calls) >= 30
    assert set(report.skipped) == set(PROTOCOL_METHODS) - {"gravity_vector"}


def test_joint_names_map_a_different_order(arm2, ref2):
    lag = ud.LagrangianDynamics(arm2)

    class Reversed:
        n_dof = 2
        joint_names = ("joint2", "joint1")

        def gravity_vector(self, q):
            return lag.gravity_vector(np.asarray(q)[..., ::-1])[..., ::-1]

        def mass_matrix(self, q):
            return lag.mass_matrix(np.asarray(q)[..., ::-1])[..., ::-1, ::-1]

    assert ud.crosscheck(Reversed(), ref2, samples=20).passed
    with pytest.raises(ud.errors.InvalidInput, match="valid names: joint1, joint2"):
        ud.crosscheck(Reversed(), ref2, joint_names=["a", "b"])


def test_engine_exceptions_become_failed_rows(arm2, ref2):
    class Broken:
        def mass_matrix(self, q):
            raise ZeroDivisionError("oops")

    report = ud.crosscheck(Broken(), ref2, samples=5)
    assert not report.passed
    assert "raised ZeroDivisionError: oops" in report.row("M").diagnosis[0]


def test_report_formats(arm2, ref2):
    report = ud.crosscheck(Wrapped(arm2, kg=-1.0), ref2, samples=20, seed=3)
    data = json.loads(report.to_json())
    assert data["passed"] is False and data["seed"] == 3 and data["samples"] == 20
    assert {"quantity", "status", "max_abs", "max_rel", "tolerance", "worst", "diagnosis"} \
        <= set(data["rows"][0])
    assert "| g | FAIL |" in report.to_markdown()
    text = report.to_text()
    assert text.startswith("FAIL: Wrapped vs pinocchio, 2 DOF, 20 random states (seed 3)")
    worst = report.row("g").worst_state
    assert len(worst["q"]) == 2


def test_bad_arguments(ref2):
    with pytest.raises(ud.errors.InvalidInput, match="samples"):
        ud.crosscheck(object(), ref2, samples=0)
    with pytest.raises(ud.errors.InvalidInput, match="unknown tolerance"):
        ud.crosscheck(object(), ref2, tolerances={"X": 1.0})
    with pytest.raises(ud.errors.InvalidInput, match="unknown function"):
        ud.crosscheck(None, ref2, mass=lambda q: q)
    with pytest.raises(ud.errors.InvalidInput, match="3 DOF but the reference has 2"):
        ud.crosscheck(ud.LagrangianDynamics(ud.PlanarArm.preset("planar_3dof")), ref2)


def test_reproducible_with_seed(arm2, ref2):
    a = ud.crosscheck(ud.LagrangianDynamics(arm2), ref2, samples=10, seed=5)
    b = ud.crosscheck(ud.LagrangianDynamics(arm2), ref2, samples=10, seed=5)
    assert a.to_json() == b.to_json()


def test_constant_mass_matrix_does_not_fake_a_skew_failure():
    """A 2-link arm whose last COM sits on its joint has constant M and C = 0: Ṁ − 2C = 0 is
    skew, and finite-difference noise must not read as 'no'."""
    arm = ud.PlanarArm("const", [ud.Link(mass=1.0, length=0.5, inertia=0.02),
                                 ud.Link(mass=0.5, length=0.3, inertia=0.01, com_ratio=0.0)])
    from urdfdyn.model.robot import from_text
    report = ud.crosscheck(ud.LagrangianDynamics(arm), from_text(arm.to_urdf()), samples=50)
    assert report.row("Mdot-2C skew").passed, report.to_text()


def test_reference_must_be_an_engine_or_a_robot(arm2):
    with pytest.raises(ud.errors.InvalidInput, match="is not a urdfdyn Engine"):
        ud.crosscheck(ud.LagrangianDynamics(arm2), object())
