"""Mimic joints, coupled (the default) and independent: load, engines, lint, viewer, CLI.

The gripper (tests/support/gripper.py) has a prismatic master ``finger``, a prismatic mimic
(multiplier −1.5, offset 0.01 m) and a revolute mimic of the prismatic finger (20 rad/m,
−0.1 rad), on a revolute shoulder and a continuous wrist.

Tolerances: the tree engine and Pinocchio are both exact recursive algorithms in float64, so
they differ by rounding only (measured ≤ 1e-15 relative); ``EXACT`` = 1e-10 relative to the
quantity's magnitude is the issue's bound. ddq goes through a solve with M (condition number of
this M ~1e3), still far below 1e-10. Kinematic identities (a joint's displacement, a geometry's
pose) are compared to 1e-12 m: forward kinematics rounds at ~1e-16 on a 1 m scale.
"""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.gripper import COUPLED_JOINTS, INDEPENDENT_JOINTS, MIMICS, gripper_urdf
from support.numerics import EXACT, rel_err
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidInput, InvalidUrdf
from urdfdyn.lint.inspect import inspect_urdf, lint_urdf
from urdfdyn.model.fidelity import find_difference
from urdfdyn.model.robot import from_text
from urdfdyn.model.urdf_text import parse_urdf_text

KINEMATIC_TOL = 1e-12   # [m] forward kinematics rounding on a 1 m scale (module docstring)


@pytest.fixture(scope="module")
def gripper_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("gripper") / "gripper.urdf"
    path.write_text(gripper_urdf())
    return path


@pytest.fixture(scope="module")
def robots(gripper_path):
    return {mode: ud.load(gripper_path, mimic=mode) for mode in ("coupled", "independent")}


def _coupling_matrix(names_full, names):
    """G (n_full, n) and offset (n_full,) from MIMICS, built here independently of the code."""
    G, offset = np.zeros((len(names_full), len(names))), np.zeros(len(names_full))
    for i, name in enumerate(names_full):
        if name in MIMICS:
            master, factor, shift = MIMICS[name]
            G[i, names.index(master)], offset[i] = factor, shift
        else:
            G[i, names.index(name)] = 1.0
    return G, offset


# ------------------------------------------------------------------ the model
def test_coupled_and_independent_sizes_and_names(robots):
    coupled, free = robots["coupled"], robots["independent"]
    assert (coupled.mimic, free.mimic) == ("coupled", "independent")
    assert coupled.joint_names == coupled.dof_names == COUPLED_JOINTS
    assert free.joint_names == free.dof_names == INDEPENDENT_JOINTS
    assert (coupled.nv, coupled.nq) == (3, 4) and (free.nv, free.nq) == (5, 6)
    assert coupled.velocity_units == ("rad", "rad", "m")
    assert coupled.is_fixed_base   # mimic joints are no "general" joints
    found = {m.name: (m.master, m.multiplier, m.offset) for m in coupled.mimic_joints}
    assert found == MIMICS and free.mimic_joints == ()
    q = np.array([0.3, -1.0, 0.02])
    assert np.allclose(coupled.angles_from_q(coupled.q_from_angles(q)), q, atol=1e-15)


def test_the_mimic_joints_move_with_their_master(robots):
    """Forward kinematics of the coupled model: each mimic joint is displaced by m·q + o."""
    import pinocchio as pin

    robot = robots["coupled"]
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(3)
    for _ in range(5):
        angles = rng.uniform(-1, 1, robot.nv)
        pin.forwardKinematics(model, data, robot.q_from_angles(angles))
        finger = angles[COUPLED_JOINTS.index("finger")]
        for name, (_, factor, shift) in MIMICS.items():
            jid = model.getJointId(name)
            value = factor * finger + shift
            placement = model.jointPlacements[jid]
            motion = data.liMi[jid]            # parent joint frame -> this joint's frame
            if name == "finger_mimic":         # prismatic along y of its origin frame
                expected = placement.translation + placement.rotation @ np.array([0, value, 0])
                assert np.max(np.abs(motion.translation - expected)) < KINEMATIC_TOL
            else:                              # revolute about x of its origin frame
                c, s = np.cos(value), np.sin(value)
                rot = placement.rotation @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
                assert np.max(np.abs(motion.rotation - rot)) < KINEMATIC_TOL


