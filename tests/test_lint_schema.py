"""The schema rule: every unknown element or attribute is a warning naming the valid one meant.

The typo tests are generated: every element and every attribute of a URDF that uses the whole
schema is renamed by each one-letter typo (a deletion, a doubled letter, two neighbours swapped)
and the rule must warn at that line with the original name as its first suggestion. The clean
tests lint valid URDFs (random trees, the committed files, every example-robot-data robot) and
expect no schema finding at all.
"""

from __future__ import annotations

import glob
import os
import re

import numpy as np
import pytest
from lxml import etree

from support.urdfgen import VALID_URDF, random_tree_urdf
from urdfdyn.lint.inspect import lint_urdf
from urdfdyn.lint.rules_schema import EXTENSIONS, SCHEMA
from urdfdyn.model.robot_names import robot_entries
from urdfdyn.model.urdf_text import parse_urdf_text, read_urdf

SCHEMA_CODES = {"unknown-element", "unknown-attribute", "extra-shape", "version-feature"}
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

FULL_URDF = """<?xml version="1.0"?>
<robot name="full" version="1.2">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/><texture filename="t.png"/></material>
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <visual name="v">
      <origin xyz="0 0 0" quat_xyzw="0 0 0 1"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="grey"/>
    </visual>
    <visual><geometry><cylinder radius="0.1" length="0.2"/></geometry></visual>
    <visual><geometry><sphere radius="0.1"/></geometry></visual>
    <visual><geometry><capsule radius="0.1" length="0.2"/></geometry></visual>
    <collision name="c">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="part.stl" scale="1 1 1"/></geometry>
    </collision>
  </link>
  <link name="fore">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="upper"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="3" acceleration="5" deceleration="5"
           jerk="50"/>
    <dynamics damping="0.1" friction="0.1"/>
    <calibration rising="0" falling="0"/>
    <safety_controller soft_lower_limit="-1" soft_upper_limit="1" k_position="1"
                       k_velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="0.3 0 0"/>
    <parent link="upper"/>
    <child link="fore"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="3"/>
    <mimic joint="shoulder" multiplier="1" offset="0"/>
  </joint>
</robot>
"""
"""A valid URDF with every element and attribute of the schema (once each where it can be)."""


def lint(text):
    return lint_urdf(parse_urdf_text(text), parsers=False, meshes=False)


def schema_findings(report):
    return [f for f in report.findings if f.code in SCHEMA_CODES]


def suggested(message):
    """The names of ``did you mean <a> or <b>?`` / ``did you mean a= or b=?``, in order."""
    found = re.search(r"did you mean (.*?)\?\)", message)
    if not found:
        return []
    return [s.strip("<>=") for s in found.group(1).split(" or ")]


def typos(word):
    """One-letter typos: each letter deleted, doubled, or swapped with the next (distinct)."""
    out = set()
    for i in range(len(word)):
        out.add(word[:i] + word[i + 1:])
        out.add(word[:i] + word[i] + word[i:])
        if i + 1 < len(word):
            out.add(word[:i] + word[i + 1] + word[i] + word[i + 2:])
    return sorted(w for w in out if w and w != word)


def _kinds():
    """(path of indexes from the root, kind) of every element of FULL_URDF under the root."""
    root = etree.fromstring(FULL_URDF.encode())
    out, stack = [], [((), root, "robot")]
    while stack:
        path, el, kind = stack.pop()
        out.append((path, kind, el.tag))
        children = [c for c in el if isinstance(c.tag, str)]
        for i, child in enumerate(children):
            stack.append((path + (i,), child, SCHEMA[kind].children[child.tag]))
    return out


ELEMENTS = _kinds()


def _edit(path, text=FULL_URDF):
    root = etree.fromstring(text.encode())
    el = root
    for i in path:
        el = [c for c in el if isinstance(c.tag, str)][i]
    return root, el


def _text_and_line(root, path):
    """The edited document as text, and the line of the element at ``path`` in that text."""
    text = etree.tostring(root).decode()
    return text, _edit(path, text)[1].sourceline


