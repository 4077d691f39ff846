"""Simulating floating bases: configurations on their Lie group, orders, momentum, files, CLI."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.tumbling import SPIN, tumbler
from urdfdyn.cli.main import main
from urdfdyn.engines.base import Engine

INTEGRATORS = {"rk4": 4, "semi_implicit_euler": 1, "explicit_euler": 1, "implicit_midpoint": 2}


@pytest.fixture(scope="module")
def robot():
    return tumbler(geometry=True)


@pytest.fixture(scope="module")
def free(robot):
    """The tumbler's Pinocchio engine without gravity: a free-floating body."""
    return ud.PinocchioDynamics(robot, gravity=0.0)


def _final(engine, integrator, dt, duration=0.5):
    traj = ud.simulate(engine, np.zeros(engine.n_dof), SPIN, duration, dt, integrator=integrator)
    return traj.configuration[-1], traj.dq[-1]


@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
def test_observed_order_on_the_group(free, robot, integrator):
    """Each scheme keeps its order on the group (RK4 as Runge–Kutta–Munthe-Kaas: 4)."""
    import pinocchio as pin
    q_ref, v_ref = _final(free, "rk4", 0.02 / 64)   # RK4 error (1/16)^4 of the finest: negligible
    errors = []
    for dt in (0.02, 0.01, 0.005):
        q, v = _final(free, integrator, dt)
        errors.append(np.linalg.norm(np.r_[pin.difference(robot.model, q_ref, q), v - v_ref]))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # measured 4.00, 1.01-1.02, 1.00, 2.00 (the tumbling body with ω up to 4.6 rad/s); ±0.25
    # leaves room for the higher-order terms and still tells each order from the next
    assert np.all(np.abs(observed - INTEGRATORS[integrator]) < 0.25), (errors, observed)


def test_momentum_is_conserved_by_a_free_floating_rk4_run(free):
    """Linear and angular momentum about the COM stay constant with no gravity and no contact."""
    traj = ud.simulate(free, np.zeros(free.n_dof), SPIN, 2.0, 1e-3, integrator="rk4")
    audit = traj.momentum_audit()
    assert audit is not None and audit.free_floating
    omega, dt, duration = float(np.abs(traj.dq).max()), 1e-3, 2.0
    # RK4's local error is ~(ω dt)^5 per step, so over duration/dt steps ~ω T (ω dt)^4 relative
    # (ω the fastest velocity, 5.0 rad/s here: 6e-9); measured ~2e-12, so 10x the bound is a
    # generous ceiling derived from the scheme's order, not from the measurement
    bound = 10 * omega * duration * (omega * dt) ** 4
    assert audit.max_linear_rel < bound and audit.max_angular_rel < bound
    assert audit.linear_scale > 0 and audit.angular_scale > 0
    assert not audit.warnings
    assert traj.metadata["momentum_drift"]["angular_rel"] == audit.max_angular_rel
    # the audit can tell a worse integrator: semi-implicit Euler drifts orders of magnitude more
    euler = ud.simulate(free, np.zeros(free.n_dof), SPIN, 2.0, 1e-3).momentum_audit()
    assert euler is not None and euler.max_angular_rel > 1e3 * max(audit.max_angular_rel, 1e-15)


def test_joint_torques_are_internal_and_base_torques_refused(free):
    """A torque on the hinge keeps momentum (internal); one on the base is refused."""
    def hinge(q, dq, t):
        return np.array([0, 0, 0, 0, 0, 0, 0.5 * np.sin(5 * t)])
    traj = ud.simulate(free, np.zeros(7), SPIN, 0.5, 1e-3, controller=hinge, integrator="rk4")
    audit = traj.momentum_audit()
    # same derived RK4 bound as above (ω ≈ 5 rad/s): internal torques move no momentum
    assert audit is not None and audit.max_angular_rel < 10 * 5 * 0.5 * (5 * 1e-3) ** 4
    assert traj.work[-1] != 0.0   # the hinge torque did work (work uses q_k ⊖ q_{k+1})

    def pushes_base(q, dq, t):
        return np.array([1.0, 0, 0, 0, 0, 0, 0])
    with pytest.raises(ud.errors.InvalidInput, match="floating base") as info:
        ud.simulate(free, np.zeros(7), SPIN, 0.01, 1e-3, controller=pushes_base)
    assert info.value.joint == "root_joint"


