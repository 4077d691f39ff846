"""Matplotlib figures of trajectories, written as PNG with the Agg canvas (no pyplot state).

Every function takes the output ``path``, writes it atomically and returns it.
"""

from __future__ import annotations

import io
import os

import numpy as np

from .._util.files import atomic_write_bytes

__all__ = ["plot_trajectory", "plot_energy", "plot_comparison", "trajectory_figure",
           "energy_figure", "comparison_figure"]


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


def _legend(ax, only: str | None = None) -> None:
    """One legend entry per label (those containing ``only``, if given), right of the axes."""
    handles, labels = ax.get_legend_handles_labels()
    unique = {label: h for label, h in zip(labels, handles, strict=True)
              if only is None or only in label}
    if unique:
        ax.legend(unique.values(), unique.keys(), loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  fontsize=8, borderaxespad=0.0)


MIN_SPAN_REL = 0.01
"""Smallest y span of a data axis, as a fraction of the largest |value| it shows."""


def _steady(ax, floor: float) -> None:
    """Plain tick labels and a minimum y span: a constant signal is drawn flat.

    The span is at least ``floor`` [axis unit] and :data:`MIN_SPAN_REL` of the largest |value|;
    labels have no offset and no ×1e-14, so rounding noise is not magnified into apparent drift.
    """
    ys = [np.asarray(line.get_ydata(), float) for line in ax.get_lines()]
    ys = [y[np.isfinite(y)] for y in ys if np.size(y)]
    values = np.concatenate(ys) if ys else np.zeros(0)
    if values.size:
        lo, hi = float(values.min()), float(values.max())
        need = max(floor, MIN_SPAN_REL * max(abs(lo), abs(hi)))
        if hi - lo < need:
            mid = (lo + hi) / 2
            ax.set_ylim(mid - need / 2, mid + need / 2)
    ax.ticklabel_format(axis="y", style="plain", useOffset=False)


def _limits(ax, values, colors, names, what: str, unit: str) -> None:
    for value, color, name in zip(values, colors, names, strict=True):
        if np.isfinite(value):
            for sign in (1, -1):
                ax.axhline(sign * value, color=color, ls="--", lw=0.8, alpha=0.7,
                           label=f"{name} {what} limit ±{value:g} {unit}")


def _title(fig, text: str, colour: str | None) -> None:
    if colour is None:
        fig.suptitle(text)
    else:   # the run's colour, as in playback.html's legend
        fig.suptitle(text, color="white", backgroundcolor=colour)


def plot_trajectory(traj, path, title: str | None = None, colour: str | None = None) -> str:
    """Write :func:`trajectory_figure` as a PNG at ``path``; returns the path."""
    return _save(trajectory_figure(traj, title, colour), path)


def trajectory_figure(traj, title: str | None = None, colour: str | None = None):
    """A matplotlib ``Figure`` (Agg canvas): angles, velocities and torques against time.

    Angles [rad], velocities [rad/s], torques [N·m], time [s].

    The torque and velocity limits (dashed), finite position limits (dashed) and, where it
    differs from the applied torque, the commanded torque (dotted) are drawn; every line is
    labelled in the legends (right of the plots). ``colour`` ('#rrggbb', e.g. the run's
    :data:`~urdfdyn.viz.scene.RUN_COLOURS` entry) marks the title.
    """
    fig, (ax_q, ax_v, ax_t) = _figure(3)
    colors = [f"C{i % 10}" for i in range(traj.n_dof)]
    for i, name in enumerate(traj.joint_names):
        ax_q.plot(traj.t, traj.q[:, i], color=colors[i], label=name)
        ax_v.plot(traj.t, traj.dq[:, i], color=colors[i], label=name)
        ax_t.plot(traj.t, traj.tau[:, i], color=colors[i], label=f"{name} applied")
        if np.any(traj.tau_cmd[:, i] != traj.tau[:, i]):
            ax_t.plot(traj.t, traj.tau_cmd[:, i], color=colors[i], lw=0.7, ls=":",
                      label=f"{name} commanded")
        for bound, side in ((traj.lower[i], "lower"), (traj.upper[i], "upper")):
            if np.isfinite(bound):
                ax_q.axhline(bound, color=colors[i], ls="--", lw=0.8, alpha=0.7,
                             label=f"{name} {side} limit {bound:g} rad")
    _limits(ax_v, traj.velocity_limits, colors, traj.joint_names, "velocity", "rad/s")
    _limits(ax_t, traj.torque_limits, colors, traj.joint_names, "torque", "N·m")
    ax_q.set_ylabel("joint angle q [rad]")
    ax_v.set_ylabel("velocity dq [rad/s]")
    ax_t.set_ylabel("torque τ [N·m]")
    ax_t.set_xlabel("time t [s]")
    for ax, floor in ((ax_q, 1e-3), (ax_v, 1e-3), (ax_t, 1e-3)):
        ax.grid(alpha=0.3)
        _steady(ax, floor)
        _legend(ax)
    _title(fig, title or f"{traj.metadata.get('robot', 'robot')}: "
           f"{traj.metadata.get('controller', '')}, {traj.metadata.get('integrator', '')}",
           colour)
    return fig