def test_pinocchio_coupled_equals_the_projected_independent_model(robots):
    """M = Gᵀ M_full G, C = Gᵀ C_full G, τ = Gᵀ τ_full, energies of the full state, ddq
    through the solve: Pinocchio's coupled model (with urdfdyn's replacements of the
    algorithms Pinocchio lacks for mimic joints) against its independent model."""
    coupled = ud.PinocchioDynamics(robots["coupled"])
    free = ud.PinocchioDynamics(robots["independent"])
    G, offset = _coupling_matrix(INDEPENDENT_JOINTS, COUPLED_JOINTS)
    rng = np.random.default_rng(7)
    q, dq, ddq = (rng.uniform(-1, 1, (12, 3)) for _ in range(3))
    qf, dqf, ddqf = q @ G.T + offset, dq @ G.T, ddq @ G.T
    assert rel_err(coupled.mass_matrix(q), G.T @ free.mass_matrix(qf) @ G) < EXACT
    assert rel_err(coupled.coriolis_matrix(q, dq),
                   G.T @ free.coriolis_matrix(qf, dqf) @ G) < EXACT
    tau = coupled.inverse_dynamics(q, dq, ddq)
    assert rel_err(tau, free.inverse_dynamics(qf, dqf, ddqf) @ G) < EXACT
    assert rel_err(coupled.gravity_vector(q), free.gravity_vector(qf) @ G) < EXACT
    assert rel_err(coupled.kinetic_energy(q, dq), free.kinetic_energy(qf, dqf)) < EXACT
    assert rel_err(coupled.potential_energy(q), free.potential_energy(qf)) < EXACT
    assert rel_err(coupled.forward_dynamics(q, dq, tau), ddq) < EXACT
    # C·dq = bias − g: Pinocchio's own computeCoriolisMatrix of a mimic model breaks this
    cdq = np.einsum("bij,bj->bi", coupled.coriolis_matrix(q, dq), dq)
    assert rel_err(cdq, coupled.bias_forces(q, dq) - coupled.gravity_vector(q)) < EXACT
    one = coupled.single_state()   # what simulate calls: the same values, one state
    assert rel_err(one.forward_dynamics(q[0], dq[0], tau[0]), ddq[0]) < EXACT
    assert rel_err(one.mass_matrix(q[0]), coupled.mass_matrix(q[0])) < EXACT
    C = coupled.coriolis_matrix(q[0], dq[0])
    assert rel_err(one.momentum_rate(q[0], dq[0], tau[0]),
                   tau[0] - coupled.gravity_vector(q[0]) + C.T @ dq[0]) < EXACT
    ke, pe = one.energies(q, dq)
    assert rel_err(ke, coupled.kinetic_energy(q, dq)) < EXACT
    assert rel_err(pe, coupled.potential_energy(q)) < EXACT


@pytest.mark.parametrize("mode", ["coupled", "independent"])
def test_tree_engine_matches_pinocchio(robots, mode):
    robot = robots[mode]
    tree, ref = ud.build_engine("tree", robot), ud.PinocchioDynamics(robot)
    assert tree.joint_names == ref.joint_names and tree.n_dof == robot.nv
    assert (type(tree).__name__ == "CoupledTreeDynamics") == (mode == "coupled")
    rng = np.random.default_rng(11)
    n = robot.nv
    q, dq, ddq, tau = (rng.uniform(-1, 1, (20, n)) for _ in range(4))
    for method, args in (("mass_matrix", (q,)), ("coriolis_matrix", (q, dq)),
                         ("gravity_vector", (q,)), ("inverse_dynamics", (q, dq, ddq)),
                         ("bias_forces", (q, dq)), ("forward_dynamics", (q, dq, tau)),
                         ("kinetic_energy", (q, dq)), ("potential_energy", (q,))):
        assert rel_err(getattr(tree, method)(*args), getattr(ref, method)(*args)) < EXACT, method
    for key in ("lower", "upper", "velocity", "effort", "damping"):
        assert np.array_equal(getattr(tree.limits(), key), getattr(ref.limits(), key)), key
    assert tree.identity.joint_units == ref.identity.joint_units


