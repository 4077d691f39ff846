"""The example-robot-data robots urdfdyn can load by name, as a report: :func:`list_robots`.

Each robot is loaded through urdfdyn's own path (screened URDF, Pinocchio model, no meshes, no
cache); a robot that cannot be loaded is listed with the reason.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from .._util.jsonio import dumps
from .._util.tables import text_table
from ..errors import UrdfDynError
from .robot import load
from .robot_names import robot_entries

__all__ = ["RobotRow", "RobotList", "list_robots"]


@dataclass
class RobotRow:
    """One robot.

    Attributes:
        name: the example-robot-data name.
        base: ``"fixed"`` or ``"floating"``.
        nq, nv: Pinocchio's configuration and velocity sizes, or ``None`` when not loadable.
        urdf: the URDF file, or ``None``.
        note: how urdfdyn's model differs from the loader's, or ``""``.
        error: why it cannot be loaded, or ``None``.
    """

    name: str
    base: str
    nq: int | None = None
    nv: int | None = None
    urdf: str | None = None
    note: str = ""
    error: str | None = None


@dataclass
class RobotList:
    """Every example-robot-data robot, loadable or not; renders as text and JSON."""

    rows: list[RobotRow] = field(default_factory=list)

    @property
    def loadable(self) -> list[RobotRow]:
        """The robots that load (``error`` is ``None``)."""
        return [r for r in self.rows if r.error is None]

    @property
    def failed(self) -> list[RobotRow]:
        """The robots that do not load, with their ``error``."""
        return [r for r in self.rows if r.error is not None]

    def to_dicts(self) -> list[dict]:
        """One dict per robot: ``name, base, nq, nv, urdf, note, error``."""
        return [asdict(r) for r in self.rows]

    def to_json(self, indent: int = 2) -> str:
        """:meth:`to_dicts` as JSON text."""
        return dumps(self.to_dicts(), indent=indent)

    def to_text(self) -> str:
        """A table of the loadable robots (name, base, nq, nv, note), then the others."""
        ok, bad = self.loadable, self.failed
        lines = text_table(["name", "base", "nq", "nv", "note"],
                           [[r.name, r.base, r.nq, r.nv, r.note] for r in ok], align="<<>><")
        if bad:
            lines += ["", f"not loadable ({len(bad)}):"]
            lines += [f"  {r.name}: {r.error}" for r in bad]
        lines.append(f"\n{len(ok)} robots loadable by name, e.g. `urdfdyn inspect {ok[0].name}`"
                     if ok else "\nno robot loadable")
        return "\n".join(lines)


MIMIC_NOTE = "--mimic independent only (Pinocchio cannot couple its mimic joints)"
"""The note of a robot that loads only with its mimic joints free (`urdfdyn check NAME` says
why, naming the joint and line)."""


def list_robots() -> RobotList:
    """Load every example-robot-data robot by name (no geometry) and report its size.

    Raises:
        InvalidUrdf: example-robot-data-loaders is not importable.
    """
    rows = []
    for entry in robot_entries():
        row = RobotRow(entry.name, "floating" if entry.floating else "fixed", urdf=entry.urdf,
                       note=entry.note)
        if entry.urdf is None:
            row.error, row.note = entry.note, ""
        else:
            try:
                robot = load(entry.name, geometry=False)
                row.nq, row.nv = robot.nq, robot.nv
            except UrdfDynError as exc:
                row.error = str(exc)
                if "bad-mimic" in row.error:   # Pinocchio cannot couple them: freed, it loads
                    try:
                        robot = load(entry.name, geometry=False, mimic="independent")
                    except UrdfDynError:
                        pass
                    else:
                        row.nq, row.nv, row.error = robot.nq, robot.nv, None
                        row.note = "; ".join(x for x in (row.note, MIMIC_NOTE) if x)
        rows.append(row)
    return RobotList(rows)
