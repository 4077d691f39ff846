"""Meshes stay inside their package: a mesh path leaving the URDF's folder and the package folders
(``..``, absolute paths, ``file://``, symlinks, the parent-folder package search) is an error naming
the mesh, link and line, unless the caller opts in; nothing outside is inlined into a page.
"""

from __future__ import annotations

import os
import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from support.special_files import call_with_timeout, make_fifo, run_main
from urdfdyn.errors import InvalidUrdf
from urdfdyn.lint.inspect import inspect_urdf
from urdfdyn.model.meshes import check_meshes
from urdfdyn.model.robot_names import is_robot_name
from urdfdyn.model.urdf_text import read_urdf

SECRET = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n# SECRET-CONTENT-4711\n"
"""An OBJ mesh whose marker must never reach an exported page unless the user opted in."""

TEMPLATE = """<?xml version="1.0"?>
<robot name="bot">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0"
      iyz="0"/></inertial>
    <visual><geometry><mesh filename="{filename}"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit effort="1" velocity="1" lower="-3" upper="3"/></joint>
</robot>
"""
MESH_LINE = 7
"""Line of the ``<mesh>`` in :data:`TEMPLATE`."""


@pytest.fixture
def layout(tmp_path):
    """tmp/secret.obj (outside), tmp/share/pkg/robots/bot.urdf, tmp/share/pkg/meshes/ok.obj."""
    (tmp_path / "secret.obj").write_text(SECRET)
    pkg = tmp_path / "share" / "pkg"
    (pkg / "robots").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "ok.obj").write_text(SECRET.replace("SECRET-CONTENT-4711", "ok"))
    (pkg / "robots" / "m").mkdir()
    (pkg / "robots" / "m" / "near.obj").write_text(SECRET.replace("SECRET-CONTENT-4711", "near"))
    return tmp_path


def _urdf(layout, filename) -> pathlib.Path:
    path = layout / "share" / "pkg" / "robots" / "bot.urdf"
    path.write_text(TEMPLATE.format(filename=filename))
    return path


def _escapes(layout):
    secret = layout / "secret.obj"
    link = layout / "share" / "pkg" / "robots" / "m" / "link.obj"
    if not link.exists():
        link.symlink_to(secret)          # inside by name, outside in fact
    return {
        "package-dotdot": "package://pkg/../../secret.obj",
        "package-deep-dotdot": "package://pkg/meshes/../../../secret.obj",
        "relative-dotdot": "../../../secret.obj",
        "absolute": str(secret),
        "file-uri": "file://" + str(secret),
        "symlink": "m/link.obj",
        "parent-search": f"package://{layout.name}/secret.obj",   # found in a parent folder
    }


ESCAPES = ["package-dotdot", "package-deep-dotdot", "relative-dotdot", "absolute", "file-uri",
           "symlink", "parent-search"]


@pytest.mark.parametrize("case", ESCAPES)
def test_a_mesh_leaving_its_folders_is_refused_naming_mesh_link_and_line(layout, case):
    filename = _escapes(layout)[case]
    urdf = _urdf(layout, filename)
    share = str(layout / "share")
    with pytest.raises(InvalidUrdf, match="outside") as info:
        ud.load(urdf, package_dirs=[share])
    err = info.value
    assert filename in str(err) and "'arm'" in str(err) and "--allow-outside-meshes" in str(err)
    assert (err.link, err.line, err.path) == ("arm", MESH_LINE, str(urdf))
    assert ud.load(urdf, package_dirs=[share], geometry=False).visual_model is None  # dynamics
    # the explicit opt-in loads it, and the page then inlines it (what the user asked for)
    robot = ud.load(urdf, package_dirs=[share], allow_outside_meshes=True)
    assert os.path.samefile(robot.visual_model.geometryObjects[0].meshPath, layout / "secret.obj")
    # lint warns (it reads no mesh), naming the mesh and the link
    report = inspect_urdf(urdf, package_dirs=[share])
    found = [f for f in report.findings if f.code == "mesh-outside"]
    assert len(found) == 1 and found[0].link == "arm" and found[0].line == MESH_LINE


