"""compare_controllers (the article's comparison) and the PNG figures."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.viz.plots import plot_comparison, plot_energy, plot_trajectory

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def comparison(ref2):
    controllers = {"gravity_only": ud.controllers.gravity_compensation(ref2),
                   "pd_gravity": ud.controllers.pd_gravity(ref2, (1.0, 0.5), kp=50, kd=10),
                   "zero_torque": None,
                   "mine": lambda q, dq, t: np.zeros(2)}
    return ud.compare_controllers(ref2, (0.0, 0.0), (0.0, 0.0), controllers, duration=1.0,
                                  dt=1e-3, target=(1.0, 0.5), integrator="rk4")


def test_table_rows(comparison):
    assert [r.name for r in comparison.rows] == ["gravity_only", "pd_gravity", "zero_torque",
                                                 "mine"]
    grav, pd, zero, mine = comparison.rows
    assert grav.final_error == pytest.approx(np.hypot(1.0, 0.5), abs=1e-9)  # it never moves
    assert pd.saturations > 0 and not pd.within_limits and pd.max_tau[0] > 20
    assert grav.saturations == 0 and grav.within_limits
    assert pd.rms_error > pd.final_error
    assert np.array_equal(zero.max_tau, [0.0, 0.0])
    assert zero.final_error == pytest.approx(mine.final_error, abs=1e-12)
    for row in comparison.rows:
        assert row.drift_rel < 1e-6      # RK4 with held torques: balance holds
    text = comparison.to_text()
    assert "pd_gravity" in text and "NO" in text and "saturations" in text
    assert comparison.row("pd_gravity") is pd
    assert set(comparison.trajectories) == {"gravity_only", "pd_gravity", "zero_torque", "mine"}


def test_compare_without_a_target_and_bad_input(ref2):
    result = ud.compare_controllers(ref2, (0.0, 0.0), None, {"z": None}, duration=0.05)
    assert np.isnan(result.rows[0].final_error)
    with pytest.raises(ud.errors.InvalidInput):
        ud.compare_controllers(ref2, (0.0, 0.0), None, {}, duration=0.05)
    with pytest.raises(ud.errors.InvalidInput):
        ud.compare_controllers(ref2, (0.0, 0.0), None, {"z": None}, duration=0.05,
                               target=(1.0,))


def test_plots_are_pngs(comparison, tmp_path):
    traj = comparison.trajectories["pd_gravity"]
    for path in (plot_trajectory(traj, tmp_path / "t.png"), plot_energy(traj, tmp_path / "e.png"),
                 plot_comparison(comparison, tmp_path / "c.png")):
        data = open(path, "rb").read()
        assert data.startswith(PNG) and len(data) > 10_000
