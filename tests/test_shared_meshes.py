"""Overlaid runs share each mesh file once in the exported page (urdfdyn.viz.page), and the page
still runs byte for byte the commands meshcat would get. No browser here (test_browser_meshes)."""

from __future__ import annotations

import base64
import pathlib
import re
import struct

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import ERD, commands, packed_commands, sine
from urdfdyn.viz import build_frames, build_html
from urdfdyn.viz.page import SHARED_MIN_BYTES, PackedCommand, RecordingWindow, static_page

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _fan_stl(path: pathlib.Path, triangles: int, seed: int) -> None:
    """A binary STL of ``triangles`` random triangles (84 + 50 per triangle bytes)."""
    rng = np.random.default_rng(seed)
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", triangles))
        for corners in rng.uniform(-0.05, 0.05, size=(triangles, 9)):
            f.write(struct.pack("<12fH", 0, 0, 0, *corners, 0))


TWIN_URDF = """<?xml version="1.0"?>
<robot name="twins">
  <link name="base"><visual><geometry><mesh filename="meshes/part.stl"/></geometry></visual>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0"
      iyz="0"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><mesh filename="meshes/part.stl"/></geometry>
    </visual>
    <visual><origin xyz="0.4 0 0"/><geometry><mesh filename="meshes/other.stl"/></geometry>
    </visual>
    <visual><geometry><box size="0.3 0.02 0.02"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit effort="1" velocity="1" lower="-3" upper="3"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def twins(tmp_path_factory):
    folder = tmp_path_factory.mktemp("twins")
    (folder / "meshes").mkdir()
    _fan_stl(folder / "meshes" / "part.stl", 40, seed=1)    # 2084 bytes
    _fan_stl(folder / "meshes" / "other.stl", 30, seed=2)   # 1584 bytes
    (folder / "twins.urdf").write_text(TWIN_URDF)
    return ud.load(folder / "twins.urdf")


def _window(robot, runs):
    """(RecordingWindow of the scene and animation of ``runs``, its Frames)."""
    import meshcat

    from urdfdyn.viz.scene import send_animation, send_scene
    frames = build_frames(robot, runs, fps=10)
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    send_scene(vis, robot, frames)
    send_animation(vis, frames)
    return window, frames


def _three_runs(nv: int) -> dict:
    return {f"run{i}": sine(nv, duration=1.0, amplitude=0.3 * (i + 1)) for i in range(3)}


def test_each_distinct_mesh_file_is_stored_once(twins):
    window, frames = _window(twins, _three_runs(twins.nv))
    html = static_page(window.commands)
    table = html.split("var meshes = ", 1)[1].split(";\n", 1)[0]
    # two distinct files (part.stl drawn by two geometries), 3 runs: 9 mesh objects, 2 entries
    assert table.count('":') == 2
    shared = [c for c in window.commands if c.meshes]
    assert len(shared) == 3 * 3
    folder = pathlib.Path(twins.visual_model.geometryObjects[0].meshPath).parent
    blobs = [base64.b64decode(b) for b in re.findall(r'"[0-9a-f]{24}": "([A-Za-z0-9+/=]+)"',
                                                     table)]
    for path in folder.iterdir():   # each file's bytes are in exactly one table entry
        assert sum(path.read_bytes() in b for b in blobs) == 1, path.name


def test_page_runs_the_same_bytes_as_the_inline_page(twins):
    window, _ = _window(twins, _three_runs(twins.nv))
    shared, inline = static_page(window.commands), static_page(window.commands,
                                                               share_meshes=False)
    recorded = [bytes(c) for c in window.commands]
    assert packed_commands(shared) == recorded == packed_commands(inline)
    assert "var meshes = {}" in inline
    assert len(shared) < len(inline)


def test_plain_bytes_and_small_meshes_stay_inline(twins):
    window, _ = _window(twins, _three_runs(twins.nv))
    plain = [bytes(c) for c in window.commands]     # what a caller's own recorder would give
    html = static_page(plain)
    assert "var meshes = {}" in html and packed_commands(html) == plain
    for command in window.commands:   # spans cover exactly the mesh blobs, big enough to share
        assert isinstance(command, PackedCommand)
        assert all(end - start >= SHARED_MIN_BYTES for start, end in command.meshes)


def test_stl_blob_is_the_file_bytes(twins):
    window, frames = _window(twins, {"one": sine(twins.nv, duration=0.5)})
    geometry = twins.visual_model.geometryObjects[0]
    data = pathlib.Path(geometry.meshPath).read_bytes()
    drawing = [c for c in window.commands if c.meshes and data in c]
    assert len(drawing) == 2                    # part.stl: the base and the arm's first visual
    for command in drawing:
        (start, end), = command.meshes
        assert command[start:end].endswith(data)   # msgpack ext header, then the file
    decoded = commands(static_page(window.commands))
    objects = [c for c in decoded if c["type"] == "set_object" and c["path"].endswith("/shape")]
    assert len(objects) == len(frames.node_paths)


@pytest.mark.skipif(ERD is None or not ERD.is_file(), reason="example-robot-data not installed")
def test_four_overlaid_ur5_runs_within_1_3_of_one_run():
    """Issue 15's bound: four overlaid UR5 runs (same trajectory length) <= 1.3 x one run's page
    size; without sharing they would be ~3.7 x (each run inlining the ~6.7 MB of DAE files)."""
    robot = ud.load(ERD, package_dirs=[str(ERD.parents[2].parent.parent)])
    rng = np.random.default_rng(15)
    amplitudes = rng.uniform(0.3, 1.0, size=4)
    runs = {f"run{i}": sine(robot.nv, duration=5.0, amplitude=a)
            for i, a in enumerate(amplitudes)}
    one = build_html(robot, build_frames(robot, {"run0": runs["run0"]}, fps=30))
    four_frames = build_frames(robot, runs, fps=30)
    four = build_html(robot, four_frames)
    inline = build_html(robot, four_frames, share_meshes=False)
    assert len(four) <= 1.3 * len(one), (len(four), len(one))
    assert len(inline) > 3 * len(one)      # what sharing saves: the test can fail
    meshes = {c["object"]["geometries"][0]["format"] for c in commands(four)
              if c["type"] == "set_object" and c["path"].endswith("/shape")}
    assert meshes == {"dae"}
