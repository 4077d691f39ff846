"""A :class:`~urdfdyn.model.robot.Robot` pickled as a recipe: its URDF text and load options.

Pinocchio 4.1 pickles a ``pin.Model`` (boost serialization; the copy ``==`` the original and the
bytes are the same in every process) and ``pin.Data`` and ``pin.GeometryModel``, but not a
``pin.ModelPool``; a Robot also holds lxml elements (its parsed URDF), which do not pickle. So a
Robot travels as what it was built from, the screened URDF text (for a xacro file: its
expansion; for an example-robot-data name: the file's text) with the options of
:func:`urdfdyn.load`, and is rebuilt where it is unpickled by the code path that loaded it: the
screen, the strict parse, the fidelity check, then Pinocchio. The URDF file itself is not needed
there; its meshes are when the robot was loaded with geometry (``geometry=False`` robots need
nothing but urdfdyn).

The SHA-256 of the model's own serialization travels too: a model changed after loading (an
inertia edited in ``robot.model``) is refused when rebuilt, never silently replaced by the URDF's.
"""

from __future__ import annotations

import hashlib
import pickle
from collections.abc import Callable
from typing import Any

from ..errors import InvalidModel

__all__ = ["reduce_robot", "rebuild_robot", "model_digest"]


def model_digest(model: Any) -> str:
    """SHA-256 (hex) of Pinocchio's own serialization of ``model`` (a ``pin.Model``)."""
    return hashlib.sha256(pickle.dumps(model, protocol=4)).hexdigest()


def reduce_robot(robot: Any, build: Callable[..., Any]) -> tuple[Any, tuple[Any, ...]]:
    """``robot.__reduce__``: :func:`rebuild_robot` and its arguments.

    Args:
        robot: the Robot to send.
        build: the builder :func:`urdfdyn.load` uses (``urdfdyn.model.robot._build``), passed by
            the class so that this module imports nothing of it.
    """
    urdf = robot.urdf
    return rebuild_robot, (build, urdf.text, urdf.path, robot.source, robot.package_dirs,
                           robot.floating_base, robot.visual_model is not None, robot.mimic,
                           robot.parser_messages, model_digest(robot.model))


def rebuild_robot(build: Callable[..., Any], text: str, path: str | None, source: str,
                  package_dirs: tuple[str, ...], floating_base: bool, geometry: bool, mimic: str,
                  parser_messages: tuple[str, ...], digest: str) -> Any:
    """The Robot :func:`reduce_robot` describes, loaded again from its URDF text.

    Raises:
        InvalidModel: the rebuilt Pinocchio model differs from the one that was sent (it was
            changed after loading, or the two sides run different Pinocchio versions).
        InvalidUrdf: the text no longer loads here (e.g. a mesh file missing on this machine).
    """
    from .urdf_text import parse_urdf_text

    urdf = parse_urdf_text(text, path=path)
    # the sender's load already refused meshes outside the allowed folders (or was told to
    # allow them); unpickling is trusted code anyway
    robot = build(urdf, source, package_dirs, floating=floating_base, geometry=geometry,
                  allow_outside_meshes=True, mimic=mimic)
    robot.parser_messages = parser_messages
    if model_digest(robot.model) != digest:
        raise InvalidModel(f"robot {robot.name!r} ({source}): its Pinocchio model was changed "
                           "after loading (or this process runs another Pinocchio), so it cannot "
                           "be rebuilt from its URDF; change the URDF text and load it again",
                           path=path)
    return robot
