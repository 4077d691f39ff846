"""Robot names: a typo gets a did-you-mean, and every example-robot-data variant loads its own
URDF (as the loader classes say) or is refused with the reason, never another robot's file."""

from __future__ import annotations

import os

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidUrdf
from urdfdyn.model.robot_list import MIMIC_NOTE
from urdfdyn.model.robot_names import did_you_mean, robot_entries, robot_entry


@pytest.mark.parametrize("typo,meant", [("pandaa", "panda"), ("UR55", "ur5"), ("Solo-12", "solo12"),
                                        ("talos_leg", "talos_legs"), ("Talos-Leg", "talos_legs"),
                                        ("tiago_nohand", "tiago_no_hand")])
def test_a_typo_gets_the_name_meant_first(typo, meant):
    with pytest.raises(InvalidUrdf, match="did you mean") as info:
        ud.load(typo, geometry=False)
    message = str(info.value)
    assert message.index(repr(meant)) == message.index("did you mean ") + len("did you mean ")
    assert len(message) < 300            # not a list of every robot


def test_no_close_name_gives_examples_not_the_whole_list():
    message = did_you_mean("zzzzqqq", [e.name for e in robot_entries()])
    assert "no robot has a similar name" in message and "urdfdyn robots" in message
    assert message.count(",") < 6