def test_damping_on_the_base_is_refused(free):
    with pytest.raises(ud.errors.InvalidInput, match="floating base"):
        ud.simulate(free, np.zeros(7), SPIN, 0.01, 1e-3, damping=0.1)
    damped = ud.simulate(free, np.zeros(7), SPIN, 0.2, 1e-3, integrator="rk4",
                         damping=[0, 0, 0, 0, 0, 0, 0.1])
    assert damped.passive_work[-1] < 0     # the hinge's damping is internal: momentum kept
    # RK4 bound as above with ω ≈ 5 rad/s over 0.2 s
    assert damped.momentum_audit().max_angular_rel < 10 * 5 * 0.2 * (5e-3) ** 4


def test_the_quaternion_stays_unit_over_a_long_run(free):
    """20,000 steps of pin.integrate: the base quaternion stays unit to rounding."""
    traj = ud.simulate(free, np.zeros(7), SPIN, 20.0, 1e-3, record_every=100)
    norms = np.linalg.norm(traj.configuration[:, 3:7], axis=1)
    # pin.integrate renormalises each step: the error is rounding (measured 2.2e-16), not a
    # random walk over 20,000 steps (which would reach ~sqrt(2e4)·1e-16 ≈ 1e-14)
    assert np.max(np.abs(norms - 1.0)) < 1e-14
    hinge = np.linalg.norm(traj.configuration[:, 7:9], axis=1)   # the (cos, sin) pair: same
    assert np.max(np.abs(hinge - 1.0)) < 1e-14


SPHERE = """<robot name="ball"><link name="ball"><inertial><mass value="1"/>
  <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"""


def test_a_rotation_through_pi_is_exact():
    """A spinning ball turns by 3.5 rad (past π) exactly: the state never goes through a log."""
    import pinocchio as pin

    from urdfdyn.model.robot import from_text
    ball = from_text(SPHERE, floating_base=True, geometry=False)
    engine = ud.PinocchioDynamics(ball, gravity=0.0)
    spin = np.array([0.0, 0.0, 0.0, 1.2, -0.8, 3.2])     # |ω| = 3.53 rad/s
    traj = ud.simulate(engine, np.zeros(6), spin, 1.0, 1e-3, integrator="rk4")
    exact = np.array([pin.integrate(ball.model, pin.neutral(ball.model), t * spin)
                      for t in traj.t])
    # q and -q are one rotation (pin.integrate from neutral picks w >= 0; the steps continue
    # through w = 0 past π): compare quaternions up to that sign
    quat, ref = traj.configuration[:, 3:7], exact[:, 3:7]
    same = np.minimum(np.abs(quat - ref).max(1), np.abs(quat + ref).max(1))
    # a spherical body spins at constant body velocity: ddq = 0 and every RKMK stage's ξ is
    # parallel to dq (dexp⁻¹ = 1), so each step is exp(h·dq) exactly; 1000 steps of rounding
    # (~1e-16 each; measured 2e-15) stay below 1e-13, where the logarithm near π loses ~1e-10
    assert same.max() < 1e-13
    assert np.max(np.abs(traj.configuration[:, :3])) < 1e-13   # it spins in place
    assert np.linalg.norm(spin[3:]) > np.pi   # it did pass a rotation of π


def test_gravity_changes_the_linear_momentum_by_m_g_t(robot):
    """Under gravity the linear momentum grows by m g t exactly, the angular one stays."""
    engine = ud.PinocchioDynamics(robot)
    traj = ud.simulate(engine, np.zeros(7), SPIN, 0.5, 1e-3, integrator="rk4")
    audit = traj.momentum_audit()
    assert audit is not None and audit.gravity == pytest.approx(9.81) and not audit.free_floating
    # RK4 integrates the linear-in-time momentum exactly up to rounding, the angular one to the
    # derived bound above (ω ≈ 5 rad/s over 0.5 s)
    assert audit.max_linear_rel < 1e-10
    assert audit.max_angular_rel < 10 * 5 * 0.5 * (5e-3) ** 4
    assert traj.metadata["floating_base"] is True and traj.metadata["gravity"] == 9.81


