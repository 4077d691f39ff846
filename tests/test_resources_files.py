"""Bounded resources of files and playback: crafted ``.npz`` trajectories are refused before
anything inflates, playback frames and page size are bounded, and odd-but-valid meshes and
numbers give a clear error or a page, never an internal error (issue 10, point 6)."""

from __future__ import annotations

import io
import json
import pathlib
import zipfile

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import Traj, sine
from urdfdyn.cli.main import main
from urdfdyn.sim import npz_screen
from urdfdyn.viz import export_html
from urdfdyn.viz.frames import MAX_FRAMES, MAX_PAGE_BYTES, build_frames, page_bytes

ROOT = pathlib.Path(__file__).resolve().parents[1]
ARM2 = str(ROOT / "urdf" / "planar_2dof.urdf")


@pytest.fixture(scope="module")
def arm2_robot():
    return ud.load(ARM2)


@pytest.fixture(scope="module")
def run_file(tmp_path_factory, arm2_robot):
    """A valid saved trajectory of the 2-DOF arm (its members are rewritten by the tests)."""
    traj = ud.simulate(ud.PinocchioDynamics(arm2_robot), [0.1, 0.2], duration=0.05, dt=1e-3)
    return traj.save(tmp_path_factory.mktemp("runs") / "run.npz")


def _members(path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as zf:
        return {i.filename: zf.read(i) for i in zf.infolist()}


def _rezip(path, members: dict[str, bytes]) -> str:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return str(path)


def _npy(array) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()


def _header_only(shape, descr="<f8", tail=b"\0" * 64) -> bytes:
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": descr, "fortran_order": False,
                                                  "shape": shape})
    return buffer.getvalue() + tail


def _refused(path, *words):
    with pytest.raises(ud.errors.InvalidTrajectory) as info:
        ud.Trajectory.load(path)
    message = str(info.value)
    assert str(path) in message, message
    for word in words:
        assert word in message, message
    return message


# ---------------------------------------------------------------- crafted .npz files
def test_a_header_claiming_a_huge_shape_is_refused_before_allocation(tmp_path, run_file):
    """(10**12, 6) float64 is 48 TB: numpy would allocate it before reading."""
    members = _members(run_file)
    members["q.npy"] = _header_only((10**12, 6))
    path = _rezip(tmp_path / "huge.npz", members)
    _refused(path, "'q.npy'", "(1000000000000, 6)", "crafted")


def test_a_metadata_zip_bomb_is_refused_from_the_zip_directory(tmp_path, run_file):
    """8 MB of zeros deflate to ~8 kB; the directory's file_size gives it away unread."""
    members = _members(run_file)
    members["metadata.npy"] = _header_only((), descr="<U2000000", tail=b"\0" * 8_000_000)
    path = _rezip(tmp_path / "bomb.npz", members)
    assert pathlib.Path(path).stat().st_size < 100_000
    _refused(path, "'metadata.npy'", "inflates to", str(npz_screen.MAX_TEXT_BYTES))


def test_arrays_over_the_budget_are_refused_before_loading(run_file, monkeypatch):
    monkeypatch.setattr(npz_screen, "MAX_ARRAY_BYTES", 1000)
    _refused(run_file, "inflate to", "GiB")


@pytest.mark.parametrize("member, array, words", [
    ("q.npy", np.array([["a", "b"]] * 51), ["dtype", "'q.npy'"]),
    ("saturated.npy", np.zeros((51, 2)), ["dtype", "'saturated.npy'"]),
    ("version.npy", np.array("1"), ["dtype", "'version.npy'"]),
    ("metadata.npy", np.array(["{}", "{}"]), ["scalar", "'metadata.npy'"]),
    ("joint_names.npy", np.array("j1"), ["shape (n,)", "'joint_names.npy'"]),
    ("t.npy", np.zeros((51, 1)), ["'t'", "shape"]),
])
def test_wrong_dtypes_and_shapes_are_refused_from_the_headers(tmp_path, run_file, member, array,
                                                              words):
    members = _members(run_file)
    members[member] = _npy(array)
    _refused(_rezip(tmp_path / "bad.npz", members), *words)


BAD_METADATA = {
    "urdf-number": {"urdf": 5}, "dirs-string": {"package_dirs": "abc"},
    "dirs-numbers": {"package_dirs": [1, 2]}, "dt-string": {"dt": "x"},
    "dt-bool": {"dt": True}, "steps-float": {"steps": 1.5},
    "controller-list": {"controller": ["pd"]}, "sha-dict": {"urdf_sha256": {}},
    "units-number": {"joint_units": 3},
}