def test_the_cli_says_it_in_one_line(capsys):
    assert main(["inspect", "pandaa"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did you mean 'panda'?" in err[0]


def test_every_variant_loads_its_own_loaders_urdf_or_is_refused_with_the_reason():
    """The URDF file is the one named by the loader class of the name (or of the class named
    after the robot when the table points elsewhere); no two names share a file, except a
    variant cut out of another robot's file (talos_legs), which says so."""
    from example_robot_data import robots_loader

    files = {}
    for entry in robot_entries():
        if entry.urdf is None:
            assert entry.note
            with pytest.raises(InvalidUrdf, match="cannot be loaded"):
                robot_entry(entry.name)
            continue
        cls = getattr(robots_loader, entry.loader)
        assert os.path.basename(entry.urdf) == cls.urdf_filename, entry.name
        if entry.cut:
            assert "without the subtree of" in entry.note
            continue
        assert entry.urdf not in files, (entry.name, files.get(entry.urdf))
        files[entry.urdf] = entry.name


def test_every_listed_name_loads_with_the_loaders_size_or_is_refused_with_a_reason(capsys):
    """What `urdfdyn robots` lists: a loadable row loads by name (no meshes) with the nq and nv
    of Pinocchio's own build of the file its loader class names (found through the loader's
    getModelPath, with its free_flyer); the others are refused, saying why."""
    import pinocchio as pin
    from example_robot_data import robots_loader

    def reference(name, mimic):
        entry = robot_entry(name)
        cls = getattr(robots_loader, entry.loader)
        sub = os.path.join(cls.path, cls.urdf_subpath, cls.urdf_filename)
        path = os.path.join(robots_loader.getModelPath(sub), sub)
        if cls.free_flyer:
            return pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer(), mimic=mimic)
        return pin.buildModelFromUrdf(path, mimic=mimic)

    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    listed = [line.split()[0] for line in out.split("\n\n")[0].splitlines()[2:]]
    refused = [line.split(":")[0].strip() for line in out.split("not loadable")[1].splitlines()
               if line.startswith("  ")]
    assert sorted(listed + refused) == sorted(e.name for e in robot_entries())
    freed = [line.split()[0] for line in out.splitlines() if MIMIC_NOTE in line]
    for name in listed:
        # mimic joints coupled (the default) unless the list says they cannot be: then they
        # load freed, and the default load names the joint Pinocchio cannot couple
        coupled = name not in freed
        if not coupled:
            with pytest.raises(InvalidUrdf, match="bad-mimic"):
                ud.load(name, geometry=False)
        robot = ud.load(name, geometry=False, mimic="coupled" if coupled else "independent")
        if robot_entry(name).cut:          # talos_legs: checked against its loader below
            continue
        theirs = reference(name, coupled)
        assert (robot.nq, robot.nv) == (theirs.nq, theirs.nv), name
    assert refused == ["cassie"]           # SDF only: the one robot without a URDF
    for name in refused:
        with pytest.raises(InvalidUrdf, match=f"{name}' cannot be loaded: .+"):
            ud.load(name, geometry=False)


@pytest.mark.parametrize("typed", ["UR5", "Ur5", "PANDA", "Talos_Legs"])
def test_names_are_case_insensitive(typed):
    robot = ud.load(typed, geometry=False)
    assert robot_entry(typed).name == typed.lower()
    assert robot.urdf.path == robot_entry(typed.lower()).urdf
    assert ud.inspect_urdf(typed).passed


def test_talos_legs_is_talos_without_its_upper_body_lines_kept():
    """talos_legs: talos' URDF without torso_1_joint's subtree. Its bodies are talos' own; the
    loader's model has the same joints, frames and placements, and the same inertias but for the
    feet, where it adds the sole frames' inertia a second time (Pinocchio's addFrame appends a
    frame's inertia, already in the joint's): we check exactly that difference."""
    import example_robot_data as erd
    import pinocchio as pin

    legs, talos = ud.load("talos_legs", geometry=False), ud.load("talos", geometry=False)
    loader = erd.load("talos_legs").model
    assert legs.floating_base and (legs.nq, legs.nv) == (19, 18)
    assert legs.joint_names == talos.joint_names[:13] == tuple(loader.names[1:])
    assert [f.name for f in legs.model.frames] == [f.name for f in loader.frames]
    for i in range(1, legs.model.njoints):
        name = legs.model.names[i]
        expected = loader.inertias[i]
        ours = legs.model.inertias[i]
        for frame in loader.frames:
            if frame.parentJoint == i and frame.type == pin.FrameType.FIXED_JOINT:
                ours = ours + frame.placement.act(frame.inertia)   # the loader's second count
        # the same URDF numbers through the same Pinocchio sums: rounding only
        np.testing.assert_allclose(ours.toDynamicParameters(), expected.toDynamicParameters(),
                                   rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_array_equal(legs.model.inertias[i].toDynamicParameters(),
                                      talos.model.inertias[i].toDynamicParameters())
        np.testing.assert_array_equal(legs.model.jointPlacements[i].homogeneous,
                                      loader.jointPlacements[i].homogeneous)
    legs_text = legs.urdf.text.splitlines()       # lines kept: a line number is the file's
    full_text = talos.urdf.text.splitlines()
    assert len(legs_text) == len(full_text)
    for element in legs.urdf.root:
        line = element.sourceline
        assert legs_text[line - 1] == full_text[line - 1]
    assert 'name="torso_1_joint"' not in legs.urdf.text.split("<transmission")[0]


def test_talos_legs_says_it_is_talos_without_the_torso_subtree(capsys):
    from urdfdyn.cli.main import main

    robot = ud.load("Talos_Legs", geometry=False)
    assert robot.name == robot.model.name == "talos_legs" and robot.source == "Talos_Legs"
    assert robot.urdf.path == robot_entry("talos_legs").urdf     # messages name the real file
    assert main(["inspect", "Talos_Legs", "--quiet"]) == 0
    header = capsys.readouterr().out.splitlines()[0]
    assert header.startswith(f"talos_legs ({robot.urdf.path} without the subtree of "
                             "torso_1_joint): floating base"), header
    assert ud.inspect_urdf("talos_legs").to_dict()["cut"] == ["torso_1_joint"]


def test_ur3_is_the_ur3_and_says_what_upstream_maps_it_to():
    entry = robot_entry("ur3")
    assert os.path.basename(entry.urdf) == "ur3_robot.urdf"
    assert "UR5Loader" in entry.note
    assert ud.load("ur3", geometry=False).urdf.path.endswith("ur3_robot.urdf")


@pytest.mark.parametrize("name,file", [("talos_arm", "talos_left_arm.urdf"),
                                       ("tiago_no_hand", "tiago_no_hand.urdf"),
                                       ("icub_reduced", "icub_reduced.urdf"),
                                       ("panda_collision", "panda_collision.urdf")])
def test_named_variants_load_their_own_file(name, file):
    assert ud.load(name, geometry=False).urdf.path.endswith(file)
