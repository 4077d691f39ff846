"""The spread of outcomes of a batch of runs: :class:`BatchSummary`, a report that renders itself.

Final joint angles as percentiles over the runs that finished, the final energy drift of each run
(``E(T) − E(0) − W(T) − W_p(T)``, the work–energy residual of :mod:`urdfdyn.sim.audits` at the end;
only the first and last samples' energies are computed, so it is cheap for 1,000 runs), and
which runs diverged and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._util.tables import text_table

if TYPE_CHECKING:
    from .trajectory_batch import TrajectoryBatch

__all__ = ["BatchSummary", "summarize", "PERCENTILES"]

PERCENTILES = (5.0, 50.0, 95.0)
"""Percentiles of the final angles shown (with the minimum and maximum)."""

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BatchSummary:
    """Outcomes of a batch.

    Attributes:
        runs: B. finished: runs that reached the end. diverged: indices of the others, with
            ``reasons`` (index -> text, for the first ten).
        joint_names: (n,). final_q: rows min, p5, p50, p95, max of the final angles [rad] over
            the finished runs, shape (5, n) (NaN if none finished).
        final_drift: final energy drift per finished run [J], (finished,).
        saturated_runs: runs whose torque was clipped at some sample.
        duration: simulated time [s]. integrator, engine: as in the metadata.
    """

    runs: int
    finished: int
    diverged: tuple[int, ...]
    joint_names: tuple[str, ...]
    final_q: FloatArray
    final_drift: FloatArray
    saturated_runs: int
    duration: float
    integrator: str = ""
    engine: str = ""
    reasons: dict[int, str] = field(default_factory=dict)

    def to_text(self) -> str:
        """A few lines: runs, diverged ones, final-angle percentiles, the drift's spread."""
        head = (f"{self.runs} runs x {self.duration:g} s ({self.integrator}, engine "
                f"{self.engine}): {self.finished} finished, {len(self.diverged)} diverged, "
                f"{self.saturated_runs} with saturated torque")
        lines = [head]
        for i, why in self.reasons.items():
            lines.append(f"  run {i}: {why}")
        if len(self.diverged) > len(self.reasons):
            lines.append(f"  ... and {len(self.diverged) - len(self.reasons)} more diverged")
        if self.finished:
            cols = ["joint", "min", *(f"p{p:g}" for p in PERCENTILES), "max"]
            rows = [[name, *(f"{x:.4g}" for x in self.final_q[:, j])]
                    for j, name in enumerate(self.joint_names)]
            lines.append("final q [rad] over the finished runs:")
            lines.extend(text_table(cols, rows, indent="  "))
            d = np.abs(self.final_drift)
            lines.append(f"final energy drift |E(T) - E(0) - W - W_p| [J]: median "
                         f"{np.median(d):.3e}, p95 {np.percentile(d, 95):.3e}, max "
                         f"{d.max():.3e}")
        return "\n".join(lines)


def _end_energies(batch: TrajectoryBatch, good: NDArray[np.bool_]) -> FloatArray:
    """E(T) − E(0) [J] of the runs ``good``, from the first and last samples only."""
    if batch._kinetic is not None and batch._potential is not None:
        E = batch._kinetic[good] + batch._potential[good]
        return E[:, -1] - E[:, 0]
    source = batch._energy_source
    if source is None:
        return np.full(int(good.sum()), np.nan)
    k = int(good.sum())
    Q = np.concatenate([batch.q[good, 0], batch.q[good, -1]])
    V = np.concatenate([batch.dq[good, 0], batch.dq[good, -1]])
    ke, pe = source(Q, V)
    E = np.asarray(ke, float) + np.asarray(pe, float)
    return E[k:] - E[:k]


def summarize(batch: TrajectoryBatch) -> BatchSummary:
    """The :class:`BatchSummary` of ``batch``."""
    good = np.array([not s.diverged for s in batch.status])
    diverged = tuple(int(i) for i in np.flatnonzero(~good))
    n = batch.n_dof
    final_q = np.full((2 + len(PERCENTILES), n), np.nan)
    drift = np.zeros(0)
    if good.any():
        last = batch.q[good, -1]
        final_q = np.vstack([last.min(0), np.percentile(last, PERCENTILES, axis=0), last.max(0)])
        drift = (_end_energies(batch, good) - batch.work[good, -1]
                 - batch.passive_work[good, -1])
    reasons = {i: batch.status[i].to_text() for i in diverged[:10]}
    meta = batch.metadata
    return BatchSummary(runs=len(batch), finished=int(good.sum()), diverged=diverged,
                        joint_names=batch.joint_names, final_q=final_q, final_drift=drift,
                        saturated_runs=int(batch.saturated.any(axis=(1, 2)).sum()),
                        duration=float(batch.t[-1] - batch.t[0]),
                        integrator=str(meta.get("integrator", "")),
                        engine=str(meta.get("engine", "")), reasons=reasons)
