"""load(): example-robot-data names, package:// and relative meshes, floating bases."""

from __future__ import annotations

import os

import numpy as np
import pytest

import urdfdyn as ud
from support.urdfgen import VALID_URDF
from urdfdyn.errors import InvalidUrdf
from urdfdyn.model.meshes import check_meshes
from urdfdyn.model.robot import from_text
from urdfdyn.model.robot_names import is_robot_name, robot_entries, robot_entry
from urdfdyn.model.urdf_text import read_urdf

STL = """solid t
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0.1 0
 endloop
endfacet
endsolid t
"""


def _with_mesh(filename: str) -> str:
    return VALID_URDF.replace(
        '<link name="l1">',
        '<link name="l1">\n'
        f'    <visual><geometry><mesh filename="{filename}"/></geometry></visual>')


def test_load_by_name_goes_through_the_screened_path():
    robot = ud.load("ur5")
    assert robot.source == "ur5" and robot.nv == 6 and not robot.floating_base
    assert robot.is_fixed_base
    assert robot.urdf.path.endswith("ur5_robot.urdf")
    assert len(robot.visual_model.geometryObjects) > 0          # meshes resolved
    assert ud.load(robot) is robot


def test_names_match_example_robot_data_own_loader():
    """Same nq/nv as example_robot_data.load, free flyer included (floating base detected).

    example-robot-data builds mimic joints independent (Pinocchio's default); urdfdyn couples
    them by default, so the Panda's mimic finger is one DOF fewer."""
    import example_robot_data as erd
    for name in ("ur5", "panda", "solo12", "double_pendulum_continuous"):
        ours = ud.load(name, geometry=False, mimic="independent")
        theirs = erd.load(name)
        assert (ours.nq, ours.nv) == (theirs.model.nq, theirs.model.nv), name
    panda, theirs = ud.load("panda", geometry=False), erd.load("panda")
    assert (panda.nq, panda.nv) == (theirs.model.nq - 1, theirs.model.nv - 1)
    assert [m.name for m in panda.mimic_joints] == ["panda_finger_joint2"]


def test_floating_base_loads_and_pinocchio_gives_its_dynamics():
    robot = ud.load("solo12", geometry=False)
    assert robot.floating_base and not robot.is_fixed_base
    assert robot.joint_names[0] == "root_joint" and robot.nq == robot.nv + 1
    angles = np.random.default_rng(0).uniform(-1, 1, (3, robot.nv))
    assert np.allclose(robot.angles_from_q(robot.q_from_angles(angles)), angles, atol=1e-12)
    ref = ud.PinocchioDynamics(robot)
    M = ref.mass_matrix(angles)
    assert M.shape == (3, 18, 18) and np.all(np.linalg.eigvalsh(M) > 0)
    assert ref.gravity_vector(angles).shape == (3, 18)


def test_every_listed_robot_loads_or_says_why():
    failures = {}
    for entry in robot_entries():
        if entry.urdf is None:
            assert entry.note                       # e.g. cassie: SDF only
            with pytest.raises(InvalidUrdf, match="cannot be loaded"):
                robot_entry(entry.name)
            continue
        try:
            robot = ud.load(entry.name, geometry=False)
        except InvalidUrdf as exc:   # coupled (the default): mimics Pinocchio cannot couple
            assert "bad-mimic" in str(exc) and exc.joint, entry.name
            robot = ud.load(entry.name, geometry=False, mimic="independent")
            failures[entry.name] = str(exc)
        assert robot.floating_base == entry.floating
        failures.setdefault(entry.name, None)
    assert "cassie" not in failures and len(failures) >= 60
    assert failures["panda"] is None and failures["romeo"] is not None   # see test_mimic


def test_unknown_name_lists_the_choices():
    with pytest.raises(InvalidUrdf,
                       match="neither a URDF file nor an example-robot-data robot.*ur5"):
        ud.load("no_such_robot")
    assert is_robot_name("ur5") and not is_robot_name("arm.urdf") and not is_robot_name("a/b")
    with pytest.raises(InvalidUrdf, match="missing.urdf: no such file"):
        ud.load("missing.urdf")