# ------------------------------------------------------------------ bad values
@pytest.mark.parametrize("thumb,words", [
    ('<mimic joint="nope"/>', "'nope', which is not defined"),
    ('<mimic joint="finger_mimic"/>', "itself a mimic joint"),
    ('<mimic joint="wrist"/>', "Pinocchio couples revolute and prismatic joints only"),
    ('<mimic joint="thumb"/>', "mimics itself"),
])
def test_mimics_pinocchio_cannot_couple_are_refused_with_joint_and_line(thumb, words):
    text = gripper_urdf(thumb=thumb)
    with pytest.raises(InvalidUrdf, match="bad-mimic") as info:
        from_text(text, geometry=False)
    assert words in str(info.value) and info.value.joint == "thumb"
    assert info.value.line == next(i for i, line in enumerate(text.splitlines(), 1)
                                   if thumb in line)
    assert from_text(text, geometry=False, mimic="independent").nv == 5


def _line_of(text, needle):
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize("mode", ["coupled", "independent"])
def test_a_mimic_without_joint_or_of_a_missing_joint_says_so(mode):
    """No ``joint=``: the attribute is named missing (not "mimics joint None"); a missing
    master: a did-you-mean from the joint names, else the moving joints listed."""
    cases = (('<mimic multiplier="2"/>', "<mimic> has no joint attribute", "None"),
             ('<mimic joint="fingr"/>', "did you mean 'finger'?", "joints:"),
             ('<mimic joint="qqqq"/>', "(joints: shoulder, wrist, finger, finger_mimic)",
              "did you mean"))
    for thumb, words, absent in cases:
        text = gripper_urdf(thumb=thumb)
        report = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False, mimic=mode)
        found = [f for f in report.errors if f.code == "bad-mimic"]
        assert len(found) == 1 and found[0].joint == "thumb", thumb
        assert words in found[0].message and absent not in found[0].message, found[0].message
        assert found[0].line == _line_of(text, thumb)
        if mode == "coupled":   # load() refuses it with the same message
            with pytest.raises(InvalidUrdf, match="bad-mimic") as info:
                from_text(text, geometry=False)
            assert words in str(info.value) and info.value.line == found[0].line


def test_a_mimic_on_a_fixed_joint_is_a_warning_that_it_is_ignored():
    tag = '<mimic joint="finger" multiplier="2"/>'
    text = gripper_urdf().replace('<origin xyz="0 0 0.06"/>', f'<origin xyz="0 0 0.06"/>{tag}')
    for mode in ("coupled", "independent"):
        report = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False, mimic=mode)
        found = [f for f in report.findings if f.joint == "tip"]
        assert [(f.severity, f.code) for f in found] == [("warning", "mimic-joint")]
        assert "ignored" in found[0].message and found[0].line == _line_of(text, tag)
        assert report.dof == (3 if mode == "coupled" else 5)   # the tip adds nothing
    assert from_text(text, geometry=False).nv == 3


