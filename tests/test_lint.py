"""Lint findings, each on a purpose-built broken URDF (a one-place edit of a valid one)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from support.urdfgen import VALID_URDF, random_tree_urdf
from urdfdyn.engines.tree import TreeDynamics
from urdfdyn.lint.inspect import INERTIA_RTOL, inspect_urdf, lint_urdf
from urdfdyn.model.urdf_text import parse_urdf_text

L1_INERTIA = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>'
L1_INERTIAL = VALID_URDF[VALID_URDF.index("    <inertial>"):VALID_URDF.index("    </inertial>")
                         + len("    </inertial>\n")]


def lint(text):
    return lint_urdf(parse_urdf_text(text))


def test_the_valid_urdf_is_clean():
    report = lint(VALID_URDF)
    assert report.findings == [] and report.passed
    assert report.root == "base"
    assert report.total_mass == pytest.approx(2.5, rel=1e-15)   # 1.5 + 0.8 + 0.2 kg
    assert [j["name"] for j in report.joints] == ["j1", "j2", "tip_joint"]


CASES = [
    # (code, severity, edit (old, new), where: link or joint)
    ("negative-mass", "error", ('<mass value="1.5"/>', '<mass value="-1.5"/>'), "l1"),
    ("zero-mass", "error", ('<mass value="1.5"/>', '<mass value="0"/>'), "l1"),
    ("inertia-not-positive-definite", "error", ('ixx="0.01"', 'ixx="-0.01"'), "l1"),
    ("triangle-inequality", "error", ('izz="0.025"', 'izz="0.035"'), "l1"),
    ("singular-inertia", "warning", ('izz="0.025"', 'izz="0.03"'), "l1"),
    ("bad-number", "error", ('ixx="0.01"', 'ixx="heavy"'), "l1"),
    ("bad-number", "error", ('<origin xyz="0.1 0 0" rpy="0 0.3 0"/>',
                             '<origin xyz="0.1 0" rpy="0 0.3 0"/>'), "l1"),
    ("non-finite", "error", ('<mass value="1.5"/>', '<mass value="nan"/>'), "l1"),
    ("non-finite", "error", ('xyz="0.3 0 0"', 'xyz="inf 0 0"'), "j2"),
    ("missing-element", "error", ('<mass value="1.5"/>', ''), "l1"),
    ("missing-element", "error", (L1_INERTIA, ''), "l1"),
    ("missing-element", "error", ('izz="0.025"', ''), "l1"),
    ("no-inertial", "warning", (L1_INERTIAL, ""), "l1"),   # warning: the links below have mass
    ("zero-axis", "error", ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'), "j1"),
    ("non-unit-axis", "warning", ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 2"/>'), "j1"),
    ("continuous-joint", "info", ('type="revolute"', 'type="continuous"'), "j1"),
    ("mimic-joint", "info", ('<limit lower="-0.5"', '<mimic joint="j1"/><limit lower="-0.5"'),
     "j2"),   # coupled (the default): it follows j1; independent it is a warning (test_mimic)
    ("bad-mimic", "error", ('<limit lower="-0.5"', '<mimic joint="nope"/><limit lower="-0.5"'),
     "j2"),
    ("missing-limit", "error", ('<limit lower="-2" upper="2" effort="10" velocity="3"/>', ''),
     "j1"),
    ("bad-limit", "error", ('lower="-2" upper="2"', 'lower="2" upper="-2"'), "j1"),
    ("bad-joint-type", "error", ('type="prismatic"', 'type="slider"'), "j2"),
    ("unsupported-joint", "warning", ('type="prismatic"', 'type="floating"'), "j2"),
    ("dangling-joint", "error", ('<parent link="l1"/>', '<parent link="l9"/>'), "j2"),
    ("missing-element", "error", ('<child link="tip"/>', ''), "tip_joint"),
    ("duplicate-link", "error", ('<link name="tip">', '<link name="l2">'), "l2"),
    ("duplicate-joint", "error", ('<joint name="j2"', '<joint name="j1"'), "j1"),
    ("multiple-roots", "error", ('<link name="base"/>', '<link name="base"/><link name="stray"/>'),
     "stray"),
    ("multiple-parents", "error", ('<child link="tip"/>', '<child link="l2"/>'), "l2"),
    ("missing-mesh", "error", ('<link name="l2">', '<link name="l2"><visual><geometry><mesh '
                                                   'filename="package://nopkg/m.stl"/>'
                                                   '</geometry></visual>'), "l2"),
    ("root-inertia", "info", ('<link name="base"/>', '<link name="base">' + L1_INERTIAL
                              + '</link>'), "base"),
]


@pytest.mark.parametrize("code,severity,edit,where", CASES,
                         ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_each_finding(code, severity, edit, where):
    old, new = edit
    assert old in VALID_URDF
    text = VALID_URDF.replace(old, new, 1)
    report = lint(text)
    hits = [f for f in report.findings if f.code == code]
    assert hits, f"expected {code}; got {[(f.code, f.message) for f in report.findings]}"
    f = hits[0]
    assert f.severity == severity
    assert where in (f.link, f.joint), f
    assert f.line is not None and 1 <= f.line <= text.count("\n") + 1
    assert f.message
    assert report.passed == (not report.errors)


def test_line_numbers_point_at_the_element():
    text = VALID_URDF.replace('ixx="0.01"', 'ixx="-0.01"')
    f = next(x for x in lint(text).findings if x.code == "inertia-not-positive-definite")
    assert "ixx=\"-0.01\"" in text.splitlines()[f.line - 1]


def test_massless_subtree_and_loops():
    # no <inertial> on the last moving link and nothing below it: M singular
    text = VALID_URDF
    last = text.replace(text[text.index('  <link name="l2">'):text.index('  <link name="tip">')],
                        '  <link name="l2"/>\n').replace(
        text[text.index('  <link name="tip">'):text.index('  <joint name="j1"')],
        '  <link name="tip"/>\n')
    report = lint(last)
    hit = next(f for f in report.findings if f.joint == "j2" and f.code == "no-inertial")
    assert hit.severity == "error" and "singular" in hit.message
    loop = VALID_URDF.replace('<joint name="tip_joint" type="fixed">',
                              '<joint name="back" type="fixed"><parent link="tip"/>'
                              '<child link="base"/></joint>\n  <joint name="tip_joint" '
                              'type="fixed">')
    assert "no-root" in lint(loop).codes("error")


def test_inertia_tolerance_is_relative():
    # a rod exactly at the triangle limit, printed with rounding below INERTIA_RTOL: a warning
    eps = 0.03 * INERTIA_RTOL * 0.5
    text = VALID_URDF.replace('izz="0.025"', f'izz="{0.03 + eps!r}"')
    report = lint(text)
    assert "triangle-inequality" not in report.codes()
    assert "singular-inertia" in report.codes("warning")


def test_parsers_that_reject_are_errors():
    # yourdfpy and Pinocchio are asked when the XML checks pass; a planar joint without limits
    # is fine for both, so this robot stays clean
    report = lint(VALID_URDF.replace('type="prismatic"', 'type="planar"'))
    assert "pinocchio-rejects" not in report.codes()


def test_json_is_the_same_data(tmp_path):
    text = VALID_URDF.replace('izz="0.025"', 'izz="0.035"')
    path = tmp_path / "r.urdf"
    path.write_text(text)
    report = inspect_urdf(str(path))
    data = json.loads(report.to_json())
    assert data["n_errors"] == len(report.errors) == 1 and data["passed"] is False
    assert data["findings"][0]["code"] == "triangle-inequality"
    assert data["findings"][0]["link"] == "l1"
    assert [x["name"] for x in data["links"]] == ["base", "l1", "l2", "tip"]
    assert data["total_mass"] == pytest.approx(2.5, rel=1e-12)  # 1.5 + 0.8 + 0.2 kg: rounding


def test_json_turns_non_finite_values_into_text():
    report = lint(VALID_URDF)
    report.links[1]["mass"] = float("nan")
    assert json.loads(report.to_json())["links"][1]["mass"] == "nan"


def test_stock_robots_have_findings():
    """Real models are inconsistent: the lint must see it (counts in the issue report)."""
    tiago = inspect_urdf("tiago")
    assert "inertia-not-positive-definite" in tiago.codes("error")
    bravo = inspect_urdf("bravo7_gripper")
    assert "no-inertial" in bravo.codes("error")
    assert inspect_urdf("ur5").passed


@pytest.mark.parametrize("geometry,code", [
    ('<box size="0.1 0.1"/>', "bad-number"),
    ('<cylinder radius="-0.1" length="0.2"/>', "bad-number"),
    ('<sphere radius="nan"/>', "non-finite"),
])
def test_geometry_numbers_are_checked(geometry, code):
    """urdfdom drops a <visual> whose numbers it cannot read, silently: the lint reports it."""
    text = VALID_URDF.replace('<link name="l2">', '<link name="l2"><visual><geometry>'
                              + geometry + '</geometry></visual>')
    hit = next(f for f in lint(text).findings if f.code == code)
    assert hit.link == "l2" and hit.severity == "error"


def test_mirrored_mesh_scale_is_fine(tmp_path):
    (tmp_path / "m.stl").write_text("solid t\nendsolid t\n")
    path = tmp_path / "r.urdf"
    path.write_text(VALID_URDF.replace('<link name="l2">', '<link name="l2"><visual><geometry>'
                                       '<mesh filename="m.stl" scale="1 -1 1"/></geometry>'
                                       '</visual>'))
    found = inspect_urdf(str(path)).findings
    # the empty mesh cannot be judged for plausibility (an info saying so); nothing else
    assert [(f.severity, f.code) for f in found] == [("info", "plausibility-skipped")]
    assert "no triangles" in found[0].message


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_random_valid_trees_have_no_errors(seed):
    """Generated trees are physically valid (random boxes): no error, and the lint's total mass is
    the tree engine's moving bodies plus the links fixed to the base, to rounding (1e-12)."""
    rng = np.random.default_rng(seed)
    text = random_tree_urdf(rng, int(rng.integers(1, 6)), int(rng.integers(0, 3)), unit_axes=True)
    report = lint(text)
    assert report.errors == [] and report.warnings == []
    tree = TreeDynamics(parse_urdf_text(text))
    base = sum(link["mass"] for link in report.links if link["name"] in tree.base_links)
    assert report.total_mass == pytest.approx(base + sum(b.mass for b in tree.bodies), rel=1e-12)


def test_a_single_body_has_no_moving_joint_unless_it_floats():
    """One link and no joint: fixed to the world it cannot move (a warning); with a free-flyer
    root it is a free body with six DOF (no warning)."""
    text = ('<robot name="box"><link name="box"><inertial><mass value="2"/>'
            '<inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0" ixz="0" iyz="0"/></inertial>'
            '</link></robot>')
    urdf = parse_urdf_text(text)
    fixed = lint_urdf(urdf, parsers=False, meshes=False)
    floating = lint_urdf(urdf, parsers=False, meshes=False, floating_base=True)
    assert "no-moving-joints" in [f.code for f in fixed.findings]
    assert "no-moving-joints" not in [f.code for f in floating.findings]
