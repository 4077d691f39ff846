"""Derivatives: Pinocchio's analytical ones vs finite differences, the planar engines' analytic
ones vs Pinocchio, linearize, and the check of a user's (deliberately broken) derivatives.

Tolerances:
- ``EXACT = 1e-10`` (tests/support/numerics.py) between two analytic computations (planar
  engines vs Pinocchio): both are exact, so they differ by rounding only (measured ≤ 1e-13).
- ``FD = 1e-7`` against central differences with step ``FD_STEP = 1e-5`` (≈ eps^(1/3)):
  truncation h²/6·f''' and rounding eps·|f|/h are both ~1e-10 relative for arms of unit size;
  1e-7 leaves three orders of margin for the larger links and velocities drawn here.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from hypothesis import given, settings

import urdfdyn as ud
from support.gripper import gripper_urdf
from support.numerics import EXACT, rel_err, states
from support.strategies import arms, reference_for
from support.urdfgen import random_tree_urdf
from urdfdyn.check.derivative_protocol import ACCEPTED_METHODS
from urdfdyn.check.derivatives import check_derivatives
from urdfdyn.engines.derivatives import finite_differences, linearize
from urdfdyn.errors import EngineError, UnsupportedJoint
from urdfdyn.model.robot import from_text

FD = 1e-7
ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLE = str(ROOT / "examples" / "derivatives_engine.py")


def random_arm(rng: np.random.Generator, n: int, gravity: float = 9.81) -> ud.PlanarArm:
    """Masses 0.1–5 kg, lengths 0.1–2 m, inertias (0.02–0.5)·m·L², com ratios in [0, 1]."""
    links = []
    for _ in range(n):
        m, L = rng.uniform(0.1, 5.0), rng.uniform(0.1, 2.0)
        links.append(ud.Link(mass=m, length=L, inertia=rng.uniform(0.02, 0.5) * m * L * L,
                             com_ratio=rng.uniform(0.0, 1.0)))
    return ud.PlanarArm("random_arm", links, gravity=gravity)


def reference(arm: ud.PlanarArm) -> ud.PinocchioDynamics:
    return ud.PinocchioDynamics(from_text(arm.to_urdf()), gravity=arm.gravity)


def assert_fd_close(mine, fd):
    """Each matrix within FD of its central differences, relative to the largest matrix of its
    family (∂τ/∂dq of one link vanishes identically; its differences are rounding noise)."""
    for family in ((0, 1, 2), (3, 4, 5)):
        floor = max(float(np.max(np.abs(fd[k]))) for k in family)
        for k in family:
            assert rel_err(mine[k], fd[k], floor=floor) < FD, k


def fd_of(engine, q, dq, ddq):
    """Central differences of RNEA and of ABA at τ = RNEA(q, dq, ddq)."""
    tau = engine.inverse_dynamics(q, dq, ddq)
    return (finite_differences(engine, q, dq, ddq, of="rnea"),
            finite_differences(engine, q, dq, tau, of="aba"), tau)


# ---------------------------------------------------------------------------- Pinocchio vs FD
@pytest.mark.parametrize("n", range(1, 7))
def test_pinocchio_derivatives_match_finite_differences_on_planar_arms(n):
    """Planar arms have continuous joints: (cos, sin) in Pinocchio's q, derivatives in angles."""
    rng = np.random.default_rng(100 + n)
    ref = reference(random_arm(rng, n))
    assert ref.robot.nq == 2 * n   # continuous joints: the tangent is the angle
    q, dq, ddq = states(rng, n, batch=6)
    (fr, fa, tau) = fd_of(ref, q, dq, ddq)
    assert_fd_close((*ref.rnea_derivatives(q, dq, ddq), *ref.aba_derivatives(q, dq, tau)),
                    (*fr, *fa))