def test_package_found_from_the_files_location(tmp_path):
    pkg = tmp_path / "my_pkg"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    (pkg / "meshes" / "part.stl").write_text(STL)
    (pkg / "package.xml").write_text("<package/>")  # the URDF's own ROS package: meshes allowed
    urdf = pkg / "urdf" / "robot.urdf"
    urdf.write_text(_with_mesh("package://my_pkg/meshes/part.stl"))
    robot = ud.load(urdf)
    assert len(robot.visual_model.geometryObjects) == 1
    assert robot.visual_model.geometryObjects[0].meshPath == str(pkg / "meshes" / "part.stl")
    assert check_meshes(read_urdf(urdf)) == {
        "package://my_pkg/meshes/part.stl": str(pkg / "meshes" / "part.stl")}


def test_package_given_by_package_dirs(tmp_path):
    share = tmp_path / "share"
    (share / "other_pkg" / "meshes").mkdir(parents=True)
    (share / "other_pkg" / "meshes" / "part.stl").write_text(STL)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    urdf = elsewhere / "robot.urdf"
    urdf.write_text(_with_mesh("package://other_pkg/meshes/part.stl"))
    with pytest.raises(InvalidUrdf) as info:
        ud.load(urdf)
    message = str(info.value)
    assert "package://other_pkg/meshes/part.stl" in message and "l1" in message
    assert f"{urdf}:5:" in message                       # file and line of the <mesh>
    robot = ud.load(urdf, package_dirs=[share])
    assert len(robot.visual_model.geometryObjects) == 1
    assert ud.load(urdf, geometry=False).visual_model is None   # dynamics only: meshes unread


def test_relative_mesh_path(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "part.stl").write_text(STL)
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(_with_mesh("meshes/part.stl"))
    robot = ud.load(urdf)
    assert os.path.samefile(robot.visual_model.geometryObjects[0].meshPath,
                            tmp_path / "meshes" / "part.stl")
    (tmp_path / "meshes" / "part.stl").unlink()
    with pytest.raises(InvalidUrdf, match="'meshes/part.stl' of link 'l1' not found"):
        ud.load(urdf)


def test_non_finite_numbers_are_refused():
    with pytest.raises(InvalidUrdf, match="non-finite"):
        from_text(VALID_URDF.replace('<mass value="1.5"/>', '<mass value="nan"/>'))
    with pytest.raises(InvalidUrdf, match="non-finite"):
        from_text(VALID_URDF.replace('xyz="0.3 0 0"', 'xyz="inf 0 0"'))


def test_check_meshes_on_a_robot_names_the_missing_file(tmp_path):
    robot = ud.load("ur5", geometry=False)
    found = check_meshes(robot)
    assert all(os.path.isfile(p) for p in found.values()) and len(found) > 5
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(_with_mesh("meshes/nothing.dae"))
    with pytest.raises(InvalidUrdf, match=r"robot.urdf:5: visual mesh 'meshes/nothing.dae'"):
        check_meshes(ud.load(urdf, geometry=False))


def test_floating_base_crosscheck_and_dof_names():
    """Per-velocity names: the free flyer's six, then the joints (crosscheck maps by them)."""
    robot = ud.load("solo12", geometry=False)
    assert robot.dof_names[:7] == ("root_joint.vx", "root_joint.vy", "root_joint.vz",
                                   "root_joint.wx", "root_joint.wy", "root_joint.wz", "FL_HAA")
    assert len(robot.dof_names) == robot.nv
    ref = ud.PinocchioDynamics(robot)
    report = ud.crosscheck(ud.PinocchioDynamics(robot), ref, samples=20, seed=0)
    assert report.passed
    fixed = ud.load("ur5", geometry=False)
    assert fixed.dof_names == fixed.joint_names


def test_velocity_units_name_prismatic_and_free_flyer_axes():
    """Used to print N vs N·m and m vs rad in the simulation summary."""
    panda = ud.load("panda", geometry=False, mimic="independent")
    assert panda.velocity_units == ("rad",) * 7 + ("m", "m")   # the two fingers slide
    coupled = ud.load("panda", geometry=False)   # the second finger follows the first
    assert coupled.velocity_units == ("rad",) * 7 + ("m",)
    solo = ud.load("solo12", geometry=False)
    assert solo.velocity_units[:6] == ("m", "m", "m", "rad", "rad", "rad")
    assert len(solo.velocity_units) == solo.nv