def test_q0_as_angles_or_configuration(free, robot):
    """q0 may be nv joint angles (the base as a tangent from neutral) or nq configuration."""
    angles = np.array([0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 0.4])
    config = robot.q_from_angles(angles)
    a = ud.simulate(free, angles, SPIN, 0.05, 1e-3)
    b = ud.simulate(free, config, SPIN, 0.05, 1e-3)
    # the same start (q_from_angles is what simulate applies to angles): bit-identical runs
    assert np.array_equal(a.configuration, b.configuration)
    assert np.allclose(a.configuration[0, :3], [0.1, 0.2, 0.3], rtol=0, atol=1e-15)
    bad = config.copy()
    bad[3:7] = [0, 0, 0, 2.0]
    with pytest.raises(ud.errors.InvalidInput, match="not unit"):
        ud.simulate(free, bad, SPIN, 0.05, 1e-3)


class AnglesOnly(Engine):
    """A user's engine that takes joint angles only (accepts_configuration False)."""

    name = "angles-only"

    def __init__(self, ref):
        self.ref, self.n_dof, self.joint_names = ref, ref.n_dof, ref.joint_names
        self.robot = ref.robot

    def _angles(self, q):
        assert np.shape(q)[-1] == self.n_dof   # never a configuration
        return q

    def mass_matrix(self, q):
        return self.ref.mass_matrix(self._angles(q))

    def coriolis_matrix(self, q, dq):
        return self.ref.coriolis_matrix(self._angles(q), dq)

    def gravity_vector(self, q):
        return self.ref.gravity_vector(self._angles(q))

    def forward_dynamics(self, q, dq, tau):
        return self.ref.forward_dynamics(self._angles(q), dq, tau)

    def kinetic_energy(self, q, dq):
        return self.ref.kinetic_energy(self._angles(q), dq)

    def potential_energy(self, q):
        return self.ref.potential_energy(self._angles(q))


@pytest.mark.parametrize("integrator", ["rk4", "implicit_midpoint"])
def test_an_engine_of_angles_gets_angles(free, integrator):
    """The plant converts configurations to angles for an engine without accepts_configuration."""
    mine = ud.simulate(AnglesOnly(free), np.zeros(7), SPIN, 0.2, 1e-3, integrator=integrator)
    ref = ud.simulate(free, np.zeros(7), SPIN, 0.2, 1e-3, integrator=integrator)
    # the angles round-trip log/exp of the base (~1e-15 away from a rotation of π) at each call
    assert np.max(np.abs(mine.configuration - ref.configuration)) < 1e-9
    assert np.allclose(mine.total_energy, ref.total_energy, rtol=1e-9, atol=0)


def test_configuration_round_trips_through_a_file(free, tmp_path):
    traj = ud.simulate(free, np.zeros(7), SPIN, 0.1, 1e-3, integrator="rk4")
    path = traj.save(tmp_path / "flight.npz")
    back = ud.Trajectory.load(path)
    assert np.array_equal(back.configuration, traj.configuration)
    assert np.array_equal(back.momentum, traj.momentum)
    assert np.array_equal(back.q, traj.q)
    before, after = traj.momentum_audit(), back.momentum_audit()
    assert before is not None and after is not None
    assert after.max_angular == before.max_angular and after.max_linear == before.max_linear
    assert back.metadata["floating_base"] is True and back.metadata["gravity"] == 0.0


def test_a_bad_configuration_member_is_refused(free, tmp_path):
    traj = ud.simulate(free, np.zeros(7), SPIN, 0.01, 1e-3)
    assert traj.total_energy.shape == (len(traj),)   # computed (and cached) from the real one
    traj.configuration = np.zeros((len(traj), 3))   # fewer numbers than nv: not a configuration
    path = traj.save(tmp_path / "bad.npz")
    with pytest.raises(ud.errors.InvalidTrajectory, match="configuration"):
        ud.Trajectory.load(path)