def test_the_full_urdf_uses_every_element_and_attribute_and_is_clean():
    parents = {path: kind for path, kind, _ in ELEMENTS}
    used_children = {(parents[path[:-1]], tag) for path, _, tag in ELEMENTS if path}
    assert used_children == {(k, t) for k, spec in SCHEMA.items() for t in spec.children}
    used_attrs = set()
    for path, kind, _ in ELEMENTS:
        used_attrs |= {(kind, a) for a in _edit(path)[1].attrib}
    assert used_attrs == {(k, a) for k, spec in SCHEMA.items() for a in spec.attributes}
    report = lint(FULL_URDF)
    assert schema_findings(report) == [] and report.codes("warning") == []
    assert "mimic-joint" in report.codes("info")   # coupled, the default: no warning


@pytest.mark.parametrize("path,kind,tag", [e for e in ELEMENTS if e[0]],
                         ids=lambda x: x if isinstance(x, str) else None)
def test_every_element_typo_warns_with_the_right_suggestion(path, kind, tag):
    parent_kind = {p: k for p, k, _ in ELEMENTS}[path[:-1]]
    allowed = set(SCHEMA[parent_kind].children) | set(EXTENSIONS.get(parent_kind, ((), ()))[0])
    for typo in typos(tag):
        if typo in allowed:
            continue
        root, el = _edit(path)
        el.tag = typo
        text, line = _text_and_line(root, path)
        report = lint(text)
        hits = [f for f in report.findings if f.code == "unknown-element" and f.line == line
                and f"<{typo}>" in f.message]
        assert len(hits) == 1, (typo, [f.message for f in report.findings])
        assert hits[0].severity == "warning"
        assert suggested(hits[0].message)[:1] == [tag], (typo, hits[0].message)


@pytest.mark.parametrize("path,kind,tag", ELEMENTS, ids=lambda x: x if isinstance(x, str) else None)
def test_every_attribute_typo_warns_with_the_right_suggestion(path, kind, tag):
    for name in list(_edit(path)[1].attrib):
        for typo in typos(name):
            if typo in SCHEMA[kind].attributes or typo in EXTENSIONS.get(kind, ((), ()))[1]:
                continue
            root, el = _edit(path)
            attrs = dict(el.attrib)
            el.attrib.clear()
            for key, value in attrs.items():     # same order, one name changed
                el.set(typo if key == name else key, value)
            text, line = _text_and_line(root, path)
            report = lint(text)
            hits = [f for f in report.findings if f.code == "unknown-attribute"
                    and f.line == line and f" {typo}=" in f.message]
            assert len(hits) == 1, (tag, typo, [f.message for f in report.findings])
            assert suggested(hits[0].message)[:1] == [name], (tag, typo, hits[0].message)


def test_the_issues_examples_say_what_the_robot_gets_instead():
    def one(old, new):
        text = VALID_URDF.replace(old, new, 1)
        assert text != VALID_URDF
        found = schema_findings(lint(text))
        assert len(found) == 1, [f.message for f in found]
        return found[0]

    f = one('<origin xyz="0 0 0.1" rpy="0 0 0"/>', '<orgin xyz="0 0 0.1" rpy="0 0 0"/>')
    assert f.joint == "j1" and f.line == 27 and "did you mean <origin>?" in f.message
    assert "origin is the identity: link 'l1' sits at the origin of link 'base'" in f.message
    f = one('<axis xyz="0 0 1"/>', '<axsi xyz="0 0 1"/>')
    assert "did you mean <axis>?" in f.message and "(1, 0, 0)" in f.message
    f = one('<limit lower="-2"', '<limits lower="-2"')
    assert "did you mean <limit>?" in f.message and "rejects the revolute joint" in f.message
    f = one('<origin xyz="0.3 0 0"', '<origin xzy="0.3 0 0"')
    assert f.joint == "j2" and "did you mean xyz=?" in f.message and "(0, 0, 0)" in f.message
    f = one('ixz="0" iyy="0.02"', 'ixzz="0" iyy="0.02"')
    assert f.link == "l1" and suggested(f.message)[0] == "ixz"
    assert "rejects the <inertia> (it needs ixz=)" in f.message
    f = one("<mass ", "<Mass ")                    # case-insensitive matching
    assert suggested(f.message) == ["mass"]


