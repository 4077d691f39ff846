"""Helpers shared by the sub-commands: numeric option values, the progress bar, lint warnings."""

from __future__ import annotations

import re
import sys
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["attach_negative_values", "Progress", "warn_lint_errors", "report_auto_choice",
           "print_cause", "inspect_command"]

_NUMERIC = re.compile(r"^-(\d|\.\d|inf\b)[\w.+\-,\s]*$", re.IGNORECASE)
"""A value that starts like a negative number: ``-1.2``, ``-1.2,0.3``, ``-1e-3``, ``-inf``."""


def attach_negative_values(argv: Sequence[str]) -> list[str]:
    """``["--q0", "-1.2,0.3"]`` -> ``["--q0=-1.2,0.3"]``: negative numeric values kept as values.

    argparse reads a word that starts with ``-`` as an option unless it is a plain negative
    number, so ``--q0 -1.2,0.3`` or ``--dt -1e-3`` would fail with "expected one argument" (or
    reach the command as a misleading message). Joining such a value to the long option before
    it with ``=`` is argparse's own documented spelling, and needs none of its internals. No
    urdfdyn flag is ever followed by a negative number, and positionals are file names and robot
    names, so the rule is unambiguous.

    Args:
        argv: the command line (without the program name).

    Returns:
        A new list; words that are not such a pair are unchanged.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        word = argv[i]
        if (word.startswith("--") and "=" not in word and i + 1 < len(argv)
                and _NUMERIC.match(argv[i + 1]) is not None):
            out.append(f"{word}={argv[i + 1]}")
            i += 2
            continue
        out.append(word)
        i += 1
    return out


class Progress:
    """A tqdm bar on stderr for ``(done, total)`` progress callbacks.

    It appears only on a terminal and only once the work has taken ``delay`` seconds, so short
    runs and pipes stay quiet.

    Args:
        enabled: ``False`` for ``--quiet``/``--no-progress``.
        unit: what is counted (``"step"``).
        description: the bar's label.
        delay: seconds before the bar appears.
    """

    def __init__(self, enabled: bool = True, *, unit: str = "step",
                 description: str | None = None, delay: float = 1.0):
        self.enabled = bool(enabled) and sys.stderr.isatty()
        self.unit, self.description, self.delay = unit, description, float(delay)
        self.bar: Any = None
        self.start = time.perf_counter()

    def __call__(self, done: int, total: int, label: str | None = None) -> None:
        """Report that ``done`` of ``total`` units are finished."""
        if not self.enabled:
            return
        if self.bar is None:
            if time.perf_counter() - self.start < self.delay:
                return
            from tqdm import tqdm
            self.bar = tqdm(total=total, file=sys.stderr, unit=self.unit, leave=False,
                            desc=self.description)
        if label:
            self.bar.set_postfix_str(label)
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


LINT_LINES = 8
"""At most this many lint findings are printed before a run (then a count of the others)."""


def warn_lint_errors(robot: Robot, command: str, *, limit: int = LINT_LINES) -> int:
    """Print the lint errors and warnings of ``robot``'s URDF on stderr, one line each.

    ``urdfdyn inspect`` finds them; printing them before ``check`` or ``simulate`` runs means a
    model that is not what the file says (an unknown ``<orgin>`` element, a typo in an
    attribute) or that is physically impossible is not run without a word. Errors come first;
    after ``limit`` lines one more line counts the rest.

    Args:
        robot: the loaded robot.
        command: the command name, for the line's prefix.
        limit: the most findings printed.

    What the C++ parsers printed while building the model (``robot.parser_messages``, captured
    from file descriptor 2) follows, one line each.

    Returns:
        The number of errors, warnings and parser messages printed.
    """
    from ..lint.inspect import lint_urdf

    report = lint_urdf(robot.urdf, floating_base=robot.floating_base, parsers=False,
                       meshes=False, mimic=robot.mimic)
    found = report.errors + report.warnings
    for f in found[:limit]:
        where = f.where()
        kind = "model error" if f.severity == "error" else "lint warning"
        print(f"urdfdyn {command}: warning: {kind} {f.code}{' (' + where + ')' if where else ''}"
              f": {f.message}", file=sys.stderr)
    if len(found) > limit:
        print(f"urdfdyn {command}: warning: and {len(found) - limit} more lint finding(s) "
              f"({len(report.errors)} error(s), {len(report.warnings)} warning(s) in all; "
              f"details: {inspect_command(robot)})", file=sys.stderr)
    elif report.errors:
        print(f"urdfdyn {command}: warning: this model has {len(report.errors)} error(s), "
              f"results may be meaningless (details: {inspect_command(robot)})",
              file=sys.stderr)
    for message in robot.parser_messages:   # what urdfdom/assimp/coal said on a good build
        print(f"urdfdyn {command}: warning: the parser said: {message}", file=sys.stderr)
    return len(found) + len(robot.parser_messages)


def inspect_command(robot: Robot) -> str:
    """The ``urdfdyn inspect`` command line that lints ``robot`` as it was loaded.

    With the base and mimic options that differ from the defaults (``--floating-base`` for a
    file loaded floating, ``--fixed-base`` for a floating robot name welded, ``--mimic
    independent``).
    """
    from ..model.robot_names import is_robot_name, robot_entry

    source = str(robot.source)
    default_floating = robot_entry(source).floating if is_robot_name(source) else False
    flags = []
    if robot.floating_base != default_floating:
        flags.append("--floating-base" if robot.floating_base else "--fixed-base")
    if robot.mimic != "coupled":
        flags.append(f"--mimic {robot.mimic}")
    return " ".join(["urdfdyn inspect", source, *flags])


def report_auto_choice(spec: str, robot: Robot, command: str) -> str | None:
    """For ``--engine auto``: say on stderr which engine it builds and why.

    ``auto`` is the Lagrangian for a planar chain and the tree engine otherwise; saying so
    means a file whose chain stopped being planar (a typo left the default axis) does not
    switch engines silently.

    Returns:
        The engine name ``auto`` chose, or ``None`` for any other ``spec``.
    """
    if spec != "auto":
        return None
    from ..engines.registry import auto_choice

    name, reason = auto_choice(robot)
    if name != "pinocchio":   # a floating base: building the engine explains the refusal
        print(f"urdfdyn {command}: auto: {reason}: using the {name} engine", file=sys.stderr)
    return name


def print_cause(cause: BaseException) -> None:
    """With ``--debug``: the traceback of the exception behind a urdfdyn error (on stderr).

    For an error of a user's engine that is the user's own exception, with the user's frames
    (file, line, code) down to where it was raised.
    """
    import traceback

    print("Traceback of the cause (--debug):", file=sys.stderr)
    traceback.print_exception(type(cause), cause, cause.__traceback__, file=sys.stderr)
