"""The ``urdfdyn`` command line: one module per sub-command, wired by :mod:`urdfdyn.cli.main`."""

from .main import build_parser, entry_point, main

__all__ = ["build_parser", "entry_point", "main"]
