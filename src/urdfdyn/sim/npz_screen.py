"""Screening a trajectory ``.npz`` before anything in it is inflated or allocated.

A ``.npz`` is a zip of ``.npy`` members. Two kinds of crafted file would make a naive
``numpy.load`` allocate without bound before any check could run: a member whose ``.npy`` header
claims a huge shape (numpy allocates the whole array, then reads), and a member that inflates to
gigabytes (a "zip bomb"). :func:`screen_npz` reads only the zip directory (each member's declared
uncompressed ``file_size``, which also bounds what Python's zip reader inflates) and each
``.npy`` header (a few hundred bytes), and checks dtype, shape and size against the trajectory
format and the budgets below. :func:`check_metadata` checks the JSON types of every metadata key
urdfdyn reads.
"""

from __future__ import annotations

import math
import zipfile
import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import InvalidTrajectory

__all__ = ["MAX_ARRAY_BYTES", "MAX_TEXT_BYTES", "METADATA_TYPES", "screen_npz",
           "check_metadata", "check_configuration_width"]

MAX_ARRAY_BYTES = 4 * 2**30
"""Most bytes the numeric arrays of one trajectory file may hold together (the bound
:func:`urdfdyn.simulate` puts on a recording, ``MAX_RECORD_BYTES``)."""

MAX_TEXT_BYTES = 2**20
"""Most bytes of each text member (``format``, ``version``, ``joint_names``, ``metadata``): the
metadata of a run is a few kilobytes of JSON (stored as UTF-32, 4 bytes per character)."""

_TEXT = {"format": "U", "version": "iu", "joint_names": "U", "metadata": "U"}
"""Text members: the dtype kinds accepted."""

_STR, _NUM, _INT, _STRS = "a string", "a number", "an integer", "a list of strings"
_BOOL = "a boolean"
METADATA_TYPES = {
    "urdf": _STR, "source": _STR, "urdf_sha256": _STR, "robot": _STR, "controller": _STR,
    "integrator": _STR, "engine": _STR, "urdfdyn_version": _STR, "dt": _NUM, "steps": _INT,
    "record_every": _INT, "package_dirs": _STRS, "joint_units": _STRS,
    "floating_base": _BOOL, "gravity": _NUM, "total_mass": _NUM, "inertia_bound": _NUM,
    "mimic": _STR, "xacro_args": _STRS, "xacro": _BOOL, "nq": _INT,
    "urdf_dynamics_sha256": _STR,
}
"""Every metadata key urdfdyn reads from a loaded trajectory and the JSON type it must have
(``null`` is allowed for each: "not recorded")."""


def _is(value: Any, kind: str) -> bool:
    if kind == _STR:
        return isinstance(value, str)
    if kind == _INT:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == _BOOL:
        return isinstance(value, bool)
    if kind == _NUM:
        return (isinstance(value, (int, float)) and not isinstance(value, bool)
                and math.isfinite(value))
    return isinstance(value, list) and all(isinstance(x, str) for x in value)


def check_metadata(metadata: Any, path: str) -> dict[str, Any]:
    """``metadata`` (parsed JSON) if it is an object whose known keys have their types.

    Raises:
        InvalidTrajectory: not a JSON object, or a key of :data:`METADATA_TYPES` of another type
            (naming the key, the type found and the type expected).
    """
    if not isinstance(metadata, dict):
        raise InvalidTrajectory(f"member 'metadata.npy' must hold a JSON object, got a JSON "
                                f"{type(metadata).__name__}", path=path)
    for key, kind in METADATA_TYPES.items():
        value = metadata.get(key)
        if value is not None and not _is(value, kind):
            raise InvalidTrajectory(f"member 'metadata.npy': key {key!r} must be {kind} (or "
                                    f"null), got {type(value).__name__} {str(value)[:40]!r}",
                                    path=path)
    return metadata


def check_configuration_width(config: Any, n: int, metadata: dict[str, Any],
                              path: str) -> None:
    """Check that a loaded configuration (N, nq) has the run's nq.

    The exact nq is its metadata's ``nq`` when recorded (:func:`urdfdyn.simulate` records it);
    else any nq with n < nq <= 2n + 1 is accepted.

    Raises:
        InvalidTrajectory: naming the file, the shape found and the one expected.
    """
    if config is None:
        return
    width, nq = config.shape[1], metadata.get("nq")
    if isinstance(nq, int) and not isinstance(nq, bool):
        if width != nq:
            raise InvalidTrajectory(f"array 'configuration' has shape {config.shape}, expected "
                                    f"({len(config)}, {nq}): the run's robot has nq = {nq} "
                                    "(its metadata)", path=path)
    elif not n < width <= 2 * n + 1:
        raise InvalidTrajectory(f"array 'configuration' has shape {config.shape}, expected "
                                f"({len(config)}, nq) with {n} < nq <= {2 * n + 1} (the file "
                                "does not record its robot's nq)", path=path)


def _header(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: str
            ) -> tuple[tuple[int, ...], np.dtype, int]:
    """(shape, dtype, data bytes declared) of one ``.npy`` member, from its header only."""
    fmt = np.lib.format
    with zf.open(info) as member:
        try:
            version = fmt.read_magic(member)
            if version == (1, 0):
                shape, _fortran, dtype = fmt.read_array_header_1_0(member)
            elif version == (2, 0):
                shape, _fortran, dtype = fmt.read_array_header_2_0(member)
            else:
                raise ValueError(f".npy format version {version} (1.0 and 2.0 are read)")
        except ValueError as exc:
            raise InvalidTrajectory(f"member {info.filename!r}: bad .npy header ({exc})",
                                    path=path) from None
        offset = member.tell()
    return tuple(int(x) for x in shape), dtype, info.file_size - offset


