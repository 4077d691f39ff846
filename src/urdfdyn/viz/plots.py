"""Matplotlib figures of trajectories, written as PNG with the Agg canvas (no pyplot state).

Every function takes the output ``path``, writes it atomically and returns it.
"""

from __future__ import annotations

import io
import os

import numpy as np

from .._util.files import atomic_write_bytes

__all__ = ["plot_trajectory", "plot_energy", "plot_comparison"]


def _figure(rows: int, height: float = 2.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, height * rows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def _save(fig, path) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    atomic_write_bytes(path, buf.getvalue())
    return os.fspath(path)


def _limits(ax, values, colors, label):
    drawn = False
    for value, color in zip(values, colors, strict=True):
        if np.isfinite(value):
            for sign in (1, -1):
                ax.axhline(sign * value, color=color, ls="--", lw=0.8, alpha=0.7,
                           label=label if not drawn else None)
                drawn = True


def plot_trajectory(traj, path, title: str | None = None) -> str:
    """Joint angles [rad], velocities [rad/s] and torques [N·m] against time [s].

    The torque and velocity limits (dashed) and finite position limits are drawn.
    """
    fig, (ax_q, ax_v, ax_t) = _figure(3)
    colors = [f"C{i % 10}" for i in range(traj.n_dof)]
    for i, name in enumerate(traj.joint_names):
        ax_q.plot(traj.t, traj.q[:, i], color=colors[i], label=name)
        ax_v.plot(traj.t, traj.dq[:, i], color=colors[i], label=name)
        ax_t.plot(traj.t, traj.tau[:, i], color=colors[i], label=name)
        if np.any(traj.tau_cmd[:, i] != traj.tau[:, i]):
            ax_t.plot(traj.t, traj.tau_cmd[:, i], color=colors[i], lw=0.7, ls=":")
        for bound in (traj.lower[i], traj.upper[i]):
            if np.isfinite(bound):
                ax_q.axhline(bound, color=colors[i], ls="--", lw=0.8, alpha=0.7)
    _limits(ax_v, traj.velocity_limits, colors, "velocity limit")
    _limits(ax_t, traj.torque_limits, colors, "torque limit")
    ax_q.set_ylabel("joint angle q [rad]")
    ax_v.set_ylabel("velocity dq [rad/s]")
    ax_t.set_ylabel("torque τ [N·m]")
    ax_t.set_xlabel("time t [s]")
    for ax in (ax_q, ax_v, ax_t):
        ax.grid(alpha=0.3)
    ax_q.legend(loc="upper right", fontsize=8)
    if np.isfinite(traj.torque_limits).any():
        ax_t.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or f"{traj.metadata.get('robot', 'robot')}: "
                 f"{traj.metadata.get('controller', '')}, {traj.metadata.get('integrator', '')}")
    return _save(fig, path)


def plot_energy(traj, path, title: str | None = None) -> str:
    """Kinetic, potential and total energy [J], and the energy-balance drift [J] over time."""
    audit = traj.energy_audit()
    fig, (ax_e, ax_d) = _figure(2)
    ax_e.plot(traj.t, traj.kinetic_energy, label="kinetic")
    ax_e.plot(traj.t, traj.potential_energy, label="potential")
    ax_e.plot(traj.t, traj.total_energy, label="total", color="k")
    ax_e.set_ylabel("energy [J]")
    ax_e.legend(loc="upper right", fontsize=8)
    ax_d.plot(traj.t, audit.drift, color="C3")
    ax_d.set_ylabel("drift E − E0 − W [J]")
    ax_d.set_xlabel("time t [s]")
    for ax in (ax_e, ax_d):
        ax.grid(alpha=0.3)
    fig.suptitle(title or f"energy audit: max drift {audit.max_drift:.2e} J "
                 f"({audit.max_drift_rel:.1e} of E_scale {audit.scale:.3g} J)")
    return _save(fig, path)


def plot_comparison(comparison, path, title: str | None = None) -> str:
    """Controller comparison: every joint's angle [rad] and torque [N·m] per controller."""
    trajs = comparison.trajectories
    first = next(iter(trajs.values()))
    n = first.n_dof
    fig, axes = _figure(2 * n, height=2.0)
    for k, (name, traj) in enumerate(trajs.items()):
        for i in range(n):
            axes[i].plot(traj.t, traj.q[:, i], color=f"C{k}", label=name)
            axes[n + i].plot(traj.t, traj.tau[:, i], color=f"C{k}", label=name)
    for i, joint in enumerate(first.joint_names):
        axes[i].set_ylabel(f"{joint} q [rad]")
        axes[n + i].set_ylabel(f"{joint} τ [N·m]")
        lim = first.torque_limits[i]
        if np.isfinite(lim):
            for sign in (1, -1):
                axes[n + i].axhline(sign * lim, color="k", ls="--", lw=0.8, alpha=0.6)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time t [s]")
    axes[0].legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "controller comparison (dashed: torque limits)")
    return _save(fig, path)
