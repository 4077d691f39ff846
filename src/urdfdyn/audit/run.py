"""audit_urdf: load a URDF, compare each peer and reading with Pinocchio, explain differences."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

from urdfdyn.audit.peer import READINGS, Peer
from urdfdyn.audit.report import AuditReport
from urdfdyn.errors import InvalidInput

__all__ = ["audit_urdf", "DEFAULT_SAMPLES"]

DEFAULT_SAMPLES = 20
"""Random states per audit: every known behaviour changes a quantity at (almost) every state, so a
few states find it; 20 keeps MuJoCo/PyBullet/Drake's per-state Python calls quick."""


def _peers(peers: Sequence[str | Peer] | None) -> list[Peer]:
    from urdfdyn.audit.peers import get_peers

    if peers is None:
        return get_peers(None)
    return [get_peers([p])[0] if isinstance(p, str) else p for p in peers]


def audit_urdf(source: str | os.PathLike, peers: Sequence[str | Peer] | None = None, *,
               samples: int = DEFAULT_SAMPLES, seed: int = 0,
               load_options: Mapping[str, Any] | None = None,
               readings: Sequence[str] = READINGS, isolate: bool = True) -> AuditReport:
    """The import audit of ``source``: each peer in each reading vs Pinocchio, with findings.

    Args:
        source: a URDF path or an example-robot-data robot name (see :func:`urdfdyn.load`).
        peers: peer names or adapter objects; ``None`` for every registered peer.
        samples: random states (>= 1).
        seed: their seed.
        load_options: keyword arguments of :func:`urdfdyn.load` (``floating_base``,
            ``package_dirs``, ``xacro``...); mimic joints are independent unless told (the
            peers read them so: MuJoCo and PyBullet ignore ``<mimic>``).
        readings: the readings to compare (default both).
        isolate: run each peer's reading in its own process (a peer that crashes the
            interpreter is then a ``"failed"`` result; see :mod:`urdfdyn.audit.isolate`).

    Returns:
        The report (absent peers listed with their install hint).

    Raises:
        InvalidInput: ``samples`` < 1, an unknown reading or peer name.
        InvalidUrdf: the file cannot be read (as every command reports it).
    """
    from urdfdyn.audit.compare import compare_peer, reference_for, urdf_path_for
    from urdfdyn.audit.detectors import detect, read_facts
    from urdfdyn.audit.explain import explain
    from urdfdyn.audit.isolate import compare_isolated
    from urdfdyn.model.limits import check_crosscheck_memory, require_movable
    from urdfdyn.model.robot import load

    if samples < 1:
        raise InvalidInput(f"samples must be >= 1, got {samples}")
    bad = [r for r in readings if r not in READINGS]
    if bad:
        raise InvalidInput(f"unknown reading {bad[0]!r}; valid choices: {', '.join(READINGS)}")
    chosen = _peers(peers)
    options = {"mimic": "independent", **dict(load_options or {}), "geometry": False}
    robot = load(source, **options)
    notes = []
    if robot.mimic_joints:
        notes.append(f"mimic joints read {robot.mimic} (--mimic); the peers read them as "
                     "independent joints, as MuJoCo and PyBullet do")
    require_movable(robot.nv, robot.name, "audit")
    check_crosscheck_memory(robot.nv, samples)   # the checker's budget: (samples, nv, nv) arrays
    ref = reference_for(robot, samples, seed)
    path, temporary = urdf_path_for(robot)
    try:
        results = []
        for peer in chosen:
            if isolate:
                for reading in readings:
                    results += compare_isolated(peer, ref, path, [reading])
            else:
                results += compare_peer(peer, ref, path, readings)
    finally:
        if temporary:
            os.unlink(temporary)
    causes = detect(read_facts(robot.urdf.root, bool(robot.floating_base),
                               coupled=robot.mimic == "coupled"))
    return AuditReport(source=os.fspath(source), floating=bool(robot.floating_base),
                       samples=samples, seed=seed, results=results,
                       findings=explain(results, causes, ref), notes=notes)
