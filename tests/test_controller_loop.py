"""Controllers in the loop: the fast loops with a controller equal the general loop and a hand loop.

The fast loops (an integrator's ``_fast_run`` with a :class:`~urdfdyn.sim.integrator.FastLoop`)
run controlled joint-angle runs that record every step; a subclass that only calls
``super()._step`` takes the general loop (:meth:`Integrator._general_run`) with the same step
rule, so the two can be compared on any run. Both evaluate the same formulas in the same order:
states, accelerations and torques are compared bit for bit. What the fast loop derives from the
samples at the end (work, passive work: batched row dot products, the same sums as ``@``, then a
cumulative sum in step order) is compared to 1e-12 relative, allowing a BLAS that sums a row in
another order (bitwise on this machine).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import urdfdyn as ud
from support.numerics import rel_err
from urdfdyn.sim.controller_registry import make_controller
from urdfdyn.sim.controllers import Controller
from urdfdyn.sim.integrator import loop_law
from urdfdyn.sim.integrators import RK4, SemiImplicitEuler

DERIVED = 1e-12   # work and passive work: the same sums, maybe in another BLAS order (see above)
SCHEMES = {"semi_implicit_euler": SemiImplicitEuler, "rk4": RK4}


def _general(base):
    """A subclass whose step rule is its base's, so that it takes the general loop."""
    class General(base):
        def _step(self, plant, q, dq, h, q_out, dq_out):
            return super()._step(plant, q, dq, h, q_out, dq_out)
    return General()


def _assert_same_run(fast, general):
    for name in ("t", "q", "dq", "ddq", "tau", "tau_cmd", "saturated"):
        assert np.array_equal(getattr(fast, name), getattr(general, name)), name
    for name in ("work", "passive_work"):
        a, b = getattr(fast, name), getattr(general, name)
        assert np.array_equal(a, b) or rel_err(a, b, 1.0) < DERIVED, name
    assert fast.metadata == general.metadata   # step_extremes included


def _both(engine, integrator, **kwargs):
    fast = ud.simulate(engine, integrator=SCHEMES[integrator](), **kwargs)
    general = ud.simulate(engine, integrator=_general(SCHEMES[integrator]), **kwargs)
    return fast, general


def _start(n, seed):
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(-0.3, 0.3, n)
    q0[0] -= np.pi / 2   # hanging
    return q0, q0 + rng.uniform(-0.3, 0.3, n)


@pytest.mark.parametrize("integrator", SCHEMES)
@pytest.mark.parametrize("law", ["pd", "computed-torque"])
def test_fast_loop_equals_the_general_loop(ref6, integrator, law):
    """planar_6dof with the URDF's torque limits: pd at the article's gains saturates (its light
    distal joints chatter at the limits), so clipping and the saturation flags are exercised."""
    q0, target = _start(6, 1)
    ctrl = make_controller(law, ref6, q0=q0, target=target, ramp=0.5)
    fast, general = _both(ref6, integrator, q0=q0, duration=0.8, controller=ctrl)
    _assert_same_run(fast, general)
    assert "step_extremes" in fast.metadata
    if law == "pd":
        assert fast.saturated.any() and not fast.saturated.all()


def _bare_model(arm):
    """The arm's Pinocchio model built here, continuous joints read as revolute (angles)."""
    model = pin.buildModelFromXML(arm.to_urdf().replace('type="continuous"', 'type="revolute"'))
    model.gravity.linear = np.array([0.0, 0.0, -arm.gravity])
    return model, model.createData()


