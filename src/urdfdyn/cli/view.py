"""``urdfdyn view``: a robot with joint sliders (and its inertia) in one offline HTML page."""

from __future__ import annotations

from ._model_options import add_model_options, model_options

LIVE_REFUSAL = ("--live is not available for view: meshcat's live server serves its own page "
                "and only sends from Python to the browser, so sliders there could not move the "
                "robot; use --html PATH (the page computes the joints' motion itself, offline)")


def register(sub) -> None:
    """Add the ``view`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("view", help="look at a robot: joint sliders, centres of mass, inertia",
                       description="Write one self-contained HTML page of ROBOT at q = 0 with a "
                                   "slider per joint (within its limits; continuous joints "
                                   "-pi..pi) that moves the robot in the browser, offline. "
                                   "--inertia adds each link's centre of mass, its "
                                   "inertia-equivalent box (or ellipsoid) and each joint's "
                                   "frame and axis, toggled in meshcat's controls. The page "
                                   "lists what `urdfdyn inspect` finds, the plausibility "
                                   "estimates from the geometry among them.")
    p.add_argument("robot", metavar="ROBOT",
                   help="URDF file or example-robot-data robot name (see `urdfdyn robots`)")
    add_model_options(p)
    p.add_argument("--html", metavar="PATH", help="write the page here")
    p.add_argument("--live", action="store_true",
                   help="not available for view (the live server cannot host sliders); "
                        "refused with an explanation")
    p.add_argument("--inertia", action="store_true",
                   help="draw centres of mass, inertia-equivalent bodies, joint frames and axes")
    p.add_argument("--inertia-shape", choices=("box", "ellipsoid"), default="box",
                   help="the inertia-equivalent body drawn (default box)")
    p.add_argument("--title", help="page title")
    p.add_argument("--allow-outside-meshes", action="store_true",
                   help="read mesh files outside the URDF's folder and the --package-dir "
                        "folders (refused by default)")
    p.set_defaults(run=run)


def run(args) -> int:
    """Run ``urdfdyn view``; returns the exit code (0, or 2 on bad input)."""
    import os

    from .._util.files import check_outputs
    from ..errors import InvalidInput
    from ..lint.inspect import lint_urdf
    from ..model.robot import load
    from ..viz.view_page import export_view

    if args.live:
        raise InvalidInput(LIVE_REFUSAL)
    if not args.html:
        raise InvalidInput("give --html PATH (the page to write)")
    source = args.robot if os.path.exists(args.robot) else None
    check_outputs([("--html", args.html)], [("the URDF", source)])   # before any work
    options = model_options(args)
    package_dirs = options.pop("package_dirs")
    robot = load(args.robot, package_dirs=package_dirs or None,
                 allow_outside_meshes=args.allow_outside_meshes, **options)
    meshes = [(f"the mesh {g.name!r}", g.meshPath) for g in robot.visual_model.geometryObjects
              if g.meshPath and os.path.isfile(g.meshPath)]
    check_outputs([("--html", args.html)], [("the URDF", robot.urdf.path)] + meshes)
    report = lint_urdf(robot.urdf, package_dirs=robot.package_dirs, parsers=False,
                       floating_base=robot.floating_base, mimic=robot.mimic)
    export_view(robot, args.html, inertia=args.inertia, shape=args.inertia_shape,
                title=args.title, report=report)
    estimates = [f for f in report.warnings if f.message.startswith("estimate:")]
    sliders = sum(1 for joint in robot.model.joints[1:] if joint.nv == 1)
    plural = {"box": "boxes", "ellipsoid": "ellipsoids"}[args.inertia_shape]
    drawn = (f", centres of mass, inertia {plural}, joint frames and axes"
             if args.inertia else "")
    print(f"wrote {args.html}: {robot.name}, {sliders} joint slider(s){drawn}; open it in a "
          "browser")
    for f in report.errors + report.warnings:
        where = f.where()
        print(f"  {f.severity} {f.code}{' (' + where + ')' if where else ''}: {f.message}")
    if estimates:
        print(f"{len(estimates)} plausibility warning(s): estimates from the geometry "
              "(collision, else visual); `urdfdyn inspect` lists them too")
    return 0
