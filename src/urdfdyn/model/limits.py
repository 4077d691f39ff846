"""Size limits and memory estimates, checked before anything large is built.

Every limit here is a documented number with the reason for it; each check raises a urdfdyn
error (exit 2 on the command line) that names the limit, the size asked for and how to lower it,
before the allocation or the call that would fail. What was measured (Pinocchio 4.1, numpy 2):

* **Pinocchio's ``Data``** (built by every dynamics command: ``check``, ``simulate``, ``play``)
  holds third-order derivative tensors: ``createData`` peaks at about ``70·nv³`` bytes (measured
  66-86 B·nv³ for nv = 50 to 300; about half of it stays). A 600-DOF chain asks for ~15 GB
  (``MemoryError``), a 10,000-DOF star for ~70 TB (the kernel kills the process). Hence
  :data:`MAX_DOF`.
* **Pinocchio's URDF parser** walks the tree recursively in C++, about 2.2 KiB of C stack per link:
  a chain of ~3,800 links overflows the usual 8 MiB stack (a segmentation fault, no Python error).
  Hence :data:`MAX_TREE_DEPTH`, well inside that stack (and inside a thread's). urdfdyn's own tree
  walks are iterative (:mod:`urdfdyn.model.urdf_tree`): ``inspect`` reads a tree of any depth and
  only skips asking Pinocchio beyond the limit.
* **xacro's expansion** (:mod:`urdfdyn.model.xacro`) is unbounded by itself: nested macros
  multiply (a file of ten lines can ask for millions of links) and xacro's time grows faster than
  linearly with the size (``scripts/bench_xacro.py``: 10,000 links, ~50,000 elements, in 3.4 s;
  15,625 links in 5.9 s; a file expanding to 200,000 links ran past 120 s). Hence
  :data:`MAX_XACRO_ELEMENTS` and :data:`MAX_XACRO_TEXT_BYTES`, counted while xacro runs; the
  largest example-robot-data robot (tiago_dual) has 4,083 elements.
* **``check``** holds a few ``samples × n × n`` arrays per quantity (the reference's and the
  engine's M and C, the finite-difference Ṁ): :func:`check_crosscheck_memory` refuses more than
  :data:`CHECK_MEMORY_BUDGET` and says which ``--samples`` fits.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import InvalidInput, InvalidUrdf

if TYPE_CHECKING:
    from .urdf_text import UrdfText

__all__ = ["MAX_DOF", "MAX_TREE_DEPTH", "MAX_XACRO_ELEMENTS", "MAX_XACRO_TEXT_BYTES",
           "CHECK_MEMORY_BUDGET", "DATA_BYTES_PER_DOF3", "JOINT_DOF", "count_dof", "tree_depth",
           "pinocchio_data_bytes",
           "check_model_size", "pinocchio_depth_problem", "crosscheck_bytes",
           "check_crosscheck_memory", "require_movable"]

MAX_DOF = 256
"""Most degrees of freedom (nv, velocity coordinates) a robot may have to be loaded: building one
``pinocchio.Data`` then peaks at ~1.2 GB (:func:`pinocchio_data_bytes`). Real robots have tens;
humanoids with hands about 70. ``urdfdyn inspect`` reads larger files (it builds no ``Data``)."""

MAX_TREE_DEPTH = 1000
"""Most links on one root-to-leaf path (fixed joints count) for Pinocchio's recursive URDF parser:
~2.2 MiB of C stack, a quarter of the usual 8 MiB (it overflows near 3,800 links)."""

MAX_XACRO_ELEMENTS = 100_000
"""Most XML elements a xacro expansion may read or create (each element of the file and of each
include read, of every macro body instantiated and of every block inserted counts once): ~25
times the largest example-robot-data robot (4,083 elements); xacro takes ~6 s to get there
(``scripts/bench_xacro.py``), and a file asking for more stops in that time."""

MAX_XACRO_TEXT_BYTES = 32 * 2**20
"""Most text [bytes] a xacro expansion may evaluate (attribute values, text, macro arguments),
the size of the largest URDF file accepted (:data:`~urdfdyn.model.urdf_text.MAX_URDF_BYTES`)."""

DATA_BYTES_PER_DOF3 = 72
"""Peak bytes of building one ``pinocchio.Data`` per nv³ (measured 66-86 for nv = 50..300; the nv²
and nv terms are added in :func:`pinocchio_data_bytes`)."""

CHECK_MEMORY_BUDGET = 4 * 2**30
"""Most memory [bytes] the arrays of one cross-check may take (see :func:`crosscheck_bytes`)."""

_CHECK_ARRAYS = 10
"""``samples × n × n`` float arrays alive at once in a cross-check (measured: about 6 for the
tree engine against Pinocchio; 10 leaves room for engines that keep copies)."""

JOINT_DOF = {"revolute": 1, "continuous": 1, "prismatic": 1, "fixed": 0, "floating": 6,
             "planar": 3}
"""Velocity coordinates per URDF joint type (Pinocchio's nv; a coupled mimic joint has none, see
:func:`count_dof`). Unknown types count as one: lint reports them."""


def count_dof(urdf: UrdfText, *, floating: bool = False, mimic: str = "independent") -> int:
    """The nv of the model Pinocchio would build, read from the XML without building it.

    Args:
        urdf: the screened URDF.
        floating: a free-flyer root joint is added (6 more).
        mimic: ``"coupled"``: a moving joint with a ``<mimic>`` counts zero (Pinocchio's coupled
            model); ``"independent"`` (default, an upper bound for both): it counts as its type.

    Returns:
        The number of velocity coordinates.
    """
    total = 6 if floating else 0
    for joint in urdf.root.iterchildren("joint"):
        kind = (joint.get("type") or "").strip()
        if mimic == "coupled" and kind != "fixed" and joint.find("mimic") is not None:
            continue
        total += JOINT_DOF.get(kind, 1)
    return total


def tree_depth(urdf: UrdfText) -> int:
    """Links on the longest root-to-leaf path of the URDF's tree (1 for a lone link).

    Uses the one iterative tree walk (:class:`~urdfdyn.model.urdf_tree.UrdfTree`); joints with a
    missing parent or child are left out (lint reports them).
    """
    from .urdf_tree import UrdfTree

    links = [link.get("name") or "" for link in urdf.root.iterchildren("link")]
    triples = []
    for joint in urdf.root.iterchildren("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            continue
        triples.append((joint.get("name") or "", parent.get("link") or "",
                        child.get("link") or ""))
    tree = UrdfTree.build(links, triples)
    return (max(tree.depth.values()) + 2) if tree.depth else (1 if links else 0)


def pinocchio_data_bytes(nv: int) -> int:
    """Estimated peak memory of building one ``pinocchio.Data`` for ``nv`` velocities [bytes]."""
    return DATA_BYTES_PER_DOF3 * nv**3 + 400 * nv**2 + 20_000 * nv + 100_000


def _gib(size: float) -> str:
    return f"{size / 2**30:.3g} GiB"


def pinocchio_depth_problem(depth: int) -> str | None:
    """Why Pinocchio's parser must not be called on a tree ``depth`` links deep, or ``None``."""
    if depth <= MAX_TREE_DEPTH:
        return None
    return (f"the kinematic tree is {depth} links deep, more than the {MAX_TREE_DEPTH} that "
            "Pinocchio's recursive URDF parser handles safely (it would overflow the C stack)")


