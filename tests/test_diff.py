"""``urdfdyn diff``: structural changes by name with both lines, numeric rows, CLI exit codes."""

from __future__ import annotations

import json
import pathlib
import re
import shlex

import numpy as np
import pytest

from urdfdyn.cli.main import main
from urdfdyn.diff import DiffReport, diff_urdfs
from urdfdyn.diff.numeric import common_dofs, sample_states
from urdfdyn.diff.props import read_props, rpy_matrix
from urdfdyn.diff.structure import ATOL, RTOL

ROOT = pathlib.Path(__file__).resolve().parent.parent
XACRO = ROOT / "tests" / "data" / "xacro"

BASE = """<?xml version="1.0"?>
<robot name="diff_test">
  <link name="base">
    <inertial>
      <mass value="3"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0.2"/>
      <mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.01"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="1"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="3" effort="40"/>
    <dynamics damping="0.1" friction="0.2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="2" effort="30"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="4" effort="10"/>
  </joint>
</robot>
"""

J2_ORIGIN = '<origin xyz="0 0 0.4" rpy="0 0 0"/>'
L1_TENSOR = '<inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.01"/>'


def write(tmp_path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def line_of(text: str, marker: str) -> int:
    """1-based line of the (unique) ``marker`` in ``text``."""
    assert text.count(marker) == 1, marker
    return text[:text.index(marker)].count("\n") + 1


def pair(tmp_path, text_b: str, text_a: str = BASE, **kwargs) -> DiffReport:
    return diff_urdfs(write(tmp_path, "a.urdf", text_a), write(tmp_path, "b.urdf", text_b),
                      samples=kwargs.pop("samples", 20), **kwargs)


def test_identical_files_have_no_change_and_zero_rows(tmp_path):
    report = pair(tmp_path, BASE)
    assert report.changes == [] and not report.changed
    # the same text builds the same Pinocchio model: every difference is exactly 0
    assert [row.absolute for row in report.rows] == [0.0] * 5
    assert report.largest_relative == 0.0 and report.notes == []
    assert report.common == ["j1", "j2", "j3"]


def test_reordered_elements_are_no_change(tmp_path):
    header, body = BASE.split("<robot name=\"diff_test\">\n")
    blocks = re.findall(r"  <(?:link|joint) .*?\n  </(?:link|joint)>\n", body, re.S)
    assert len(blocks) == 7
    reordered = header + "<robot name=\"diff_test\">\n" + "".join(blocks[::-1]) + "</robot>\n"
    report = pair(tmp_path, reordered)
    assert report.changes == []
    # the same tree built in another order: only rounding (~1e-16 relative) may differ
    assert report.largest_relative < 1e-12


def test_a_rotated_inertial_with_an_equal_tensor_is_no_change(tmp_path):
    rng = np.random.default_rng(3)
    rpy = rng.uniform(-np.pi, np.pi, 3)
    rotation = rpy_matrix(rpy)
    tensor = np.array([[0.02, 0.001, 0], [0.001, 0.03, 0.002], [0, 0.002, 0.01]])
    local = rotation.T @ tensor @ rotation       # written in the rotated frame: R local Rᵀ = I
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    values = tuple(float(local[i, j]) for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2),
                                                   (2, 2)))
    written = "<inertia " + " ".join(f'{n}="{v!r}"'
                                     for n, v in zip(names, values, strict=True)) + "/>"
    text = BASE.replace('<origin xyz="0.1 0 0.2"/>',
                        f'<origin xyz="0.1 0 0.2" rpy="{" ".join(repr(float(v)) for v in rpy)}"/>'
                        ).replace(L1_TENSOR, written)
    report = pair(tmp_path, text)
    assert report.changes == []
    # the tensor rotated back in double precision: rounding only (~1e-16 relative)
    assert report.largest_relative < 1e-12
    # the same tensor in the same rotated frame but 1e-6 off is a change, within the tolerance
    off = text.replace(f'ixx="{values[0]!r}"', f'ixx="{values[0] * (1 + 1e-6)!r}"')
    assert [(c.name, c.field) for c in pair(tmp_path, off).changes] == [("l1", "inertia")]


def test_the_tolerance_is_the_stated_one(tmp_path):
    small = 2.0 * (1 + RTOL / 10)      # inside ATOL + RTOL·|m|
    large = 2.0 * (1 + RTOL * 10)      # outside
    assert pair(tmp_path, BASE.replace('<mass value="2"/>', f'<mass value="{small!r}"/>')
                ).changes == []
    changes = pair(tmp_path, BASE.replace('<mass value="2"/>', f'<mass value="{large!r}"/>')
                   ).changes
    assert [(c.field, c.a, c.b) for c in changes] == [("mass", 2.0, large)]
    assert ATOL < RTOL