@pytest.mark.parametrize("case", ["package-dotdot", "absolute", "file-uri", "symlink"])
def test_the_cli_never_inlines_an_outside_mesh_without_the_flag(layout, case):
    urdf = _urdf(layout, _escapes(layout)[case])
    page = layout / "page.html"
    argv = ["simulate", urdf, "--duration", "0.02", "--dt", "0.01", "--quiet", "--package-dir",
            layout / "share", "--html", page]
    code, _, err = run_main(*argv)
    assert code == 2 and "outside" in err and len(err.strip().splitlines()) == 1, err
    assert not page.exists()
    code, _, err = run_main(*argv, "--allow-outside-meshes")
    assert code == 0, err
    assert page.stat().st_size > 0


def test_meshes_inside_their_folders_still_load(layout):
    share = str(layout / "share")
    for filename in ("package://pkg/meshes/ok.obj", "m/near.obj",
                     str(layout / "share" / "pkg" / "robots" / "m" / "near.obj"),
                     "file://" + str(layout / "share" / "pkg" / "robots" / "m" / "near.obj"),
                     "package://pkg/robots/../meshes/ok.obj"):    # '..' that stays inside
        urdf = _urdf(layout, filename)
        robot = ud.load(urdf, package_dirs=[share])
        path = robot.visual_model.geometryObjects[0].meshPath
        assert path == check_meshes(read_urdf(urdf), [share])[filename]  # what was checked
        assert "SECRET" not in pathlib.Path(path).read_text()
    # the URDF's own folder is allowed without any package folder
    robot = ud.load(_urdf(layout, "m/near.obj"))
    assert robot.visual_model.ngeoms == 1


def test_the_package_search_through_parent_folders_needs_the_package_given(layout):
    """``package://pkg`` found only through a parent folder lies outside the URDF's folder: it is
    refused unless the folder is given or the URDF lives in that ROS package (package.xml)."""
    urdf = _urdf(layout, "package://pkg/meshes/ok.obj")
    with pytest.raises(InvalidUrdf, match="--package-dir"):
        ud.load(urdf)
    (layout / "share" / "pkg" / "package.xml").write_text("<package/>")
    assert ud.load(urdf).visual_model.ngeoms == 1


def test_a_fifo_mesh_is_refused_not_read(layout):
    make_fifo(layout / "share" / "pkg" / "robots" / "m" / "pipe.obj")
    urdf = _urdf(layout, "m/pipe.obj")
    with pytest.raises(InvalidUrdf, match="FIFO") as info:
        call_with_timeout(ud.load, urdf)
    assert info.value.link == "arm"


def test_export_reads_mesh_files_as_regular_files_only(layout, tmp_path):
    urdf = _urdf(layout, "m/near.obj")
    robot = ud.load(urdf)
    mesh = layout / "share" / "pkg" / "robots" / "m" / "near.obj"
    mesh.unlink()
    make_fifo(mesh)                              # swapped in after the robot was loaded
    traj = (np.linspace(0.0, 1.0, 3), np.zeros((3, 1)))
    with pytest.raises(InvalidUrdf, match="FIFO"):
        call_with_timeout(ud.export_html, robot, traj, tmp_path / "p.html")
    assert not (tmp_path / "p.html").exists()


@pytest.mark.skipif(not is_robot_name("ur5"), reason="example-robot-data not installed")
@pytest.mark.parametrize("name", ["ur5", "panda", "talos", "solo12"])
def test_example_robot_data_meshes_are_inside_their_packages(name):
    robot = ud.load(name)                       # with geometry: every mesh resolved and checked
    meshes = [g.meshPath for g in robot.visual_model.geometryObjects if os.sep in g.meshPath]
    assert meshes and all(os.path.isfile(m) for m in meshes)
