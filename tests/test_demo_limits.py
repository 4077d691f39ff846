"""The demo's "limits ok" column and report cover torque, velocity and position limits and say
which one failed (a comparison on a model built to break each kind, not the 15 s demo run)."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.demo import DemoReport
from urdfdyn.sim.controller_registry import make_controller
from urdfdyn.sim.controllers import zero_torque

ROOT = pathlib.Path(__file__).resolve().parent.parent
LINK = """<inertial><origin xyz="0.25 0 0"/><mass value="1"/>
      <inertia ixx="0.001" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>"""
ARM = f"""<?xml version="1.0"?>
<robot name="tight">
  <link name="base"/><link name="upper">{LINK}</link><link name="lower">{LINK}</link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 -1 0"/>
    <limit lower="-0.3" upper="0.3" effort="30" velocity="50"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="lower"/><origin xyz="0.5 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="30" velocity="0.8"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    path = tmp_path_factory.mktemp("tight") / "tight.urdf"
    path.write_text(ARM)
    ref = ud.PinocchioDynamics.from_urdf(str(path))
    q0 = np.zeros(2)
    controllers = {"hold": make_controller("gravity", ref),   # stays put: every limit holds
                   "fall": zero_torque(ref),                   # breaks velocity and position
                   "slam": make_controller("pd", ref, target=(0.2, 0.0), kp=5e3, kd=1.0)}
    comparison = ud.compare_controllers(ref, q0, q0, controllers, duration=1.0, dt=1e-3,
                                        target=(0.2, 0.0), integrator="rk4")
    audits = {name: t.torque_audit() for name, t in comparison.trajectories.items()}
    arm = ud.PlanarArm.preset("planar_2dof")
    check = ud.crosscheck(ud.LagrangianDynamics(arm),
                          ud.PinocchioDynamics.from_urdf(str(ROOT / "urdf" / "planar_2dof.urdf")),
                          samples=8)
    return DemoReport(out_dir="out", urdf_path=str(path), crosschecks={"lagrangian": check},
                      article_energy={}, comparison=comparison, torque_audits=audits)


def test_rows_know_which_limit_failed(report):
    rows = {r.name: r for r in report.comparison.rows}
    assert rows["hold"].limits_ok and rows["hold"].failed_limits == ()
    assert rows["fall"].failed_limits == ("velocity", "position")
    assert rows["fall"].within_limits   # no torque at all: the torque-only verdict said "yes"
    assert "torque" in rows["slam"].failed_limits
    for name, row in rows.items():
        traj = report.comparison.trajectories[name]
        assert row.velocity_violations == int(traj.velocity_violation.sum())
        assert row.position_violations == int(traj.position_violation.sum())
        assert row.failed_limits == report.torque_audits[name].failed_limits


def test_limits_ok_column_and_report_say_which_limit(report):
    table = report.comparison.to_text().splitlines()
    assert "limits ok" in table[0]
    line = {row.split()[0]: row for row in table[2:]}
    assert "NO: velocity, position" in line["fall"] and " yes " in line["hold"]
    assert "NO: torque" in line["slam"]
    text = report.to_text()
    assert "motor limits (torque) and joint limits (velocity, position)? no:" in text
    assert "fall: velocity, position limits broken" in text
    assert "hold:" not in text
    # the detail names the joint and the amount
    fall = report.torque_audits["fall"]
    (velocity,) = [w for w in fall.warnings if w.kind == "velocity_limit"]
    assert velocity.message in text and "elbow" in velocity.message
    assert "shoulder (" in text and "past [-0.3, 0.3] rad" in text
    assert "torque limit exceeded: shoulder asked" in text and "(limit 30 N·m)" in text