EDITS = [   # (old text, new text, element, name, field)
    ('<mass value="2"/>', '<mass value="2.5"/>', "link", "l1", "mass"),
    ('<origin xyz="0 0 0.15"/>', '<origin xyz="0 0.01 0.15"/>', "link", "l2", "com"),
    (L1_TENSOR, L1_TENSOR.replace('iyz="0.002"', 'iyz="0.003"'), "link", "l1", "inertia"),
    (J2_ORIGIN, '<origin xyz="0 0 0.4" rpy="0.1 0 0"/>', "joint", "j2", "origin"),
    ('<axis xyz="1 0 0"/>', '<axis xyz="0 0.6 0.8"/>', "joint", "j3", "axis"),
    ('lower="-2.5"', 'lower="-2.4"', "joint", "j2", "limit.lower"),
    ('upper="2.5"', 'upper="2.6"', "joint", "j2", "limit.upper"),
    ('velocity="4"', 'velocity="5"', "joint", "j3", "limit.velocity"),
    ('effort="40"', 'effort="45"', "joint", "j1", "limit.effort"),
    ('<dynamics damping="0.1" friction="0.2"/>', '<dynamics damping="0.3" friction="0.2"/>',
     "joint", "j1", "dynamics.damping"),
    ('<dynamics damping="0.1" friction="0.2"/>', '<dynamics damping="0.1" friction="0.5"/>',
     "joint", "j1", "dynamics.friction"),
    ('<joint name="j3" type="revolute">', '<joint name="j3" type="continuous">', "joint", "j3",
     "type"),
]


@pytest.mark.parametrize("old,new,element,name,field", EDITS,
                         ids=[f"{e[3]}-{e[4]}" for e in EDITS])
def test_each_change_is_named_with_both_lines(tmp_path, old, new, element, name, field):
    text = BASE.replace(old, new)
    report = pair(tmp_path, text)
    assert [(c.element, c.name, c.field) for c in report.changes] == [(element, name, field)]
    change = report.changes[0]
    assert change.line_a == line_of(BASE, old) and change.line_b == line_of(text, new)
    assert change.a != change.b
    assert f"{element} {name!r}: {field}" in report.to_text()


def test_a_damping_added_where_there_was_none_points_at_the_joint_line(tmp_path):
    text = BASE.replace('<limit lower="-1" upper="1" velocity="4" effort="10"/>',
                        '<limit lower="-1" upper="1" velocity="4" effort="10"/>\n'
                        '    <dynamics damping="0.7"/>')
    (change,) = pair(tmp_path, text).changes
    assert (change.name, change.field, change.a, change.b) == ("j3", "dynamics.damping", 0.0, 0.7)
    assert change.line_a == line_of(BASE, '<joint name="j3"')      # no <dynamics> in A
    assert change.line_b == line_of(text, '<dynamics damping="0.7"/>')


def test_a_mimic_added_is_named_and_its_joint_leaves_the_common_set(tmp_path):
    old = '<axis xyz="1 0 0"/>'
    text = BASE.replace(old, old + '\n    <mimic joint="j2" multiplier="2"/>')
    report = pair(tmp_path, text)
    assert [(c.name, c.field) for c in report.changes] == [("j3", "mimic")]
    assert report.changes[0].b == {"joint": "j2", "multiplier": 2.0, "offset": 0.0}
    assert report.only_a == ["j3"] and report.only_b == [] and report.notes


def test_a_joint_added_and_removed(tmp_path):
    extra = ('  <link name="l4">\n    <inertial>\n      <mass value="0.2"/>\n'
             '      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>\n'
             '    </inertial>\n  </link>\n'
             '  <joint name="j4" type="revolute">\n    <parent link="l3"/>\n'
             '    <child link="l4"/>\n    <axis xyz="0 0 1"/>\n'
             '    <limit lower="-1" upper="1" velocity="1" effort="1"/>\n  </joint>\n')
    bigger = BASE.replace("</robot>", extra + "</robot>")
    added = pair(tmp_path, bigger)
    assert [(c.element, c.name, c.field) for c in added.changes] == [
        ("link", "l4", "added"), ("joint", "j4", "added")]
    assert added.changes[1].line_b == line_of(bigger, '<joint name="j4"')
    assert added.changes[1].line_a is None
    assert added.only_b == ["j4"] and added.common == ["j1", "j2", "j3"]
    assert any("only in B: j4" in note for note in added.notes)
    removed = pair(tmp_path, BASE, text_a=bigger)
    assert [(c.name, c.field, c.line_a) for c in removed.changes] == [
        ("l4", "removed", line_of(bigger, '<link name="l4"')),
        ("j4", "removed", line_of(bigger, '<joint name="j4"'))]


