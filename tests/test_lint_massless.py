"""A joint that moves no mass: lint's error and the engines' InvalidModel name the same joint.

The class: a revolute joint whose subtree has mass only as point masses on its axis (no inertia
about the axis), a prismatic joint with no mass below it. The diagonal of M that lint computes
from the URDF numbers is checked against Pinocchio's CRBA on random trees.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import urdfdyn as ud
from support.urdfgen import random_tree_urdf
from urdfdyn.engines.registry import build_engine
from urdfdyn.lint.context import LintContext
from urdfdyn.lint.inspect import lint_urdf
from urdfdyn.lint.registry import ordered
from urdfdyn.lint.rules_tree import diagonal_of_m
from urdfdyn.model.robot import from_text
from urdfdyn.model.urdf_text import parse_urdf_text

POINT = '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>'
BODY = '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'


def arm(elbow_axis="1 0 0", tip_com="0.2 0 0", elbow_type="continuous", extra=""):
    """Shoulder (y axis) -> upper (a body) -> elbow -> tip (a point mass at ``tip_com``)."""
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' \
        if elbow_type == "prismatic" else ""
    return f"""<robot name="point_on_axis">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>{BODY}</inertial></link>
  <link name="tip"><inertial><origin xyz="{tip_com}"/><mass value="0.5"/>{POINT}</inertial>
  </link>{extra}
  <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="elbow" type="{elbow_type}"><parent link="upper"/><child link="tip"/>
    <origin xyz="0.4 0 0"/><axis xyz="{elbow_axis}"/>{limit}</joint>