@pytest.mark.parametrize("seed", range(4))
def test_pinocchio_derivatives_match_finite_differences_on_spatial_trees(seed):
    """Random 3-D trees: revolute, continuous and prismatic joints, non-unit axes."""
    rng = np.random.default_rng(seed)
    ref = ud.PinocchioDynamics(from_text(random_tree_urdf(rng, n_moving=5, n_fixed=1)))
    q, dq, ddq = states(rng, ref.n_dof, batch=4)
    (fr, fa, tau) = fd_of(ref, q, dq, ddq)
    assert_fd_close((*ref.rnea_derivatives(q, dq, ddq), *ref.aba_derivatives(q, dq, tau)),
                    (*fr, *fa))


def test_floating_base_derivatives_are_in_pinocchios_tangent_convention():
    """∂τ/∂q of a floating base equals central differences along pin.integrate(q, δ)."""
    import pinocchio as pin

    rng = np.random.default_rng(7)
    ref = ud.PinocchioDynamics(from_text(random_tree_urdf(rng, 3, 0), floating_base=True))
    model, n = ref.model, ref.n_dof
    q = ref.robot.q_from_angles(rng.uniform(-1, 1, n))
    dq, ddq = rng.uniform(-1, 1, (2, n))
    dtau_dq = ref.rnea_derivatives(q, dq, ddq)[0]
    h = 1e-5   # the step of FD_STEP; the error budget of the module docstring
    fd = np.empty((n, n))
    data = model.createData()
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        plus = pin.rnea(model, data, pin.integrate(model, q, e), dq, ddq).copy()
        minus = pin.rnea(model, data, pin.integrate(model, q, -e), dq, ddq).copy()
        fd[:, j] = (plus - minus) / (2 * h)
    assert rel_err(dtau_dq, fd) < FD


def test_mimic_robots_are_refused_with_the_joint_named():
    ref = ud.PinocchioDynamics(from_text(gripper_urdf()))
    with pytest.raises(UnsupportedJoint, match="mimic") as info:
        ref.rnea_derivatives(np.zeros(ref.n_dof), np.zeros(ref.n_dof), np.zeros(ref.n_dof))
    assert info.value.joint


# ---------------------------------------------------------------------------- planar, analytic
@pytest.mark.parametrize("n", range(1, 7))
@pytest.mark.parametrize("kind", [ud.NewtonEulerDynamics, ud.LagrangianDynamics])
def test_planar_analytic_derivatives_match_pinocchio(n, kind):
    rng = np.random.default_rng(10 * n)
    for gravity in (9.81, 0.0):
        arm = random_arm(rng, n, gravity)
        ref, eng = reference(arm), kind(arm)
        q, dq, ddq = states(rng, n, batch=32)
        tau = ref.inverse_dynamics(q, dq, ddq)
        for mine, theirs in zip((*eng.rnea_derivatives(q, dq, ddq),
                                 *eng.aba_derivatives(q, dq, tau)),
                                (*ref.rnea_derivatives(q, dq, ddq),
                                 *ref.aba_derivatives(q, dq, tau)), strict=True):
            assert mine.shape == (32, n, n)
            assert rel_err(mine, theirs) < EXACT


@pytest.mark.parametrize("n", [1, 3, 6])
def test_planar_analytic_derivatives_match_their_own_finite_differences(n):
    rng = np.random.default_rng(n)
    eng = ud.NewtonEulerDynamics(random_arm(rng, n))
    q, dq, ddq = states(rng, n, batch=5)
    (fr, fa, tau) = fd_of(eng, q, dq, ddq)
    assert_fd_close((*eng.rnea_derivatives(q, dq, ddq), *eng.aba_derivatives(q, dq, tau)),
                    (*fr, *fa))


def test_derivatives_keep_the_batch_shape():
    rng = np.random.default_rng(3)
    arm = random_arm(rng, 3)
    for eng in (ud.NewtonEulerDynamics(arm), reference(arm)):
        one = eng.rnea_derivatives(np.zeros(3), np.ones(3), np.ones(3))
        assert [x.shape for x in one] == [(3, 3)] * 3
        q, dq, tau = rng.uniform(-1, 1, (3, 2, 4, 3))
        assert [x.shape for x in eng.aba_derivatives(q, dq, tau)] == [(2, 4, 3, 3)] * 3


