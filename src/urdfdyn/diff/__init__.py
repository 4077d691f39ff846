"""``urdfdyn diff``: the dynamics difference between two versions of a URDF.

:func:`diff_urdfs` compares links and joints by name (mass, COM, inertia in the link frame;
joint type, parent, child, origin, axis, limits, dynamics, mimic), then M, g, C·dq, total mass
and COM over seeded random states; it returns a :class:`DiffReport`.
"""

from __future__ import annotations

from .compare import diff_urdfs
from .report import Change, DiffReport, NumericRow

__all__ = ["diff_urdfs", "DiffReport", "Change", "NumericRow"]
