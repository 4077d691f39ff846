"""Controllers: each law does what it says, on any engine; gains per joint or scalar."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import urdfdyn as ud

TARGET = (1.0, 0.5)


def test_zero_torque(ref2):
    assert np.array_equal(ud.controllers.zero_torque(ref2)(np.ones(2), np.ones(2), 0.0),
                          np.zeros(2))
    assert np.array_equal(ud.controllers.zero_torque(3)(None, None, 0.0), np.zeros(3))


@pytest.mark.parametrize("engine", ["ref2", "lagrangian", "newton_euler"])
def test_gravity_compensation_holds_a_pose(request, arm2, engine):
    """From rest, τ = g(q) cancels gravity: the arm stays put up to integration rounding
    (1e-9 rad over 1 s; measured ~1e-14)."""
    dyn = {"ref2": request.getfixturevalue("ref2"), "lagrangian": ud.LagrangianDynamics(arm2),
           "newton_euler": ud.NewtonEulerDynamics(arm2)}[engine]
    traj = ud.simulate(dyn, (0.5, 0.8), None, 1.0, 1e-3,
                       controller=ud.controllers.gravity_compensation(dyn))
    assert np.max(np.abs(traj.q - traj.q[0])) < 1e-9


def test_pd_gravity_reaches_its_target(ref2):
    """The article's PD + gravity (kp 50, kd 10) from q = 0, limits off: after 3 s the error is
    below 1e-4 rad (measured 2e-8: the closed loop is well damped)."""
    ctrl = ud.controllers.pd_gravity(ref2, target=TARGET, kp=50, kd=10)
    traj = ud.simulate(ref2, (0.0, 0.0), None, 3.0, 1e-3, controller=ctrl, torque_limits=None,
                       integrator="rk4")
    assert np.max(np.abs(traj.q[-1] - TARGET)) < 1e-4
    assert "PD + gravity" in ctrl.description and "kp 50" in ctrl.description
    q, dq = np.array([0.2, 0.1]), np.array([0.3, -0.4])
    expected = ref2.gravity_vector(q) + 50 * (np.array(TARGET) - q) - 10 * dq
    assert np.allclose(ctrl(q, dq, 0.0), expected, rtol=0, atol=1e-12)


def test_gains_per_joint(ref2):
    ctrl = ud.controllers.pd_gravity(ref2, target=(0.0, 0.0), kp=[10.0, 20.0], kd=[1.0, 2.0])
    q, dq = np.array([0.1, 0.1]), np.array([1.0, 1.0])
    tau = ctrl(q, dq, 0.0) - ref2.gravity_vector(q)
    assert np.allclose(tau, [-10 * 0.1 - 1.0, -20 * 0.1 - 2.0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    (dict(target=(1.0,)), "target must have 2"),
    (dict(target=TARGET, kp=[1.0, 2.0, 3.0]), "kp must have 2 entries"),
    (dict(target=TARGET, kd=-1.0), "kd must be >= 0"),
    (dict(target=TARGET, kd=np.inf), "kd must be finite"),
    (dict(target=TARGET, kp="a"), "kp must be"),
])
def test_bad_controller_arguments(ref2, kwargs, match):
    with pytest.raises(ud.errors.InvalidInput, match=match):
        ud.controllers.pd_gravity(ref2, **kwargs)


def test_computed_torque_tracks_a_min_jerk_reference(ref2, arm2):
    """Computed torque with the exact model linearises the loop. What remains is the
    zero-order hold (τ is sampled once per step): an O(dt) tracking error, 1.6e-4 rad at
    dt = 1 ms, halving with dt (measured ratio 0.50; accepted 0.4-0.6), the same with the
    Newton-Euler engine as the controller's model."""
    path = ud.controllers.min_jerk((0.0, 0.0), TARGET, 1.5)

    def worst(dyn, dt):
        ctrl = ud.controllers.computed_torque(dyn, path, path.velocity, path.acceleration,
                                              kp=100, kd=20)
        traj = ud.simulate(ref2, (0.0, 0.0), None, 2.0, dt, controller=ctrl,
                           integrator="rk4", torque_limits=None)
        return np.max(np.abs(traj.q - np.array([path(t) for t in traj.t]))), ctrl

    coarse, ctrl = worst(ref2, 1e-3)
    assert coarse < 1e-3
    fine, _ = worst(ref2, 5e-4)
    assert 0.4 < fine / coarse < 0.6
    ne, _ = worst(ud.NewtonEulerDynamics(arm2), 1e-3)
    assert abs(ne - coarse) < 1e-9
    assert "computed torque" in ctrl.description and "min-jerk" in ctrl.description


