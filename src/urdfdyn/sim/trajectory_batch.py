"""A batch of simulated runs: :class:`TrajectoryBatch`, with per-run status and ``.npz`` files.

Shapes: ``B`` runs, ``N`` samples each (one time grid ``t`` for all), ``n`` joints. Per-run arrays
have the run as leading axis (``q``: (B, N, n), ``work``: (B, N)); limits and joint names are
shared. ``batch[i]`` is run i as a :class:`~urdfdyn.sim.trajectory.Trajectory` (a diverged run: its
good samples only, as :class:`~urdfdyn.errors.SimulationDiverged` keeps them for a single run);
in the batch's arrays a diverged run's samples from its first bad one on are NaN.
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._util.files import atomic_open
from ..errors import InvalidInput, InvalidTrajectory
from .npz_screen import MAX_TEXT_BYTES, check_metadata, screen_npz
from .trajectory import Trajectory

if TYPE_CHECKING:
    from .audits import EnergyAudit
    from .batch_summary import BatchSummary

__all__ = ["TrajectoryBatch", "RunStatus", "BATCH_FORMAT"]

FloatArray = NDArray[np.float64]
BATCH_FORMAT = "urdfdyn.trajectory_batch"
"""Marker stored under the ``format`` key of every batch file."""
FORMAT_VERSION = 1

_PER_RUN = ("q", "dq", "ddq", "tau", "tau_cmd", "saturated", "work", "passive_work")
_SHARED = ("torque_limits", "lower", "upper", "velocity_limits")
_ARRAYS = {  # name: (shape kind, dtype), B runs, N samples, n joints
    "t": ("N", float), "q": ("BNn", float), "dq": ("BNn", float), "ddq": ("BNn", float),
    "tau": ("BNn", float), "tau_cmd": ("BNn", float), "saturated": ("BNn", bool),
    "work": ("BN", float), "passive_work": ("BN", float), "kinetic": ("BN", float),
    "potential": ("BN", float), "torque_limits": ("n", float), "lower": ("n", float),
    "upper": ("n", float), "velocity_limits": ("n", float), "step_q_min": ("Bn", float),
    "step_q_max": ("Bn", float), "step_dq_abs_max": ("Bn", float),
    "status_step": ("B", int), "status_sample": ("B", int), "status_time": ("B", float),
}


@dataclass(frozen=True)
class RunStatus:
    """How one run of a batch ended.

    Attributes:
        diverged: whether the run stopped early.
        step: the step whose result was bad (the state after ``step`` steps), -1 if none.
        time: that state's time [s] (NaN if none). sample: the run's first NaN sample (-1).
        reason: why it stopped ("" if it did not).
    """

    diverged: bool = False
    step: int = -1
    time: float = float("nan")
    sample: int = -1
    reason: str = ""

    @classmethod
    def ok(cls) -> RunStatus:
        """A run that went to the end."""
        return cls()

    def to_text(self) -> str:
        """``ok`` or ``diverged at step k (t = … s): reason``."""
        if not self.diverged:
            return "ok"
        return f"diverged at step {self.step} (t = {self.time:.6g} s): {self.reason}"


class TrajectoryBatch:
    """B simulated runs on one time grid (see the module docstring for shapes).

    Attributes:
        t: sample times [s], (N,). q, dq, ddq, tau, tau_cmd: (B, N, n). saturated: (B, N, n).
        work, passive_work: cumulative works [J], (B, N).
        torque_limits, lower, upper, velocity_limits: (n,), shared by the runs.
        joint_names: (n,). metadata: the runs' shared metadata. status: one
        :class:`RunStatus` per run. step_extremes: (q_min, q_max, |dq| max) over every step,
        (B, n) each, or ``None``.
    """

    def __init__(self, *, t: ArrayLike, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike,
                 tau: ArrayLike, tau_cmd: ArrayLike, saturated: ArrayLike, work: ArrayLike,
                 passive_work: ArrayLike, torque_limits: ArrayLike, lower: ArrayLike,
                 upper: ArrayLike, velocity_limits: ArrayLike, joint_names: Sequence[str],
                 metadata: dict[str, Any], status: Sequence[RunStatus],
                 step_extremes: tuple[FloatArray, FloatArray, FloatArray] | None = None,
                 kinetic: ArrayLike | None = None, potential: ArrayLike | None = None,
                 energy_source: Callable[..., Any] | None = None) -> None:
        self.t = np.asarray(t, float)
        self.q, self.dq, self.ddq, self.tau, self.tau_cmd = (
            np.asarray(x, float) for x in (q, dq, ddq, tau, tau_cmd))
        self.saturated = np.asarray(saturated, bool)
        self.work, self.passive_work = np.asarray(work, float), np.asarray(passive_work, float)
        self.torque_limits, self.lower, self.upper, self.velocity_limits = (
            np.asarray(x, float) for x in (torque_limits, lower, upper, velocity_limits))
        self.joint_names = tuple(joint_names)
        self.metadata = dict(metadata)
        self.status = list(status)
        if self.q.ndim != 3 or len(self.status) != len(self.q):
            raise InvalidTrajectory(f"a batch needs q of shape (B, N, n) and B statuses, got "
                                    f"{self.q.shape} and {len(self.status)}")
        self.step_extremes = step_extremes
        self._kinetic = None if kinetic is None else np.asarray(kinetic, float)
        self._potential = None if potential is None else np.asarray(potential, float)
        self._energy_source = energy_source

    def __len__(self) -> int:
        return len(self.q)

    def __getstate__(self) -> dict[str, Any]:
        """The pickled state: energies computed, the engine's energy function left out.

        A batch crosses to another process (a dask worker's result) whole; the engine's
        function may not pickle.
        """
        if self._energy_source is not None:
            self._energies()
        state = dict(self.__dict__)
        state["_energy_source"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def __iter__(self) -> Iterator[Trajectory]:
        return (self[i] for i in range(len(self)))

    @property
    def n_dof(self) -> int:
        """Number of joints n."""
        return int(self.q.shape[2])

    @property
    def diverged(self) -> NDArray[np.intp]:
        """Indices of the runs that diverged, (k,)."""
        return np.flatnonzero([s.diverged for s in self.status])

    def __repr__(self) -> str:
        return (f"TrajectoryBatch({len(self)} runs, {len(self.t)} samples, {self.n_dof} joints, "
                f"{len(self.diverged)} diverged)")

    # ------------------------------------------------------------------ energies
    def _energies(self) -> tuple[FloatArray, FloatArray]:
        if self._kinetic is None or self._potential is None:
            if self._energy_source is None:
                raise InvalidTrajectory("this batch has no energies and no engine to compute "
                                        "them")
            B, N, n = self.q.shape
            Q, V = self.q.reshape(-1, n), self.dq.reshape(-1, n)
            good = np.isfinite(Q).all(1) & np.isfinite(V).all(1)
            ke, pe = np.full(B * N, np.nan), np.full(B * N, np.nan)
            if good.any():
                ke[good], pe[good] = self._energy_source(Q[good], V[good])
            self._kinetic, self._potential = ke.reshape(B, N), pe.reshape(B, N)
        return self._kinetic, self._potential

    @property
    def kinetic_energy(self) -> FloatArray:
        """½ dqᵀ M dq [J], (B, N) (NaN after a run diverged)."""
        return self._energies()[0]

    @property
    def potential_energy(self) -> FloatArray:
        """Gravitational potential energy [J], (B, N)."""
        return self._energies()[1]

    def energy_audits(self) -> list[EnergyAudit]:
        """:meth:`Trajectory.energy_audit` of every run (a diverged run: its good samples)."""
        return [run.energy_audit() for run in self]

    def summary(self) -> BatchSummary:
        """The spread of outcomes (:class:`~urdfdyn.sim.batch_summary.BatchSummary`)."""
        from .batch_summary import summarize
        return summarize(self)

    # ------------------------------------------------------------------ one run
    def __getitem__(self, i: int) -> Trajectory:
        """Run ``i`` as a :class:`Trajectory` (a diverged run: its good samples only)."""
        if not isinstance(i, (int, np.integer)) or not -len(self) <= i < len(self):
            raise InvalidInput(f"a batch of {len(self)} runs has no run {i!r}")
        i = int(i) % len(self)
        st = self.status[i]
        c = max(st.sample, 1) if st.diverged else len(self.t)
        meta = dict(self.metadata)
        per_run = meta.pop("integrator_stats_per_run", None)
        meta.pop("diverged_reasons", None)
        meta["integrator_stats"] = ({} if per_run is None
                                    else {"max_iterations_used": int(per_run[i])})
        if self.step_extremes is not None:
            q_min, q_max, dq_abs = self.step_extremes
            meta["step_extremes"] = {"q_min": q_min[i].tolist(), "q_max": q_max[i].tolist(),
                                     "dq_abs_max": dq_abs[i].tolist()}
        meta["batch_run"] = i
        energies: dict[str, Any] = {}
        if self._kinetic is not None and self._potential is not None:
            energies = {"kinetic": self._kinetic[i, :c], "potential": self._potential[i, :c]}
        return Trajectory(t=self.t[:c], q=self.q[i, :c], dq=self.dq[i, :c],
                          ddq=self.ddq[i, :c], tau=self.tau[i, :c], tau_cmd=self.tau_cmd[i, :c],
                          saturated=self.saturated[i, :c], work=self.work[i, :c],
                          passive_work=self.passive_work[i, :c],
                          torque_limits=self.torque_limits, lower=self.lower, upper=self.upper,
                          velocity_limits=self.velocity_limits, joint_names=self.joint_names,
                          metadata=meta, energy_source=self._energy_source, **energies)

    # ------------------------------------------------------------------ many batches
    @classmethod
    def concatenate(cls, batches: Sequence[TrajectoryBatch]) -> TrajectoryBatch:
        """The runs of ``batches`` one after the other (same time grid, joints, limits).

        Raises:
            InvalidInput: no batch, or batches of different time grids, joints, limits or
                settings (metadata other than the per-run entries).
        """
        batches = list(batches)
        if not batches:
            raise InvalidInput("concatenate needs at least one batch")
        first = batches[0]
        shared = _shared_metadata(first.metadata)
        for other in batches[1:]:
            same = (other.t.shape == first.t.shape and np.array_equal(other.t, first.t)
                    and other.joint_names == first.joint_names
                    and all(np.array_equal(getattr(other, k), getattr(first, k))
                            for k in _SHARED)
                    and _shared_metadata(other.metadata) == shared)
            if not same:
                raise InvalidInput("cannot concatenate batches of different time grids, joints, "
                                   "limits or settings")
        meta = dict(first.metadata)
        per_run = [b.metadata.get("integrator_stats_per_run") for b in batches]
        if all(p is not None for p in per_run):
            meta["integrator_stats_per_run"] = [x for p in per_run for x in p]  # type: ignore
        extremes = None
        if all(b.step_extremes is not None for b in batches):
            extremes = tuple(np.concatenate([b.step_extremes[j] for b in batches])  # type: ignore
                             for j in range(3))
        energies: dict[str, Any] = {}
        if all(b._kinetic is not None and b._potential is not None for b in batches):
            energies = {"kinetic": np.concatenate([b._kinetic for b in batches]),
                        "potential": np.concatenate([b._potential for b in batches])}
        return cls(t=first.t, **{k: np.concatenate([getattr(b, k) for b in batches])
                                 for k in _PER_RUN},
                   **{k: getattr(first, k) for k in _SHARED}, joint_names=first.joint_names,
                   metadata=meta, status=[s for b in batches for s in b.status],
                   step_extremes=extremes,  # type: ignore[arg-type]
                   energy_source=first._energy_source, **energies)

    # ------------------------------------------------------------------ files
    def save(self, path: str | os.PathLike) -> str:
        """Write the batch to ``path`` (``.npz``, energies included) atomically; return the path."""
        path = os.fspath(path)
        ke, pe = self._energies()
        payload: dict[str, Any] = {k: getattr(self, k) for k in (*_PER_RUN, *_SHARED)}
        payload.update(t=self.t, kinetic=ke, potential=pe)
        if self.step_extremes is not None:
            payload.update(zip(("step_q_min", "step_q_max", "step_dq_abs_max"),
                               self.step_extremes, strict=True))
        payload["status_step"] = np.array([s.step for s in self.status], dtype=np.int64)
        payload["status_sample"] = np.array([s.sample for s in self.status], dtype=np.int64)
        payload["status_time"] = np.array([s.time for s in self.status], dtype=float)
        meta = dict(self.metadata)
        meta["diverged_reasons"] = {str(i): s.reason for i, s in enumerate(self.status)
                                    if s.diverged}
        payload["format"] = np.array(BATCH_FORMAT)
        payload["version"] = np.array(FORMAT_VERSION)
        payload["joint_names"] = np.array(self.joint_names, dtype=str)
        payload["metadata"] = np.array(json.dumps(meta, default=str))
        if payload["metadata"].nbytes > MAX_TEXT_BYTES:
            raise InvalidTrajectory(f"metadata takes {payload['metadata'].nbytes} bytes, more "
                                    f"than the {MAX_TEXT_BYTES} a batch file may hold", path=path)
        with atomic_open(path, "wb") as handle:
            np.savez_compressed(handle, **payload)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> TrajectoryBatch:
        """Read a file written by :meth:`save` (screened first: :mod:`urdfdyn.sim.npz_screen`).

        Raises:
            InvalidTrajectory: missing, corrupt, truncated or foreign file (the message names it;
                a single run's file is told apart).
        """
        path = os.fspath(path)
        from .._util.inputs import open_regular
        with open_regular(path, what="a trajectory batch (.npz) file",
                          error=InvalidTrajectory) as fh:
            if fh.read(4) != b"PK\x03\x04":
                raise InvalidTrajectory("not a .npz file; batches are the .npz files written by "
                                        "TrajectoryBatch.save / urdfdyn simulate --samples -o",
                                        path=path)
            fh.seek(0)
            if not is_batch_file(path):
                single = _format_of(path) == "urdfdyn.trajectory"
                hint = " (a single run: load it with Trajectory.load)" if single else ""
                raise InvalidTrajectory(f"not a urdfdyn trajectory batch (no 'format' marker "
                                        f"{BATCH_FORMAT!r}){hint}", path=path)
            screen_npz(path, _ARRAYS, batch_key="status_step")
            try:
                with np.load(fh, allow_pickle=False) as npz:
                    keys = set(npz.files)
                    marker = str(npz["format"]) if "format" in keys else None
                    if marker != BATCH_FORMAT:
                        hint = (" (a single run: load it with Trajectory.load)"
                                if marker == "urdfdyn.trajectory" else "")
                        raise InvalidTrajectory(f"not a urdfdyn trajectory batch (format "
                                                f"{marker!r}){hint}", path=path)
                    if int(npz["version"]) > FORMAT_VERSION:
                        raise InvalidTrajectory("batch format version is newer than this "
                                                "urdfdyn reads", path=path)
                    required = set(_ARRAYS) - {"step_q_min", "step_q_max", "step_dq_abs_max"}
                    missing = sorted(required - keys)
                    if missing:
                        raise InvalidTrajectory(f"missing arrays: {', '.join(missing)}",
                                                path=path)
                    data = {k: npz[k] for k in _ARRAYS if k in keys}
                    names = [str(x) for x in npz["joint_names"]]
                    metadata = json.loads(str(npz["metadata"]))
            except InvalidTrajectory:
                raise
            except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error,
                    NotImplementedError, json.JSONDecodeError, RecursionError) as exc:
                raise InvalidTrajectory(f"corrupt or truncated batch file ({type(exc).__name__}:"
                                        f" {exc})", path=path) from None
        return cls._from_arrays(data, names, check_metadata(metadata, path), path)

    @classmethod
    def _from_arrays(cls, data: dict[str, Any], names: list[str], metadata: dict[str, Any],
                     path: str) -> TrajectoryBatch:
        """A loaded batch's arrays (shapes checked by the screen) as a TrajectoryBatch."""
        reasons = metadata.pop("diverged_reasons", None) or {}
        if not isinstance(reasons, dict) or not all(isinstance(v, str) for v in reasons.values()):
            raise InvalidTrajectory("metadata 'diverged_reasons' must map run indices to text",
                                    path=path)
        status = [RunStatus(diverged=int(step) >= 0, step=int(step), time=float(time),
                            sample=int(sample), reason=reasons.get(str(i), ""))
                  for i, (step, sample, time) in enumerate(zip(
                      data.pop("status_step"), data.pop("status_sample"),
                      data.pop("status_time"), strict=True))]
        keys = ("step_q_min", "step_q_max", "step_dq_abs_max")
        extremes = (tuple(data.pop(k) for k in keys) if all(k in data for k in keys) else None)
        for k in keys:
            data.pop(k, None)
        return cls(joint_names=names, metadata=metadata, status=status,
                   step_extremes=extremes, **data)


def _shared_metadata(meta: dict[str, Any]) -> dict[str, Any]:
    """Metadata without the per-run entries (what batches must share to be concatenated)."""
    return {k: v for k, v in meta.items()
            if k not in ("integrator_stats_per_run", "diverged_reasons", "batch_runs")}


def _format_of(path: str | os.PathLike) -> str | None:
    """The ``format`` marker of a ``.npz`` (read from a member of at most 4 KiB), or None."""
    from .._util.inputs import open_regular
    try:
        # only a regular file is read (a FIFO would block, /dev/zero never end): anything else
        # is no batch, and the trajectory loader then refuses it with its own message
        with open_regular(os.fspath(path), what="a trajectory (.npz) file",
                          error=InvalidTrajectory) as fh, zipfile.ZipFile(fh) as zf:
            if "format.npy" not in zf.namelist() or zf.getinfo("format.npy").file_size > 4096:
                return None
            with zf.open("format.npy") as member:
                value = np.lib.format.read_array(member, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile, KeyError, zlib.error, NotImplementedError,
            InvalidTrajectory):
        return None
    return str(value) if value.dtype.kind == "U" and value.ndim == 0 else None


def is_batch_file(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a readable ``.npz`` whose ``format`` marker is a batch's."""
    return _format_of(path) == BATCH_FORMAT