def test_a_renamed_link_is_removed_and_added(tmp_path):
    text = BASE.replace('<link name="l3">', '<link name="tip">').replace(
        '<child link="l3"/>', '<child link="tip"/>')
    changes = pair(tmp_path, text).changes
    assert [(c.element, c.name, c.field) for c in changes] == [
        ("link", "l3", "removed"), ("link", "tip", "added"), ("joint", "j3", "child")]
    assert changes[2].line_b == line_of(text, '<child link="tip"/>')


def _direct(robot, index, q, dq):
    """M, g, C·dq of ``robot`` by Pinocchio directly (the other joints at 0)."""
    import pinocchio as pin
    model, data = robot.model, robot.model.createData()
    angles, velocity = np.zeros(robot.nv), np.zeros(robot.nv)
    angles[index], velocity[index] = q, dq
    config = robot.q_from_angles(angles)
    mass = pin.crba(model, data, config)
    mass = np.triu(mass) + np.triu(mass, 1).T
    g = pin.rnea(model, data, config, np.zeros(robot.nv), np.zeros(robot.nv))
    cdq = pin.rnea(model, data, config, velocity, np.zeros(robot.nv)) - g
    return {"M": mass[np.ix_(index, index)], "g": g[index], "C·dq": cdq[index]}


def test_numeric_rows_equal_the_direct_computation(tmp_path):
    import urdfdyn as ud
    text = BASE.replace('<mass value="1"/>', '<mass value="1.4"/>').replace(
        J2_ORIGIN, '<origin xyz="0 0.02 0.45" rpy="0 0 0"/>')
    a, b = write(tmp_path, "a.urdf", BASE), write(tmp_path, "b.urdf", text)
    report = diff_urdfs(a, b, samples=30, seed=7)
    ra, rb = ud.load(a, geometry=False), ud.load(b, geometry=False)
    common = common_dofs(ra, rb)
    q, dq = sample_states(common, read_props(ra.urdf), read_props(rb.urdf), 30,
                          np.random.default_rng(7))
    rows = {row.quantity: row for row in report.rows}
    for key in ("M", "g", "C·dq"):
        deltas, sizes = [], []
        for s in range(30):
            da, db = _direct(ra, common.index_a, q[s], dq[s]), _direct(rb, common.index_b,
                                                                        q[s], dq[s])
            deltas.append(np.max(np.abs(db[key] - da[key])))
            sizes.append(np.max(np.abs(da[key])))
        row = rows[key]
        # the same Pinocchio calls (g by RNEA here, by computeGeneralizedGravity there):
        # rounding only, 1e-12 relative to the quantity's size
        assert row.absolute == pytest.approx(max(deltas), rel=1e-12, abs=1e-12 * max(sizes))
        assert row.scale == pytest.approx(max(sizes), rel=1e-12)
        assert row.relative == pytest.approx(max(deltas) / max(sizes), rel=1e-9)
        worst = int(np.argmax(deltas))
        assert list(row.state["q"].values()) == pytest.approx(q[worst], abs=0.0)
        lo = np.array([-2.0, -2.5, -1.0])                    # every state within the limits
        assert np.all(q >= lo) and np.all(q <= -lo)
    mass_a = sum(i.mass for i in ra.model.inertias)
    assert rows["total mass"].absolute == pytest.approx(0.4, rel=1e-12)   # 1.4 - 1 kg
    assert rows["total mass"].relative == pytest.approx(0.4 / mass_a, rel=1e-12)
    assert mass_a == pytest.approx(6.5, rel=1e-12)    # 3 + 2 + 1 + 0.5 kg: the base included