def test_computed_torque_to_a_constant_target(ref2):
    ctrl = ud.controllers.computed_torque(ref2, TARGET, kp=25, kd=10)
    traj = ud.simulate(ref2, (0.0, 0.0), None, 3.0, 1e-3, controller=ctrl, torque_limits=None)
    assert np.max(np.abs(traj.q[-1] - TARGET)) < 1e-3   # e'' + 10 e' + 25 e = 0: e(3) ~ 1e-5
    with pytest.raises(ud.errors.InvalidInput):
        ud.controllers.computed_torque(ref2, None)


def test_min_jerk_boundary_values():
    path = ud.controllers.min_jerk((0.0, 1.0), (1.0, -1.0), 2.0)
    def close(a, b):
        return np.allclose(a, b, rtol=0, atol=1e-12)  # exact up to rounding

    assert close(path(0.0), [0.0, 1.0]) and close(path(2.0), [1.0, -1.0])
    assert close(path(5.0), [1.0, -1.0]) and close(path.velocity(0.0), 0.0)
    assert close(path.velocity(2.0), 0.0) and close(path.acceleration(2.0), 0.0)
    h = 1e-6   # central difference: truncation ~1e-12, rounding ~1e-10 -> 1e-7
    assert np.allclose((path(0.7 + h) - path(0.7 - h)) / (2 * h), path.velocity(0.7), atol=1e-7)


def test_a_user_callable_is_a_controller(ref2):
    seen = []

    def mine(q, dq, t):
        seen.append(t)
        return [0.0, 0.0]

    traj = ud.simulate(ref2, (0.5, 0.8), None, 0.01, 1e-3, controller=mine)
    assert len(seen) == 11 and traj.metadata["controller"] == "mine"   # 10 steps + final sample


def test_the_registry_holds_the_cli_choices_and_the_default_gains(ref2, capsys):
    """The CLI's --controller choices and gain help are the registry's; pd_gravity and
    computed_torque without gains use the registry's defaults (the article's 50/10; 100/20)."""
    from urdfdyn.cli.main import main
    from urdfdyn.sim.controller_registry import CONTROLLERS, make_controller

    assert list(CONTROLLERS) == ["zero", "gravity", "pd", "computed-torque"]
    assert main(["simulate", "--help"]) == 0
    help_text = " ".join(capsys.readouterr().out.split())
    assert "zero, gravity, pd, computed-torque" in help_text
    assert "default 50 for pd, 100 for computed" in help_text
    assert "default 10 for pd, 20 for computed" in help_text   # argparse may wrap at "-"
    pd = make_controller("pd", ref2, target=TARGET)
    assert pd.description == ud.controllers.pd_gravity(ref2, TARGET, kp=50.0, kd=10.0).description
    assert pd.description == ud.controllers.pd_gravity(ref2, TARGET).description
    q, dq = np.array([0.2, 0.1]), np.array([0.3, -0.4])
    assert np.array_equal(pd(q, dq, 0.0),
                          ud.controllers.pd_gravity(ref2, TARGET, 50.0, 10.0)(q, dq, 0.0))
    ct = make_controller("computed_torque", ref2, target=TARGET, ramp=1.0)
    assert "kp 100, kd 20" in ct.description
    assert make_controller("zero", ref2) is None
    assert "gravity" in make_controller("gravity", ref2).description
    with pytest.raises(ud.errors.InvalidInput, match="choose one of: zero, gravity, pd"):
        make_controller("lqr", ref2)
    with pytest.raises(ud.errors.InvalidInput, match="needs a target"):
        make_controller("pd", ref2)


def test_a_new_controller_is_one_function_and_one_registry_entry(ref2, monkeypatch, capsys):
    """Registering an entry is all the CLI needs: `urdfdyn simulate --controller damp` runs it."""
    from urdfdyn.cli.main import main
    from urdfdyn.sim import controller_registry
    from urdfdyn.sim.controllers import Controller

    def damp(engine, *, kd=None, **_):
        gain = 3.0 if kd is None else kd
        return Controller(lambda q, dq, t: -gain * np.asarray(dq), "pure damping")

    monkeypatch.setitem(controller_registry.CONTROLLERS, "damp",
                        controller_registry.ControllerEntry(damp, "pure damping"))
    path = str(Path(__file__).resolve().parents[1] / "urdf" / "planar_2dof.urdf")
    code = main(["simulate", path, "--q0", "0.5,0.8", "--duration", "0.05", "--controller",
                 "damp", "--quiet"])
    assert code == 0 and "pure damping" in capsys.readouterr().out
