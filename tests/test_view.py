"""``urdfdyn view``: the page's kinematic data against Pinocchio (in numpy here; the page's own
JavaScript in Chromium is tests/test_browser_view.py), the inertia objects, the CLI's refusals."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import commands
from urdfdyn.cli.main import main
from urdfdyn.lint.plausibility_geometry import equivalent_box
from urdfdyn.viz.view_model import principal_frame
from urdfdyn.viz.view_page import build_view_html

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
TOL = 1e-12   # [m, unitless]: the same products as Pinocchio's, in another order (rounding)


def view_data(html: str) -> dict:
    """The view model the page's script carries (its JSON)."""
    text = html.split("var VIEW = ", 1)[1].split(";\n", 1)[0]
    return json.loads(text.replace("<\\/", "</"))


def fk(view: dict, q) -> dict:
    """The page's forward kinematics, in numpy: path -> world pose (4, 4)."""
    poses = []
    for j in view["joints"]:
        v = 0.0
        if j["slider"] is not None:
            v = q[j["slider"]]
        elif j["mimic"]:
            v = j["mimic"][1] * q[j["mimic"][0]] + j["mimic"][2]
        m = np.eye(4)
        u = np.array(j["axis"])
        if j["kind"] == "revolute":
            k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
            m[:3, :3] = np.eye(3) + math.sin(v) * k + (1 - math.cos(v)) * k @ k
        elif j["kind"] == "prismatic":
            m[:3, 3] = u * v
        parent = np.eye(4) if j["parent"] < 0 else poses[j["parent"]]
        poses.append(parent @ np.array(j["placement"]).reshape(4, 4) @ m)
    return {n["path"]: (np.eye(4) if n["joint"] < 0 else poses[n["joint"]])
            @ np.array(n["placement"]).reshape(4, 4) for n in view["nodes"]}


def pinocchio_poses(robot, view, q) -> list:
    import pinocchio as pin
    angles = np.zeros(robot.nv)
    for s, v in zip(view["sliders"], q, strict=True):
        angles[robot.dof_names.index(s["name"])] = v
    data, vdata = robot.model.createData(), pin.GeometryData(robot.visual_model)
    pin.forwardKinematics(robot.model, data, robot.q_from_angles(angles))
    pin.updateGeometryPlacements(robot.model, data, robot.visual_model, vdata)
    return [vdata.oMg[g].homogeneous for g in range(robot.visual_model.ngeoms)], data


@pytest.mark.parametrize("name", [URDF2, str(ROOT / "urdf" / "planar_6dof.urdf"), "ur5",
                                  "panda"])
def test_view_data_moves_like_pinocchio(name):
    robot = ud.load(name)
    view = view_data(build_view_html(robot, inertia=True))
    rng = np.random.default_rng(7)
    paths = [n["path"] for n in view["nodes"] if "/robot/" in n["path"]]
    assert len(paths) == robot.visual_model.ngeoms
    for _ in range(5):
        q = [rng.uniform(s["lower"], s["upper"]) for s in view["sliders"]]
        poses = fk(view, q)
        expected, _ = pinocchio_poses(robot, view, q)
        worst = max(np.abs(poses[p] - e).max() for p, e in zip(paths, expected, strict=True))
        assert worst < TOL


def test_sliders_limits_and_mimic():
    planar = view_data(build_view_html(ud.load(URDF2)))["sliders"]
    assert [(s["name"], s["lower"], s["upper"], s["value"]) for s in planar] == [
        ("joint1", -math.pi, math.pi, 0.0), ("joint2", -math.pi, math.pi, 0.0)]   # continuous
    panda = ud.load("panda")
    view = view_data(build_view_html(panda))
    names = [s["name"] for s in view["sliders"]]
    assert "panda_finger_joint2" not in names and len(names) == panda.nv
    finger = next(j for j in view["joints"] if j["name"] == "panda_finger_joint2")
    assert finger["mimic"][0] == names.index("panda_finger_joint1") and finger["kind"] == \
        "prismatic"
    for s in view["sliders"]:   # the URDF's limits
        j = panda.model.joints[panda.model.getJointId(s["name"])]
        assert (s["lower"], s["upper"]) == (panda.model.lowerPositionLimit[j.idx_q],
                                            panda.model.upperPositionLimit[j.idx_q])


def test_a_start_outside_the_limits_is_the_nearest_limit(tmp_path):
    text = pathlib.Path(URDF2).read_text().replace(
        '<limit effort="20.0" velocity="10.0"/>',
        '<limit lower="0.5" upper="1.5" effort="20.0" velocity="10.0"/>').replace(
        'name="joint1" type="continuous"', 'name="joint1" type="revolute"')
    (tmp_path / "r.urdf").write_text(text)
    robot = ud.load(tmp_path / "r.urdf")
    html = build_view_html(robot)
    view = view_data(html)
    assert view["sliders"][0]["value"] == 0.5
    expected, _ = pinocchio_poses(robot, view, [0.5, 0.0])
    sent = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands(html)
            if c["type"] == "set_transform"}
    names = [g.name for g in robot.visual_model.geometryObjects]
    node = next(n["path"] for n in view["nodes"] if n["path"].endswith("/link2_0"))
    # the pose sent at load (float32) is the sliders' start, not q = 0
    assert np.abs(sent[node] - expected[names.index("link2_0")]).max() < 1e-6  # float32, ~1 m


