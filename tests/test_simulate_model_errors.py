"""simulate() applies the one singular-M policy of the engine contract: a model in which a joint
moves no mass is an InvalidModel naming that joint, for every engine and integrator, never a
"diverged, use a smaller dt" report built from NaN states."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.urdfgen import ZERO_TIP
from urdfdyn.cli.main import main
from urdfdyn.engines.registry import build_engine
from urdfdyn.model.robot import from_text
from urdfdyn.sim.integrators import INTEGRATORS


@pytest.mark.parametrize("engine_name", ["pinocchio", "tree"])
@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
def test_simulate_names_the_joint_that_moves_no_mass(engine_name, integrator):
    engine = build_engine(engine_name, from_text(ZERO_TIP, geometry=False))
    with pytest.raises(ud.errors.InvalidModel, match="wrist") as info:
        ud.simulate(engine, [0.1, 0.2], duration=0.01, integrator=integrator)
    assert info.value.joint == "wrist"


def test_a_controller_does_not_hide_it():
    engine = ud.PinocchioDynamics(from_text(ZERO_TIP, geometry=False))
    with pytest.raises(ud.errors.InvalidModel, match="wrist"):
        ud.simulate(engine, [0.1, 0.2], duration=0.01,
                    controller=ud.controllers.gravity_compensation(engine))


def test_the_cli_says_so_in_one_line_and_writes_no_partial_run(tmp_path, capsys):
    urdf = tmp_path / "zero_tip.urdf"
    urdf.write_text(ZERO_TIP)
    out = tmp_path / "run.npz"
    code = main(["simulate", str(urdf), "--engine", "pinocchio", "--duration", "0.05",
                 "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not out.exists()
    assert err[-1].startswith("urdfdyn simulate: error:") and "wrist" in err[-1]
    assert "smaller" not in err[-1]   # not blamed on the time step


def test_a_genuine_divergence_is_still_reported_as_one():
    """A valid model driven to blow up (explicit Euler, huge dt) diverges: no model error."""
    arm = ud.PlanarArm.preset("planar_2dof")
    engine = ud.PinocchioDynamics(from_text(arm.to_urdf(), geometry=False))
    with pytest.raises(ud.errors.SimulationDiverged):
        ud.simulate(engine, [1.0, 1.0], [50.0, -50.0], duration=200.0, dt=0.2,
                    integrator="explicit_euler", torque_limits=None, max_state=1e3)
    assert np.isfinite(engine.forward_dynamics([1.0, 1.0], [0.0, 0.0], [0.0, 0.0])).all()
