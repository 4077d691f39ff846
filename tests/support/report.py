"""Helpers of the lab-report tests: real simulated runs of planar_2dof saved as .npz, a check."""

from __future__ import annotations

import pathlib

__all__ = ["URDF2", "URDF3", "save_runs", "save_check"]

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
URDF3 = str(ROOT / "urdf" / "planar_3dof.urdf")


def save_runs(folder: pathlib.Path, duration: float = 2.0) -> dict:
    """Two runs of planar_2dof from rest at q = 0 (RK4, dt 5 ms), saved in ``folder``.

    ``pd``: PD + gravity to (1.0, 0.5) rad with high gains, so the torque saturates at the URDF's
    limits (the commanded torque differs from the applied one); ``zero``: zero torque (it falls).
    Returns ``{name: path}``.
    """
    import urdfdyn as ud
    from urdfdyn.sim.controller_registry import make_controller

    engine = ud.PinocchioDynamics(ud.load(URDF2))
    pd = make_controller("pd", engine, target=(1.0, 0.5), kp=400.0, kd=40.0)
    runs = {"pd": ud.simulate(engine, [0.0, 0.0], [0.0, 0.0], duration=duration, dt=5e-3,
                              controller=pd, integrator="rk4"),
            "zero": ud.simulate(engine, [0.0, 0.0], [0.0, 0.0], duration=duration, dt=5e-3,
                                integrator="rk4")}
    return {name: traj.save(folder / f"{name}.npz") for name, traj in runs.items()}


def save_check(path: pathlib.Path, samples: int = 30) -> str:
    """A crosscheck report of the Lagrangian engine on planar_2dof as JSON (``check --json``)."""
    import urdfdyn as ud

    arm = ud.PlanarArm.preset("planar_2dof")
    report = ud.crosscheck(ud.LagrangianDynamics(arm), ud.PinocchioDynamics(ud.load(URDF2)),
                           samples=samples, seed=0)
    path.write_text(report.to_json() + "\n", encoding="utf-8")
    return str(path)