def test_fixed_base_runs_have_no_configuration(tmp_path):
    robot = ud.load("urdf/planar_2dof.urdf", geometry=False)
    traj = ud.simulate(ud.PinocchioDynamics(robot), [0.5, 0.8], None, 0.05, 1e-3)
    assert traj.configuration is None and traj.momentum is None
    assert traj.momentum_audit() is None and traj.metadata["floating_base"] is False
    back = ud.Trajectory.load(traj.save(tmp_path / "arm.npz"))
    assert back.configuration is None and back.momentum is None


def test_playback_moves_the_base(free, robot):
    """Frames come from the configurations: the root link's geometry moves and turns."""
    from urdfdyn.viz.frames import build_frames
    traj = ud.simulate(free, np.zeros(7), SPIN, 1.0, 1e-3, integrator="rk4")
    frames = build_frames(robot, traj, fps=30)
    body = [i for i, g in enumerate(frames.node_geometry)
            if robot.visual_model.geometryObjects[int(g)].parentJoint == 1]   # the free flyer
    assert body and all(i in frames.moving_nodes() for i in body)
    first, last = frames.transforms[0, body[0]], frames.transforms[-1, body[0]]
    # the last frame is the last configuration's pose (1 s at 30 fps is a whole frame count)
    import pinocchio as pin
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, traj.configuration[-1])
    vdata = pin.GeometryData(robot.visual_model)
    pin.updateGeometryPlacements(robot.model, data, robot.visual_model, vdata)
    assert np.allclose(last, vdata.oMg[int(frames.node_geometry[body[0]])].homogeneous,
                       rtol=0, atol=1e-12)   # the same forward kinematics: rounding only
    assert np.linalg.norm(first[:3, :3] - last[:3, :3]) > 0.1   # it turned


def _cli(argv):
    """``urdfdyn`` with ``argv``; its exit code."""
    return main([str(a) for a in argv])


def test_cli_free_floating_run_and_playback(tmp_path, capsys):
    npz, html, page = tmp_path / "flight.npz", tmp_path / "flight.html", tmp_path / "play.html"
    dq0 = ",".join(["0"] * 3 + ["1", "2", "0.5"] + ["0"] * 12)
    code = _cli(["simulate", "anymal", "--duration", "0.05", "--gravity", "0", "--dq0", dq0,
                 "--integrator", "rk4", "-o", npz, "--html", html, "--quiet"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "momentum: max |p(t) - p(0)|" in out and "final base: position" in out
    back = ud.Trajectory.load(npz)
    assert back.configuration is not None and back.configuration.shape[1] == 19
    assert back.metadata["floating_base"] is True and back.metadata["gravity"] == 0.0
    assert html.stat().st_size > 0
    assert _cli(["play", npz, "--html", page]) == 0   # the floating base from the recording
    capsys.readouterr()
    # told otherwise, play builds a fixed-base anymal: its 18 angles do not fit 12 joints
    assert _cli(["play", npz, "--fixed-base", "--html", page]) == 2
    err = capsys.readouterr().err
    assert "recorded with a floating base" in err and "drop --fixed-base" in err


def test_cli_controllers_need_a_welded_base(capsys):
    assert _cli(["simulate", "talos", "--controller", "gravity", "--duration", "0.01"]) == 2
    err = capsys.readouterr().err
    assert "floating base" in err and "--fixed-base" in err
    assert _cli(["simulate", "talos", "--fixed-base", "--controller", "gravity",
                 "--duration", "0.02", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "gravity compensation" in out and "final base" not in out


def test_cli_gravity_option(capsys):
    assert _cli(["simulate", "urdf/planar_2dof.urdf", "--gravity", "-1"]) == 2
    assert "--gravity" in capsys.readouterr().err
    assert _cli(["simulate", "urdf/planar_2dof.urdf", "--engine", "lagrangian", "--gravity", "3",
                 "--duration", "0.01"]) == 2
    assert "--engine pinocchio or tree" in capsys.readouterr().err
    assert _cli(["simulate", "urdf/planar_2dof.urdf", "--gravity", "0", "--q0", "0.5,0.5",
                 "--duration", "0.05", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "final q: 0.5 rad, 0.5 rad" in out   # no gravity, at rest: nothing moves