def test_the_com_row_is_the_whole_robot_centre_of_mass(tmp_path):
    import pinocchio as pin

    import urdfdyn as ud
    text = BASE.replace('<origin xyz="0 0 0.15"/>', '<origin xyz="0 0.1 0.15"/>')
    a, b = write(tmp_path, "a.urdf", BASE), write(tmp_path, "b.urdf", text)
    row = next(r for r in diff_urdfs(a, b, samples=10).rows if r.quantity == "COM")
    ra, rb = ud.load(a, geometry=False), ud.load(b, geometry=False)
    q = np.array(list(row.state["q"].values()))

    def com(robot):
        moving = pin.computeTotalMass(robot.model)
        c = pin.centerOfMass(robot.model, robot.model.createData(), robot.q_from_angles(q))
        root = robot.model.inertias[0]
        return (moving * c + root.mass * root.lever) / (moving + root.mass)

    # the same formula: rounding only (1e-12 m on a ~1 m robot)
    assert row.absolute == pytest.approx(np.linalg.norm(com(rb) - com(ra)), abs=1e-12)
    assert row.absolute > 0


def test_a_xacro_source_and_its_expanded_urdf_have_no_change():
    report = diff_urdfs(XACRO / "robot" / "arm.urdf.xacro", XACRO / "robot" / "arm.urdf",
                        samples=10, package_dirs=[str(XACRO / "packages")],
                        xacro_args={"prefix": "left_", "upper_mass": "3"})
    assert report.changes == [] and report.common == ["left_shoulder", "left_elbow",
                                                      "left_wrist_roll"]
    # the hand expansion writes the xacro's numbers with the same digits: rounding only
    assert report.largest_relative < 1e-12


