"""Robot names: a typo gets a did-you-mean, and every example-robot-data variant loads its own
URDF (as the loader classes say) or is refused with the reason, never another robot's file."""

from __future__ import annotations

import os

import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidUrdf
from urdfdyn.model.robot_names import did_you_mean, robot_entries, robot_entry


@pytest.mark.parametrize("typo,meant", [("pandaa", "panda"), ("UR5", "ur5"), ("Solo12", "solo12"),
                                        ("talos_leg", "talos_legs"), ("tiago_nohand",
                                                                      "tiago_no_hand")])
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
    after the robot when the table points elsewhere); no two names share a file."""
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
        assert entry.urdf not in files, (entry.name, files.get(entry.urdf))
        files[entry.urdf] = entry.name


def test_talos_legs_is_refused_not_the_full_talos():
    with pytest.raises(InvalidUrdf, match="talos_legs.*builds this model in Python.*'talos'"):
        ud.load("talos_legs", geometry=False)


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