def test_an_axis_without_xyz_is_a_zero_axis_error():
    """urdfdom reads ``<axis/>`` as (0, 0, 0): Pinocchio builds M = 0 for that joint."""
    report = lint(VALID_URDF.replace('<axis xyz="0 0 1"/>', '<axis xzy="0 0 1"/>'))
    assert [(f.code, f.joint) for f in report.errors] == [("zero-axis", "j1")]
    assert "moves nothing" in next(f for f in report.warnings).message


def test_misplaced_unknown_and_top_level_elements():
    report = lint(VALID_URDF.replace('<mass value="1.5"/>', '<mass value="1.5"/><limit/>'))
    (f,) = schema_findings(report)
    assert f.link == "l1" and "<limit> belongs in <joint>" in f.message
    report = lint(VALID_URDF.replace('<link name="base"/>', '<link name="base"><foo/></link>'))
    (f,) = schema_findings(report)
    assert "valid here: <inertial>, <visual>, <collision>" in f.message
    report = lint(VALID_URDF.replace("<robot name=\"two_link\">",
                                     '<robot name="two_link"><jiont name="j9"/>'))
    (f,) = schema_findings(report)
    assert "did you mean <joint>?" in f.message


def test_link_origin_is_info_when_identity_else_a_warning():
    ident = lint(VALID_URDF.replace('<link name="base"/>',
                                    '<link name="base"><origin xyz="0 0 0" rpy="0 -0 0"/></link>'))
    assert [(f.severity, f.code) for f in ident.findings] == [("info", "unknown-element")]
    moved = lint(VALID_URDF.replace('<link name="base"/>',
                                    '<link name="base"><origin xyz="0 0 1"/></link>'))
    assert [(f.severity, f.code) for f in moved.findings] == [("warning", "unknown-element")]


def test_version_gated_features_and_extra_shapes():
    text = FULL_URDF.replace(' version="1.2"', "")
    found = [f.message.split()[0] for f in schema_findings(lint(text))
             if f.code == "version-feature"]
    assert sorted(found) == ["<capsule>", "acceleration=", "deceleration=", "jerk=",
                             "quat_xyzw="], found
    text = FULL_URDF.replace('<box size="0.1 0.1 0.1"/>',
                             '<box size="0.1 0.1 0.1"/><sphere radius="1"/>')
    assert [f.code for f in schema_findings(lint(text))] == ["extra-shape"]


def test_extensions_and_foreign_namespaces_are_not_reported():
    text = VALID_URDF.replace('<link name="base"/>', """<link name="base" type="x">
      <contact><lateral_friction value="1"/></contact><gravity>1</gravity>
      <collision group="g"><geometry><box size="1 1 1"/></geometry><material name="m"/>
        <verbose value="1"/></collision></link>
    <gazebo reference="base"><anything/></gazebo>
    <transmission name="t"><type>x</type></transmission>
    <ros2_control name="r" type="system"/>
    <mujoco><compiler meshdir="m"/></mujoco>
    <x:foo xmlns:x="http://example.com/x"/>""")
    assert schema_findings(lint(text)) == []


@pytest.mark.parametrize("seed", range(20))
def test_random_valid_trees_have_no_schema_finding(seed):
    rng = np.random.default_rng(seed)
    text = random_tree_urdf(rng, int(rng.integers(1, 8)), int(rng.integers(0, 4)))
    assert schema_findings(lint(text)) == []


def test_committed_urdfs_and_every_stock_robot_have_no_schema_warning():
    files = sorted(glob.glob(os.path.join(ROOT, "urdf", "*.urdf")))
    assert files
    files += [e.urdf for e in robot_entries() if e.urdf]
    for path in files:
        report = lint_urdf(read_urdf(path), parsers=False, meshes=False)
        found = [(f.code, f.where(), f.message) for f in schema_findings(report)
                 if f.severity != "info"]
        assert found == [], path


def test_pinocchio_reads_the_full_urdf_as_the_schema_says():
    """urdfdom accepts every element and attribute of the schema (version 1.2 features too)."""
    import pinocchio as pin
    model = pin.buildModelFromXML(FULL_URDF)
    assert list(model.names)[1:] == ["shoulder", "elbow"]
    assert model.inertias[1].mass == pytest.approx(1.0, abs=0)   # exact: "1" is read as 1.0
