"""Oracles for the fuzz tests: "the model checked is the model in the file" and "the CLI exits
0, 1 or 2".

:func:`fidelity_mismatch` is written here, independently of urdfdyn's own fidelity check: it
compares Pinocchio's model (built by urdfdom from the text) with urdfdyn's tree engine (built by
yourdfpy, i.e. lxml, from the same text) and with the masses an lxml reading with Python's
``float`` gives. Any difference means one of the two readers saw something else in the file.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
from lxml import etree

RTOL = 1e-9
"""Relative tolerance of the model comparison: both engines evaluate the same rigid-body sums in
double precision (round-off ~1e-15 relative); 1e-9 leaves room for ill-scaled random inertias
and is still far below any real difference (a dropped inertial changes M by O(1))."""

SRC = Path(__file__).resolve().parents[2] / "src"


def _file_masses(text: str) -> float | None:
    """Total mass read with lxml and Python's ``float`` (``None`` if a mass is unreadable)."""
    root = etree.fromstring(text.encode("utf-8") if isinstance(text, str) else text)
    total = 0.0
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        if mass is None:
            continue
        try:
            total += float(mass.get("value", ""))
        except ValueError:
            return None
    return total


def _rel(a, b, floor: float = 1e-300) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)),
                floor)
    return float(np.max(np.abs(a - b), initial=0.0)) / scale


def _same_limits(a, b) -> bool:
    for x, y in ((a.lower, b.lower), (a.upper, b.upper), (a.velocity, b.velocity),
                 (a.effort, b.effort)):
        x, y = np.asarray(x, float), np.asarray(y, float)
        if np.any(np.isinf(x) != np.isinf(y)):
            return False
        finite = np.isfinite(x)
        if finite.any() and _rel(x[finite], y[finite]) > RTOL:
            return False
    return True


def fidelity_mismatch(robot, seed: int = 0, samples: int = 3) -> str | None:
    """Compare Pinocchio's model of ``robot`` with the file as lxml/yourdfpy read it.

    Checked: the total mass (Pinocchio's bodies, fixed-joint merges included, vs the sum of the
    file's ``<mass>`` values read with Python's ``float``), the joint names in order, M(q) and
    g(q) at ``samples`` seeded random states (to :data:`RTOL` relative to the largest entry) and
    the joint limits.

    Returns:
        ``None`` when they agree, else a one-line description of the first difference. A model
        the tree engine cannot represent (floating, planar joints, mimic) is not compared
        (``None``).
    """
    from urdfdyn.engines.pinocchio import PinocchioDynamics
    from urdfdyn.engines.tree import TreeDynamics
    from urdfdyn.errors import UrdfDynError

    model = robot.model
    pin_mass = float(sum(model.inertias[i].mass for i in range(model.njoints)))
    file_mass = _file_masses(robot.urdf.text)
    if file_mass is not None and abs(pin_mass - file_mass) > RTOL * max(abs(file_mass), 1e-300):
        return f"total mass: the file says {file_mass!r} kg, Pinocchio holds {pin_mass!r} kg"
    if robot.mimic_joints:   # coupled: tests/test_mimic.py compares the coupling
        return None
    try:
        tree = TreeDynamics(robot, mimic="independent")
    except UrdfDynError:
        return None
    ref = PinocchioDynamics(robot)
    if tuple(tree.joint_names) != tuple(ref.joint_names):
        return f"joints: yourdfpy reads {tree.joint_names}, Pinocchio {ref.joint_names}"
    # g(q) can vanish by symmetry (a vertical axis): judge it against m·|g|·L, the size of a
    # gravity torque of the whole robot at its reach L (sum of joint offsets and levers) [N·m]
    reach = sum(float(np.linalg.norm(model.jointPlacements[i].translation)) +
                float(np.linalg.norm(model.inertias[i].lever)) for i in range(model.njoints))
    floors = {"mass_matrix": 1e-300, "gravity_vector": 9.81 * abs(pin_mass) * max(reach, 1e-3)}
    for body in tree.bodies:
        placement = model.jointPlacements[model.getJointId(body.joint)]
        for what, a, b in (("origin xyz", placement.translation, body.translation),
                           ("origin rotation", placement.rotation, body.rotation)):
            err = _rel(a, b, 1.0)
            if not err <= RTOL:
                return (f"joint {body.joint} {what}: Pinocchio {np.round(a, 6).tolist()}, the "
                        f"file {np.round(b, 6).tolist()}")
    rng = np.random.default_rng(seed)
    with np.errstate(all="ignore"):
        for _ in range(samples):
            q = rng.uniform(-1.0, 1.0, ref.n_dof)
            for what in ("mass_matrix", "gravity_vector"):
                a, b = getattr(ref, what)(q), getattr(tree, what)(q)
                if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                    continue     # overflowing values (1e308) are judged by the lint, not here
                err = _rel(a, b, floors[what])
                if not err <= RTOL:
                    return (f"{what} at q={np.round(q, 3).tolist()}: relative difference "
                            f"{err:.3g} between Pinocchio and the file")
    if not _same_limits(ref.limits(), tree.limits()):
        return f"limits: Pinocchio {ref.limits()} vs the file {tree.limits()}"
    return None


