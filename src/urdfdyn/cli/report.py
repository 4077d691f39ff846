"""``urdfdyn report``: saved trajectories (+ a check report) -> one offline HTML lab report."""

from __future__ import annotations

import os

from ._model_options import add_model_options


def register(sub) -> None:
    """Add the ``report`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("report", help="one offline HTML lab report of saved runs",
                       description="Write one self-contained HTML file: the runs played back "
                                   "in meshcat (overlaid, one colour each), plots of q, dq, τ "
                                   "(with limits) and energy synchronised with the playback "
                                   "(a cursor follows the animation; click or drag on a plot "
                                   "to move the robot), each run's audits and metadata, and "
                                   "the table of a check report (--check). It opens offline.")
    p.add_argument("trajectories", nargs="+", metavar="RUN.npz",
                   help="trajectories saved by `urdfdyn simulate -o` (one robot)")
    p.add_argument("-o", "--out", required=True, metavar="REPORT.html", help="the HTML file")
    p.add_argument("--check", metavar="CHECK.json",
                   help="a crosscheck report written by `urdfdyn check URDF --json CHECK.json`")
    p.add_argument("--urdf", help="robot URDF (default: the one recorded in the first "
                                  "trajectory's metadata)")
    add_model_options(p)
    p.add_argument("--fps", type=float, default=30.0, help="playback frames per second "
                                                           "(default 30)")
    p.add_argument("--title", help="the report's heading")
    p.add_argument("--ee-frame", help="frame whose path is traced (default: tip, or the end "
                                      "of the kinematic chain)")
    p.add_argument("--max-runs", type=int, default=8, metavar="K",
                   help="of a batch file (simulate --samples), show its first K runs "
                        "(default 8)")
    p.add_argument("--allow-outside-meshes", action="store_true",
                   help="read mesh files outside the URDF's folder and the --package-dir "
                        "folders (refused by default)")
    p.set_defaults(run=run)


def _one_robot(paths, trajectories) -> None:
    """Refuse runs recorded on different robots (metadata ``robot`` or ``urdf_sha256``)."""
    from ..errors import InvalidInput

    first = None
    for path, traj in zip(paths, trajectories, strict=True):
        meta = getattr(traj, "metadata", None) or {}
        robot, sha = meta.get("robot"), meta.get("urdf_sha256")
        if first is None:
            first = (path, robot, sha)
            continue
        path0, robot0, sha0 = first
        if (robot and robot0 and robot != robot0) or (sha and sha0 and sha != sha0):
            what = (f"robot {robot!r}, not {robot0!r}" if robot != robot0 else
                    f"another URDF (sha256 {str(sha)[:12]}..., not {str(sha0)[:12]}...)")
            raise InvalidInput(f"{path} is a run of {what} as in {path0}: a report shows the "
                               "runs of one robot; write one report per robot", path=path)


def _check_fits_runs(path: str, check: dict, joint_names) -> None:
    """Refuse a check report of other joints than the runs' (``joint_names`` in its JSON)."""
    from ..errors import InvalidInput

    checked = check.get("joint_names")
    if isinstance(checked, list) and checked and list(checked) != list(joint_names):
        raise InvalidInput(f"{path} checks the joints {', '.join(map(str, checked))}, but the "
                           f"runs have {', '.join(joint_names)}: check the runs' robot "
                           "(`urdfdyn check URDF --json FILE`)", path=path)


def run(args) -> int:
    """Run ``urdfdyn report``; returns the exit code."""
    from .._util.files import check_outputs
    from ..errors import InvalidInput
    from ..viz.report_page import write_report
    from ..viz.report_tables import read_check_json
    from .play import _check_fits, _expand, _names, _robot_for, load_trajectory

    if args.max_runs < 1:
        raise InvalidInput(f"--max-runs must be >= 1, got {args.max_runs}")
    if not (args.fps > 0):
        raise InvalidInput(f"--fps must be > 0, got {args.fps}")
    outputs = [("-o", args.out)]
    inputs = [("a trajectory", p) for p in args.trajectories] + [("the URDF", args.urdf),
                                                                 ("--check", args.check)]
    check_outputs(outputs, inputs)     # before any work
    check = read_check_json(args.check) if args.check else None
    trajectories = [load_trajectory(p) for p in args.trajectories]
    _one_robot(args.trajectories, trajectories)
    if check is not None:
        first = trajectories[0][0] if hasattr(trajectories[0], "status") else trajectories[0]
        _check_fits_runs(args.check, check, first.joint_names)
    robot = _robot_for(args, trajectories)
    for path, traj in zip(args.trajectories, trajectories, strict=True):
        _check_fits(args, path, traj[0] if hasattr(traj, "status") else traj, robot)
    meshes = [(f"the mesh {g.name!r}", g.meshPath) for g in
              (robot.visual_model.geometryObjects if robot.visual_model is not None else [])
              if g.meshPath and os.path.isfile(g.meshPath)]
    check_outputs(outputs, [("the URDF", robot.urdf.path)] + meshes)
    names = _names(args.trajectories)
    runs, notes = _expand(names, trajectories, args.max_runs)
    for note in notes:
        print(note.replace("(--max-runs)", "(report --max-runs)"))
    files = {}
    for name, path in zip(names, args.trajectories, strict=True):
        for key in runs:
            if key == name or key.startswith(f"{name}_run"):
                files[key] = path
    write_report(robot, runs, args.out, check=check, check_source=args.check or "",
                 files=files, fps=args.fps, title=args.title, ee_frame=args.ee_frame)
    size = os.path.getsize(args.out)
    print(f"wrote {args.out}: {len(runs)} run{'s' if len(runs) != 1 else ''} of {robot.name}, "
          f"{size / 1e6:.2f} MB; open it in a browser (it works offline)")
    return 0
