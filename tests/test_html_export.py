"""Static HTML export: one offline file, meshcat's animation of the frames, camera, legend,
overlays, meshes (STL/OBJ/DAE, package://) and missing meshes. No browser here (test_browser)."""

from __future__ import annotations

import math
import os
import pathlib
import re
import struct

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import ERD, commands, sine
from urdfdyn.viz import build_frames, export_html

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def robot3():
    return ud.load(ROOT / "urdf" / "planar_3dof.urdf")


@pytest.fixture(scope="module")
def page3(robot3, tmp_path_factory):
    path = tmp_path_factory.mktemp("html") / "run.html"
    traj = sine(3, duration=2.0)
    traj.metadata.update(dt=0.01)
    out = export_html(robot3, traj, path, fps=30)
    return out, path.read_text(encoding="utf-8"), build_frames(robot3, traj, fps=30)


def test_one_offline_file(page3):
    out, html, _ = page3
    assert os.path.isfile(out)
    assert html.startswith("<!DOCTYPE html>")
    # nothing fetched from the network: no external scripts, styles, images or fetch() calls
    assert not re.search(r'<(script|link|img)[^>]+(src|href)=', html)
    assert "fetch(" not in html.split("var viewer", 1)[1]
    assert "MeshCat.Viewer" in html and len(html) > 500_000  # meshcat's main.min.js inlined


def test_animation_plays_loops_and_matches_frames(page3):
    _, html, frames = page3
    cmds = commands(html)
    [anim] = [c for c in cmds if c["type"] == "set_animation"]
    assert anim["options"] == {"play": True, "repetitions": math.inf}
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    base = frames.node_paths[0]
    assert base not in clips  # the fixed base box has no track
    assert set(clips) == set(frames.node_paths[1:])
    node = 3
    clip = clips[frames.node_paths[node]]
    assert clip["fps"] == 30
    tracks = {t["name"]: t for t in clip["tracks"]}
    position = tracks[".position"]["keys"]
    assert [k["time"] for k in position] == list(range(len(frames.times)))
    np.testing.assert_allclose([k["value"] for k in position],
                               frames.transforms[:, node, :3, 3], atol=1e-6)  # float32
    assert len(tracks[".quaternion"]["keys"]) == len(frames.times)


def test_objects_materials_and_camera(page3, robot3):
    _, html, frames = page3
    cmds = commands(html)
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    for path in frames.node_paths:
        assert path + "/shape" in objects
    box = objects[frames.node_paths[1] + "/shape"]["object"]
    assert box["geometries"][0]["type"] == "BoxGeometry"
    colour = robot3.visual_model.geometryObjects[1].meshColor
    expected = sum(int(round(c * 255)) << s for c, s in zip(colour[:3], (16, 8, 0), strict=True))
    assert box["materials"][0]["color"] == expected  # the URDF's colour
    assert "/urdfdyn/sine/trace" in objects
    camera = [c for c in cmds if c["path"] == "/Cameras/default/rotated/<object>"]
    assert camera and camera[0]["property"] == "position"
    x, y, z = camera[0]["value"]  # rotated frame: world (x, -z, y)
    assert z > 0 and abs(x) < 1e-6  # planar arm: seen from -y
    assert np.hypot(y, z) > 1.0


def test_legend_names_robot_controller_integrator_duration(page3):
    _, html, _ = page3
    legend = html.split('<div id="urdfdyn-legend"', 1)[1].split("</div></div>", 1)[0]
    for text in ("planar_3dof", "sine", "analytic", "2.00 s", "30 fps", "dt 0.01 s"):
        assert text in legend
    assert "<title>planar_3dof playback</title>" in html


def test_title_is_escaped(robot3, tmp_path):
    html = pathlib.Path(export_html(robot3, sine(3, duration=0.2), tmp_path / "x.html",
                                    title="<b>PD & friends</b>")).read_text()
    assert "&lt;b&gt;PD &amp; friends&lt;/b&gt;" in html and "<b>PD &" not in html