def screen_npz(path: str, arrays: Mapping[str, tuple[str, Any]], *,
               batch_key: str | None = None) -> None:
    """Check a trajectory file's zip directory and ``.npy`` headers before loading it.

    Args:
        path: the ``.npz`` file.
        arrays: the format's numeric arrays: ``name: (shape kind, dtype)`` with shape kind
            ``"N"``, ``"Nn"``, ``"n"``, ``"N6"`` or ``"Nq"`` (N samples, n joints, 6 numbers, a
            configuration of nq numbers with n < nq <= 2n + 1) and dtype ``float``, ``int`` or
            ``bool``; a batch (:mod:`urdfdyn.sim.trajectory_batch`) adds the kinds ``"B"``,
            ``"Bn"``, ``"BN"`` and ``"BNn"`` (B runs).
        batch_key: the (B,) member that gives a batch's B (``None``: not a batch).

    Raises:
        InvalidTrajectory: naming the file and the member: a text member over
            :data:`MAX_TEXT_BYTES`, arrays over :data:`MAX_ARRAY_BYTES` together, an object or
            wrong dtype, a shape that does not fit the format, or a header claiming more data
            than the member holds. Members missing here are reported by the loader.
    """
    try:
        with zipfile.ZipFile(path) as zf:
            infos = {i.filename[:-4]: i for i in zf.infolist() if i.filename.endswith(".npy")}
            declared = sum(i.file_size for k, i in infos.items() if k in arrays)
            if declared > MAX_ARRAY_BYTES:
                raise InvalidTrajectory(f"its arrays inflate to {declared / 2**30:.3g} GiB, "
                                        f"more than the {MAX_ARRAY_BYTES / 2**30:g} GiB a "
                                        "trajectory may hold", path=path)
            for key in _TEXT:
                info = infos.get(key)
                if info is not None and info.file_size > MAX_TEXT_BYTES:
                    raise InvalidTrajectory(f"member {info.filename!r} inflates to "
                                            f"{info.file_size} bytes, more than the "
                                            f"{MAX_TEXT_BYTES} accepted", path=path)
            headers = {k: _header(zf, infos[k], path) for k in (*_TEXT, *arrays) if k in infos}
    except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError, OSError) as exc:
        # NotImplementedError: a compression method zipfile does not know
        raise InvalidTrajectory(f"corrupt or truncated trajectory file ({type(exc).__name__}: "
                                f"{exc})", path=path) from None
    for key, (shape, dtype, room) in headers.items():
        name = f"{key}.npy"
        kinds = _TEXT.get(key) or ("b" if arrays[key][1] is bool else "fiu")
        if dtype.hasobject or dtype.kind not in kinds:
            raise InvalidTrajectory(f"member {name!r} has dtype {dtype.str}, expected kind "
                                    f"{'/'.join(kinds)}", path=path)
        need = math.prod(shape) * dtype.itemsize
        if need > room:
            raise InvalidTrajectory(f"member {name!r}: its header claims shape {shape} "
                                    f"({need} bytes) but the member holds {max(room, 0)} bytes: "
                                    "corrupt or crafted", path=path)
    scalars = [k for k in ("format", "version", "metadata") if k in headers]
    for key in scalars:
        if headers[key][0] != ():
            raise InvalidTrajectory(f"member '{key}.npy' must be a scalar, got shape "
                                    f"{headers[key][0]}", path=path)
    if "joint_names" in headers and len(headers["joint_names"][0]) != 1:
        raise InvalidTrajectory(f"member 'joint_names.npy' must have shape (n,), got "
                                f"{headers['joint_names'][0]}", path=path)
    if "t" not in headers or "joint_names" not in headers:
        return
    N, n = headers["t"][0][:1] or (0,), headers["joint_names"][0][:1] or (0,)
    B: tuple[int, ...] = (0,)
    if batch_key is not None and batch_key in headers:
        B = headers[batch_key][0][:1] or (0,)
    for key, (kind, _dtype) in arrays.items():
        if key in headers:
            found = headers[key][0]
            if kind == "Nq":   # a configuration: at most 2 nv + 1 numbers per sample here;
                # the exact nq (or nv < nq) is checked once the metadata is read
                # (check_configuration_width)
                if len(found) == 2 and found[0] == N[0] and 0 < found[1] <= 2 * n[0] + 1:
                    continue
                raise InvalidTrajectory(f"array {key!r} has shape {found}, expected ({N[0]}, "
                                        f"nq) with {n[0]} < nq <= {2 * n[0] + 1} (member "
                                        f"'{key}.npy')", path=path)
            expected = {"N": N, "Nn": N + n, "n": n, "N6": N + (6,), "B": B, "Bn": B + n,
                        "BN": B + N, "BNn": B + N + n}[kind]
            if found != expected:
                raise InvalidTrajectory(f"array {key!r} has shape {headers[key][0]}, "
                                        f"expected {expected} (member '{key}.npy')",
                                        path=path)
