"""The spread of a batch of runs as a PNG: median and 5–95 % band of each joint against time.

Percentiles are over the runs at each sample, diverged runs counted until they stopped (their NaN
samples are left out, ``numpy.nanpercentile``).
"""

from __future__ import annotations

import os
import warnings
from typing import TYPE_CHECKING

import numpy as np

from .plots import _figure, _legend, _save, _steady

if TYPE_CHECKING:
    from ..sim.trajectory_batch import TrajectoryBatch

__all__ = ["plot_batch", "spread"]


def spread(values: np.ndarray) -> np.ndarray:
    """Rows p5, p50, p95 over the runs (axis 0) of ``values`` (B, N, n) -> (3, N, n); NaN-aware."""
    with warnings.catch_warnings():   # a sample where every run has stopped: NaN, no warning
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanpercentile(values, (5.0, 50.0, 95.0), axis=0)


def plot_batch(batch: TrajectoryBatch, path: str | os.PathLike, title: str | None = None) -> str:
    """Angles [rad] and velocities [rad/s] of every joint: median line and 5–95 % band."""
    fig, (ax_q, ax_v) = _figure(2)
    for ax, values, label in ((ax_q, batch.q, "q [rad]"), (ax_v, batch.dq, "dq [rad/s]")):
        lo, mid, hi = spread(values)
        for j, name in enumerate(batch.joint_names):
            color = f"C{j % 10}"
            ax.fill_between(batch.t, lo[:, j], hi[:, j], color=color, alpha=0.25, lw=0)
            ax.plot(batch.t, mid[:, j], color=color, label=name)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        _steady(ax, 1e-3)
        _legend(ax)
    ax_v.set_xlabel("t [s]")
    diverged = len(batch.diverged)
    ax_q.set_title(title or f"{len(batch)} runs: median and 5-95 % band"
                   + (f" ({diverged} diverged)" if diverged else ""))
    return _save(fig, path)
