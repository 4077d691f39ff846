"""The main job, library side: :func:`run_demo` on the article's 2-DOF arm; returns a report.

Steps: emit the arm's URDF, load it into Pinocchio, cross-check the Lagrangian and Newton–Euler
engines against it, audit the article's energy example (zero torque from q0 = (0.5, 0.8) rad,
dt = 1 ms, 5 s) with semi-implicit Euler and RK4, run the article's three controllers (gravity only,
PD + gravity, zero torque) plus computed torque from rest at q = 0, audit energy, torque,
velocity and position limits (and the runs' sanity warnings), and write plots (PNG),
trajectories (``.npz``) and the summary (``summary.txt``, the text the CLI prints, and
``summary.json``, the same as data) to the output folder. Each run has the colour
:data:`~urdfdyn.viz.scene.RUN_COLOURS` gives its place in the comparison, in every PNG and in
``playback.html``.

Playback: :func:`write_playback` writes ``playback.html``, the runs overlaid in one offline page.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .sim.compare import Comparison

__all__ = ["run_demo", "DemoReport", "write_playback", "write_summary", "DEFAULT_OUT",
           "ARTICLE_Q0", "TARGET", "E_SCALE_NOTE"]

DEFAULT_OUT = "urdfdyn-demo"
ARTICLE_Q0 = (0.5, 0.8)
"""The article's energy-check start [rad]."""
TARGET = (1.0, 0.5)
"""The article's PD target [rad]."""
E_SCALE_NOTE = ("E_scale = max KE + (max V - min V) over the run: the energy the run moves "
                "around,\nthe scale the drift is relative to (unlike E0, it does not depend on "
                "where V is zero)")
"""How the summary explains E_scale (:meth:`~urdfdyn.sim.audits.EnergyAudit.scale`)."""
SUMMARY_FILES = ("summary.txt", "summary.json")


def write_playback(robot, trajectories: dict, out_dir: str) -> str:
    """Write ``out_dir/playback.html``: the demo's runs overlaid in one offline meshcat page.

    Args:
        robot: the :class:`~urdfdyn.model.robot.Robot` simulated (visual geometry in
            ``robot.visual_model``).
        trajectories: ``{name: Trajectory}`` of the demo's runs.
        out_dir: the demo's output folder.

    Returns:
        The path written.
    """
    from .viz import export_html

    path = os.path.join(out_dir, "playback.html")
    return export_html(robot, trajectories, path, fps=30,
                       title=f"urdfdyn demo: {robot.name}, {len(trajectories)} controllers")


@dataclass
class DemoReport:
    """What the demo did and found. :meth:`to_text` is the summary the CLI prints."""

    out_dir: str
    urdf_path: str
    crosschecks: dict
    article_energy: dict
    comparison: Comparison
    torque_audits: dict
    files: list = field(default_factory=list)
    playback: str | None = None
    article_metric: float = float("nan")
    seconds: float = 0.0

    @property
    def limits_ok(self) -> bool:
        """True when every controller's run kept its torque, velocity and position limits."""
        return all(a.limits_ok for a in self.torque_audits.values())

    @property
    def passed(self) -> bool:
        """True when both hand engines agree with Pinocchio."""
        return all(r.passed for r in self.crosschecks.values())

    def to_text(self) -> str:
        """The summary the CLI prints: cross-checks, energy audits, controllers, torques."""
        lines = [f"urdfdyn demo: the article's 2-DOF arm -> {self.urdf_path}", ""]
        samples = next(iter(self.crosschecks.values())).samples
        lines.append(f"cross-check against Pinocchio (CRBA/RNEA/ABA), {samples} random states:")
        for name, rep in self.crosschecks.items():
            worst = max((r.max_rel for r in rep.rows if r.kind == "reference"
                         and r.max_rel is not None and np.isfinite(r.max_rel)),
                        default=float("nan"))
            lines.append(f"  {name:<13} {'PASS' if rep.passed else 'FAIL'}  "
                         f"(worst relative error {worst:.1e})")
        lines += ["", "article energy check (zero torque, q0 = (0.5, 0.8) rad, dt = 1 ms, 5 s):"]
        lines += [f"  {line}" for line in E_SCALE_NOTE.splitlines()]
        for name, audit in self.article_energy.items():
            lines.append(f"  {name:<20} max |E - E0| = {audit.max_drift:.3e} J = "
                         f"{audit.max_drift_rel:.2e} of E_scale {audit.scale:.3g} J")
        se = self.article_energy.get("semi_implicit_euler")
        if se is not None:
            verdict = "holds" if se.max_drift_rel < 0.01 else "does NOT hold"
            lines.append(f"  the article's 'energy conserved within 1%' {verdict} for its "
                         f"semi-implicit Euler ({100 * se.max_drift_rel:.2f}% of E_scale; by "
                         f"its own measure |E - E0|/E0 with E0 = {se.initial:.3g} J, "
                         f"{100 * self.article_metric:.1f}%)")
        lines += ["", f"controllers from rest at q = 0, 3 s, RK4, dt = 1 ms, target "
                      f"{TARGET} rad, torque limits from the URDF:",
                  self.comparison.to_text(), ""]
        lines += ["limits ok: torque within the URDF's effort, velocity within its velocity "
                  "limit and angles", "  within its lower/upper limits, at every recorded "
                  "sample (and every step's extremes)"]
        lines.append("do runs stay within motor limits (torque) and joint limits (velocity, "
                     "position)? " +
                     ("yes, for every controller" if self.limits_ok else "no:"))
        for name, audit in self.torque_audits.items():
            if audit.failed_limits:
                lines.append(f"  {name}: {', '.join(audit.failed_limits)} limit"
                             f"{'s' if len(audit.failed_limits) > 1 else ''} broken")
                lines += [f"    {line}" for line in audit.limit_report().splitlines()]
        for name, audit in self.article_energy.items():
            lines += [f"warning ({name} energy check): {w.message}" for w in audit.warnings]
        lines.append(f"playback: {self.playback} (open it in a browser; it works offline)")
        lines.append(f"wrote {len(self.files)} files to {self.out_dir}/ in {self.seconds:.1f} s")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """The summary as data (``summary.json``): verdicts and numbers, no prose."""
        crosschecks = {name: {"passed": rep.passed, "samples": rep.samples}
                       for name, rep in self.crosschecks.items()}
        energy = {name: {"max_drift_J": a.max_drift, "max_drift_rel": a.max_drift_rel,
                         "E_scale_J": a.scale, "E0_J": a.initial}
                  for name, a in self.article_energy.items()}
        rows = [{"controller": r.name, "max_tau_Nm": list(r.max_tau), "limits_ok": r.limits_ok,
                 "failed_limits": list(r.failed_limits), "final_error_rad": r.final_error,
                 "rms_error_rad": r.rms_error, "max_drift_J": r.max_drift,
                 "drift_rel": r.drift_rel, "saturations": r.saturations}
                for r in self.comparison.rows]
        return {"urdf": self.urdf_path, "passed": self.passed, "limits_ok": self.limits_ok,
                "limits_checked": ["torque", "velocity", "position"],
                "crosschecks": crosschecks, "article_energy": energy,
                "article_metric_rel_E0": self.article_metric, "E_scale": E_SCALE_NOTE,
                "controllers": rows, "playback": self.playback,
                "files": [os.path.basename(f) for f in self.files], "seconds": self.seconds}


