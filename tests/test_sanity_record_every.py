"""Sanity verdicts do not depend on ``record_every`` (issue 10, point 9).

Limits are checked at every step (the general loop tracks per joint the extremes of q and |dq|,
metadata ``step_extremes``), and the energy drift is not judged from too few samples.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.sim.sanity import MIN_DRIFT_SAMPLES, run_warnings

U2 = str(pathlib.Path(__file__).resolve().parent.parent / "urdf" / "planar_2dof.urdf")
EVERY = (1, 25, 1000)


def _summary(capsys, *args: str) -> str:
    code = main(["simulate", U2, *args])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return captured.out


@pytest.mark.parametrize("every", EVERY)
def test_velocity_excursion_is_seen_whatever_is_recorded(every, capsys):
    out = _summary(capsys, "--duration", "1", "--dt", "0.02", "--record-every", str(every))
    assert "velocity_limit: velocity limit exceeded" in out and "joint2" in out
    row = next(line for line in out.splitlines() if line.startswith("joint2 "))
    assert row.split()[-1] != "0"   # the dq-limit column of the torque audit


def test_limit_verdicts_agree_through_the_api():
    engine = ud.PinocchioDynamics.from_urdf(U2)
    found = {}
    for every in EVERY:
        traj = ud.simulate(engine, (0.0, 0.0), None, 1.0, 0.02, record_every=every)
        warnings = {w.kind: w for w in run_warnings(traj)}
        assert "velocity_limit" in warnings and warnings["velocity_limit"].joints == ("joint2",)
        audit = traj.torque_audit()
        assert audit.velocity_violations[1] >= 1 and "velocity" in audit.failed_limits
        found[every] = audit.max_velocity_excess[1]
    # every step is seen: the worst excess is the same whatever is recorded
    assert found[25] == pytest.approx(found[1]) and found[1000] == pytest.approx(found[1])


def test_step_extremes_survive_save_and_load(tmp_path):
    engine = ud.PinocchioDynamics.from_urdf(U2)
    traj = ud.simulate(engine, (0.0, 0.0), None, 1.0, 0.02, record_every=25)
    assert "step_extremes" in traj.metadata
    loaded = ud.Trajectory.load(traj.save(tmp_path / "run.npz"))
    assert [w.kind for w in run_warnings(loaded)] == [w.kind for w in run_warnings(traj)]
    assert np.array_equal(loaded.torque_audit().velocity_violations,
                          traj.torque_audit().velocity_violations)


@pytest.mark.parametrize("every", EVERY)
def test_energy_drift_verdict_does_not_flip(every, capsys):
    out = _summary(capsys, "--duration", "1", "--record-every", str(every))
    assert "energy_drift" not in out   # the run conserves energy to 0.31 %: never warned
    if every == 1000:   # 2 samples: not judged, and the summary says so
        assert "energy drift not judged: only 2 samples recorded" in out
        assert "smaller --record-every" in out
    else:
        assert "not judged" not in out and "sanity: no warnings" in out


def test_drift_rule_counts_samples_and_interval():
    engine = ud.PinocchioDynamics.from_urdf(U2)
    for every, judged in ((1, True), (50, True), (51, False), (1000, False)):
        traj = ud.simulate(engine, (0.0, 0.0), None, 1.0, 1e-3, record_every=every)
        kinds = {w.kind for w in traj.energy_audit().warnings}
        assert ("drift_not_judged" not in kinds) is judged, (every, len(traj), kinds)
        assert "energy_drift" not in kinds
    assert MIN_DRIFT_SAMPLES == 20