def test_overlay_runs_colours_opacity_legend(robot3, tmp_path):
    runs = {"pd": sine(3), "gravity only": sine(3, amplitude=-0.4), "zero": sine(3, 1.0)}
    html = pathlib.Path(export_html(robot3, runs, tmp_path / "compare.html", fps=15)).read_text()
    cmds = commands(html)
    colours, opacities = {}, {}
    for c in cmds:
        if c["type"] == "set_object" and c["path"].endswith("/shape"):
            run = c["path"].split("/")[2]
            colours.setdefault(run, set()).add(c["object"]["materials"][0]["color"])
            opacities.setdefault(run, set()).add(c["object"]["materials"][0]["opacity"])
    assert set(colours) == {"pd", "gravity_only", "zero"}
    assert all(len(v) == 1 for v in colours.values())
    assert len({v.pop() for v in colours.values()}) == 3  # one colour per run
    assert opacities["pd"] == {1.0} and opacities["zero"] == {np.float32(0.55)}
    traces = [c for c in cmds if c["type"] == "set_object" and c["path"].endswith("/trace")]
    assert len(traces) == 3
    for name in ("pd", "gravity only", "zero"):
        assert f"<b>{name}</b>" in html


def test_hidden_robot_option(robot3, tmp_path):
    html = pathlib.Path(export_html(robot3, sine(3, duration=0.5), tmp_path / "h.html",
                                    robot_visible=False)).read_text()
    hidden = [c for c in commands(html) if c["type"] == "set_property"
              and c["path"] == "/urdfdyn/sine/robot"]
    assert hidden and hidden[0]["value"] is False


def test_write_is_atomic_and_keeps_old_file_on_error(robot3, tmp_path):
    path = tmp_path / "run.html"
    path.write_text("old")
    with pytest.raises(ud.errors.InvalidInput):
        export_html(robot3, (np.array([0.0, 0.0]), np.zeros((2, 3))), path)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["run.html"]


def test_size_grows_linearly_with_frames(robot3, tmp_path):
    sizes = [os.path.getsize(export_html(robot3, sine(3, duration=d), tmp_path / f"{d}.html",
                                         legend=False)) for d in (2.0, 4.0, 8.0)]
    a, b = sizes[1] - sizes[0], sizes[2] - sizes[1]  # 60 and 120 more frames
    # linear up to msgpack's integer widths (frame numbers >= 128, >= 256 take 1-2 more bytes)
    assert b == pytest.approx(2 * a, rel=0.05)


