"""Playback as data: (robot, trajectories, fps) -> :class:`Frames`, plain numpy arrays.

No meshcat, no server: :func:`build_frames` resamples each trajectory to the frame rate from its own
times (so playback is real time whatever the record rate), runs Pinocchio's forward kinematics and
geometry placements on every frame, and returns the meshcat node paths, the 4×4 rigid transforms
of every visual geometry and the end-effector trace of every run.

A trajectory is anything with ``.t`` (T,) [s] and ``.q`` (T, nv) joint angles [rad or m]
(optionally ``.configuration`` (T, nq), Pinocchio's configurations of a floating-base run, used
instead of the angles when present: the base is interpolated on its group by ``pin.interpolate``;
optionally ``.metadata``, a dict with keys such as ``controller``, ``integrator``, ``engine``,
``urdf``, ``dt``), or a plain ``(t, q)`` tuple. Several runs are given as a ``{name: trajectory}``
dict (insertion order is the legend order).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInput
from .end_effector import end_effector_frame

__all__ = ["Frames", "Run", "build_frames", "as_runs", "ROOT", "end_effector_frame", "MAX_FPS",
           "MAX_FRAMES", "MAX_PAGE_BYTES", "page_bytes", "check_float32", "FLOAT32_MAX",
           "SCENE_MAX"]

ROOT = "urdfdyn"
"""Top meshcat node: every run lives under ``/urdfdyn/<run>/``."""


@dataclass(frozen=True)
class Run:
    """One trajectory, validated.

    Attributes:
        name: legend name (also the meshcat node name, sanitized).
        t: sample times [s], shape (T,), strictly increasing.
        q: joint angles [rad or m], shape (T, nv).
        metadata: the trajectory's metadata dict (empty if it had none).
        configuration: Pinocchio configurations, shape (T, nq), or ``None`` (use ``q``).
    """

    name: str
    t: np.ndarray
    q: np.ndarray
    metadata: dict = field(default_factory=dict)
    configuration: np.ndarray | None = None

    @property
    def duration(self) -> float:
        """t[-1] − t[0] [s]."""
        return float(self.t[-1] - self.t[0])


MOTION_TOL = 1e-12
"""A node moves when an entry of its 4×4 pose changes by more than this [m, or unitless for
rotations]: well above the rounding of forward kinematics (~1e-16), far below anything visible."""


@dataclass(frozen=True)
class Frames:
    """The whole playback as arrays (``F`` frames, ``N`` animated nodes, ``R`` runs).

    Attributes:
        times: playback times [s] from 0, shape (F,): ``k / fps``.
        fps: frame rate [1/s].
        runs: the validated runs, in legend order.
        node_paths: meshcat path of each animated node, length N
            (``/urdfdyn/<run>/robot/<geometry>``), grouped run by run.
        node_run: index into ``runs`` of each node, shape (N,).
        node_geometry: index into ``robot.visual_model.geometryObjects`` of each node, shape (N,).
        transforms: world pose of each node [m], shape (F, N, 4, 4): Pinocchio's
            ``visual_data.oMg[i].homogeneous`` (rigid; mesh scale and primitive axis fixes are
            static and live on the node's ``shape`` child, see :mod:`urdfdyn.viz.scene`).
        traces: end-effector positions [m], shape (R, F, 3).
        ee_frame: name of the Pinocchio frame traced.
    """

    times: np.ndarray
    fps: float
    runs: tuple
    node_paths: list
    node_run: np.ndarray
    node_geometry: np.ndarray
    transforms: np.ndarray
    traces: np.ndarray
    ee_frame: str

    @property
    def duration(self) -> float:
        """Playback length [s] (time of the last frame)."""
        return float(self.times[-1])

    def moving_nodes(self) -> list[int]:
        """Indices of the nodes whose pose changes during the playback.

        A change is more than :data:`MOTION_TOL` in any entry of the 4×4 transform; the other
        nodes keep a static pose.
        """
        flat = self.transforms.reshape(len(self.times), len(self.node_paths), -1)
        spread = np.ptp(flat, axis=0).max(axis=1) if len(self.times) else np.zeros(0)
        return [int(n) for n in np.flatnonzero(spread > MOTION_TOL)]


def _node_name(name: str) -> str:
    """A meshcat path element: no '/', no spaces (they are legal but awkward in the GUI)."""
    cleaned = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("_")
    return cleaned or "run"


def _unique(names: list) -> list:
    seen, out = set(), []
    for i, name in enumerate(names):
        out.append(name if name not in seen else f"{name}_{i}")
        seen.add(out[-1])
    return out


def _as_run(name: str, traj, nv: int, nq: int | None = None, model=None) -> Run:
    config = None
    if isinstance(traj, tuple) and len(traj) == 2:
        t, q, metadata = traj[0], traj[1], {}
    elif hasattr(traj, "t") and hasattr(traj, "q"):
        t, q = traj.t, traj.q
        metadata = dict(getattr(traj, "metadata", None) or {})
        config = getattr(traj, "configuration", None)
    else:
        raise InvalidInput(f"run {name!r}: expected a trajectory with .t and .q, or a (t, q) "
                           f"tuple, got {type(traj).__name__}")
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if t.ndim != 1 or t.size < 1:
        raise InvalidInput(f"run {name!r}: t must have shape (T,) with T >= 1, got {t.shape}")
    if q.ndim == 1 and nv == 1:
        q = q[:, None]
    if q.shape != (t.size, nv):
        raise InvalidInput(f"run {name!r}: q must have shape (T, nv) = ({t.size}, {nv}) "
                           f"for this robot, got {q.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
        raise InvalidInput(f"run {name!r}: t and q must be finite (NaN or inf found)")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise InvalidInput(f"run {name!r}: t must be strictly increasing")
    if config is not None and nq is not None and nq != nv:
        config = np.asarray(config, dtype=float)
        if config.shape != (t.size, nq):
            raise InvalidInput(f"run {name!r}: configuration must have shape (T, nq) = "
                               f"({t.size}, {nq}) for this robot, got {config.shape} (was it "
                               "simulated with another base? see --floating-base/--fixed-base)")
        if not np.all(np.isfinite(config)):
            raise InvalidInput(f"run {name!r}: the configuration must be finite")
        if model is not None:
            from ..sim.configuration_space import non_unit_sample
            fault = non_unit_sample(model, config)
            if fault is not None:
                sample, joint, what, error = fault
                raise InvalidInput(f"run {name!r}: sample {sample} (t = {t[sample]:g} s): the "
                                   f"{what} of joint {joint!r} is not unit (| |u| - 1 | = "
                                   f"{error:.3g})", joint=joint)
    else:
        config = None
    return Run(str(name), t, q, metadata, config)


def as_runs(trajectories, nv: int, nq: int | None = None, model=None) -> tuple:
    """Validate one trajectory or a ``{name: trajectory}`` dict -> tuple of :class:`Run`.

    A single trajectory is named by its ``metadata['controller']`` if it has one, else ``run``.
    With ``nq`` (≠ nv: the robot's configuration is not a vector) a trajectory's
    ``configuration`` (T, nq) is kept for playback; with the robot's Pinocchio ``model`` too,
    its quaternions and (cos, sin) pairs must be unit at every sample (within 1e-6).
    """
    if isinstance(trajectories, dict):
        if not trajectories:
            raise InvalidInput("no trajectories given (empty dict)")
        items = list(trajectories.items())
    else:
        meta = getattr(trajectories, "metadata", None) or {}
        items = [(meta.get("controller") or "run", trajectories)]
    runs = tuple(_as_run(name, traj, nv, nq, model) for name, traj in items)
    nodes = [_node_name(r.name) for r in runs]
    if len(set(nodes)) != len(nodes):
        raise InvalidInput(f"run names must stay distinct as meshcat nodes, got {nodes}")
    return runs


MAX_FPS = 240.0
"""Highest playback frame rate [1/s]; beyond what screens show, it only inflates the page."""


MAX_FRAMES = 100_000
"""Default most frames of one playback: 55 minutes at 30 fps. Every frame is computed, kept and
sent; a trajectory spanning 1e6 s at 30 fps would be 3e7 frames (and gigabytes)."""

MAX_PAGE_BYTES = 128 * 2**20
"""Most bytes the animation of one playback may take (:func:`page_bytes`), in an HTML page or
sent to the live viewer; browsers struggle well before, and building it takes ~8× this in
Python objects."""

PAGE_BYTES_PER_POSE = 16 * 5 * 4 // 3 + 8
"""Bytes of one node's pose in one frame: 16 float32 numbers packed by msgpack (5 bytes each),
base64 in the page (4/3), and the track's time."""


def page_bytes(count: int, nodes: int) -> int:
    """Estimated bytes of the animation of ``count`` frames of ``nodes`` nodes (all moving)."""
    return int(count) * int(nodes) * PAGE_BYTES_PER_POSE


def _check_bounds(duration: float, fps: float, nodes: int, max_frames: int) -> int:
    """The frame count ``floor(duration·fps) + 1``, refused above the frame and page bounds."""
    estimate = duration * fps + 1
    if not estimate <= max_frames:
        raise InvalidInput(f"a playback of {duration:g} s at {fps:g} fps is {estimate:.3g} "
                           f"frames, more than the {max_frames} allowed (max_frames; `play "
                           f"--max-frames`); use "
                           f"--fps {0.999 * (max_frames - 1) / duration:.3g} or lower, or a "
                           "shorter trajectory")
    count = int(math.floor(duration * fps + 1e-9)) + 1
    need = page_bytes(count, nodes)
    if need > MAX_PAGE_BYTES:
        fits = MAX_PAGE_BYTES / (PAGE_BYTES_PER_POSE * max(nodes, 1))
        raise InvalidInput(f"{count} frames of {nodes} visual geometries would make a "
                           f"{need / 2**20:.0f} MiB animation, more than the "
                           f"{MAX_PAGE_BYTES / 2**20:g} MiB allowed; use --fps "
                           f"{0.999 * max(fits - 1, 1) / max(duration, 1e-300):.3g} or lower, "
                           "fewer runs, or a shorter trajectory")
    return count


def build_frames(robot, trajectories, fps: float = 30.0, *, ee_frame: str | None = None,
                 max_frames: int = MAX_FRAMES) -> Frames:
    """Resample trajectories to ``fps`` and compute every visual geometry's pose per frame.

    Frame ``k`` is at playback time ``k / fps`` [s]; there are ``floor(D·fps) + 1`` frames for the
    longest run's duration ``D`` (so the last sample is shown). Joint angles are interpolated
    linearly from each run's own times (``t − t[0]``); a run shorter than the longest holds its
    last pose.

    Args:
        robot: a :class:`urdfdyn.Robot` (``model``, ``visual_model``, ``q_from_angles``).
        trajectories: one trajectory, a ``(t, q)`` tuple, or a ``{name: trajectory}`` dict.
        fps: frames per second, > 0.
        ee_frame: frame to trace (default: ``tip`` or the end of the chain).
        max_frames: most frames (default :data:`MAX_FRAMES`); the animation is also bounded by
            :data:`MAX_PAGE_BYTES`. Both are checked before anything is computed.

    Returns:
        :class:`Frames`.

    Raises:
        InvalidInput: bad shapes, non-increasing times, non-finite values, bad fps or frame, more
            frames than ``max_frames`` or an animation over :data:`MAX_PAGE_BYTES` (the message
            gives the ``fps`` that fits).
    """
    import pinocchio as pin

    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and 0 < fps <= MAX_FPS):
        raise InvalidInput(f"fps must be a number in (0, {MAX_FPS:g}] frames per second, got "
                           f"{fps!r} (a page stores every frame: its size grows with fps)")
    if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 1:
        raise InvalidInput(f"max_frames must be an integer >= 1, got {max_frames!r}")
    fps = float(fps)
    runs = as_runs(trajectories, robot.nv, robot.nq, robot.model)
    ee = end_effector_frame(robot.model, ee_frame)
    duration = max(r.duration for r in runs)
    model, vmodel = robot.model, robot.visual_model
    count = _check_bounds(duration, fps, len(runs) * vmodel.ngeoms, max_frames)
    times = np.arange(count) / fps

    data, vdata = model.createData(), pin.GeometryData(vmodel)
    n_geom = vmodel.ngeoms
    geom_names = _unique([_node_name(g.name) for g in vmodel.geometryObjects])
    paths, node_run, node_geom = [], [], []
    for r_index, run in enumerate(runs):
        for g_index, name in enumerate(geom_names):
            paths.append(f"/{ROOT}/{_node_name(run.name)}/robot/{name}")
            node_run.append(r_index)
            node_geom.append(g_index)
    transforms = np.empty((count, len(paths), 4, 4))
    traces = np.empty((len(runs), count, 3))
    for r_index, run in enumerate(runs):
        rel = run.t - run.t[0]
        if run.configuration is not None:
            qs = _resample_configurations(model, rel, run.configuration, times)
        else:
            angles = np.column_stack([np.interp(times, rel, run.q[:, j])
                                      for j in range(robot.nv)]) if robot.nv else \
                np.zeros((count, 0))
            qs = robot.q_from_angles(angles)
        base = r_index * n_geom
        for k in range(count):
            pin.forwardKinematics(model, data, qs[k])
            pin.updateGeometryPlacements(model, data, vmodel, vdata)
            for g in range(n_geom):
                transforms[k, base + g] = vdata.oMg[g].homogeneous
            traces[r_index, k] = pin.updateFramePlacement(model, data, ee).translation
    return Frames(times=times, fps=fps, runs=runs, node_paths=paths,
                  node_run=np.array(node_run, int), node_geometry=np.array(node_geom, int),
                  transforms=transforms, traces=traces, ee_frame=model.frames[ee].name)


def _resample_configurations(model, rel: np.ndarray, Q: np.ndarray,
                             times: np.ndarray) -> np.ndarray:
    """Configurations (T, nq) at times ``rel`` resampled at ``times``: ``pin.interpolate``.

    Between two samples the configuration moves along the group (a unit quaternion stays unit);
    before the first and after the last sample it holds.
    """
    import pinocchio as pin

    out = np.empty((len(times), Q.shape[1]))
    k = np.clip(np.searchsorted(rel, times, side="right") - 1, 0, len(rel) - 1)
    for i, (j, t) in enumerate(zip(k, times, strict=True)):
        if j + 1 >= len(rel) or t <= rel[j]:
            out[i] = Q[j]
        else:
            u = (t - rel[j]) / (rel[j + 1] - rel[j])
            out[i] = pin.interpolate(model, Q[j], Q[j + 1], float(min(u, 1.0)))
    return out


FLOAT32_MAX = float(np.finfo(np.float32).max)
"""Largest magnitude meshcat can carry (~3.4e38): its messages pack numbers as float32."""

SCENE_MAX = FLOAT32_MAX / 8
"""Largest distance [m] or size a playback may hold: an eighth of float32's range, so the camera
(placed ~1.5 scene radii away) and the bounds derived from it also fit."""


def _extent(geom) -> float:
    """A visual geometry's size [m]: its local bounding radius times its largest mesh scale."""
    scale = float(np.max(np.abs(np.asarray(getattr(geom, "meshScale", np.ones(3)), float))))
    try:
        geom.geometry.computeLocalAABB()
        radius = float(geom.geometry.aabb_radius)
    except (AttributeError, RuntimeError):   # a shape coal cannot bound: its scale only
        radius = 1.0
    return max(radius * scale, scale)


def check_float32(robot, frames: Frames) -> None:
    """Refuse a playback whose poses, sizes or traces do not fit meshcat's float32 numbers.

    Everything must stay within :data:`SCENE_MAX`. Refusing is chosen over clipping: a link
    ~1e39 m away or that large is a broken model, and a clipped pose would show a wrong scene
    without a word.

    Raises:
        InvalidInput: naming the run, the geometry, its link (Pinocchio frame) and the value.
    """
    limit = f"beyond the {SCENE_MAX:.3g} m the viewer's float32 numbers hold"
    objects = robot.visual_model.geometryObjects
    size = np.abs(frames.transforms).reshape(len(frames.times), len(frames.node_paths), 16)
    worst = size.max(axis=(0, 2)) if size.size else np.zeros(len(frames.node_paths))
    extents: dict[int, float] = {}
    for node, g in enumerate(frames.node_geometry):
        geom = objects[int(g)]
        link = robot.model.frames[geom.parentFrame].name
        if not worst[node] <= SCENE_MAX:
            raise InvalidInput(f"visual {geom.name!r} of link {link!r} is placed "
                               f"{worst[node]:.3g} m away, {limit}; fix the model's origins",
                               link=link)
        if int(g) not in extents:
            extents[int(g)] = _extent(geom)
        extent = extents[int(g)]
        if not extent <= SCENE_MAX:
            raise InvalidInput(f"visual {geom.name!r} of link {link!r} is {extent:.3g} m in "
                               f"size, {limit}; fix its size or mesh scale", link=link)
    for r, run in enumerate(frames.runs):
        trace = frames.traces[r]
        if trace.size and not np.max(np.abs(trace)) <= SCENE_MAX:
            raise InvalidInput(f"run {run.name!r}: the traced frame {frames.ee_frame!r} reaches "
                               f"{np.max(np.abs(trace)):.3g} m, {limit}; fix the model's origins")
