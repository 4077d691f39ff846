"""Helpers shared by sub-commands."""

from __future__ import annotations

import sys


def warn_lint_errors(robot, command: str) -> int:
    """Print the lint errors of ``robot``'s URDF (``urdfdyn inspect`` finds them) as warnings on
    stderr, so a physically impossible model is not simulated or checked without a word.

    Returns:
        The number of errors found.
    """
    from ..lint.inspect import lint_urdf

    report = lint_urdf(robot.urdf, floating_base=robot.floating_base, parsers=False,
                       meshes=False)
    errors = report.errors
    if errors:
        shown = "; ".join(f"{f.code} ({f.where()}): {f.message}" for f in errors[:3])
        more = f"; and {len(errors) - 3} more" if len(errors) > 3 else ""
        print(f"urdfdyn {command}: warning: this model has {len(errors)} physical/structural "
              f"error(s), results may be meaningless: {shown}{more} (details: urdfdyn inspect)",
              file=sys.stderr)
    return len(errors)