# --------------------------------------------------------------------------- meshes
def _tetrahedron(folder: pathlib.Path):
    v = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], float)
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "tet.stl", "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(faces)))
        for a, b, c in faces:
            f.write(struct.pack("<12fH", 0, 0, 0, *v[a], *v[b], *v[c], 0))
    with open(folder / "tet.obj", "w") as f:
        f.writelines("v %g %g %g\n" % tuple(p) for p in v)
        f.writelines("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in faces)


MESH_URDF = """<?xml version="1.0"?>
<robot name="meshbot">
  <link name="base"><visual><geometry>
    <mesh filename="package://meshpkg/meshes/tet.stl" scale="2 2 2"/></geometry></visual></link>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0"
      iyz="0"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><mesh filename="meshes/tet.obj"/></geometry></visual>
    <visual><geometry><cylinder radius="0.02" length="0.3"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit effort="1" velocity="1" lower="-3" upper="3"/></joint>
</robot>
"""


@pytest.fixture
def meshbot(tmp_path):
    pkg = tmp_path / "meshpkg"
    _tetrahedron(pkg / "meshes")
    (pkg / "bot.urdf").write_text(MESH_URDF)
    return pkg


def test_stl_obj_package_urls_and_scale(meshbot, tmp_path):
    robot = ud.load(meshbot / "bot.urdf", package_dirs=[str(tmp_path)])
    traj = (np.linspace(0, 1, 11), np.linspace(0, 1, 11)[:, None])
    html = pathlib.Path(export_html(robot, traj, tmp_path / "m.html")).read_text()
    cmds = commands(html)
    shapes = {c["path"].split("/")[-2]: c for c in cmds
              if c["type"] == "set_object" and c["path"].endswith("/shape")}
    assert shapes["base_0"]["object"]["geometries"][0]["format"] == "stl"
    assert shapes["arm_0"]["object"]["geometries"][0]["format"] == "obj"
    assert shapes["arm_1"]["object"]["geometries"][0]["type"] == "CylinderGeometry"
    intrinsic = {c["path"].split("/")[-2]: np.reshape(c["matrix"], (4, 4)).T for c in cmds
                 if c["type"] == "set_transform" and c["path"].endswith("/shape")}
    np.testing.assert_allclose(intrinsic["base_0"], np.diag([2, 2, 2, 1]))  # mesh scale
    np.testing.assert_allclose(intrinsic["arm_1"] @ [0, 1, 0, 0], [0, 0, 1, 0], atol=1e-7)


def test_mesh_missing_at_load_names_the_file(meshbot, tmp_path):
    (meshbot / "meshes" / "tet.obj").unlink()
    with pytest.raises(ud.errors.InvalidUrdf, match="tet.obj"):
        ud.load(meshbot / "bot.urdf", package_dirs=[str(tmp_path)])


def test_mesh_missing_at_export_names_the_file(meshbot, tmp_path):
    robot = ud.load(meshbot / "bot.urdf", package_dirs=[str(tmp_path)])
    (meshbot / "meshes" / "tet.stl").unlink()
    with pytest.raises(ud.errors.InvalidUrdf, match=r"mesh file not found: .*tet\.stl"):
        export_html(robot, (np.array([0.0]), np.zeros((1, 1))), tmp_path / "m.html")
    assert not (tmp_path / "m.html").exists()


@pytest.mark.skipif(ERD is None or not ERD.is_file(), reason="example-robot-data not installed")
def test_ur5_with_dae_meshes(tmp_path):
    robots = ERD.parents[2]  # .../share/example-robot-data/robots
    robot = ud.load(ERD, package_dirs=[str(robots.parent.parent)])
    traj = sine(robot.nv, duration=1.0)
    html = pathlib.Path(export_html(robot, traj, tmp_path / "ur5.html")).read_text()
    formats = {c["object"]["geometries"][0].get("format") for c in commands(html)
               if c["type"] == "set_object" and c["path"].endswith("/shape")}
    assert formats == {"dae"}
    assert "tool0" in html  # the traced end of the chain


def test_robot_without_visuals_is_a_clear_error(tmp_path):
    from urdfdyn.model.robot import from_text
    text = MESH_URDF
    for _start in range(3):
        a = text.find("<visual>")
        if a < 0:
            break
        text = text[:a] + text[text.find("</visual>", a) + len("</visual>"):]
    robot = from_text(text)
    assert robot.visual_model.ngeoms == 0
    with pytest.raises(ud.errors.InvalidInput, match="no <visual> geometry"):
        export_html(robot, (np.array([0.0]), np.zeros((1, 1))), tmp_path / "x.html")


def test_camera_sees_every_geometry_not_just_origins(robot3, tmp_path):
    """Every corner of every box of the arm, at every frame, lies inside the exported page's
    camera cone (meshcat's 75° vertical field of view, looking at the scene's origin), so meshes
    and long links are not clipped."""
    traj = sine(3, duration=1.0, amplitude=1.0)
    html = pathlib.Path(export_html(robot3, traj, tmp_path / "cam.html", fps=10)).read_text()
    frames = build_frames(robot3, traj, fps=10)
    cmds = commands(html)
    shift = [c for c in cmds if c["type"] == "set_transform" and c["path"] == "/urdfdyn"]
    assert len(shift) == 1
    shift = np.reshape(shift[0]["matrix"], (4, 4)).T[:3, 3]  # meshcat sends column-major
    x, y, z = [c for c in cmds if c["path"] == "/Cameras/default/rotated/<object>"][0]["value"]
    camera = np.array([x, -z, y])    # the rotated camera frame: world (x, y, z) = local (x, -z, y)
    objects = list(robot3.visual_model.geometryObjects)
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    checked = 0
    for node, g in enumerate(frames.node_geometry):
        shape = objects[int(g)].geometry
        if not hasattr(shape, "halfSide"):
            continue
        corners = signs * np.asarray(shape.halfSide)                  # (8, 3) local
        T = frames.transforms[:, node]                                 # (F, 4, 4)
        world = np.einsum("fij,cj->fci", T[:, :3, :3], corners) + T[:, None, :3, 3] + shift
        sight = world - camera
        cos = sight @ -camera / (np.linalg.norm(sight, axis=-1) * np.linalg.norm(camera))
        # half-angle 37.5°, plus 1e-9° for rounding in the arccos of float64 values
        assert np.all(np.degrees(np.arccos(np.clip(cos, -1, 1))) <= 37.5 + 1e-9), node
        checked += 1
    assert checked >= 4   # the base and three link boxes
