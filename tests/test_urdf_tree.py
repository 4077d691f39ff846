"""The one URDF tree walk (urdfdyn.model.urdf_tree) and the reports and rules built on it."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yourdfpy

from support.urdfgen import VALID_URDF, random_tree_urdf
from urdfdyn.engines.tree import TreeDynamics
from urdfdyn.lint import registry
from urdfdyn.lint.inspect import inspect_urdf, lint_urdf
from urdfdyn.model.robot import from_text
from urdfdyn.model.urdf_text import parse_urdf_text
from urdfdyn.model.urdf_tree import UrdfTree


def test_children_come_in_joint_name_order_and_depth_first():
    tree = UrdfTree.build(["r", "a", "b", "c"],
                          [("z", "r", "a"), ("m", "r", "b"), ("k", "b", "c")])
    assert tree.roots == ["r"] and tree.root == "r"
    assert [e.joint for e in tree.children("r")] == ["m", "z"]          # by name, not file
    assert [e.joint for e in tree.order] == ["m", "k", "z"]             # depth first
    assert tree.depth == {"m": 0, "k": 1, "z": 0}
    assert tree.subtree("b") == ["b", "c"] and tree.unreachable == []


def test_second_parent_loop_and_second_root_are_reported_not_raised():
    tree = UrdfTree.build(["r", "a", "b", "x", "y"],
                          [("j1", "r", "a"), ("j2", "b", "a"), ("j3", "x", "y"),
                           ("j4", "y", "x")])
    assert [(e.joint, first) for e, first in tree.conflicts] == [("j2", "j1")]
    assert tree.roots == ["b", "r"]
    assert tree.unreachable == ["x", "y"]                               # a loop, cut off


def test_a_long_chain_is_walked_without_recursion():
    n = 20_000
    links = [f"l{i}" for i in range(n + 1)]
    joints = [(f"j{i:05d}", f"l{i}", f"l{i + 1}") for i in range(n)]
    tree = UrdfTree.build(links, joints)
    assert len(tree.order) == n and tree.depth[f"j{n - 1:05d}"] == n - 1


@pytest.mark.parametrize("seed", range(8))
def test_the_tree_engine_and_pinocchio_agree_on_the_joint_order(seed):
    """urdfdom orders children by joint name; the shared walk must give Pinocchio's order."""
    text = random_tree_urdf(np.random.default_rng(seed), n_moving=6, n_fixed=3)
    robot = from_text(text, geometry=False)
    parsed = yourdfpy.URDF.load(__import__("io").StringIO(text), build_scene_graph=False,
                                load_meshes=False).robot
    tree = UrdfTree.build([l.name for l in parsed.links],
                          [(j.name, j.parent, j.child) for j in parsed.joints])
    moving = [e.joint for e in tree.order
              if next(j for j in parsed.joints if j.name == e.joint).type != "fixed"]
    assert moving == list(robot.joint_names)
    assert list(TreeDynamics(robot).joint_names) == list(robot.joint_names)


def test_lint_walks_a_deep_chain():
    """A 1500-link chain: every joint at its depth, no recursion error, no finding."""
    n = 1500
    inertial = ('<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" '
                'iyz="0" izz="0.1"/></inertial>')
    body = "".join(f'<link name="l{i}">{inertial}</link>' for i in range(n + 1))
    body += "".join(f'<joint name="j{i}" type="continuous"><parent link="l{i}"/>'
                    f'<child link="l{i + 1}"/><axis xyz="0 0 1"/></joint>' for i in range(n))
    report = lint_urdf(parse_urdf_text(f'<robot name="chain">{body}</robot>'), parsers=False)
    assert report.errors == [] and report.joints[-1]["depth"] == n - 1
    assert report.root == "l0"


def test_the_report_renders_its_tree_and_link_table(tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(VALID_URDF)
    report = inspect_urdf(str(path))
    text = report.to_text()
    lines = text.splitlines()
    tree = lines[lines.index("tree:") + 1:lines.index("links:") - 1]
    assert tree[0] == f"  {report.root}"
    assert [line.split(" (")[0].strip() for line in tree[1:]] == ["j1", "j2", "tip_joint"]
    assert all(line.startswith("    " + "  " * j["depth"] + j["name"])
               for line, j in zip(tree[1:], report.joints, strict=True))
    table = lines[lines.index("links:") + 1:]
    assert table[0].split()[:3] == ["name", "mass", "[kg]"] and set(table[1]) <= {" ", "-"}
    assert text.endswith("PASS: no errors")
    assert report.to_text(quiet=True).count("\n") < text.count("\n")
    assert json.loads(report.to_json())["passed"] is True


def test_every_documented_code_has_a_registered_rule():
    import urdfdyn.lint.inspect as inspect_module
    documented = set(inspect_module.__doc__.split("Codes:")[1].replace("``", " ")
                     .replace(",", " ").replace(".", " ").split())
    registered = {code for rule in registry.RULES for code in rule.codes}
    assert documented == registered


def test_a_new_rule_is_one_registered_function(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "RULES", list(registry.RULES))

    @registry.rule("long-robot-name")
    def long_robot_name(ctx):
        name = ctx.urdf.root.get("name") or ""
        if len(name) > 3:
            ctx.add("warning", "long-robot-name", f"robot name {name!r} is long")

    report = lint_urdf(parse_urdf_text(VALID_URDF), parsers=False)
    assert report.codes("warning") == ["long-robot-name"]


def test_mass_behind_an_undefined_link_does_not_count():
    """l1 -> (undefined l2) -> tip: Pinocchio cannot build that chain, so tip's mass is not
    below j1, and j1 moving a link without <inertial> is an error, not a warning."""
    inertial = ('<inertial><mass value="0.2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" '
                'iyz="0" izz="0.1"/></inertial>')
    text = (f'<robot name="r"><link name="base"/><link name="l1"/><link name="tip">{inertial}'
            '</link><joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>'
            '</joint><joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/></joint>'
            '<joint name="j3" type="fixed"><parent link="l2"/><child link="tip"/></joint></robot>')
    report = lint_urdf(parse_urdf_text(text), parsers=False)
    assert ("error", "no-inertial") in {(f.severity, f.code) for f in report.findings}
    assert "dangling-joint" in report.codes("error")