</robot>"""


def lint(text):
    return lint_urdf(parse_urdf_text(text), parsers=False, meshes=False)


def massless(report, severity="error"):
    return [f for f in report.findings if f.code == "massless-subtree" and f.severity == severity]


def test_point_masses_on_the_axis_move_nothing_and_every_engine_names_the_same_joint():
    text = arm()
    (f,) = massless(lint(text))
    assert f.joint == "elbow" and "a point mass on the axis" in f.message and "0.5 kg" in f.message
    robot = from_text(text, geometry=False)
    for name in ("pinocchio", "tree"):
        engine = build_engine(name, robot)
        with pytest.raises(ud.errors.InvalidModel, match="elbow") as info:
            engine.forward_dynamics([0.1, 0.2], [0.0, 0.0], [0.0, 0.0])
        assert info.value.joint == f.joint, name


def test_the_cli_inspect_exits_1_on_it(tmp_path, capsys):
    from urdfdyn.cli.main import main
    path = tmp_path / "a.urdf"
    path.write_text(arm())
    assert main(["inspect", str(path), "--quiet"]) == 1
    assert "massless-subtree (link tip, joint elbow" in capsys.readouterr().out


@pytest.mark.parametrize("axis", ["1 0 0", "-2 0 0"])
def test_on_axis_whatever_the_axis_sign_or_length(axis):
    assert [f.joint for f in massless(lint(arm(elbow_axis=axis)))] == ["elbow"]


def test_a_millimetre_off_the_axis_moves_mass():
    """0.5 kg at 1 mm: 5e-7 kg·m², far above 1e-12 of the largest diagonal entry (~0.2)."""
    report = lint(arm(tip_com="0.2 0.001 0"))
    assert massless(report) == [] and massless(report, "warning") == []


def test_a_prismatic_joint_moves_a_point_mass_but_not_nothing():
    assert massless(lint(arm(elbow_type="prismatic"))) == []
    empty = arm(elbow_type="prismatic").replace('<mass value="0.5"/>', '<mass value="0"/>')
    (f,) = massless(lint(empty))
    assert f.joint == "elbow" and "no mass" in f.message


def test_on_the_axis_at_q0_only_is_a_warning():
    """A wrist between elbow and tip moves the point mass off the elbow axis except at q = 0."""
    text = arm().replace('<child link="tip"/>', '<child link="hand"/>')
    text = text.replace("</robot>", f"""  <link name="hand">
    <inertial><mass value="0"/>{POINT}</inertial></link>
  <joint name="wrist" type="continuous"><parent link="hand"/><child link="tip"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>""").replace('<origin xyz="0.2 0 0"/><mass value="0.5"/>',
                     '<origin xyz="0.1 0 0"/><mass value="0.5"/>')
    report = lint(text)
    assert massless(report) == []
    (f,) = massless(report, "warning")
    assert f.joint == "elbow" and "at q = 0" in f.message


@pytest.mark.parametrize("seed", range(12))
def test_the_diagonal_of_m_from_the_urdf_is_pinocchios(seed):
    """At q = 0; tolerance 1e-10 relative: the same float64 sums in another order (~1e-14 seen)."""
    rng = np.random.default_rng(seed)
    text = random_tree_urdf(rng, int(rng.integers(1, 7)), int(rng.integers(0, 3)))
    ctx = LintContext.of(parse_urdf_text(text))
    for rule in ordered():
        if rule.needs is None:
            rule.check(ctx)
    assert ctx.tree is not None
    values, _ = diagonal_of_m(ctx, ctx.tree)
    model = pin.buildModelFromXML(text)
    M = pin.crba(model, model.createData(), pin.neutral(model))
    for jid in range(1, model.njoints):
        iv = model.joints[jid].idx_v
        assert values[model.names[jid]][0] == pytest.approx(M[iv, iv], rel=1e-10)
    assert massless(lint(text)) == [] and massless(lint(text), "warning") == []


def _floating(base_inertial: str, joints: int) -> str:
    """A base link (``base_inertial`` inside it) and ``joints`` revolute limbs of 1 kg each."""
    limbs = "".join(
        f'<link name="limb{k}"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        f'<joint name="j{k}" type="revolute"><parent link="hub"/><child link="limb{k}"/>'
        f'<origin xyz="0 {0.2 * k} 0"/><axis xyz="0 {1 - k % 2} {k % 2}"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' for k in range(joints))
    return (f'<robot name="floater"><link name="base">{base_inertial}</link><link name="hub"/>'
            '<joint name="fix" type="fixed"><parent link="base"/><child link="hub"/></joint>'
            f'{limbs}</robot>')


MASSIVE = ('<inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" '
           'iyz="0"/></inertial>')


@pytest.mark.parametrize(("base", "joints", "singular"), [
    ("", 1, True),         # massless base (two links fixed together), one joint: redundant
    ("", 0, True),         # nothing has mass
    ("", 2, False),        # two limbs on a massless base: M regular
    (MASSIVE, 1, False),   # the base has mass
])
def test_a_massless_floating_base_with_one_joint_is_an_error(base, joints, singular):
    """Lint says so exactly when Pinocchio's M is singular at a random state (κ ≥ 1e12: the
    engines' MASSLESS_RATIO), and `check` refuses such a model naming the joints."""
    text = _floating(base, joints)
    codes = [f.code for f in lint_urdf(parse_urdf_text(text), parsers=False, meshes=False,
                                       floating_base=True).errors]
    assert ("massless-floating-base" in codes) == singular
    fixed = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False).errors
    assert "massless-floating-base" not in [f.code for f in fixed]   # a fixed base: no base
    if joints == 0:
        return
    robot = from_text(text, floating_base=True, geometry=False)
    q = np.random.default_rng(3).uniform(-1, 1, robot.nv)
    M = ud.PinocchioDynamics(robot).mass_matrix(q)
    assert (np.linalg.cond(M) >= 1e12) == singular
    if singular:
        with pytest.raises(ud.errors.InvalidModel, match="j0 together") as info:
            ud.crosscheck(build_engine("tree", robot), ud.PinocchioDynamics(robot), samples=20)
        assert info.value.joint is not None and "root_joint" in str(info.value)
