"""The lab report's plots: one matplotlib figure as inline SVG, with its axes' boxes for scrubbing.

:func:`report_figure` draws, for every run in its own colour (the playback's
:data:`~urdfdyn.viz.scene.RUN_COLOURS`), one row per joint (angle q, velocity dq, torque τ, with
the position, velocity and torque limits drawn and named in the legend, and the commanded torque
where saturation clipped it) and a last row of energies (kinetic, total, and the energy-balance
drift). The legend sits above the axes, outside the data. Time is each run's ``t − t[0]`` [s]:
the playback's time.

The SVG comes with :class:`PlotMap`: each axes' box in the SVG's own units (its ``viewBox``) and
its time limits, so a few lines of JavaScript map a playback time to an x position (the cursor)
and a click back to a time (scrubbing). The layout is frozen before the SVG is written, so the
boxes are the ones drawn.
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass

import numpy as np

from .scene import RUN_COLOURS

__all__ = ["PlotMap", "report_figure", "MIN_SPAN"]

LIMIT_COLOUR = "#555555"
MIN_SPAN = 1e-3
"""Smallest y span of an axes, relative to max(1, |centre|): a nearly constant signal (rounding
noise of 1e-14) is drawn flat, not magnified into apparent drift."""

ROW_HEIGHT = 1.75
"""Height of one row of axes [in]."""

WIDTH = 9.0
"""Figure width [in]."""


@dataclass(frozen=True)
class PlotMap:
    """Where the axes are in the SVG.

    Attributes:
        width, height: the SVG's ``viewBox`` size [pt].
        boxes: per axes ``(x0, y0, x1, y1)`` in viewBox units, y down (SVG's convention).
        t0, t1: the time limits of every axes' x axis [s].
        names: per axes, what it shows (``"joint1 q"``, ``"energy total"``, ...).
    """

    width: float
    height: float
    boxes: tuple
    t0: float
    t1: float
    names: tuple

    def to_dict(self) -> dict:
        """Plain data for the page's script."""
        return {"width": self.width, "height": self.height, "t0": self.t0, "t1": self.t1,
                "boxes": [list(b) for b in self.boxes], "names": list(self.names)}

    def x_of(self, index: int, t: float) -> float:
        """The viewBox x of time ``t`` [s] on axes ``index``."""
        x0, _, x1, _ = self.boxes[index]
        return x0 + (t - self.t0) / (self.t1 - self.t0) * (x1 - x0)


def _units(runs: dict, n: int) -> list:
    first = next(iter(runs.values()))
    units = list((first.metadata or {}).get("joint_units") or ())
    return [units[i] if i < len(units) and units[i] in ("rad", "m") else "rad" for i in range(n)]


def _limits(ax, values, style: str, label: str, handles: dict) -> None:
    """Dashed horizontal lines at each finite value (once each); one legend entry per kind."""
    for value in sorted({float(v) for v in values if np.isfinite(v)}):
        line = ax.axhline(value, color=LIMIT_COLOUR, ls=style, lw=0.9)
        handles.setdefault(label, line)


def _floor_span(ax) -> None:
    """Widen an axes whose y span is below :data:`MIN_SPAN` (see there); never an offset."""
    from matplotlib.ticker import ScalarFormatter

    lo, hi = ax.get_ylim()
    centre = (lo + hi) / 2
    floor = MIN_SPAN * max(1.0, abs(centre))
    if hi - lo < floor:
        ax.set_ylim(centre - floor / 2, centre + floor / 2)
    formatter = ScalarFormatter(useOffset=False)
    formatter.set_powerlimits((-4, 5))
    ax.yaxis.set_major_formatter(formatter)


def _joint_rows(axes, runs: dict, colours: dict, units: list, handles: dict) -> None:
    names = next(iter(runs.values())).joint_names
    for i, joint in enumerate(names):
        ax_q, ax_v, ax_t = axes[i]
        u = units[i]
        force = "N" if u == "m" else "N·m"
        for name, traj in runs.items():
            t = traj.t - traj.t[0]
            colour = colours[name]
            ax_q.plot(t, traj.q[:, i], color=colour, lw=1.2)
            ax_v.plot(t, traj.dq[:, i], color=colour, lw=1.2)
            ax_t.plot(t, traj.tau[:, i], color=colour, lw=1.2)
            if np.any(traj.tau_cmd[:, i] != traj.tau[:, i]):
                line, = ax_t.plot(t, traj.tau_cmd[:, i], color=colour, lw=0.8, ls=":")
                handles.setdefault("commanded τ (before saturation)", line)
        runs_ = list(runs.values())
        _limits(ax_q, [b for r in runs_ for b in (r.lower[i], r.upper[i])], "--",
                "position limit", handles)
        _limits(ax_v, [s * r.velocity_limits[i] for r in runs_ for s in (1, -1)], "-.",
                "velocity limit", handles)
        _limits(ax_t, [s * r.torque_limits[i] for r in runs_ for s in (1, -1)], "--",
                "torque limit", handles)
        ax_q.set_title(f"{joint}: angle q [{u}]", fontsize=9, loc="left")
        ax_v.set_title(f"{joint}: velocity dq [{u}/s]", fontsize=9, loc="left")
        ax_t.set_title(f"{joint}: torque τ [{force}]", fontsize=9, loc="left")


def _energy_row(axes, runs: dict, colours: dict) -> None:
    ax_k, ax_e, ax_d = axes
    for name, traj in runs.items():
        t = traj.t - traj.t[0]
        audit = traj.energy_audit()
        ax_k.plot(t, traj.kinetic_energy, color=colours[name], lw=1.2)
        ax_e.plot(t, traj.total_energy, color=colours[name], lw=1.2)
        ax_d.plot(t, audit.drift, color=colours[name], lw=1.2)
    ax_k.set_title("kinetic energy KE [J]", fontsize=9, loc="left")
    ax_e.set_title("total energy E = KE + V [J]", fontsize=9, loc="left")
    ax_d.set_title("drift E − E0 − W − W_p [J]", fontsize=9, loc="left")


def report_figure(runs: dict, colours: dict | None = None) -> tuple[str, PlotMap]:
    """The report's plots of ``runs`` as one SVG document and its :class:`PlotMap`.

    Args:
        runs: ``{name: Trajectory}`` (``t`` (N,) [s], ``q``/``dq``/``tau``/``tau_cmd`` (N, n),
            limits (n,), energies), one robot: every run has the first run's joints.
        colours: ``{name: '#rrggbb'}``; default :data:`~urdfdyn.viz.scene.RUN_COLOURS` in order.

    Returns:
        (the ``<svg>`` element's text, without the XML prologue; its map).
    """
    from matplotlib import rc_context
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    colours = colours or {name: RUN_COLOURS[i % len(RUN_COLOURS)]
                          for i, name in enumerate(runs)}
    first = next(iter(runs.values()))
    n = first.n_dof
    t1 = max(float(r.t[-1] - r.t[0]) for r in runs.values())
    t1 = t1 if t1 > 0 else 1.0
    rows = n + 1
    with rc_context({"svg.fonttype": "none", "svg.hashsalt": "urdfdyn-report",
                     "font.size": 8, "axes.titlesize": 9}):
        fig = Figure(figsize=(WIDTH, ROW_HEIGHT * rows + 0.6), dpi=72, layout="constrained")
        FigureCanvasSVG(fig)
        grid = fig.subplots(rows, 3, sharex=True, squeeze=False)
        handles: dict = {}
        _joint_rows(grid[:n], runs, colours, _units(runs, n), handles)
        _energy_row(grid[n], runs, colours)
        for ax in grid.ravel():
            ax.set_xlim(0.0, t1)
            ax.grid(alpha=0.3)
            _floor_span(ax)
        for ax in grid[-1]:
            ax.set_xlabel("time t [s]")
        entries = [(Line2D([], [], color=colours[name], lw=2), name) for name in runs]
        entries += [(line, label) for label, line in handles.items()]
        fig.legend([h for h, _ in entries], [label for _, label in entries],
                   loc="outside upper center", ncols=min(4, len(entries)), fontsize=8,
                   frameon=False)
        fig.canvas.draw()                 # resolve the constrained layout, then freeze it
        fig.set_layout_engine("none")
        width, height = fig.get_figwidth() * 72, fig.get_figheight() * 72
        boxes, names = [], []
        columns = ("q", "dq", "tau") if n else ()
        for r in range(rows):
            for c in range(3):
                pos = grid[r, c].get_position()
                boxes.append(tuple(round(float(v), 3) for v in (
                    pos.x0 * width, (1 - pos.y1) * height, pos.x1 * width,
                    (1 - pos.y0) * height)))
                names.append(f"{first.joint_names[r]} {columns[c]}" if r < n else
                             f"energy {('kinetic', 'total', 'drift')[c]}")
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    svg = buf.getvalue()
    svg = svg[svg.index("<svg"):]
    svg = re.sub(r'<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1', svg, count=1)
    return svg, PlotMap(width=width, height=height, boxes=tuple(boxes), t0=0.0, t1=t1,
                        names=tuple(names))
