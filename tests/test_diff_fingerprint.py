"""``urdfdyn.diff.fingerprint.dynamics_sha256``: the URDF's dynamics as one hash, recorded by
``simulate`` so that ``play --urdf`` can tell a comment edit from a dynamics edit."""

from __future__ import annotations

import pathlib

import pytest

import urdfdyn as ud
from urdfdyn.diff.fingerprint import dynamics_sha256

ROOT = pathlib.Path(__file__).resolve().parent.parent
TEXT = (ROOT / "urdf" / "planar_2dof.urdf").read_text()


def _hash(tmp_path, text: str) -> str:
    path = tmp_path / "r.urdf"
    path.write_text(text)
    return dynamics_sha256(ud.load(path, geometry=False).urdf)


@pytest.mark.parametrize("old, new", [
    ("<robot", "<!-- a comment -->\n<robot"),               # a comment
    ("<link", "\n\n   <link"),                               # whitespace
    ('<mass value="1.0"', '<mass value="1"'),                # number spelling
])
def test_formatting_keeps_the_hash(tmp_path, old, new):
    assert old in TEXT
    assert _hash(tmp_path, TEXT.replace(old, new, 1)) == _hash(tmp_path, TEXT)


@pytest.mark.parametrize("old, new", [
    ('<mass value="1.0"', '<mass value="1.001"'),            # a mass
    ('name="joint2"', 'name="elbow"'),                       # a joint name
    ('<axis xyz="0.0 -1.0 0.0"', '<axis xyz="0 0 1"'),       # an axis
])
def test_a_dynamics_edit_changes_the_hash(tmp_path, old, new):
    assert old in TEXT
    assert _hash(tmp_path, TEXT.replace(old, new, 1)) != _hash(tmp_path, TEXT)


def test_simulate_records_it():
    robot = ud.load(ROOT / "urdf" / "planar_2dof.urdf")
    traj = ud.simulate(ud.PinocchioDynamics(robot), [0.1, 0.2], duration=0.01, dt=1e-3)
    assert traj.metadata["urdf_dynamics_sha256"] == dynamics_sha256(robot.urdf)


def test_simulate_batch_records_it():
    robot = ud.load(ROOT / "urdf" / "planar_2dof.urdf")
    batch = ud.simulate_batch(ud.PinocchioDynamics(robot), [[0.1, 0.2], [0.3, 0.4]],
                              duration=0.01, dt=1e-3)
    assert batch.metadata["urdf_dynamics_sha256"] == dynamics_sha256(robot.urdf)