def test_fail_above_exit_codes(tmp_path, capsys):
    a = write(tmp_path, "a.urdf", BASE)
    b = write(tmp_path, "b.urdf", BASE.replace('<mass value="1"/>', '<mass value="1.5"/>'))
    largest = diff_urdfs(a, b, samples=10).largest_relative
    assert largest > 0
    argv = ["diff", a, b, "--samples", "10"]
    assert main(argv) == 0                                           # no gate: always 0
    assert main(argv + ["--fail-above", f"{largest * 0.99!r}"]) == 1
    assert "FAIL: largest relative change" in capsys.readouterr().out
    assert main(argv + ["--fail-above", f"{largest * 1.01!r}"]) == 0
    assert main(["diff", a, a, "--fail-above", "0"]) == 0              # identical: 0 <= 0
    capsys.readouterr()
    assert main(["diff", a, str(tmp_path / "missing.urdf")]) == 2
    assert main(argv + ["--fail-above", "-1"]) == 2
    assert main(argv + ["--samples", "0"]) == 2
    capsys.readouterr()
    bad = write(tmp_path, "bad.urdf", BASE.replace('<mass value="2"/>', '<mass value="2 "/>'))
    assert main(["diff", a, bad]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.urdf:" in err[0]
    assert main(["diff", a, b, "--xacro-arg", "x:=1"]) == 2           # neither side is xacro
    assert main(["diff", a, b, "--json", a]) == 2                     # never over an input


def test_json_round_trip_and_files(tmp_path, capsys):
    a = write(tmp_path, "a.urdf", BASE)
    b = write(tmp_path, "b.urdf", BASE.replace(J2_ORIGIN, '<origin xyz="0 0 0.5"/>')
              .replace('effort="40"', 'effort="41"'))
    report = diff_urdfs(a, b, samples=5)
    assert DiffReport.from_json(report.to_json()) == report
    out_json, out_md = tmp_path / "d.json", tmp_path / "d.md"
    assert main(["diff", a, b, "--samples", "5", "--json", str(out_json),
                 "--markdown", str(out_md)]) == 0
    assert capsys.readouterr().out.strip() == report.to_text()
    assert DiffReport.from_json(out_json.read_text(encoding="utf-8")) == report
    data = json.loads(out_json.read_text(encoding="utf-8"))
    assert [c["field"] for c in data["changes"]] == ["limit.effort", "origin"]
    assert "| joint | `j2` | origin |" in out_md.read_text(encoding="utf-8")


def test_a_link_with_zero_rows_where_a_side_has_no_common_joint(tmp_path):
    """Renaming every joint leaves no common joint: rows are 0 and a note says why."""
    text = BASE
    for name in ("j1", "j2", "j3"):
        text = text.replace(f'name="{name}"', f'name="x{name}"')
    report = pair(tmp_path, text)
    assert report.common == [] and report.only_a == ["j1", "j2", "j3"]
    assert "compared on the 0 common" in report.notes[0]
    assert {r.quantity: r.absolute for r in report.rows}["M"] == 0.0


def _readme_section() -> str:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    return readme.split("## Comparing two versions of a URDF", 1)[1].split("\n## ", 1)[0]


def test_readme_commands_run_as_pasted(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```bash\n(.*?)\n```", _readme_section(), flags=re.S)
    commands = []
    for block in blocks:
        for line in block.replace("\\\n", " ").splitlines():
            command, _, comment = line.partition("#")
            if command.strip():
                code = int(m.group(1)) if (m := re.search(r"exit (\d)", comment)) else 0
                commands.append((shlex.split(command), code))
    assert len(commands) == 3
    monkeypatch.chdir(tmp_path)   # outputs (diff.json) land here; inputs are the repository's
    outputs = []
    for argv, code in commands:
        assert argv[0] == "urdfdyn"
        argv = [str(ROOT / x) if (ROOT / x).exists() and not x.startswith("-") else x
                for x in argv[1:]]
        assert main(argv) == code, argv
        outputs.append(capsys.readouterr().out.replace(str(ROOT) + "/", ""))
    shown = re.findall(r"```(?:text)?\n(urdfdyn diff: .*?)\n```", _readme_section(), flags=re.S)
    assert shown and outputs[0].strip() == shown[0]
    assert (tmp_path / "diff.json").is_file()
    xacro = next(i for i, (argv, _) in enumerate(commands)
                 if any(a.endswith(".xacro") for a in argv))
    assert "no structural change" in outputs[xacro]


def test_equal_spellings_are_no_change(tmp_path):
    """One rotation written two ways, a scaled axis, and 0 written as 1e-17: no change."""
    text = BASE.replace(J2_ORIGIN, f'<origin xyz="0 0 0.4" rpy="0 0 {2 * np.pi!r}"/>').replace(
        '<axis xyz="1 0 0"/>', '<axis xyz="2 0 0"/>').replace(
        L1_TENSOR, L1_TENSOR.replace('ixz="0"', 'ixz="1e-17"'))
    assert pair(tmp_path, text).changes == []


def test_an_inertial_removed_from_a_massless_link_is_no_change(tmp_path):
    zero = ('<inertial>\n      <origin xyz="0.05 0 0"/>\n      <mass value="0.5"/>\n'
            '      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>\n'
            '    </inertial>')
    assert zero in BASE
    massless = BASE.replace(zero, '<inertial>\n      <mass value="0"/>\n      <inertia ixx="0" '
                                  'ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>\n    </inertial>')
    gone = BASE.replace(zero, "")
    changes = pair(tmp_path, gone, text_a=massless).changes
    assert changes == []   # both massless (the URDF spec): no dynamics changed (review, issue 14)
    changes = pair(tmp_path, gone).changes       # a real mass removed: mass, com and inertia
    assert [(c.name, c.field) for c in changes] == [("l3", "mass"), ("l3", "com"),
                                                   ("l3", "inertia")]
    assert changes[0].line_a == line_of(BASE, '<mass value="0.5"/>')
    assert changes[0].line_b == line_of(gone, '<link name="l3">')


def test_diff_imports_no_heavy_optional_package_nor_a_peer(tmp_path):
    import os
    import subprocess
    import sys
    planar = str(ROOT / "urdf" / "planar_3dof.urdf")
    code = ("import json, sys\nfrom urdfdyn.cli import main\n"
            f"rc = main(['diff', {planar!r}, {planar!r}, '--samples', '3'])\n"
            "print('\\nMODULES=' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})))\n"
            "sys.exit(rc)\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    modules = set(json.loads(done.stdout.rsplit("MODULES=", 1)[1]))
    heavy = {"yourdfpy", "trimesh", "scipy", "matplotlib", "meshcat", "xacro", "sympy",
             "numba", "dask", "mujoco", "pybullet", "pydrake"}
    assert heavy & modules == set()


MASSLESS = '''<robot name="m">
  <link name="base"/>
  <link name="a">
    <inertial><mass value="1"/><origin xyz="0.1 0 0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tool">{tool}</link>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="a"/><child link="tool"/></joint>
</robot>
'''


@pytest.mark.parametrize("tool", [
    '<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>'
    '</inertial>',                                                  # explicit zero: massless too
    '<inertial><mass value="0"/><origin xyz="0.5 0 0"/>'
    '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'])   # COM moved
def test_a_massless_link_written_another_way_is_no_change(tmp_path, tool):
    """Review of issue 14: an explicit zero <inertial> against none, or a massless link's COM
    moved, changes no dynamics (the URDF spec: no <inertial> is massless)."""
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    a.write_text(MASSLESS.format(tool=""))
    b.write_text(MASSLESS.format(tool=tool))
    report = diff_urdfs(str(a), str(b), samples=5)
    assert [c for c in report.changes if c.name == "tool"] == []
