"""Plots (issue 15, part 6): one colour per run as in playback.html, every line labelled, no
offset notation on constant signals, legends outside the data; the end-effector choice."""

from __future__ import annotations

import pathlib
import re

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.viz.frames import build_frames, end_effector_frame
from urdfdyn.viz.plots import comparison_figure, energy_figure, trajectory_figure
from urdfdyn.viz.scene import RUN_COLOURS, legend_html

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def comparison(ref2):
    controllers = {"gravity_only": ud.controllers.gravity_compensation(ref2),
                   "pd_gravity": ud.controllers.pd_gravity(ref2, (1.0, 0.5), kp=50, kd=10),
                   "zero_torque": None}
    return ud.compare_controllers(ref2, (0.0, 0.0), (0.0, 0.0), controllers, duration=0.5,
                                  dt=1e-3, target=(1.0, 0.5), integrator="rk4")


def _hex(colour) -> str:
    from matplotlib.colors import to_hex
    return to_hex(colour).lower()


def test_comparison_colours_are_the_playback_legend_colours(comparison, ref2):
    """Each run's lines in the PNG have the colour of its swatch in playback.html's legend."""
    fig = comparison_figure(comparison)
    robot = ud.load(str(ROOT / "urdf" / "planar_2dof.urdf"))
    frames = build_frames(robot, comparison.trajectories, fps=10)
    legend = legend_html(robot.name, frames, None)
    swatches = re.findall(r'background:(#[0-9a-fA-F]{6})"></span><b>([^<]+)</b>', legend)
    page = {name: colour.lower() for colour, name in swatches}
    assert list(page) == list(comparison.trajectories)
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_label() in page:
                assert _hex(line.get_color()) == page[line.get_label()]
    drawn = {line.get_label() for line in fig.axes[0].get_lines()}
    assert drawn == set(page)
    assert list(page.values()) == [c.lower() for c in RUN_COLOURS[:3]]


def _all_lines(fig):
    return [line for ax in fig.axes for line in ax.get_lines()]


def test_every_line_is_labelled(comparison):
    pd = comparison.trajectories["pd_gravity"]      # saturates: commanded != applied
    assert np.any(pd.tau_cmd != pd.tau)
    figs = [trajectory_figure(pd), energy_figure(pd), comparison_figure(comparison)]
    for fig in figs:
        lines = _all_lines(fig)
        assert lines
        unlabelled = [line for line in lines if line.get_label().startswith("_")]
        assert unlabelled == []
    labels = {line.get_label() for line in _all_lines(figs[0])}
    assert any(label.endswith(" commanded") for label in labels)
    assert any("torque limit" in label for label in labels)
    limit = f"torque limit ±{pd.torque_limits[0]:g} N·m"   # the URDF's effort, as drawn
    assert {line.get_label() for line in _all_lines(figs[2])} >= {"gravity_only", limit}


def test_legends_sit_outside_the_axes(comparison):
    """Every legend's box lies right of its axes' data area (no curve is covered)."""
    fig = trajectory_figure(comparison.trajectories["pd_gravity"])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [ax for ax in fig.axes if ax.get_legend() is not None]
    assert len(legends) == 3
    for ax in legends:
        box = ax.get_legend().get_window_extent(renderer)
        assert box.x0 >= ax.get_window_extent(renderer).x1 - 1.0   # 1 px: rounding of layout


def test_constant_signal_axis_has_no_offset_text(comparison):
    """Gravity compensation from rest: q stays 0 up to ~1e-14 rad of rounding; its axis must
    not autoscale to ×1e-14 (no offset or multiplier text) and spans at least 1e-3 rad."""
    traj = comparison.trajectories["gravity_only"]
    assert 0 < np.ptp(traj.q) < 1e-9            # the rounding noise the plot must not magnify
    fig = trajectory_figure(traj)
    fig.canvas.draw()
    ax_q = fig.axes[0]
    assert ax_q.yaxis.get_offset_text().get_text() == ""
    low, high = ax_q.get_ylim()
    assert high - low >= 1e-3
    fig = comparison_figure(comparison)
    fig.canvas.draw()
    assert all(ax.yaxis.get_offset_text().get_text() == "" for ax in fig.axes)


@pytest.mark.parametrize(("name", "expected"), [("panda", "panda_hand_tcp"), ("ur5", "tool0")])
def test_default_end_effector_follows_the_hand(name, expected):
    """Panda: the fingers branch after the wrist, so the trace follows the hand's TCP (not
    panda_rightfinger); UR5, a chain: its tool flange."""
    model = ud.load(name, geometry=False).model
    assert model.frames[end_effector_frame(model)].name == expected


def test_end_effector_keeps_tip_and_the_explicit_choice():
    model = ud.load(str(ROOT / "urdf" / "planar_3dof.urdf"), geometry=False).model
    assert model.frames[end_effector_frame(model)].name == "tip"
    assert model.frames[end_effector_frame(model, "link2")].name == "link2"
    with pytest.raises(ud.errors.InvalidInput, match="no frame 'nope'"):
        end_effector_frame(model, "nope")