def test_the_inspect_header_claims_no_coupling_that_fails():
    """A mimic Pinocchio cannot couple: the header counts the joints free (the only way the
    robot loads) and says why, instead of "(2 mimic joints coupled)"."""
    text = gripper_urdf(thumb='<mimic joint="finger_mimic"/>')   # a chain: not couplable
    report = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False)
    header = report.to_text(quiet=True).splitlines()[0]
    assert report.coupling_refused and "coupled" not in header.replace("not coupled", "")
    assert "5 DOF (2 mimic joints not coupled" in header and "--mimic independent" in header
    assert report.dof == from_text(text, geometry=False, mimic="independent").nv == 5
    good = lint_urdf(parse_urdf_text(gripper_urdf()), parsers=False, meshes=False)
    assert not good.coupling_refused and "3 DOF (2 mimic joints coupled)" in good.to_text()


def test_a_mimic_before_its_master_in_pinocchio_order_is_refused():
    # children of the palm by name: "finger" < "finger_mimic" < "thumb"; the finger mimicking
    # the thumb comes first, which Pinocchio cannot couple
    text = gripper_urdf(thumb="", finger_mimic='<mimic joint="thumb" multiplier="0.1"/>')
    with pytest.raises(InvalidUrdf, match="comes after it") as info:
        from_text(text, geometry=False)
    assert info.value.joint == "finger_mimic"


def test_the_tree_engine_refuses_what_it_cannot_couple():
    from urdfdyn.engines.tree import TreeDynamics

    chain = parse_urdf_text(gripper_urdf(thumb='<mimic joint="finger_mimic"/>'))
    with pytest.raises(InvalidUrdf, match="itself a mimic joint") as info:
        TreeDynamics(chain)                     # UrdfText: not screened by load()
    assert info.value.joint == "thumb"
    assert TreeDynamics(chain, mimic="independent").n_dof == 5
    for call in (lambda: TreeDynamics(chain), lambda: TreeDynamics(chain, mimic="coupled")):
        with pytest.raises(InvalidUrdf, match="itself a mimic joint"):
            call()


def test_unknown_mimic_choice(gripper_path):
    for call in (lambda: ud.load(gripper_path, mimic="yes"),
                 lambda: inspect_urdf(gripper_path, mimic="coupl")):
        with pytest.raises(InvalidInput, match="'coupled', 'independent'"):
            call()


def test_fidelity_compares_the_mimic_coupling():
    import pinocchio as pin

    urdf = parse_urdf_text(gripper_urdf())
    report = lint_urdf(urdf, parsers=False, meshes=False)
    good = pin.buildModelFromXML(urdf.text, mimic=True)
    assert find_difference(good, urdf, report) is None
    other = gripper_urdf(finger_mimic='<mimic joint="finger" multiplier="-1.4" offset="0.01"/>')
    found = find_difference(pin.buildModelFromXML(other, mimic=True), urdf, report)
    assert found is not None and found.joint == "finger_mimic" and "multiplier" in found.message
    found = find_difference(pin.buildModelFromXML(urdf.text), urdf, report)   # not coupled
    assert found is not None and found.joint == "finger_mimic" and "mimic 'finger'" in found.message
    free = lint_urdf(urdf, parsers=False, meshes=False, mimic="independent")
    assert find_difference(pin.buildModelFromXML(urdf.text), urdf, free) is None


# ------------------------------------------------------------------ lint, viewer, CLI
def test_lint_follows_the_choice(gripper_path):
    coupled, free = (inspect_urdf(gripper_path, mimic=m) for m in ("coupled", "independent"))
    assert (coupled.dof, free.dof) == (3, 5)
    sev = {m: [f.severity for f in r.findings if f.code == "mimic-joint"]
           for m, r in (("coupled", coupled), ("independent", free))}
    assert sev == {"coupled": ["info", "info"], "independent": ["warning", "warning"]}
    assert "3 DOF (2 mimic joints coupled)" in coupled.to_text()
    assert "5 DOF (2 mimic joints independent)" in free.to_text()