@pytest.mark.parametrize("name", [*BAD_METADATA, "a-list", "a-number", "nested"])
def test_metadata_of_the_wrong_json_type_is_invalid_not_a_crash(tmp_path, run_file, capsys,
                                                                name):
    if name in BAD_METADATA:
        text = json.dumps(BAD_METADATA[name])
    else:
        text = {"a-list": "[1, 2]", "a-number": "5", "nested": "[" * 100_000 + "]" * 100_000}[name]
    members = _members(run_file)
    members["metadata.npy"] = _npy(np.array(text))
    path = _rezip(tmp_path / f"{name}.npz", members)
    message = _refused(path)
    if name in BAD_METADATA:
        assert repr(next(iter(BAD_METADATA[name]))) in message
    assert main(["play", path, "--urdf", ARM2, "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error" not in err[0], err


def test_random_damage_to_a_file_is_a_trajectory_or_invalid_never_a_crash(tmp_path, run_file):
    """Seeded byte flips, truncations and header edits of a valid file: every outcome is a
    loaded Trajectory or InvalidTrajectory (any other exception is an exit-3 bug)."""
    rng = np.random.default_rng(10)
    data = pathlib.Path(run_file).read_bytes()
    outcomes = {"loaded": 0, "refused": 0}
    for k in range(300):
        damaged = bytearray(data)
        mode = k % 3
        if mode == 0:
            for _ in range(int(rng.integers(1, 4))):
                damaged[int(rng.integers(0, len(damaged)))] = int(rng.integers(0, 256))
        elif mode == 1:
            damaged = damaged[:int(rng.integers(4, len(damaged)))]
        else:   # rewrite one member with random header fields
            members = _members(run_file)
            name = str(rng.choice(sorted(members)))
            shape = tuple(int(x) for x in rng.integers(0, 10**int(rng.integers(1, 13)),
                                                       int(rng.integers(0, 3))))
            descr = str(rng.choice(["<f8", "<i8", "|b1", "<U7", "<c16", "|O", ">f4"]))
            members[name] = _header_only(shape, descr=descr,
                                         tail=bytes(int(rng.integers(0, 200))))
            damaged = bytearray(pathlib.Path(_rezip(tmp_path / "m.npz", members)).read_bytes())
        path = tmp_path / f"damaged{k}.npz"
        path.write_bytes(bytes(damaged))
        try:
            ud.Trajectory.load(path)
            outcomes["loaded"] += 1
        except ud.errors.InvalidTrajectory:
            outcomes["refused"] += 1
    assert outcomes["refused"] > 150, outcomes


# ---------------------------------------------------------------- playback bounds
def test_a_trajectory_spanning_1e6_s_is_refused_before_frames_are_built(arm2_robot):
    """Before: 3e7 frames, past 6 GB. The message gives an fps that fits."""
    long_run = Traj(np.array([0.0, 5e5, 1e6]), np.zeros((3, 2)))
    with pytest.raises(ud.errors.InvalidInput, match=f"more than the {MAX_FRAMES} allowed") as e:
        build_frames(arm2_robot, long_run, fps=30)
    fps = float(str(e.value).split("--fps ")[1].split()[0])
    frames = build_frames(arm2_robot, long_run, fps=fps)   # the suggestion fits
    assert len(frames.times) <= MAX_FRAMES


def test_the_page_size_is_estimated_before_frames_are_built(arm2_robot):
    nodes = arm2_robot.visual_model.ngeoms
    runs = {f"r{i}": sine(2, duration=3000.0, rate=1.0) for i in range(8)}
    count = 3000 * 30 + 1
    assert count <= MAX_FRAMES and page_bytes(count, 8 * nodes) > MAX_PAGE_BYTES
    with pytest.raises(ud.errors.InvalidInput, match="MiB animation"):
        build_frames(arm2_robot, runs, fps=30)


def test_play_cli_bounds_frames_and_max_frames_raises_the_bound(tmp_path, capsys, arm2_robot):
    t = np.linspace(0.0, 1e6, 3)
    zeros = np.zeros((3, 2))
    traj = ud.Trajectory(t=t, q=zeros, dq=zeros, ddq=zeros, tau=zeros, kinetic=np.zeros(3),
                         potential=np.zeros(3), joint_names=arm2_robot.joint_names)
    path = traj.save(tmp_path / "long.npz")
    out = str(tmp_path / "long.html")
    assert main(["play", path, "--urdf", ARM2, "--html", out]) == 2
    err = capsys.readouterr().err
    assert "--max-frames" in err and "--fps" in err and not pathlib.Path(out).exists()
    assert main(["play", path, "--urdf", ARM2, "--html", out, "--fps", "1e-4",
                 "--max-frames", "200"]) == 0
    assert pathlib.Path(out).exists()
    assert main(["play", path, "--urdf", ARM2, "--html", out, "--max-frames", "0"]) == 2


# ---------------------------------------------------------------- odd but valid models
OBJ = (b"# made by caf\xe9 tools \xff\xfe (Latin-1, not UTF-8)\n"
       b"v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")


def _mesh_robot(tmp_path, *, xyz="0 0 0", box=None):
    (tmp_path / "tri.obj").write_bytes(OBJ)
    shape = f'<box size="{box}"/>' if box else '<mesh filename="tri.obj"/>'
    text = f"""<?xml version="1.0"?>
<robot name="odd">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01"
    iyz="0" izz="0.01"/></inertial><visual><geometry>{shape}</geometry></visual></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="{xyz}"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""
    path = tmp_path / "odd.urdf"
    path.write_text(text, encoding="utf-8")
    return ud.load(path)


def test_a_non_utf8_obj_comment_exports(tmp_path):
    robot = _mesh_robot(tmp_path)
    page = pathlib.Path(export_html(robot, sine(1, duration=0.5), tmp_path / "p.html"))
    assert page.stat().st_size > 1000


@pytest.mark.parametrize("where", ["origin", "box"])
def test_values_beyond_float32_are_refused_naming_the_geometry(tmp_path, where):
    robot = (_mesh_robot(tmp_path, xyz="1e39 0 0") if where == "origin"
             else _mesh_robot(tmp_path, box="1e39 1 1"))
    with pytest.raises(ud.errors.InvalidInput, match="float32") as info:
        export_html(robot, sine(1, duration=0.5), tmp_path / "p.html")
    assert "link 'arm'" in str(info.value) and info.value.link == "arm"
    assert not (tmp_path / "p.html").exists()
