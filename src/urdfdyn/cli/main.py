"""The ``urdfdyn`` command line: :func:`build_parser` and :func:`main`.

Each sub-command lives in :mod:`urdfdyn.cli` as a module with ``register(subparsers)``;
heavy libraries (numpy, Pinocchio) are imported only when a command runs, so ``--help`` is fast.

Exit codes: 0 success (all rows pass), 1 a mismatch or failed check, 2 bad input.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence, TextIO, cast

__all__ = ["build_parser", "main", "entry_point", "COMMANDS"]

COMMANDS = ("emit", "check", "inspect", "expand", "robots", "simulate", "demo", "play", "view",
            "report", "bench", "derive", "diff", "audit")
"""Sub-command modules under :mod:`urdfdyn.cli`, in help order."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command."""
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="urdfdyn",
        description="Rigid-body robot dynamics from URDF, cross-validated against Pinocchio.",
        epilog="Exit codes: 0 success, 1 a mismatch or failed check, 2 bad input, 3 an internal "
               "error (a bug: please report it with the --debug traceback).")
    parser.add_argument("--version", action="version", version=f"urdfdyn {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show a traceback for unexpected errors and for exceptions "
                             "raised inside a user's engine")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f".{name}", __package__).register(sub)
    return parser




class _StdoutGuard:
    """``sys.stdout`` while a command runs: a closed pipe drops output instead of raising.

    Once the reader has gone (``urdfdyn simulate ... | head -1``), the command still finishes
    its work (every output file is written) and returns its own exit code: a broken pipe never
    turns an error into 0, nor a success into an error. File descriptor 1 is then pointed at
    ``os.devnull`` so the interpreter's final flush stays quiet.
    """

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.broken = False

    def write(self, text: str) -> int:
        if not self.broken:
            try:
                return self.stream.write(text)
            except BrokenPipeError:
                self._broke()
        return len(text)

    def flush(self) -> None:
        if not self.broken:
            try:
                self.stream.flush()
            except BrokenPipeError:
                self._broke()

    def _broke(self) -> None:
        import os

        self.broken = True
        try:
            fd = self.stream.fileno()
        except (OSError, ValueError, AttributeError):   # not a real file (a test's capture)
            return
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, fd)
        finally:
            os.close(devnull)

    def __getattr__(self, name: str):
        return getattr(self.stream, name)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code.

    Standard output goes through a guard (see :class:`_StdoutGuard`): a reader that closes the
    pipe early loses only the printed text, never an output file or the exit code.
    """
    guard = _StdoutGuard(sys.stdout)
    sys.stdout = cast(TextIO, guard)
    try:
        return _main(argv)
    finally:
        guard.flush()
        if sys.stdout is guard:
            sys.stdout = guard.stream


def _main(argv: Sequence[str] | None) -> int:
    from ..errors import UrdfDynError
    from ._options import attach_negative_values, print_cause

    parser = build_parser()
    try:
        args = parser.parse_args(attach_negative_values(sys.argv[1:] if argv is None else argv))
    except SystemExit as exc:  # argparse exits 2 on bad usage, 0 on --help
        return int(exc.code or 0)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.run(args))
    except UrdfDynError as exc:
        if args.debug and exc.__cause__ is not None:   # e.g. the user's engine raised it
            print_cause(exc.__cause__)
        print(f"urdfdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"urdfdyn {args.command}: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # the environment (disk full, permissions, a closed socket), not a bug
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"urdfdyn {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: one line unless --debug
        if args.debug:
            raise
        print(f"urdfdyn {args.command}: internal error: {type(exc).__name__}: {exc} "
              "(rerun with --debug for the traceback)", file=sys.stderr)
        return 3


def entry_point() -> None:
    """Console-script entry: ``sys.exit(main())``."""
    sys.exit(main())