def test_a_massless_mimic_link_is_no_singular_row_when_coupled():
    """The thumb's link without <inertial>: a zero row of M when the thumb is free (an error),
    only a warning when it is coupled (it has no row; M stays regular)."""
    text = gripper_urdf(thumb_mass=0)
    urdf = parse_urdf_text(text)
    free = lint_urdf(urdf, parsers=False, meshes=False, mimic="independent")
    coupled = lint_urdf(urdf, parsers=False, meshes=False)
    assert [f.joint for f in free.errors if f.code == "no-inertial"] == ["thumb"]
    assert [(f.severity, f.code) for f in coupled.findings if f.joint == "thumb"
            and f.code != "mimic-joint"] == [("warning", "no-inertial")]
    engine = ud.PinocchioDynamics(from_text(text, geometry=False))
    assert np.all(np.isfinite(engine.forward_dynamics(np.zeros(3), np.zeros(3), np.zeros(3))))


def test_the_viewer_moves_a_mimic_joint_with_its_master(robots):
    """Frames from the coupled configuration: a finger trajectory moves the mimic finger's
    geometry exactly where the independent model puts it at q_full = G q + o."""
    import pinocchio as pin

    from urdfdyn.viz import build_frames

    coupled, free = robots["coupled"], robots["independent"]
    t = np.linspace(0.0, 1.0, 11)
    q = np.zeros((len(t), 3))
    q[:, COUPLED_JOINTS.index("finger")] = 0.04 * t      # only the master moves
    frames = build_frames(coupled, (t, q), fps=10)
    names = [g.name for g in coupled.visual_model.geometryObjects]
    mimic_node = next(i for i, n in enumerate(names) if n.startswith("finger_r"))
    assert mimic_node in frames.moving_nodes()
    G, offset = _coupling_matrix(INDEPENDENT_JOINTS, COUPLED_JOINTS)
    data, vdata = free.model.createData(), pin.GeometryData(free.visual_model)
    for k, angles in enumerate(q):
        pin.forwardKinematics(free.model, data, free.q_from_angles(G @ angles + offset))
        pin.updateGeometryPlacements(free.model, data, free.visual_model, vdata)
        expected = vdata.oMg[mimic_node].homogeneous
        assert np.max(np.abs(frames.transforms[k, mimic_node] - expected)) < KINEMATIC_TOL


@pytest.mark.parametrize("mode,dof", [("coupled", 3), ("independent", 5)])
def test_check_passes_both_ways(capsys, gripper_path, mode, dof):
    code = main(["check", str(gripper_path), "--engine", "tree", "--mimic", mode,
                 "--samples", "50"])
    out = capsys.readouterr().out
    assert code == 0 and f"PASS: tree vs pinocchio, {dof} DOF" in out


def test_inspect_output_differs(capsys, gripper_path):
    outs = {}
    for mode in ("coupled", "independent"):
        assert main(["inspect", str(gripper_path), "--quiet", "--mimic", mode]) == 0
        outs[mode] = capsys.readouterr().out
    assert "3 DOF (2 mimic joints coupled)" in outs["coupled"]
    assert "warn  mimic-joint" not in outs["coupled"]
    assert "5 DOF (2 mimic joints independent)" in outs["independent"]
    assert "warn  mimic-joint (joint thumb" in outs["independent"]


@pytest.mark.parametrize("mode,dof", [("coupled", 3), ("independent", 5)])
def test_simulate_records_the_choice_and_play_follows_it(tmp_path, gripper_path, capsys, mode,
                                                         dof):
    out, page = tmp_path / "run.npz", tmp_path / "run.html"
    assert main(["simulate", str(gripper_path), "--duration", "0.02", "--dt", "0.001",
                 "--mimic", mode, "-o", str(out), "--quiet"]) == 0
    traj = ud.Trajectory.load(out)
    assert traj.metadata["mimic"] == mode and traj.q.shape[1] == dof
    # play reloads the robot as simulated (its nv must match the recorded q)
    assert main(["play", str(out), "--html", str(page)]) == 0 and page.stat().st_size > 0