def write_summary(report: DemoReport) -> list:
    """Write ``summary.txt`` and ``summary.json`` into the report's folder, atomically.

    ``summary.txt`` is :meth:`DemoReport.to_text` (what ``urdfdyn demo`` prints),
    ``summary.json`` is :meth:`DemoReport.to_dict`.

    Returns:
        The two paths.
    """
    from ._util.files import atomic_write_text
    from ._util.jsonio import dumps

    txt, js = (os.path.join(report.out_dir, name) for name in SUMMARY_FILES)
    atomic_write_text(txt, report.to_text() + "\n")
    atomic_write_text(js, dumps(report.to_dict()) + "\n")
    return [txt, js]


def run_demo(out_dir: str | os.PathLike = DEFAULT_OUT, *, samples: int = 1000,
             seed: int = 0) -> DemoReport:
    """Run the main job (see the module docstring) and write its files to ``out_dir``."""
    from .check.crosscheck import crosscheck
    from .engines import LagrangianDynamics, NewtonEulerDynamics, PinocchioDynamics
    from .model.arm import PlanarArm
    from .sim.compare import compare_controllers
    from .sim.controller_registry import make_controller
    from .sim.controllers import zero_torque
    from .sim.simulator import simulate
    from .viz.plots import plot_comparison, plot_energy, plot_trajectory

    start = time.perf_counter()
    out_dir = os.fspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    files = []
    arm = PlanarArm.preset("planar_2dof")
    urdf_path = arm.write_urdf(os.path.join(out_dir, "planar_2dof.urdf"))
    files.append(urdf_path)
    ref = PinocchioDynamics.from_urdf(urdf_path, gravity=arm.gravity)
    checks = {eng.name: crosscheck(eng, ref, samples=samples, seed=seed)
              for eng in (LagrangianDynamics(arm), NewtonEulerDynamics(arm))}

    article = {}
    for integ in ("semi_implicit_euler", "rk4"):
        traj = simulate(ref, ARTICLE_Q0, (0.0, 0.0), 5.0, 1e-3, integrator=integ)
        article[integ] = traj.energy_audit()
        if integ == "semi_implicit_euler":  # the article's figure: relative to E0 (its zero)
            total = traj.total_energy
            article_metric = float(np.max(np.abs(total - total[0])) / abs(total[0]))
        files.append(plot_energy(traj, os.path.join(out_dir, f"energy_article_{integ}.png")))
        files.append(traj.save(os.path.join(out_dir, f"article_{integ}.npz")))

    q0 = np.zeros(2)
    controllers = {   # the registry's laws with its default gains; zero torque as a controller
        "gravity_only": make_controller("gravity", ref),
        "pd_gravity": make_controller("pd", ref, target=TARGET),
        "zero_torque": zero_torque(ref),
        "computed_torque": make_controller("computed-torque", ref, q0=q0, target=TARGET,
                                           ramp=1.5),
    }
    comparison = compare_controllers(ref, q0, q0, controllers, duration=3.0, dt=1e-3,
                                     target=TARGET, integrator="rk4")
    from .viz.scene import RUN_COLOURS

    audits = {}
    for k, (name, traj) in enumerate(comparison.trajectories.items()):
        audits[name] = traj.torque_audit()
        files.append(traj.save(os.path.join(out_dir, f"{name}.npz")))
        files.append(plot_trajectory(traj, os.path.join(out_dir, f"{name}.png"),
                                     colour=RUN_COLOURS[k % len(RUN_COLOURS)]))
    files.append(plot_comparison(comparison, os.path.join(out_dir, "comparison.png")))
    playback = write_playback(ref.robot, comparison.trajectories, out_dir)
    if playback:
        files.append(playback)
    files += [os.path.join(out_dir, name) for name in SUMMARY_FILES]
    report = DemoReport(out_dir=out_dir, urdf_path=urdf_path, crosschecks=checks,
                        article_energy=article, article_metric=article_metric,
                        comparison=comparison, torque_audits=audits,
                        files=files, playback=playback, seconds=time.perf_counter() - start)
    write_summary(report)
    return report
