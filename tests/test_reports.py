"""Reports render themselves: the robots list, without the CLI and without loading robots."""

from __future__ import annotations

import json

from urdfdyn.model.robot_list import RobotList, RobotRow


def _robots() -> RobotList:
    return RobotList([RobotRow("arm", "fixed", 6, 6, "/x/arm.urdf"),
                      RobotRow("legged_robot", "floating", 19, 18, "/x/l.urdf", note="rescaled"),
                      RobotRow("sdf_only", "fixed", error="described by an SDF file")])


def test_robot_list_text_is_an_aligned_table_then_the_failures():
    lines = _robots().to_text().splitlines()
    assert lines[0].split() == ["name", "base", "nq", "nv", "note"]
    assert set(lines[1]) <= {"-", " "}
    assert lines[2].split() == ["arm", "fixed", "6", "6"]
    assert lines[3].split() == ["legged_robot", "floating", "19", "18", "rescaled"]
    assert len(lines[2]) == lines[3].rindex("18") + 2                 # nv right-aligned
    assert "not loadable (1):" in lines and "  sdf_only: described by an SDF file" in lines
    assert lines[-1] == "2 robots loadable by name, e.g. `urdfdyn inspect arm`"


def test_robot_list_json_has_one_object_per_robot():
    data = json.loads(_robots().to_json())
    assert [d["name"] for d in data] == ["arm", "legged_robot", "sdf_only"]
    assert data[2] == {"name": "sdf_only", "base": "fixed", "nq": None, "nv": None,
                       "urdf": None, "note": "", "error": "described by an SDF file"}


def test_an_empty_list_says_so():
    assert RobotList([]).to_text().endswith("no robot loadable")