@pytest.mark.parametrize("integrator", SCHEMES)
@pytest.mark.parametrize("law", ["pd", "computed-torque"])
def test_a_hand_loop_of_raw_pin_calls_gives_the_same_samples(arm6, ref6, integrator, law):
    """PD + gravity (computeGeneralizedGravity) and computed torque along a min-jerk path (rnea)
    written by hand, with clip, aba and the scheme's products on (q, dq, ddq): the same samples
    to 1e-12 relative (the same formulas in the same order on a model that reads the continuous
    joints as revolute: rounding at most; bitwise here)."""
    model, data = _bare_model(arm6)
    q0, target = _start(6, 2)
    lim = np.array(ref6.limits().effort)
    h, steps, ramp = 1e-3, 500, 0.3
    stages, final = RK4().matrices(h)
    F = SemiImplicitEuler.matrix(h)
    Z, TAU = np.zeros((steps + 1, 3, 6)), np.zeros((steps + 1, 6))
    Z[0, 0] = q0
    delta = target - q0

    def torque(q, dq, t):
        if law == "pd":
            g = pin.computeGeneralizedGravity(model, data, q)
            return np.clip(g + 50.0 * (target - q) - 10.0 * dq, -lim, lim)
        x = min(max(t / ramp, 0.0), 1.0)
        qd = q0 + delta * (10 * x**3 - 15 * x**4 + 6 * x**5)
        dqd = delta * (30 * x**2 - 60 * x**3 + 30 * x**4) / ramp
        ddqd = delta * (60 * x - 180 * x**2 + 120 * x**3) / ramp**2
        ref = ddqd + 100.0 * (qd - q) + 20.0 * (dqd - dq)
        return np.clip(pin.rnea(model, data, q, dq, ref), -lim, lim)

    for k in range(steps):
        q, dq = Z[k, 0], Z[k, 1]
        TAU[k] = tau = torque(q, dq, k * h)
        Z[k, 2] = pin.aba(model, data, q, dq, tau)
        if integrator == "semi_implicit_euler":
            Z[k + 1, :2] = F @ Z[k]
            continue
        S = np.zeros((6, 6))
        S[:3] = Z[k]
        for i in range(1, 4):
            y = stages[i] @ S[:2 + i]
            S[2 + i] = pin.aba(model, data, y[0], y[1], tau)
        Z[k + 1, :2] = final @ S
    TAU[steps] = torque(Z[steps, 0], Z[steps, 1], steps * h)
    Z[steps, 2] = pin.aba(model, data, Z[steps, 0], Z[steps, 1], TAU[steps])
    ctrl = make_controller(law, ref6, q0=q0, target=target, ramp=ramp)   # default gains
    traj = ud.simulate(ref6, q0, None, steps * h, h, integrator=integrator, controller=ctrl)
    for got, want in ((traj.q, Z[:, 0]), (traj.dq, Z[:, 1]), (traj.ddq, Z[:, 2]),
                      (traj.tau, TAU)):
        assert rel_err(got, want, 1.0) < 1e-12


@pytest.mark.parametrize("integrator", SCHEMES)
def test_with_damping_friction_and_explicit_limits(ref2, integrator):
    """Passive torques at every stage and their work, clipping to limits given as numbers."""
    ctrl = ud.controllers.pd_gravity(ref2, (1.0, 0.5))
    fast, general = _both(ref2, integrator, q0=(0.0, 0.0), duration=0.6, controller=ctrl,
                          torque_limits=(8.0, 3.0),
                          damping={"damping": (0.3, 0.1), "friction": (0.05, 0.02)})
    _assert_same_run(fast, general)
    assert fast.saturated.any() and np.any(fast.passive_work != 0)


@pytest.mark.parametrize("integrator", SCHEMES)
def test_passive_torques_without_a_controller(ref2, integrator):
    fast, general = _both(ref2, integrator, q0=(0.5, 0.8), duration=0.4, damping=0.2)
    _assert_same_run(fast, general)
    assert not fast.tau.any()


@pytest.mark.parametrize("integrator", SCHEMES)
def test_record_every_is_the_every_step_run_subsampled(ref6, integrator):
    """record_every = 7 takes the general loop: its samples are the fast every-step run's rows
    (bitwise: the same step rule), its extremes those over every step."""
    q0, target = _start(6, 3)
    ctrl = make_controller("computed-torque", ref6, q0=q0, target=target, ramp=0.3)
    kwargs = dict(q0=q0, duration=0.5, controller=ctrl, integrator=integrator)
    every = ud.simulate(ref6, **kwargs)
    sparse = ud.simulate(ref6, record_every=7, **kwargs)
    rows = np.r_[np.arange(0, 500, 7), 500]
    for name in ("t", "q", "dq", "ddq", "tau", "tau_cmd", "saturated"):
        assert np.array_equal(getattr(sparse, name), getattr(every, name)[rows]), name
    assert rel_err(sparse.work, every.work[rows], 1.0) < DERIVED
    assert sparse.metadata["step_extremes"] == every.metadata["step_extremes"]


@pytest.mark.parametrize("integrator", SCHEMES)
def test_a_user_controller_is_checked_and_equal(ref2, integrator):
    """A plain function (returning a list) runs in the fast loop through the checks; a wrong
    shape is refused there with the time of the step, as in the general loop."""
    def mine(q, dq, t):
        return [3.0 * np.sin(5 * t) - dq[0], -2.0 * q[1]]

    fast, general = _both(ref2, integrator, q0=(0.2, 0.1), duration=0.3, controller=mine)
    _assert_same_run(fast, general)

    def bad(q, dq, t):
        return np.zeros(3) if t > 0.01 else np.zeros(2)

    for integ in (SCHEMES[integrator](), _general(SCHEMES[integrator])):
        with pytest.raises(ud.errors.InvalidInput, match=r"at t = 0\.011"):
            ud.simulate(ref2, (0.2, 0.1), None, 0.1, 1e-3, controller=bad, integrator=integ)