def plot_energy(traj, path, title: str | None = None) -> str:
    """Write :func:`energy_figure` as a PNG at ``path``; returns the path."""
    return _save(energy_figure(traj, title), path)


def energy_figure(traj, title: str | None = None):
    """A ``Figure``: kinetic, potential and total energy [J] and the energy-balance drift [J].

    The title gives the drift relative to E_scale = max KE + (max V − min V) over the run.
    """
    audit = traj.energy_audit()
    fig, (ax_e, ax_d) = _figure(2)
    ax_e.plot(traj.t, traj.kinetic_energy, label="kinetic")
    ax_e.plot(traj.t, traj.potential_energy, label="potential")
    ax_e.plot(traj.t, traj.total_energy, label="total", color="k")
    ax_e.set_ylabel("energy [J]")
    ax_d.plot(traj.t, audit.drift, color="C3", label="drift E − E0 − W")
    ax_d.set_ylabel("drift E − E0 − W [J]")
    ax_d.set_xlabel("time t [s]")
    _steady(ax_e, 1e-6)
    ax_d.ticklabel_format(axis="y", useOffset=False)   # the drift itself: its own scale
    for ax in (ax_e, ax_d):
        ax.grid(alpha=0.3)
        _legend(ax)
    fig.suptitle(title or f"energy audit: max drift {audit.max_drift:.2e} J "
                 f"({audit.max_drift_rel:.1e} of E_scale = max KE + ΔV = {audit.scale:.3g} J)")
    return fig


def plot_comparison(comparison, path, title: str | None = None) -> str:
    """Write :func:`comparison_figure` as a PNG at ``path``; returns the path."""
    return _save(comparison_figure(comparison, title), path)


def comparison_figure(comparison, title: str | None = None):
    """A ``Figure`` of a controller comparison: each joint's angle [rad] and torque [N·m] per run.

    Run k is drawn in ``RUN_COLOURS[k]``, the colour its robot and trace have in the playback
    page (:func:`urdfdyn.viz.export_html` of the same runs in the same order).
    """
    from .scene import RUN_COLOURS

    trajs = comparison.trajectories
    first = next(iter(trajs.values()))
    n = first.n_dof
    fig, axes = _figure(2 * n, height=2.0)
    for k, (name, traj) in enumerate(trajs.items()):
        colour = RUN_COLOURS[k % len(RUN_COLOURS)]
        for i in range(n):
            axes[i].plot(traj.t, traj.q[:, i], color=colour, label=name)
            axes[n + i].plot(traj.t, traj.tau[:, i], color=colour, label=name)
    for i, joint in enumerate(first.joint_names):
        axes[i].set_ylabel(f"{joint} q [rad]")
        axes[n + i].set_ylabel(f"{joint} τ [N·m]")
        lim = first.torque_limits[i]
        if np.isfinite(lim):
            for sign in (1, -1):
                axes[n + i].axhline(sign * lim, color="k", ls="--", lw=0.8, alpha=0.6,
                                    label=f"torque limit ±{lim:g} N·m")
    for ax in axes:
        ax.grid(alpha=0.3)
        _steady(ax, 1e-3)
    _legend(axes[0])        # the runs
    _legend(axes[n])        # the runs and the torque limit
    for ax in axes[n + 1:]:
        _legend(ax, only="limit")
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(title or "controller comparison (dashed: torque limits)")
    return fig
