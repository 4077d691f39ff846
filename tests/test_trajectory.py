"""Trajectory files: round trip, atomic save, corrupt/truncated/foreign loads, CSV."""

from __future__ import annotations

import os

import numpy as np
import pytest

import urdfdyn as ud


@pytest.fixture(scope="module")
def traj(ref2):
    ctrl = ud.controllers.pd_gravity(ref2, target=(1.0, 0.5), kp=50, kd=10)
    return ud.simulate(ref2, (0.0, 0.0), None, 0.3, 1e-3, controller=ctrl)


def test_round_trip_is_exact(traj, tmp_path):
    path = traj.save(tmp_path / "run.npz")
    back = ud.Trajectory.load(path)
    for key in ("t", "q", "dq", "ddq", "tau", "tau_cmd", "saturated", "work", "torque_limits",
                "lower", "upper", "velocity_limits", "kinetic_energy", "potential_energy"):
        assert np.array_equal(getattr(back, key), getattr(traj, key)), key
    assert back.metadata == traj.metadata and back.joint_names == traj.joint_names
    assert back.energy["total"].shape == (len(traj),)
    assert back.energy_audit().max_drift == traj.energy_audit().max_drift


def test_save_is_atomic(traj, tmp_path, monkeypatch):
    path = tmp_path / "run.npz"
    traj.save(path)
    before = path.read_bytes()

    def broken(handle, **arrays):
        handle.write(b"PK\x03\x04 half a file")
        raise KeyboardInterrupt  # an interrupted run

    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(KeyboardInterrupt):
        traj.save(path)
    assert path.read_bytes() == before                    # the old file is untouched
    assert sorted(os.listdir(tmp_path)) == ["run.npz"]    # no temporary file left behind
    with pytest.raises(KeyboardInterrupt):
        traj.save(tmp_path / "new.npz")
    assert not (tmp_path / "new.npz").exists()


def test_load_rejects_bad_files_naming_them(traj, tmp_path):
    good = traj.save(tmp_path / "good.npz")
    data = open(good, "rb").read()
    cases = {
        "truncated.npz": data[: len(data) // 2],
        "garbage.npz": np.random.default_rng(0).bytes(500),
        "empty.npz": b"",
        "text.npz": b"t,q\n0,1\n",
    }
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
    np.savez(tmp_path / "foreign.npz", a=np.arange(3))
    np.savez(tmp_path / "wrongmark.npz", format=np.array("something.else"), t=np.arange(3))
    np.savez(tmp_path / "missing.npz", format=np.array("urdfdyn.trajectory"),
             version=np.array(1), t=np.arange(3))
    for name in [*cases, "foreign.npz", "wrongmark.npz", "missing.npz", "nonexistent.npz"]:
        with pytest.raises(ud.errors.InvalidTrajectory) as info:
            ud.Trajectory.load(tmp_path / name)
        assert name in str(info.value), str(info.value)
        assert isinstance(info.value, ud.errors.InvalidInput)


def test_load_rejects_inconsistent_shapes_and_newer_versions(traj, tmp_path):
    path = traj.save(tmp_path / "run.npz")
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    np.savez(tmp_path / "shapes.npz", **{**arrays, "q": arrays["q"][:-1]})
    with pytest.raises(ud.errors.InvalidTrajectory, match="'q' has shape"):
        ud.Trajectory.load(tmp_path / "shapes.npz")
    np.savez(tmp_path / "future.npz", **{**arrays, "version": np.array(99)})
    with pytest.raises(ud.errors.InvalidTrajectory, match="newer"):
        ud.Trajectory.load(tmp_path / "future.npz")


def test_csv_export(traj, tmp_path):
    path = traj.to_csv(tmp_path / "run.csv")
    lines = open(path).read().splitlines()
    header = lines[0].split(",")
    assert header[0] == "t[s]" and "q_joint1[rad]" in header and "tau_joint2[N*m]" in header
    assert "total[J]" in header and "saturated_joint1[0/1]" in header
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (len(traj), len(header))
    assert np.array_equal(table[:, header.index("q_joint2[rad]")], traj.q[:, 1])  # %.17g: exact
    assert np.array_equal(table[:, header.index("total[J]")], traj.total_energy)


def test_energy_is_documented_both_ways(traj):
    assert set(traj.energy) == {"kinetic", "potential", "total"}
    assert np.array_equal(traj.energy["total"], traj.total_energy)
    assert "samples" in repr(traj)
