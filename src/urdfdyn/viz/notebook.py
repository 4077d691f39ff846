"""HTML for Jupyter: summaries of robots and runs, and a playback page embedded in an ``<iframe>``.

The ``_repr_html_`` methods of :class:`~urdfdyn.Robot` and :class:`~urdfdyn.Trajectory` (and
:func:`urdfdyn.show`) return this module's HTML. A playback is the offline page of
:func:`~urdfdyn.viz.html_export.build_html`, inlined as the ``srcdoc`` of an ``<iframe>`` (a
notebook saved with it opens offline too). The page is bounded by :data:`MAX_NOTEBOOK_BYTES`:
a longer run is shown at a lower frame rate, and a page that does not fit even then (large
meshes) is left out with a note saying how to write it to a file instead. Nothing here imports
IPython: the display protocol only needs the ``_repr_html_`` method.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._util.tables import escape, html_table

__all__ = ["MAX_NOTEBOOK_BYTES", "FALLBACK_FPS", "Shown", "playback_iframe", "robot_html",
           "robot_summary_html", "trajectory_summary_html"]

MAX_NOTEBOOK_BYTES = 10 * 2**20
"""Largest playback page [bytes] embedded in one notebook output (meshcat's viewer is ~0.9 MB
of it); a larger one is downsampled (:data:`FALLBACK_FPS`) or left out with a note."""

FALLBACK_FPS = (10.0, 3.0, 1.0)
"""Frame rates [1/s] tried, in order, when a playback at the asked rate is too large."""

_STYLE = ("<style>table.urdfdyn{border-collapse:collapse;margin:4px 0}"
          "table.urdfdyn td,table.urdfdyn th{border:1px solid #ccc;padding:2px 8px;"
          "text-align:left;font-family:monospace}</style>")


class Shown:
    """An object Jupyter displays (IPython's display protocol: :meth:`_repr_html_`).

    Attributes:
        html: the HTML fragment shown.
        notes: what was changed or left out to keep the output small (downsampled frame rate,
            a playback not embedded), also shown in the HTML.
    """

    def __init__(self, html: str, notes: tuple[str, ...] = ()) -> None:
        self.html = html
        self.notes = tuple(notes)

    def _repr_html_(self) -> str:
        return self.html

    def __repr__(self) -> str:
        notes = f", notes={list(self.notes)!r}" if self.notes else ""
        return f"Shown({len(self.html)} bytes of HTML{notes})"


def _note(text: str) -> str:
    return f'<p class="urdfdyn-note"><b>note:</b> {escape(text)}</p>'


def _mib(size: float) -> str:
    return f"{size / 2**20:.3g} MiB"


def playback_iframe(robot: Any, runs: Any, *, fps: float = 30.0,
                    max_bytes: int = MAX_NOTEBOOK_BYTES, title: str | None = None,
                    play: bool = True, height: int = 420) -> tuple[str, list[str]]:
    """The playback of ``runs`` as an ``<iframe srcdoc=...>`` of at most ``max_bytes`` (escaped).

    Args:
        robot: a :class:`urdfdyn.Robot` (with its visual geometry).
        runs: what :func:`~urdfdyn.viz.frames.build_frames` takes (a trajectory, ``(t, q)``, a
            ``{name: trajectory}`` dict).
        fps: frame rate [1/s]; lowered to the first of :data:`FALLBACK_FPS` that fits.
        max_bytes: largest page [bytes].
        title: legend heading.
        play: start playing when shown.
        height: the iframe's height [CSS px].

    Returns:
        ``(html, notes)``: the iframe (or ``""`` when even 1 fps does not fit) and the notes.
    """
    from .frames import build_frames
    from .html_export import build_html

    notes: list[str] = []
    size = 0
    for rate in (fps, *(f for f in FALLBACK_FPS if f < fps)):
        frames = build_frames(robot, runs, rate)
        page = build_html(robot, frames, title=title, play=play)
        frame = (f'<iframe srcdoc="{escape(page)}" style="width:100%;height:{int(height)}px;'
                 'border:1px solid #ccc" sandbox="allow-scripts"></iframe>')
        size = len(frame.encode("utf-8"))   # escaped, as the notebook stores it
        if size <= max_bytes:
            if rate != fps:
                notes.append(f"playback shown at {rate:g} fps instead of {fps:g} to keep this "
                             f"output under {_mib(max_bytes)}")
            return frame, notes
    notes.append(f"playback not embedded: its page is {_mib(size)} even at "
                 f"{min((fps, *FALLBACK_FPS)):g} fps, more than the {_mib(max_bytes)} of one "
                 "notebook output; write it to a file with ud.export_html(robot, traj, "
                 "'run.html'), or pass a larger max_bytes to ud.show")
    return "", notes


def robot_summary_html(robot: Any) -> str:
    """A robot's summary: name, source, sizes, mass, and one row per joint with its limits."""
    model = robot.model
    mass = float(sum(model.inertias[i].mass for i in range(1, model.njoints)))
    base = "floating base" if robot.floating_base else "fixed base"
    head = (f"<p><b>{escape(robot.name)}</b> ({escape(robot.source)}): {base}, "
            f"nq = {robot.nq}, nv = {robot.nv}, {len(robot.joint_names)} moving joints, "
            f"total mass {mass:.6g} kg</p>")
    rows = []
    for i in range(1, model.njoints):
        joint = model.joints[i]
        if joint.nv != 1:
            continue
        iv, iq = joint.idx_v, joint.idx_q
        lower = model.lowerPositionLimit[iq] if joint.nq == 1 else -np.inf
        upper = model.upperPositionLimit[iq] if joint.nq == 1 else np.inf
        rows.append((model.names[i], joint.shortname().removeprefix("JointModel"),
                     _g(lower), _g(upper), _g(model.velocityLimit[iv]),
                     _g(model.effortLimit[iv])))
    table = html_table(("joint", "type", "lower", "upper", "velocity limit", "effort limit"),
                       rows, caption="joints (limits in rad or m, rad/s or m/s, N·m or N)")
    return _STYLE + head + table


def robot_html(robot: Any, *, max_bytes: int = MAX_NOTEBOOK_BYTES) -> str:
    """A robot's summary and the robot at q = 0 (a one-frame page; none without geometry)."""
    parts = [robot_summary_html(robot)]
    if robot.visual_model is None:
        parts.append(_note("loaded with geometry=False: nothing to draw"))
        return "".join(parts)
    pose = (np.zeros(1), np.zeros((1, robot.nv)))
    frame, notes = playback_iframe(robot, {"q = 0": pose}, max_bytes=max_bytes, play=False,
                                   title=f"{robot.name} at q = 0")
    return "".join(parts + [frame] + [_note(n) for n in notes])


def _g(x: float) -> str:
    x = float(x)
    return "-" if not math.isfinite(x) or abs(x) >= 1e300 else f"{x:.4g}"


def trajectory_summary_html(traj: Any) -> str:
    """A run's summary: metadata, energy and torque audits, and one row per joint."""
    meta = traj.metadata or {}
    dt = meta.get("dt")
    head = [("samples", len(traj)), ("joints", traj.n_dof),
            ("t [s]", f"{traj.t[0]:g} .. {traj.t[-1]:g}")]
    head += [(key, meta[key]) for key in ("robot", "urdf", "engine", "integrator", "controller")
             if meta.get(key) is not None]
    if dt is not None:
        head.append(("dt [s]", f"{dt:g}"))
    torque = traj.torque_audit()
    try:
        energy = traj.energy_audit()
    except Exception:   # noqa: BLE001 - a run without energies: the other rows still show
        energy = None
    if energy is not None:
        head.append(("energy drift", f"{energy.max_drift:.3g} J = {energy.max_drift_rel:.3g} "
                                     f"of E_scale ({energy.scale:.3g} J)"))
    head.append(("limits broken", ", ".join(torque.failed_limits) or "none"))
    rows = [(name, _g(np.min(traj.q[:, j])), _g(np.max(traj.q[:, j])),
             _g(np.max(np.abs(traj.dq[:, j]))), _g(torque.max_applied[j]),
             _g(torque.limit[j]), int(torque.saturated_samples[j]))
            for j, name in enumerate(traj.joint_names)]
    return (_STYLE + f"<p><b>{escape(repr(traj))}</b></p>"
            + html_table(("", "value"), head, caption="run")
            + html_table(("joint", "min q", "max q", "max |dq|", "max |tau|", "tau limit",
                          "saturated samples"), rows,
                         caption="per joint (rad or m, rad/s or m/s, N·m or N)"))
