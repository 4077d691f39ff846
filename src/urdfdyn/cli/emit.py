"""``urdfdyn emit``: write a planar arm as URDF."""

from __future__ import annotations

import sys


def register(sub) -> None:
    """Add the ``emit`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("emit", help="write a planar N-DOF arm as URDF",
                       description="Write a planar arm (x-z plane, axes (0,-1,0), gravity -z) as "
                                   "URDF. --dof 2..6 gives the preset planar_<N>dof; other sizes, "
                                   "or --mass/--length, give uniform rods (inertia m*L^2/12).")
    p.add_argument("--dof", type=int, help="number of joints (>= 1)")
    p.add_argument("--preset", help="a preset name, e.g. planar_2dof (the article's arm)")
    p.add_argument("--mass", type=float, help="mass of each link [kg] (uniform arm)")
    p.add_argument("--length", type=float, help="length of each link [m] (uniform arm)")
    p.add_argument("--name", help="robot name")
    p.add_argument("-o", "--output", help="output file (default: standard output)")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn emit``; returns the exit code."""
    from ..errors import InvalidInput
    from ..model.arm import PRESETS, PlanarArm

    if args.preset and (args.dof or args.mass or args.length):
        raise InvalidInput("give either --preset or --dof/--mass/--length, not both")
    if args.preset:
        arm = PlanarArm.preset(args.preset)
    elif args.dof is None:
        raise InvalidInput(f"give --dof N or --preset NAME (presets: {', '.join(PRESETS)})")
    elif args.mass is None and args.length is None and f"planar_{args.dof}dof" in PRESETS:
        arm = PlanarArm.preset(f"planar_{args.dof}dof")
    else:
        arm = PlanarArm.uniform(args.dof, mass=1.0 if args.mass is None else args.mass,
                                length=0.5 if args.length is None else args.length)
    if args.name:
        arm = PlanarArm(args.name, arm.links, gravity=arm.gravity)
    if args.output is None:
        sys.stdout.write(arm.to_urdf())
        return 0
    arm.write_urdf(args.output)
    print(f"wrote {args.output}: {arm.n_dof}-DOF planar arm {arm.name!r}")
    return 0