def check_model_size(urdf: UrdfText, *, floating: bool = False) -> None:
    """Refuse, before Pinocchio is called, a URDF too deep or with too many DOF to load.

    Raises:
        InvalidUrdf: the tree is deeper than :data:`MAX_TREE_DEPTH` links, or the model would
            have more than :data:`MAX_DOF` velocity coordinates (the message gives the memory
            Pinocchio's ``Data`` would take); ``urdfdyn inspect`` still reads such files.
    """
    name = urdf.root.get("name") or "the robot"
    problem = pinocchio_depth_problem(tree_depth(urdf))
    if problem:
        raise InvalidUrdf(f"robot {name!r} cannot be loaded: {problem}; `urdfdyn inspect` reads "
                          "it", path=urdf.path)
    nv = count_dof(urdf, floating=floating)
    if nv > MAX_DOF:
        raise InvalidUrdf(
            f"robot {name!r} has {nv} degrees of freedom, more than the {MAX_DOF} urdfdyn "
            f"loads: Pinocchio's Data alone would take ~{_gib(pinocchio_data_bytes(nv))} "
            f"(~{DATA_BYTES_PER_DOF3}·nv³ bytes; {_gib(pinocchio_data_bytes(MAX_DOF))} at "
            f"{MAX_DOF}); fix joints that do not move (type=\"fixed\") or split the model; "
            "`urdfdyn inspect` reads it", path=urdf.path)


def crosscheck_bytes(n: int, samples: int) -> int:
    """Estimated memory of a cross-check of ``samples`` states of an ``n``-DOF model [bytes]."""
    return 8 * samples * (_CHECK_ARRAYS * n * n + 40 * n + 40)


def check_crosscheck_memory(n: int, samples: int) -> None:
    """Refuse a cross-check whose arrays would exceed :data:`CHECK_MEMORY_BUDGET`.

    Raises:
        InvalidInput: naming the estimate, the budget and the largest ``samples`` that fits.
    """
    need = crosscheck_bytes(n, samples)
    if need <= CHECK_MEMORY_BUDGET:
        return
    fits = max(1, CHECK_MEMORY_BUDGET // max(1, crosscheck_bytes(n, 1)))
    raise InvalidInput(f"a cross-check of {samples} states of this {n}-DOF model needs ~"
                       f"{_gib(need)} ({_CHECK_ARRAYS} arrays of samples × n × n floats), more "
                       f"than the {_gib(CHECK_MEMORY_BUDGET)} budget; use --samples {fits} or "
                       "fewer")


def require_movable(n_dof: int, robot: str, what: str) -> None:
    """Refuse a model without a movable joint: there is nothing to ``what`` (check, simulate).

    Raises:
        InvalidInput: ``robot X has no movable joint: nothing to <what>``.
    """
    if int(n_dof) < 1:
        raise InvalidInput(f"robot {robot!r} has no movable joint: nothing to {what} (every "
                           "joint is fixed; `urdfdyn inspect` shows its tree)")