# ---------------------------------------------------------------------------- linearize
def test_linearize_blocks_and_finite_difference_fallback():
    rng = np.random.default_rng(5)
    arm = random_arm(rng, 3)
    eng = ud.NewtonEulerDynamics(arm)
    q, dq, tau = rng.uniform(-1, 1, (3, 4, 3))
    A, B = linearize(eng, q, dq, tau)
    assert A.shape == (4, 6, 6) and B.shape == (4, 6, 3)
    assert np.array_equal(A[:, :3, :3], np.zeros((4, 3, 3)))
    assert np.array_equal(A[:, :3, 3:], np.broadcast_to(np.eye(3), (4, 3, 3)))
    assert np.array_equal(B[:, :3], np.zeros((4, 3, 3)))
    d_q, d_v, minv = eng.aba_derivatives(q, dq, tau)
    assert np.array_equal(A[:, 3:, :3], d_q) and np.array_equal(B[:, 3:], minv)
    A_fd, B_fd = linearize(eng, q, dq, tau, method="finite-differences")
    assert rel_err(A_fd, A) < FD and rel_err(B_fd, B) < FD
    ref = reference(arm)
    A_ref, B_ref = linearize(ref, q, dq, tau)
    assert rel_err(A, A_ref) < EXACT and rel_err(B, B_ref) < EXACT


def test_linearize_analytic_needs_aba_derivatives():
    tree = ud.build_engine("tree", ud.load(ROOT / "urdf" / "planar_2dof.urdf"))
    assert not callable(getattr(tree, "aba_derivatives", None))   # else pick another engine
    with pytest.raises(EngineError, match="aba_derivatives"):
        linearize(tree, np.zeros(2), np.zeros(2), np.zeros(2), method="analytic")
    A, _ = linearize(tree, np.zeros(2), np.zeros(2), np.zeros(2))   # the FD fallback
    ref = ud.PinocchioDynamics.from_urdf(ROOT / "urdf" / "planar_2dof.urdf")
    assert rel_err(A, linearize(ref, np.zeros(2), np.zeros(2), np.zeros(2))[0]) < FD


# ---------------------------------------------------------------------------- broken user code
class Wrong:
    """Derivatives from a correct engine, with one deliberate mistake chosen by ``slip``."""

    def __init__(self, engine, slip: str):
        self.engine, self.slip = engine, slip

    def rnea_derivatives(self, q, dq, ddq):
        d_q, d_v, M = self.engine.rnea_derivatives(q, dq, ddq)
        if self.slip == "sign":
            d_v = -d_v
        if self.slip == "transposed":
            d_q = np.swapaxes(d_q, -1, -2)
        if self.slip == "missing":   # ∂M/∂q·ddq left out: ∂τ/∂q at ddq = 0
            d_q = self.engine.rnea_derivatives(q, dq, np.zeros_like(ddq))[0]
        if self.slip == "entry":
            d_q = np.array(d_q)
            d_q[..., 1, 0] *= 3.0
        return d_q, d_v, M

    def dddq_dq(self, q, dq, tau):
        ddq = self.engine.forward_dynamics(q, dq, tau)
        d_q, _, M = self.rnea_derivatives(q, dq, ddq)
        return -np.linalg.solve(M, d_q)

    def linearize(self, q, dq, tau):
        A, B = linearize(self.engine, q, dq, tau)
        if self.slip == "identity":
            A = np.array(A)
            A[..., :3, 3:] = 0.0
        return A, B


@pytest.fixture(scope="module")
def arm3():
    return random_arm(np.random.default_rng(33), 3)


def report_for(arm, slip, **kw):
    return check_derivatives(Wrong(ud.NewtonEulerDynamics(arm), slip), reference(arm),
                             samples=40, **kw)


def test_correct_derivatives_pass(arm3):
    report = report_for(arm3, "none")
    assert report.passed, report.to_text()
    assert {r.quantity for r in report.rows} == {"∂τ/∂q", "∂τ/∂dq", "∂τ/∂ddq", "∂ddq/∂q",
                                                 "A", "B"}


