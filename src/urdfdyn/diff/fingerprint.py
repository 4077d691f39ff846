"""A URDF's dynamics as one hash: :func:`dynamics_sha256`.

The hash covers what :func:`~urdfdyn.diff.structure.structural_changes` compares (links and
joints by name; see :mod:`urdfdyn.diff.props`), each number rounded to :data:`DIGITS`
significant digits: the URDF's comments, whitespace, attribute order and number spelling
(``1`` or ``1.0``) do not change it; a mass, inertia, centre of mass, joint origin, axis, limit,
damping, friction or mimic change does. A trajectory records it (``urdf_dynamics_sha256``) so
that ``urdfdyn play --urdf`` can say whether an edited URDF still has the run's dynamics after the
old text is gone.
"""

from __future__ import annotations

import functools
import hashlib
import json
from typing import Any

import numpy as np

from .props import read_props

__all__ = ["dynamics_sha256", "DIGITS"]

DIGITS = 9
"""Significant digits kept per number: the diff's relative tolerance (1e-9) in decimal; a
rotation spelled another way (rounding ~1e-16) keeps its digits, any edit a person makes does
not."""


def _numbers(values: Any) -> list[str]:
    flat = np.asarray(values, dtype=float).ravel()
    return [f"{0.0 if abs(v) < 1e-12 else v:.{DIGITS}g}" for v in flat]   # -0 and 1e-17 are 0


@functools.lru_cache(maxsize=16)
def dynamics_sha256(urdf) -> str:
    """SHA-256 of the dynamics of the URDF ``urdf`` (a screened :class:`UrdfText`).

    Memoised per (immutable) ``UrdfText``: a control loop calling :func:`urdfdyn.simulate` many
    times on one robot reads its URDF once (0.8 ms for planar_6dof, against 5.5 ms for a whole
    1,000-step run).

    Args:
        urdf: a robot's ``urdf`` attribute (:func:`urdfdyn.load`).

    Returns:
        64 hexadecimal digits.
    """
    props = read_props(urdf)
    links = {name: [_numbers(link.mass), _numbers(link.com) if link.mass else [],
                    _numbers(link.inertia)] for name, link in sorted(props.links.items())}
    joints = {}
    for name, joint in sorted(props.joints.items()):
        fixed = joint.type == "fixed"
        limit = {} if fixed else {k: _numbers(v) for k, v in sorted(joint.limit.items())
                                  if not (joint.type == "continuous" and k in ("lower", "upper"))}
        mimic = None if joint.mimic is None else [joint.mimic["joint"],
                                                 _numbers(joint.mimic["multiplier"]),
                                                 _numbers(joint.mimic["offset"])]
        joints[name] = [joint.type, joint.parent, joint.child, _numbers(joint.origin),
                        [] if fixed else _numbers(joint.axis), limit,
                        {k: _numbers(v) for k, v in sorted(joint.dynamics.items())}, mimic]
    text = json.dumps({"links": links, "joints": joints}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
