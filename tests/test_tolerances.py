"""Tolerances that cannot be gamed (issue 10, point 4).

A relative error of 1 or more never passes, whatever the tolerance; a tolerance outside (0, 1) is
refused; ill-conditioned states are judged in rows of their own with their κ, never by widening
every state's tolerance; a comparison with nothing to compare is an error, and a report without a
required row never passes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.check.crosscheck import DEFAULT_TOLERANCES
from urdfdyn.check.report import CrosscheckReport, Row
from urdfdyn.check.rows import ILL_SUFFIX, ILL_TOLERANCE_CAP, KAPPA_ILL, compare, within
from urdfdyn.model.robot import from_text


def tiny_tip(mass: float):
    """planar_3dof with a tip link of ``mass`` [kg] (inertia 0.01·mass [kg·m²]): κ(M) ~ 1/mass."""
    base = ud.PlanarArm.preset("planar_3dof")
    links = list(base.links)
    links[-1] = dataclasses.replace(links[-1], mass=mass, inertia=0.01 * mass)
    arm = dataclasses.replace(base, links=tuple(links))
    ref = ud.PinocchioDynamics(from_text(arm.to_urdf(), geometry=False), gravity=arm.gravity)
    return arm, ref


class ZeroForward:
    """The gaming engine: forward dynamics that returns zeros (relative error exactly 1)."""

    def forward_dynamics(self, q, dq, tau):
        return np.zeros(np.shape(q))


class ScaledForward:
    """Forward dynamics off by a factor ``1 + eps`` (relative error ``eps``)."""

    def __init__(self, ref, eps):
        self.ref, self.eps = ref, eps

    def forward_dynamics(self, q, dq, tau):
        return (1 + self.eps) * self.ref.forward_dynamics(q, dq, tau)


def test_a_tip_link_of_1e_14_kg_moves_no_mass_for_every_engine():
    """The old rule raised the tolerance to 1e-14·max κ (≥ 1 at a 1e-14 kg tip): zeros passed.
    Now such a joint (its diagonal of M below MASSLESS_RATIO of the largest) is the one
    singular-M model error, whatever the engine checked: nothing passes."""
    _, ref = tiny_tip(1e-14)
    for engine in (ZeroForward(), ref):
        with pytest.raises(ud.errors.InvalidModel, match="move no mass") as info:
            ud.crosscheck(engine, ref, samples=200, seed=1)
        assert info.value.joint == ref.joint_names[-1]


@pytest.mark.parametrize("mass", [1e-10, 1e-6])
def test_a_forward_dynamics_returning_zeros_fails_on_a_tiny_tip_arm(mass):
    """Ill-conditioned but not singular (κ up to ~1e11): zeros fail, never pass."""
    _, ref = tiny_tip(mass)
    report = ud.crosscheck(ZeroForward(), ref, samples=200, seed=1)
    assert not report.passed
    for row in report.rows:
        assert not row.passed and row.tolerance < 1 and row.max_rel == pytest.approx(1.0)


def test_every_state_ill_conditioned_is_said_loudly_and_judged_with_its_kappa():
    arm, ref = tiny_tip(1e-10)   # κ(M) ≈ 4e10 .. 1.3e11 at every state
    report = ud.crosscheck(ud.NewtonEulerDynamics(arm), ref, samples=200, seed=2)
    # exact engines agree to ~1e-14 even here (measured 2e-14): the κ-scaled rows pass
    assert report.passed
    names = [r.quantity for r in report.rows]
    assert "ddq" not in names and "FD(ID)" not in names
    for quantity in ("ddq", "FD(ID)"):
        row = report.row(quantity + ILL_SUFFIX)
        assert row.kappa > KAPPA_ILL and row.tolerance <= ILL_TOLERANCE_CAP
        assert f"200 of 200 states have κ(M) > {KAPPA_ILL:.0e}" in row.diagnosis[0]
    assert len(report.warnings) == 1 and "EVERY sampled state is ill-conditioned" in \
        report.warnings[0]
    assert report.to_text().splitlines()[1].startswith("WARNING: EVERY sampled state")
    assert "Warning:** EVERY" in report.to_markdown()
    assert report.to_dict()["warnings"] == report.warnings


def test_ill_and_well_conditioned_states_get_separate_rows():
    """κ straddles 1e8: the well-conditioned states keep the normal tolerance, so an error of
    1e-6 (100 × the ddq tolerance, within the κ-scaled one) fails there and passes apart."""
    _, ref = tiny_tip(1e-7)
    report = ud.crosscheck(ScaledForward(ref, 1e-6), ref, samples=300, seed=3)
    well, ill = report.row("ddq"), report.row("ddq" + ILL_SUFFIX)
    assert well.tolerance == DEFAULT_TOLERANCES["ddq"] and well.kappa <= KAPPA_ILL
    assert not well.passed and ill.passed and ill.kappa > KAPPA_ILL
    assert not report.passed and not report.warnings
    # the worst state indexes all sampled states: its κ is on the row's side of the threshold
    kappa = np.linalg.cond(ref.mass_matrix(np.array(report.row("ddq").worst_state["q"])))
    assert kappa <= KAPPA_ILL


def test_a_well_conditioned_robot_keeps_one_row_and_the_normal_tolerance():
    arm = ud.PlanarArm.preset("planar_3dof")
    ref = ud.PinocchioDynamics(from_text(arm.to_urdf(), geometry=False), gravity=arm.gravity)
    report = ud.crosscheck(ud.LagrangianDynamics(arm), ref, samples=100)
    assert report.passed and not report.warnings
    for quantity in ("ddq", "FD(ID)"):
        row = report.row(quantity)
        assert row.tolerance == DEFAULT_TOLERANCES[quantity] and row.kappa < KAPPA_ILL
    assert not any(r.quantity.endswith(ILL_SUFFIX) for r in report.rows)


@pytest.mark.parametrize("bad", [1, 1.0, 1.5, math.inf, math.nan, 0, -1e-3, True, "1e-3", None])
def test_a_tolerance_outside_0_1_is_refused(bad):
    _, ref = tiny_tip(1.0)
    with pytest.raises(ud.errors.InvalidInput, match=r"must be a number in \(0, 1\)"):
        ud.crosscheck(ZeroForward(), ref, samples=5, tolerances={"ddq": bad})


def test_a_relative_error_of_one_fails_with_any_tolerance_allowed():
    """Seeded random tolerances up to 1 − 1e-12: the zeros engine fails every time."""
    _, ref = tiny_tip(1.0)
    rng = np.random.default_rng(10)
    for tol in [1 - 1e-12, *rng.uniform(0.5, 1.0, 3)]:
        report = ud.crosscheck(ZeroForward(), ref, samples=20, tolerances={"ddq": tol})
        assert not report.passed and report.row("ddq").max_rel == pytest.approx(1.0)


def test_the_pass_rule_of_every_row():
    rng = np.random.default_rng(11)
    for tol, rel in zip(rng.uniform(0, 10, 50), rng.uniform(1, 100, 50), strict=True):
        assert not within(rel, tol)          # a relative error >= 1 never passes
    assert not within(math.nan, 0.5) and not within(1.0, 1.0) and within(0.5, 0.5)
    e = np.zeros((4, 2))
    r = np.ones((4, 2))
    row = compare("x", "", "", e, r, 1e9, {"q": e})   # even a (wrongly built) huge tolerance
    assert row.max_rel == 1.0 and not row.passed


def test_nothing_to_compare_is_an_error_not_a_fail():
    _, ref = tiny_tip(1.0)
    with pytest.raises(ud.errors.InvalidInput, match="nothing to compare"):
        ud.crosscheck(None, ref)
    with pytest.raises(ud.errors.EngineError, match="none of the protocol methods"):
        ud.crosscheck(object(), ref)


def test_a_report_without_required_rows_never_passes():
    empty = CrosscheckReport(engine="e", reference="r", n_dof=1, samples=1, seed=0, rows=[])
    assert not empty.passed and empty.to_text().startswith("FAIL")
    prop = Row(quantity="Mdot-2C skew", kind="property", max_abs=0.0, max_rel=0.0,
               tolerance=1e-6, passed=True)
    assert not CrosscheckReport(engine="e", reference="r", n_dof=1, samples=1, seed=0,
                                rows=[prop]).passed


def test_an_error_in_a_property_row_fails_the_check():
    """The skew property calls mass_matrix again (at q ± h·dq): an engine that returns complex
    values only there fails the report, with an ERROR row, instead of passing."""
    arm = ud.PlanarArm.preset("planar_2dof")
    ref = ud.PinocchioDynamics(from_text(arm.to_urdf(), geometry=False), gravity=arm.gravity)
    lag = ud.LagrangianDynamics(arm)
    calls = []

    class LateComplex:
        def mass_matrix(self, q):
            calls.append(1)
            M = lag.mass_matrix(q)
            return M + 1e-3j if len(calls) > 5 else M   # 5: the batch decision

        def coriolis_matrix(self, q, dq):
            return lag.coriolis_matrix(q, dq)

    report = ud.crosscheck(LateComplex(), ref, samples=20)
    row = report.row("Mdot-2C skew")
    assert row.status == "ERROR" and row.required and not report.passed
    assert "mass_matrix returned complex values" in row.diagnosis[0]
    assert report.row("M").passed


@pytest.mark.parametrize("bad, words", [
    (lambda M: M + 1j, "returned complex values"),
    (lambda M: np.where(M > 0, np.nan, M), "non-finite values"),
    (lambda M: M[..., :1], r"returned shape \(20, 3, 1\)"),
])
def test_a_reference_that_cannot_judge_is_an_error(bad, words):
    """A reference is checked like an engine: complex, non-finite or misshapen values are an
    EngineError before any row is judged against them."""
    arm = ud.PlanarArm.preset("planar_3dof")

    class BadReference(ud.LagrangianDynamics):
        def mass_matrix(self, q):
            return bad(super().mass_matrix(q))

    with pytest.raises(ud.errors.EngineError, match=f"the reference .*mass_matrix.*{words}"):
        ud.crosscheck(ud.LagrangianDynamics(arm), BadReference(arm), samples=20)