def load_outcome(data: str | bytes, path: Path | None = None):
    """Load URDF text (or the file ``path`` holding it) without geometry.

    Returns:
        ``("ok", robot)`` or ``("urdfdyn-error", exception)``; anything else propagates.
    """
    from urdfdyn.errors import UrdfDynError
    from urdfdyn.model.robot import from_text, load

    try:
        with np.errstate(all="ignore"):
            robot = load(path, geometry=False) if path is not None else \
                from_text(data, geometry=False)
        return "ok", robot
    except UrdfDynError as exc:
        return "urdfdyn-error", exc


CLI_COMMANDS = (("inspect",), ("check", "--samples", "10"),
                ("simulate", "--duration", "0.01", "--quiet"))
"""The commands every generated input runs through (small budgets: exit codes, not speed)."""


def cli(argv: list[str]) -> tuple[int | str, str]:
    """``urdfdyn.cli.main(argv)`` in this process, output captured.

    Returns:
        (exit code, or ``"raised <Type>"`` when main raised; the last line of the output).
    """
    from urdfdyn.cli.main import main

    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out), \
                np.errstate(all="ignore"):
            code: int | str = main(list(argv))
    except BaseException as exc:  # SystemExit, MemoryError... : main must return a code
        code = f"raised {type(exc).__name__}"
    lines = [x for x in out.getvalue().splitlines() if x.strip()]
    return code, (lines[-1] if lines else "")[:300]


_CHILD = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[1])
    from urdfdyn.cli.main import main
    sys.exit(main(sys.argv[2:]))
""")


def child_run(argv: list[str], timeout: float = 60.0,
              memory_bytes: int | None = None) -> tuple[int | str, list[str]]:
    """``urdfdyn.cli.main(argv)`` in a child interpreter (special files, memory bombs).

    Args:
        argv: the command line.
        timeout: seconds before the child counts as hung (killed; ``"hang"`` returned).
        memory_bytes: address-space limit of the child (``RLIMIT_AS``), so a memory bomb fails
            in the child instead of swapping the machine.

    Returns:
        (exit code, ``"hang"``, or ``"signal N"``; every line the child wrote on stderr).
    """
    def limit() -> None:
        if memory_bytes is not None:
            import resource
            resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))

    env = {**os.environ, "PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"}
    try:
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(SRC), *argv],
                              capture_output=True, text=True, timeout=timeout, env=env,
                              stdin=subprocess.DEVNULL, preexec_fn=limit)
    except subprocess.TimeoutExpired:
        return "hang", []
    code: int | str = proc.returncode if proc.returncode >= 0 else f"signal {-proc.returncode}"
    return code, [x for x in proc.stderr.splitlines() if x.strip()]


def cli_subprocess(argv: list[str], timeout: float = 60.0,
                   memory_bytes: int | None = None) -> tuple[int | str, str]:
    """:func:`child_run`, returning the last unindented stderr line instead of all lines."""
    code, lines = child_run(argv, timeout, memory_bytes)
    lines = [x for x in lines if not x.startswith(" ")]
    return code, (lines[-1][:300] if lines else "")


def summary(records: list[dict]) -> str:
    """One JSON line per outcome count (for failure messages)."""
    counts: dict[str, int] = {}
    for r in records:
        counts[str(r.get("outcome"))] = counts.get(str(r.get("outcome")), 0) + 1
    return json.dumps(counts, sort_keys=True)