def test_inertia_objects_are_the_equivalent_boxes():
    robot = ud.load(URDF2)
    html = build_view_html(robot, inertia=True)
    sent = {c["path"]: c for c in commands(html) if c["type"] == "set_object"}
    from urdfdyn.lint.inspect import inspect_urdf
    report = inspect_urdf(URDF2)
    for row in report.links:
        path = f"/urdfdyn/view/inertia/{row['name']}/shape"
        if not row["mass"] > 0:
            assert path not in sent
            continue
        geometry = sent[path]["object"]["geometries"][0]
        sides = equivalent_box(row["mass"], principal_frame(row["inertia"])[0])
        assert geometry["type"] == "BoxGeometry"
        assert np.allclose([geometry["width"], geometry["height"], geometry["depth"]], sides,
                           rtol=1e-6)   # float32 in the message
        material = sent[path]["object"]["materials"][0]
        assert material["transparent"] and material["opacity"] == pytest.approx(0.35)
        assert f"/urdfdyn/view/com/{row['name']}" in sent
    for joint in ("joint1", "joint2"):
        assert f"/urdfdyn/view/joint_frames/{joint}" in sent
        assert f"/urdfdyn/view/joint_axes/{joint}/shaft" in sent
    ellipsoid = build_view_html(robot, inertia=True, shape="ellipsoid")
    kinds = {c["object"]["geometries"][0]["type"] for c in commands(ellipsoid)
             if c["type"] == "set_object" and "/view/inertia/" in c["path"]}
    assert kinds == {"SphereGeometry"}    # meshcat's ellipsoid: a scaled sphere
    plain = build_view_html(robot)
    assert not [c for c in commands(plain) if "/urdfdyn/view/" in c.get("path", "")
                and "/robot/" not in c["path"]]


def test_cli_writes_the_page_and_lists_the_estimates(tmp_path, capsys):
    out = tmp_path / "v.html"
    assert main(["view", "ur5", "--inertia", "--html", str(out)]) == 0
    said = capsys.readouterr().out
    assert "6 joint slider(s)" in said and "inertia-vs-geometry (link wrist_1_link" in said
    html = out.read_text()
    assert 'data-code="inertia-vs-geometry"' in html and "estimate:" in html


@pytest.mark.parametrize("argv, message", [
    (["view", URDF2, "--live"], "--live is not available for view"),
    (["view", URDF2], "give --html PATH"),
    (["view", URDF2, "--html", URDF2], "--html"),
    (["view", URDF2, "--html", "x.html", "--inertia-shape", "cone"], "invalid choice"),
])
def test_cli_refusals_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert pathlib.Path(URDF2).read_text().startswith("<?xml")   # the URDF is untouched


def _with_visuals(text: str, rng) -> str:
    """Every link of a random tree gets a box visual at a random origin."""
    def box():
        xyz = " ".join(f"{v:.6f}" for v in rng.uniform(-0.2, 0.2, 3))
        rpy = " ".join(f"{v:.6f}" for v in rng.uniform(-3, 3, 3))
        return (f'    <visual><origin xyz="{xyz}" rpy="{rpy}"/><geometry><box size="0.05 0.1 '
                f'0.02"/></geometry></visual>\n  </link>')
    parts = text.split("  </link>")
    return "".join(p + box() for p in parts[:-1]) + parts[-1]


@pytest.mark.parametrize("seed", range(6))
def test_random_trees_move_like_pinocchio(seed, tmp_path):
    """Random trees (support.urdfgen: revolute, continuous, prismatic, fixed joints at random
    origins, non-unit axes): every geometry and centre of mass where Pinocchio puts it."""
    import pinocchio as pin

    from support.urdfgen import random_tree_urdf
    from urdfdyn.lint.inspect import inspect_urdf
    rng = np.random.default_rng(seed)
    path = tmp_path / "tree.urdf"
    path.write_text(_with_visuals(random_tree_urdf(rng, n_moving=5, n_fixed=2), rng))
    robot = ud.load(path)
    view = view_data(build_view_html(robot, inertia=True))
    rows = {r["name"]: r for r in inspect_urdf(str(path)).links}
    paths = [n["path"] for n in view["nodes"] if "/robot/" in n["path"]]
    for _ in range(3):
        q = [rng.uniform(s["lower"], s["upper"]) for s in view["sliders"]]
        poses = fk(view, q)
        expected, data = pinocchio_poses(robot, view, q)
        pin.updateFramePlacements(robot.model, data)
        for p, e in zip(paths, expected, strict=True):
            assert np.abs(poses[p] - e).max() < TOL
        for n in view["nodes"]:
            if n["what"] == "com":
                frame = robot.model.getFrameId(n["name"], pin.BODY)
                where = data.oMf[frame].act(np.asarray(rows[n["name"]]["com"], float))
                assert np.abs(poses[n["path"]][:3, 3] - where).max() < TOL
            if n["what"] == "inertia":   # the box's axes are the principal axes, in the world
                frame = robot.model.getFrameId(n["name"], pin.BODY)
                turn = data.oMf[frame].rotation
                world = turn @ np.asarray(rows[n["name"]]["inertia"]) @ turn.T
                axes = poses[n["path"]][:3, :3]
                local = axes.T @ world @ axes
                moments = np.sort(rows[n["name"]]["principal_moments"])
                scale = moments.max()
                assert np.abs(local - np.diag(moments)).max() < 1e-9 * scale   # eigh rounding