def test_a_sign_error_is_named(arm3):
    report = report_for(arm3, "sign")
    row = report.row("∂τ/∂dq")
    assert not row.passed and "sign flipped" in " ".join(row.diagnosis)
    assert report.row("∂τ/∂q").passed


def test_a_transposed_matrix_is_named(arm3):
    report = report_for(arm3, "transposed")
    assert "transposed" in " ".join(report.row("∂τ/∂q").diagnosis)
    assert not report.row("∂ddq/∂q").passed   # dddq_dq is built from it


def test_a_missing_term_is_named_by_part_and_in_the_forward_derivative(arm3):
    report = report_for(arm3, "missing")
    text = " ".join(report.row("∂τ/∂q").diagnosis)
    assert "gravity part ∂g/∂q = ∂τ/∂q(q, 0, 0): agrees" in text
    assert "inertial part ∂(M·ddq)/∂q" in text and "WRONG" in text
    assert "velocity part ∂(C·dq)/∂q = ∂τ/∂q(q, dq, 0) − ∂g/∂q: agrees" in text
    assert "∂M/∂q·ddq term is missing" in report.row("∂ddq/∂q").diagnosis[0]


def test_a_wrong_entry_is_named_by_joints(arm3):
    report = report_for(arm3, "entry")
    names = reference(arm3).joint_names
    lines = report.row("∂τ/∂q").diagnosis
    assert any(f"∂τ[{names[1]}]/∂q[{names[0]}]: scaled by a constant factor 3" in x
               for x in lines), lines
    assert f"1 of 9 entries wrong; the worst is ∂τ[{names[1]}]/∂q[{names[0]}]" in " ".join(lines)


def test_a_wrong_linearisation_block_is_named(arm3):
    report = report_for(arm3, "identity")
    names = reference(arm3).joint_names
    text = " ".join(report.row("A").diagnosis)
    assert f"∂dq[{names[0]}]/∂dq[{names[0]}]" in text and "missing" in text
    assert report.row("B").passed


def test_joint_order_by_name(arm3):
    """A user whose joints are in reverse order passes once the order is given by name."""
    eng = ud.NewtonEulerDynamics(arm3)
    names = reference(arm3).joint_names

    class Reversed:
        def rnea_derivatives(self, q, dq, ddq):
            back = np.asarray(q)[..., ::-1], np.asarray(dq)[..., ::-1], np.asarray(ddq)[..., ::-1]
            return tuple(np.asarray(x)[..., ::-1, ::-1] for x in eng.rnea_derivatives(*back))

    assert not check_derivatives(Reversed(), reference(arm3), samples=10).passed
    report = check_derivatives(Reversed(), reference(arm3), samples=10,
                               joint_names=names[::-1])
    assert report.passed, report.to_text()


def test_a_two_tuple_skips_the_third_matrix_and_a_raising_method_is_a_row(arm3):
    eng = ud.NewtonEulerDynamics(arm3)

    class Partial:
        def rnea_derivatives(self, q, dq, ddq):
            return eng.rnea_derivatives(q, dq, ddq)[:2]

        def dddq_dtau(self, q, dq, tau):
            raise RuntimeError("not derived yet")

    report = check_derivatives(Partial(), reference(arm3), samples=5)
    assert "∂τ/∂ddq" in report.skipped and report.row("∂τ/∂q").passed
    row = report.row("∂ddq/∂τ")
    assert row.error and "not derived yet" in row.diagnosis[0]


def test_no_derivative_method_lists_the_accepted_names(arm3):
    class Nothing:
        def mass_matrix(self, q):
            return np.eye(3)

    with pytest.raises(EngineError) as info:
        check_derivatives(Nothing(), reference(arm3))
    for name in ACCEPTED_METHODS:
        assert name in str(info.value)


