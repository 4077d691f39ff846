"""The options of every command that reads a robot: packages, base, mimic joints, xacro."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_model_options", "model_options", "MIMIC_CHOICES"]

MIMIC_CHOICES = ("coupled", "independent")


def add_model_options(p: argparse.ArgumentParser, *, base: bool = True) -> None:
    """Add ``--package-dir``, ``--floating-base``/``--fixed-base``, ``--mimic``, ``--xacro``.

    Args:
        p: the command's parser.
        base: also add the base options (commands that replay a recorded run take the base
            from the recording unless told).
    """
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="folder containing the packages of package:// meshes (repeatable)")
    if base:
        group = p.add_mutually_exclusive_group()
        group.add_argument("--floating-base", dest="base", action="store_const",
                           const="floating",
                           help="give the robot a free-flyer root joint (robot names know "
                                "their base; a URDF file is fixed unless told)")
        group.add_argument("--fixed-base", dest="base", action="store_const", const="fixed",
                           help="weld the root link to the world, for any robot (a humanoid's "
                                "arms on a fixed torso)")
    p.add_argument("--mimic", choices=MIMIC_CHOICES, default=None,
                   help="mimic joints: 'coupled' (default: as the URDF says, each follows its "
                        "joint) or 'independent' (each moves freely)")
    p.add_argument("--xacro", action="store_true",
                   help="read SOURCE as a xacro file (implied by a .xacro suffix)")
    p.add_argument("--xacro-arg", action="append", default=[], metavar="NAME:=VALUE",
                   help="a xacro argument (repeatable), e.g. --xacro-arg prefix:=left_")


def model_options(args: argparse.Namespace) -> dict[str, Any]:
    """Keyword arguments of :func:`urdfdyn.load` from the options of :func:`add_model_options`.

    Only the options given are returned (the others keep :func:`~urdfdyn.load`'s defaults).
    """
    out: dict[str, Any] = {"package_dirs": list(args.package_dir or [])}
    base = getattr(args, "base", None)
    if base is not None:
        out["floating_base"] = base == "floating"
    if args.mimic is not None:
        out["mimic"] = args.mimic
    if args.xacro:
        out["xacro"] = True
    if args.xacro_arg:
        out["xacro_args"] = list(args.xacro_arg)
    return out