def test_the_loop_law_protocol(ref2):
    """urdfdyn's laws are called unchecked and equal their public call bitwise; a Controller
    built by a user, or a subclass overriding __call__, is called through the checks."""
    rng = np.random.default_rng(4)
    path = ud.controllers.min_jerk((0.0, 0.0), (1.0, 0.5), 1.0)
    laws = [ud.controllers.zero_torque(ref2), ud.controllers.gravity_compensation(ref2),
            ud.controllers.pd_gravity(ref2, (1.0, 0.5)),
            ud.controllers.computed_torque(ref2, path, path.velocity, path.acceleration)]
    for ctrl in laws:
        law = loop_law(ctrl, 2)
        assert law is ctrl.loop_law() is not None
        for _ in range(20):
            q, dq, t = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2), float(rng.uniform(0, 2))
            assert np.array_equal(law(q, dq, t), ctrl(q, dq, t))
            assert np.array_equal(ctrl(list(q), list(dq), t), ctrl(q, dq, t))  # public path
    user = Controller(lambda q, dq, t: -dq, "damping")
    assert user.loop_law() is None and loop_law(user, 2) is not user

    class Louder(Controller):
        def __call__(self, q, dq, t):
            return 2 * np.asarray(super().__call__(q, dq, t))

    loud = Louder(laws[2]._fn, "louder", loop=laws[2].loop_law())
    assert loud.loop_law() is None
    traj = ud.simulate(ref2, (0.0, 0.0), None, 0.05, 1e-3, controller=loud, torque_limits=None)
    q, dq = traj.q[3], traj.dq[3]
    assert np.array_equal(traj.tau[3], 2 * laws[2](q, dq, traj.t[3]))


def test_single_state_g_and_tau_are_the_protocol_values(ref6):
    """SingleState.gravity / inverse_dynamics give gravity_vector / inverse_dynamics bit for bit
    (planar_6dof's joints are continuous: the twin takes angles), new arrays per call."""
    fs = ref6.single_state()
    rng = np.random.default_rng(5)
    for _ in range(50):
        q, dq, ddq = rng.uniform(-3, 3, (3, 6))
        assert np.array_equal(fs.gravity(q), ref6.gravity_vector(q))
        assert np.array_equal(fs.inverse_dynamics(q, dq, ddq), ref6.inverse_dynamics(q, dq, ddq))
    first = fs.gravity(np.zeros(6))
    before = first.copy()
    fs.gravity(np.ones(6))
    assert np.array_equal(first, before)


def test_configurations_and_other_engines_have_no_single_state_g(arm2):
    """A floating base's single-state q is a configuration: no g of angles is offered; the hand
    engines offer none either (their controllers use the protocol methods, as before)."""
    from urdfdyn.model.robot import from_text

    floating = ud.PinocchioDynamics(from_text(arm2.to_urdf(), floating_base=True,
                                              geometry=False))
    assert floating.single_state().gravity is None
    assert floating.single_state().inverse_dynamics is None
    ne = ud.NewtonEulerDynamics(arm2)
    assert ne.single_state().gravity is None
    assert ud.controllers.pd_gravity(ne, (1.0, 0.5)).loop_law() is None


def test_a_user_engine_subclass_keeps_its_own_gravity(arm2):
    """A subclass of PinocchioDynamics overriding gravity_vector: the controller calls the
    override (the single-state path would bypass it)."""
    class Heavier(ud.PinocchioDynamics):
        def gravity_vector(self, q):
            return 2 * super().gravity_vector(q)

    from urdfdyn.model.robot import from_text

    eng = Heavier(from_text(arm2.to_urdf()), gravity=arm2.gravity)
    ctrl = ud.controllers.gravity_compensation(eng)
    q = np.array([0.3, -0.2])
    assert ctrl.loop_law() is None
    assert np.array_equal(ctrl(q, np.zeros(2), 0.0), eng.gravity_vector(q))


@pytest.mark.parametrize("integrator", SCHEMES)
def test_divergence_keeps_the_same_partial_run(ref2, integrator):
    """A controller that spins the arm past max_state (20 rad/s, finite): both loops raise at
    the same step and keep the same samples, torques, work and extremes (of the steps run up to
    the check that failed)."""
    def wild(q, dq, t):
        return np.array([60.0, 30.0])

    errors = []
    for integ in (SCHEMES[integrator](), _general(SCHEMES[integrator])):
        with pytest.raises(ud.errors.SimulationDiverged) as info:
            ud.simulate(ref2, (0.0, 0.0), None, 5.0, 1e-3, controller=wild, torque_limits=None,
                        integrator=integ, max_state=20.0)
        errors.append(info.value)
    fast, general = errors
    assert fast.step == general.step > 0
    _assert_same_run(fast.trajectory, general.trajectory)