# ---------------------------------------------------------------------------- more shapes of use
@settings(max_examples=25, deadline=None)
@given(arm=arms(max_dof=6))
def test_property_newton_euler_derivatives_equal_pinocchios(arm):
    """Random arms n = 1..6 (hypothesis, tests/support/strategies.py), EXACT relative to the
    largest matrix of each family (∂τ/∂dq vanishes identically for one link)."""
    ref, eng = reference_for(arm), ud.NewtonEulerDynamics(arm)
    q, dq, ddq = states(np.random.default_rng(arm.n_dof), arm.n_dof, batch=8)
    tau = ref.inverse_dynamics(q, dq, ddq)
    mine = (*eng.rnea_derivatives(q, dq, ddq), *eng.aba_derivatives(q, dq, tau))
    theirs = (*ref.rnea_derivatives(q, dq, ddq), *ref.aba_derivatives(q, dq, tau))
    for family in ((0, 1, 2), (3, 4, 5)):
        floor = max(float(np.max(np.abs(theirs[k]))) for k in family)
        for k in family:
            assert rel_err(mine[k], theirs[k], floor=floor) < EXACT


def test_a_wrapped_user_engine_is_checked_through_its_own_methods(arm3):
    import importlib.util

    from urdfdyn.engines.user import wrap_engine
    spec = importlib.util.spec_from_file_location("derivatives_engine", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    ref = ud.PinocchioDynamics.from_urdf(ROOT / "urdf" / "planar_2dof.urdf")
    arm = ud.PlanarArm.preset("planar_2dof")
    wrapped = wrap_engine(module.MyDerivatives(arm), ref)
    report = check_derivatives(wrapped, ref, samples=20)
    assert report.passed and report.engine == "MyDerivatives", report.to_text()


def test_a_floating_base_is_checked_with_the_convention_said():
    rng = np.random.default_rng(8)
    ref = ud.PinocchioDynamics(from_text(random_tree_urdf(rng, 2, 0), floating_base=True))
    report = check_derivatives(ref, ref, samples=5)
    assert report.passed
    assert any("tangent convention" in w for w in report.warnings)


def test_usual_confusions_are_named(arm3):
    """C(q, dq) given as ∂τ/∂dq, and M given as M⁻¹."""
    eng = ud.LagrangianDynamics(arm3)   # its C is the Christoffel one: ∂(C·dq)/∂dq = 2C

    class Confused:
        def dtau_dv(self, q, dq, ddq):
            return eng.coriolis_matrix(q, dq)

        def dddq_dtau(self, q, dq, tau):
            return eng.mass_matrix(q)

    report = check_derivatives(Confused(), reference(arm3), samples=20)
    assert report.row("∂τ/∂dq").diagnosis[0].startswith("this is C(q, dq), not ∂τ/∂dq")
    assert report.row("∂ddq/∂τ").diagnosis[0] == "this is M, not ∂ddq/∂τ = M⁻¹"


def test_a_vanishing_derivative_is_not_failed_for_rounding():
    """∂τ/∂dq of a 2-link arm whose outer link has ~no mass and its COM on its joint is ~1e-22:
    the errors are measured against max|τ| / max|dq| (and κ(M) ≈ 7e8 splits the ∂ddq rows)."""
    links = [ud.Link(mass=2.0, length=1.0, inertia=0.2, com_ratio=0.5),
             ud.Link(mass=1e-6, length=0.5, inertia=1e-9, com_ratio=0.0)]
    arm = ud.PlanarArm("nearly_massless_tip", links)
    report = check_derivatives(ud.NewtonEulerDynamics(arm), reference(arm), samples=30)
    assert report.passed, report.to_text()
    assert report.row("∂ddq/∂dq (ill-conditioned)").passed
    engine = ud.NewtonEulerDynamics(arm)

    class OnePercentOff:
        def dtau_dq(self, q, dq, ddq):
            return 1.01 * engine.rnea_derivatives(q, dq, ddq)[0]

    wrong = check_derivatives(OnePercentOff(), reference(arm), samples=30)
    assert "scaled by a constant factor 1.01" in " ".join(wrong.row("∂τ/∂q").diagnosis)
