"""A recorded simulation: :class:`Trajectory`, with ``.npz`` save/load and CSV export.

Shapes: ``N`` recorded samples, ``n`` joints. Sample ``k`` is the state at time ``t[k]`` and the
torque applied (held) over the step that starts there.

A floating-base run (a robot whose configuration is not a vector) also keeps its configurations,
``configuration`` (N, nq): Pinocchio's q (position, unit quaternion x y z w, continuous joints as
(cos, sin)), the state the simulation integrated; ``q`` holds their joint angles (the base as the
tangent from the neutral pose, whose rotation part has norm at most π: it jumps when the base
turns past π) for plots and CSV. Energies, the momentum audit and playback use
the configurations. Files without a configuration (fixed-base runs, older files) load as before.
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from .._util.files import atomic_open, atomic_write_text
from ..errors import InvalidTrajectory
from .npz_screen import MAX_TEXT_BYTES, check_configuration_width, check_metadata, screen_npz

if TYPE_CHECKING:
    from .audits import EnergyAudit, TorqueAudit
    from .momentum import MomentumAudit

__all__ = ["Trajectory", "FORMAT", "FORMAT_VERSION"]

FORMAT = "urdfdyn.trajectory"
"""Marker stored under the ``format`` key of every trajectory file."""
FORMAT_VERSION = 1

_ARRAYS = {  # name: (trailing shape kind, dtype)
    "t": ("N", float), "q": ("Nn", float), "dq": ("Nn", float), "ddq": ("Nn", float),
    "tau": ("Nn", float), "tau_cmd": ("Nn", float), "saturated": ("Nn", bool),
    "work": ("N", float), "passive_work": ("N", float),
    "kinetic": ("N", float), "potential": ("N", float),
    "torque_limits": ("n", float), "lower": ("n", float), "upper": ("n", float),
    "velocity_limits": ("n", float),
}
_OPTIONAL = {"configuration": ("Nq", float), "momentum": ("N6", float)}
"""Arrays only some trajectories have (floating-base runs)."""


class Trajectory:
    """A simulated run.

    Attributes:
        t: sample times [s], shape (N,).
        q, dq, ddq: joint angles [rad], velocities [rad/s], accelerations [rad/s²], (N, n).
        tau: applied controller torque (after saturation) [N·m], (N, n).
        tau_cmd: torque the controller asked for (before saturation) [N·m], (N, n).
        saturated: True where ``tau_cmd`` exceeded its limit and was clipped, (N, n) bool.
        work: cumulative work done by ``tau`` since t[0] [J], (N,). Exact for a torque held
            over each step: Σ τ_kᵀ (q_{k+1} − q_k).
        passive_work: cumulative work of joint damping and friction [J] (≤ 0), (N,).
        torque_limits, velocity_limits: [N·m], [rad/s], (n,), ``inf`` where none.
        lower, upper: joint position limits [rad], (n,), ``∓inf`` where none.
        joint_names: (n,) names.
        configuration: Pinocchio configurations (N, nq) of a floating-base run, else ``None``.
        momentum: centroidal momentum (N, 6) of a floating-base run, ``(p, L)`` [kg·m/s,
            kg·m²/s] (see :mod:`urdfdyn.sim.momentum`), else ``None``.
        metadata: dict (URDF path and sha256, engine, integrator, dt, controller, version, ...).
        energy: dict of ``kinetic``, ``potential``, ``total`` [J], (N,) each; also the attributes
            :attr:`kinetic_energy`, :attr:`potential_energy`, :attr:`total_energy`. For a fresh
            run they are computed on first access (so stepping is not slowed), then cached.
    """

    def __init__(self, *, t: ArrayLike, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike,
                 tau: ArrayLike, tau_cmd: ArrayLike | None = None,
                 saturated: ArrayLike | None = None, work: ArrayLike | None = None,
                 passive_work: ArrayLike | None = None, torque_limits: ArrayLike | None = None,
                 lower: ArrayLike | None = None, upper: ArrayLike | None = None,
                 velocity_limits: ArrayLike | None = None,
                 joint_names: Sequence[str] | None = None,
                 metadata: dict[str, Any] | None = None, kinetic: ArrayLike | None = None,
                 potential: ArrayLike | None = None,
                 energy_source: Callable[..., Any] | None = None,
                 configuration: ArrayLike | None = None,
                 momentum: ArrayLike | None = None) -> None:
        self.t = np.asarray(t, float)
        self.q, self.dq, self.ddq = (np.asarray(x, float) for x in (q, dq, ddq))
        self.tau = np.asarray(tau, float)
        N, n = self.q.shape
        self.tau_cmd = self.tau if tau_cmd is None else np.asarray(tau_cmd, float)
        self.saturated = (np.zeros((N, n), bool) if saturated is None
                          else np.asarray(saturated, bool))
        self.work = np.zeros(N) if work is None else np.asarray(work, float)
        self.passive_work = np.zeros(N) if passive_work is None else np.asarray(passive_work, float)
        inf = np.full(n, np.inf)
        self.torque_limits = inf if torque_limits is None else np.asarray(torque_limits, float)
        self.velocity_limits = inf if velocity_limits is None else np.asarray(velocity_limits,
                                                                              float)
        self.lower = -inf if lower is None else np.asarray(lower, float)
        self.upper = inf if upper is None else np.asarray(upper, float)
        self.joint_names = tuple(joint_names or (f"joint{i + 1}" for i in range(n)))
        self.metadata = dict(metadata or {})
        self._kinetic = None if kinetic is None else np.asarray(kinetic, float)
        self._potential = None if potential is None else np.asarray(potential, float)
        self._energy_source = energy_source
        self.configuration = None if configuration is None else np.asarray(configuration, float)
        if self.configuration is not None and (self.configuration.ndim != 2
                                               or len(self.configuration) != N):
            raise InvalidTrajectory(f"configuration must have shape ({N}, nq), got "
                                    f"{self.configuration.shape}")
        self.momentum = None if momentum is None else np.asarray(momentum, float)

    # ------------------------------------------------------------------ derived quantities
    def __len__(self) -> int:
        return len(self.t)

    @property
    def n_dof(self) -> int:
        """Number of joints n."""
        return int(self.q.shape[1])

    def _energies(self) -> tuple[np.ndarray, np.ndarray]:
        if self._kinetic is None:
            if self._energy_source is None:
                raise InvalidTrajectory("this trajectory has no energies and no engine to "
                                        "compute them")
            states = self.q if self.configuration is None else self.configuration
            ke, pe = self._energy_source(states, self.dq)
            self._kinetic, self._potential = np.asarray(ke, float), np.asarray(pe, float)
        if self._potential is None:   # given kinetic without potential: none either
            raise InvalidTrajectory("this trajectory has a kinetic but no potential energy")
        return self._kinetic, self._potential

    @property
    def kinetic_energy(self) -> np.ndarray:
        """Kinetic energy ½ dqᵀ M dq [J], (N,)."""
        return self._energies()[0]

    @property
    def potential_energy(self) -> np.ndarray:
        """Gravitational potential energy [J] (zero at the base height), (N,)."""
        return self._energies()[1]

    @property
    def total_energy(self) -> np.ndarray:
        """Kinetic + potential [J], (N,)."""
        ke, pe = self._energies()
        return ke + pe

    @property
    def energy(self) -> dict:
        """``{"kinetic", "potential", "total"}`` [J], (N,) each."""
        ke, pe = self._energies()
        return {"kinetic": ke, "potential": pe, "total": ke + pe}

    LIMIT_SLACK = 1e-9
    """Excursions past a limit by less than this [rad, rad/s] are rounding, not violations (a
    joint resting on its limit drifts by ~1e-16)."""

    @property
    def position_violation(self) -> np.ndarray:
        """True where q is outside [lower, upper] by more than :attr:`LIMIT_SLACK`, (N, n) bool."""
        slack = self.LIMIT_SLACK
        return (self.q < self.lower - slack) | (self.q > self.upper + slack)

    @property
    def velocity_violation(self) -> np.ndarray:
        """True where |dq| exceeds its limit by more than :attr:`LIMIT_SLACK`, (N, n) bool."""
        return np.abs(self.dq) > self.velocity_limits + self.LIMIT_SLACK

    def energy_audit(self) -> EnergyAudit:
        """See :func:`urdfdyn.sim.audits.energy_audit`."""
        from .audits import energy_audit
        return energy_audit(self)

    def momentum_audit(self) -> MomentumAudit | None:
        """See :func:`urdfdyn.sim.momentum.momentum_audit` (``None`` unless a floating base)."""
        from .momentum import momentum_audit
        return momentum_audit(self)

    def torque_audit(self) -> TorqueAudit:
        """See :func:`urdfdyn.sim.audits.torque_audit`."""
        from .audits import torque_audit
        return torque_audit(self)

    def __repr__(self) -> str:
        return (f"Trajectory({len(self)} samples, {self.n_dof} joints, "
                f"t = {self.t[0]:g} .. {self.t[-1]:g} s)")

    def _repr_html_(self) -> str:
        """Jupyter: the summary and, when the run's URDF is found, its playback."""
        from ..viz.show import trajectory_html
        return trajectory_html(self)

    # ------------------------------------------------------------------ files
    def _arrays(self) -> dict:
        ke, pe = self._energies()
        return {"t": self.t, "q": self.q, "dq": self.dq, "ddq": self.ddq, "tau": self.tau,
                "tau_cmd": self.tau_cmd, "saturated": self.saturated, "work": self.work,
                "passive_work": self.passive_work, "kinetic": ke, "potential": pe,
                "torque_limits": self.torque_limits, "lower": self.lower, "upper": self.upper,
                "velocity_limits": self.velocity_limits}

    def save(self, path: str | os.PathLike) -> str:
        """Write the trajectory to ``path`` (``.npz``) atomically; return the path.

        A temporary file in the same folder is renamed onto ``path`` only once complete, so an
        interrupted save never leaves a half-written file.
        """
        path = os.fspath(path)
        payload = dict(self._arrays())
        for key in _OPTIONAL:
            if getattr(self, key) is not None:
                payload[key] = getattr(self, key)
        payload["format"] = np.array(FORMAT)
        payload["version"] = np.array(FORMAT_VERSION)
        payload["joint_names"] = np.array(self.joint_names, dtype=str)
        payload["metadata"] = np.array(json.dumps(self.metadata, default=str))
        if payload["metadata"].nbytes > MAX_TEXT_BYTES:   # load() would refuse the file
            raise InvalidTrajectory(f"metadata takes {payload['metadata'].nbytes} bytes, more "
                                    f"than the {MAX_TEXT_BYTES} a trajectory file may hold",
                                    path=path)
        with atomic_open(path, "wb") as handle:
            np.savez_compressed(handle, **payload)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Trajectory":
        """Read a file written by :meth:`save`.

        Raises:
            InvalidTrajectory: missing, corrupt, truncated or foreign file (the message names it).
        """
        path = os.fspath(path)
        from .._util.inputs import open_regular
        # a FIFO, device or directory is refused before it is opened (never blocks); the one
        # descriptor checked is the one read
        with open_regular(path, what="a trajectory (.npz) file", error=InvalidTrajectory) as fh:
            try:
                magic = fh.read(4)
                fh.seek(0)
            except OSError as exc:
                raise InvalidTrajectory(f"cannot read: {exc.strerror}", path=path) from None
            return cls._load_open(fh, path, magic)

    @classmethod
    def _load_open(cls, handle: Any, path: str, magic: bytes) -> "Trajectory":
        """:meth:`load` of the opened regular file ``handle`` whose first bytes are ``magic``."""
        if magic != b"PK\x03\x04":   # every .npz is a zip archive
            what = "a URDF (XML) file" if magic.lstrip().startswith(b"<") else "not a .npz file"
            raise InvalidTrajectory(f"{what}; urdfdyn trajectories are the .npz files written by "
                                    "Trajectory.save / urdfdyn simulate -o", path=path)
        # zip directory and .npy headers, before anything inflates
        screen_npz(path, {**_ARRAYS, **_OPTIONAL})
        try:
            with np.load(handle, allow_pickle=False) as npz:
                keys = set(npz.files)
                if "format" not in keys or str(npz["format"]) != FORMAT:
                    raise InvalidTrajectory("not a urdfdyn trajectory (no 'format' marker "
                                            f"{FORMAT!r})", path=path)
                version = int(npz["version"])
                if version > FORMAT_VERSION:
                    raise InvalidTrajectory(f"trajectory format version {version} is newer than "
                                            f"this urdfdyn reads ({FORMAT_VERSION})", path=path)
                missing = sorted(set(_ARRAYS) - keys)
                if missing:
                    raise InvalidTrajectory(f"missing arrays: {', '.join(missing)}", path=path)
                data = {k: npz[k] for k in _ARRAYS}
                data.update({k: npz[k] for k in _OPTIONAL if k in keys})
                names = [str(x) for x in npz["joint_names"]]
                metadata = json.loads(str(npz["metadata"]))
        except InvalidTrajectory:
            raise
        except FileNotFoundError:
            raise InvalidTrajectory("no such file", path=path) from None
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error,
                NotImplementedError, json.JSONDecodeError, RecursionError) as exc:
            # zlib.error: a damaged deflate stream; RecursionError: metadata [[[[...]]]]
            raise InvalidTrajectory(f"corrupt or truncated trajectory file "
                                    f"({type(exc).__name__}: {exc})", path=path) from None
        N, n = len(data["t"]), len(names)
        for key, (kind, _dtype) in _ARRAYS.items():
            shape = {"N": (N,), "Nn": (N, n), "n": (n,)}[kind]
            if data[key].shape != shape:
                raise InvalidTrajectory(f"array {key!r} has shape {data[key].shape}, expected "
                                        f"{shape}", path=path)
        metadata = check_metadata(metadata, path)
        check_configuration_width(data.get("configuration"), n, metadata, path)
        return cls(joint_names=names, metadata=metadata, **data)

    def to_csv(self, path: str | os.PathLike) -> str:
        """Write one row per sample atomically; units in the header. Returns the path.

        Columns: t, q_*, dq_*, ddq_*, tau_*, saturated_*, energies, work.
        """
        path = os.fspath(path)
        ke, pe = self._energies()
        cols, header = [self.t[:, None]], ["t[s]"]
        for key, unit in (("q", "rad"), ("dq", "rad/s"), ("ddq", "rad/s^2"), ("tau", "N*m"),
                          ("saturated", "0/1")):
            cols.append(getattr(self, key).astype(float))
            header += [f"{key}_{name}[{unit}]" for name in self.joint_names]
        cols.append(np.column_stack([ke, pe, ke + pe, self.work, self.passive_work]))
        header += ["kinetic[J]", "potential[J]", "total[J]", "work[J]", "passive_work[J]"]
        table = np.hstack(cols)
        lines = [",".join(header)]
        lines += [",".join(f"{x:.17g}" for x in row) for row in table]
        atomic_write_text(path, "\n".join(lines) + "\n")
        return path

    def __getstate__(self) -> dict[str, Any]:  # pickled with its energies, not their engine
        if self._kinetic is None and self._energy_source is not None:
            self._energies()
        return {**self.__dict__, "_energy_source": None}
