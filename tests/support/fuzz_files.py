"""Crafted ``.npz`` trajectories and special files (FIFO, directory, symlink loop, device node)
for the fuzzers. Nothing here touches a file outside the folder it is given: the "device" output
is a character device made with ``mknod`` in that folder (root only), never ``/dev/null``.
"""

from __future__ import annotations

import io
import json
import os
import stat
import zipfile
from pathlib import Path

import numpy as np
from numpy.lib import format as npy

from .urdfgen import RICH_URDF


def valid_trajectory(folder: Path) -> tuple[Path, Path]:
    """(URDF, trajectory .npz) of a short simulation of RICH_URDF written in ``folder``."""
    from .fuzz_oracle import cli
    urdf = folder / "robot.urdf"
    urdf.write_text(RICH_URDF)
    npz = folder / "run.npz"
    code, last = cli(["simulate", str(urdf), "--duration", "0.02", "--quiet", "-o", str(npz)])
    if code != 0:
        raise RuntimeError(f"simulate failed ({code}): {last}")
    return urdf, npz


def _members(npz: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(npz) as z:
        return {name: z.read(name) for name in z.namelist()}


def _npy(array) -> bytes:
    out = io.BytesIO()
    npy.write_array(out, np.asanyarray(array), allow_pickle=True)
    return out.getvalue()


def _claimed(shape, dtype="<f8", data: bytes = b"\0" * 64) -> bytes:
    """A .npy member whose header claims ``shape`` but which holds only ``data``."""
    out = io.BytesIO()
    npy.write_array_header_1_0(out, {"descr": dtype, "fortran_order": False, "shape": shape})
    return out.getvalue() + data


def npz_cases(npz: Path):
    """(label, members) of crafted variants of a valid trajectory file."""
    base = _members(npz)
    arrays = {k[:-4]: np.load(io.BytesIO(v), allow_pickle=False) for k, v in base.items()}
    n_t = len(arrays["t"])

    def variant(**changes):
        out = dict(base)
        for key, value in changes.items():
            if value is None:
                out.pop(f"{key}.npy", None)
            else:
                out[f"{key}.npy"] = value if isinstance(value, bytes) else _npy(value)
        return out

    for key in ("t", "q", "dq", "tau", "joint_names", "metadata", "format", "version"):
        yield f"{key} missing", variant(**{key: None})
    for key in ("t", "q", "tau"):
        a = arrays[key]
        yield f"{key} as complex", variant(**{key: a.astype(complex) + 1j})
        yield f"{key} as strings", variant(**{key: a.astype(str)})
        yield f"{key} as object (pickled)", variant(**{key: a.astype(object)})
        yield f"{key} as bool", variant(**{key: a.astype(bool)})
        yield f"{key} transposed", variant(**{key: a.T.copy()})
        yield f"{key} with an extra axis", variant(**{key: a[..., None]})
        yield f"{key} empty", variant(**{key: a[:0]})
        yield f"{key} scalar", variant(**{key: np.float64(1.0)})
        yield f"{key} header claims 2**40 rows", variant(**{key: _claimed((2**40,) + a.shape[1:])})
        yield f"{key} header claims 10**9 rows", variant(**{key: _claimed((10**9,) + a.shape[1:])})
    yield "t not increasing", variant(t=arrays["t"][::-1].copy())
    yield "t all NaN", variant(t=np.full(n_t, np.nan))
    yield "t spans 1e6 s", variant(t=np.linspace(0, 1e6, n_t))
    yield "joint_names as ints", variant(joint_names=np.arange(len(arrays["joint_names"])))
    yield "joint_names duplicated", variant(joint_names=np.array(["j1", "j1"]))
    yield "version as text", variant(version=np.array("two"))
    yield "version as a vector", variant(version=np.array([1, 2]))
    yield "version huge", variant(version=np.array(10**30, dtype=object))
    yield "format as bytes", variant(format=np.array(b"urdfdyn-trajectory"))
    meta = json.loads(str(arrays["metadata"]))
    for label, value in (("a list", [1, 2]), ("a number", 5), ("null", None), ("a string", "x"),
                         ("urdf as a number", {**meta, "urdf": 5}),
                         ("urdf as a list", {**meta, "urdf": ["a"]}),
                         ("urdf_sha256 as a list", {**meta, "urdf_sha256": [1]}),
                         ("package_dirs as a number", {**meta, "package_dirs": 7}),
                         ("package_dirs as a string", {**meta, "package_dirs": "/tmp"}),
                         ("source as a dict", {**meta, "source": {"a": 1}}),
                         ("urdf pointing at a directory", {**meta, "urdf": "/"})):
        yield f"metadata {label}", variant(metadata=np.array(json.dumps(value)))
    yield "metadata not JSON", variant(metadata=np.array("{not json"))
    yield "metadata header claims 10**9 chars", variant(metadata=_claimed((), "<U1000000000"))
    yield "not a zip", {"": b"PK\x03\x04" + b"\0" * 100}


def write_npz(path: Path, members: dict[str, bytes]) -> Path:
    """Write ``members`` as a zip (``{"": raw}`` writes raw bytes instead)."""
    if "" in members:
        path.write_bytes(members[""])
        return path
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return path


def write_bomb(path: Path, npz: Path, inflated: int) -> Path:
    """The trajectory with a ``metadata`` member that inflates to ``inflated`` bytes [B]."""
    base = _members(npz)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in base.items():
            if name != "metadata.npy":
                z.writestr(name, data)
        rows = inflated // 256          # '<U64': 256 bytes per row
        header = io.BytesIO()
        npy.write_array_header_1_0(header, {"descr": "<U64", "fortran_order": False,
                                            "shape": (rows,)})
        with z.open("metadata.npy", "w", force_zip64=True) as member:
            member.write(header.getvalue())
            chunk = b"\0" * (1 << 22)
            for _ in range(rows * 256 // len(chunk)):
                member.write(chunk)
    return path


def special_inputs(folder: Path) -> dict[str, Path]:
    """Non-regular inputs: a FIFO, a directory, a symlink loop, an empty file, /dev/null."""
    fifo = folder / "fifo.urdf"
    os.mkfifo(fifo)
    loop = folder / "loop.urdf"
    os.symlink(loop, loop)
    directory = folder / "dir.urdf"
    directory.mkdir()
    empty = folder / "empty.urdf"
    empty.write_bytes(b"")
    return {"fifo": fifo, "directory": directory, "symlink loop": loop, "empty file": empty,
            "/dev/null": Path("/dev/null")}


def special_outputs(folder: Path) -> dict[str, Path]:
    """Output targets that must keep their kind: a FIFO, a symlink to a file, a directory, and a
    character device (made here with mknod when running as root)."""
    out = {}
    fifo = folder / "out.fifo"
    os.mkfifo(fifo)
    out["fifo"] = fifo
    target = folder / "target.bin"
    target.write_bytes(b"keep")
    link = folder / "link.out"
    os.symlink(target, link)
    out["symlink"] = link
    directory = folder / "outdir"
    directory.mkdir()
    out["directory"] = directory
    if os.geteuid() == 0:
        device = folder / "null.dev"
        os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        out["device"] = device
    return out


def kind_of(path: Path) -> str:
    """"fifo", "symlink", "directory", "device", "file" or "missing" (without following links)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return "missing"
    for kind, test in (("symlink", stat.S_ISLNK), ("fifo", stat.S_ISFIFO),
                       ("directory", stat.S_ISDIR), ("device", stat.S_ISCHR)):
        if test(mode):
            return kind
    return "file"
