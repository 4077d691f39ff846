"""``urdfdyn play``: saved trajectories (.npz) -> one HTML file and/or a live meshcat viewer."""

from __future__ import annotations

import os
import sys

from ._model_options import add_model_options, model_options


def register(sub) -> None:
    """Add the ``play`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser("play", help="play saved trajectories in the browser (meshcat)",
                       description="Play one or more trajectories saved by `urdfdyn simulate -o "
                                   "run.npz`: --html writes one self-contained HTML file (opens "
                                   "offline, plays in real time, loops); --live starts a meshcat "
                                   "server on 127.0.0.1 and prints its URL (Ctrl-C stops it); "
                                   "--mp4/--gif record a video, each frame drawn by headless "
                                   "Chromium (pip install \"urdfdyn[video]\"). "
                                   "Several files are overlaid, one colour each; a batch "
                                   "file (simulate --samples) overlays its first --max-runs "
                                   "runs.")
    p.add_argument("trajectories", nargs="+", metavar="RUN.npz", help="saved trajectories")
    p.add_argument("--urdf", help="robot URDF (default: the one recorded in the first "
                                  "trajectory's metadata; its base, floating or fixed, too, "
                                  "unless --floating-base or --fixed-base is given)")
    add_model_options(p)
    p.add_argument("--html", metavar="PATH", help="write a self-contained HTML playback")
    p.add_argument("--live", action="store_true", help="serve a live viewer on 127.0.0.1")
    p.add_argument("--open", action="store_true", help="with --live, open the default browser")
    p.add_argument("--mp4", metavar="PATH", help="record an MP4 video (H.264) of the playback")
    p.add_argument("--gif", metavar="PATH", help="record a looping GIF of the playback")
    p.add_argument("--width", type=int, default=960, help="video width [px] (default 960)")
    p.add_argument("--height", type=int, default=540, help="video height [px] (default 540)")
    p.add_argument("--fps", type=float, default=30.0,
                   help="frames per second of the playback and of a video (default 30)")
    p.add_argument("--max-frames", type=int, default=None, metavar="N",
                   help="most frames of the playback (default 100000: 55 min at 30 fps; the "
                        "animation is also bounded to 128 MiB); lower --fps for long runs")
    p.add_argument("--title", help="legend title")
    p.add_argument("--allow-outside-meshes", action="store_true",
                   help="read mesh files outside the URDF's folder and the --package-dir "
                        "folders (refused by default)")
    p.add_argument("--max-runs", type=int, default=20, metavar="K",
                   help="of a batch file (urdfdyn simulate --samples -o runs.npz), overlay its "
                        "first K runs (default 20; a note says how many were left out)")
    p.add_argument("--plot", metavar="PNG", help="of a batch file: plot the spread of its runs "
                                                 "(median and 5-95 %% band per joint)")
    p.add_argument("--ee-frame", help="frame whose path is traced (default: tip, or the end "
                                      "of the kinematic chain)")
    p.set_defaults(run=run)


def load_trajectory(path: str):
    """Read a ``.npz`` written by ``Trajectory.save`` or ``TrajectoryBatch.save``.

    InvalidTrajectory names a bad file.
    """
    from ..sim.trajectory import Trajectory
    from ..sim.trajectory_batch import TrajectoryBatch, is_batch_file
    if is_batch_file(path):
        return TrajectoryBatch.load(path)
    return Trajectory.load(path)


def _expand(names, loaded, max_runs: int) -> tuple[dict, list[str]]:
    """Runs to overlay, name -> Trajectory (a batch: its first ``max_runs``), and notes."""
    from ..sim.trajectory_batch import TrajectoryBatch
    runs, notes = {}, []
    for name, item in zip(names, loaded, strict=True):
        if not isinstance(item, TrajectoryBatch):
            runs[name] = item
            continue
        shown = min(len(item), max_runs)
        for i in range(shown):
            runs[f"{name}_run{i}"] = item[i]
        if shown < len(item):
            notes.append(f"note: {name} holds {len(item)} runs; showing the first {shown} "
                         "(--max-runs)")
    return runs, notes


def _names(paths) -> list:
    names = []
    for path in paths:
        stem = os.path.splitext(os.path.basename(path))[0] or "run"
        name, i = stem, 2
        while name in names:
            name, i = f"{stem}_{i}", i + 1
        names.append(name)
    return names


def _robot_for(args, trajectories):
    from ..errors import InvalidInput
    from ..model.robot import load
    from ..model.robot_names import is_robot_name

    urdf = args.urdf
    first = args.trajectories[0]
    options = model_options(args)
    package_dirs = options.pop("package_dirs")
    recorded_base = (getattr(trajectories[0], "metadata", None) or {}).get("floating_base")
    if "floating_base" not in options and isinstance(recorded_base, bool):
        options["floating_base"] = recorded_base   # the base the run had, unless told
    run_meta = getattr(trajectories[0], "metadata", None) or {}
    if run_meta.get("xacro") is True and urdf is None:   # the recorded file, expanded alike
        options.setdefault("xacro", True)
        if "xacro_args" not in options and run_meta.get("xacro_args"):
            options["xacro_args"] = list(run_meta["xacro_args"])
    recorded_mimic = run_meta.get("mimic")
    if "mimic" not in options and recorded_mimic is not None:
        options["mimic"] = recorded_mimic   # as simulated (load() refuses a value not a choice)
    if urdf is None:
        meta = getattr(trajectories[0], "metadata", None) or {}
        recorded = meta.get("urdf")
        if not recorded:
            raise InvalidInput(f"{first} does not record its URDF; pass --urdf PATH")
        candidates = [recorded, os.path.join(os.path.dirname(os.path.abspath(first)), recorded)]
        urdf = next((c for c in candidates if os.path.isfile(c)), None)
        source = meta.get("source")
        if urdf is None and isinstance(source, str) and is_robot_name(source):
            urdf = source          # simulated by example-robot-data name: load it by name
        if urdf is None:
            raise InvalidInput(f"{first} was simulated with {recorded}, which is not found "
                               "from here; pass --urdf PATH")
        package_dirs += [d for d in meta.get("package_dirs") or [] if os.path.isdir(d)]
    robot = load(urdf, package_dirs=package_dirs or None,
                 allow_outside_meshes=args.allow_outside_meshes, **options)
    from ._play_urdf import refusal, warning
    for path, traj in zip(args.trajectories, trajectories, strict=True):
        sha = (getattr(traj, "metadata", None) or {}).get("urdf_sha256")
        if sha and sha != robot.sha256:
            if args.urdf is None:
                raise InvalidInput(refusal(path, urdf, len(args.trajectories)), path=path)
            print(warning(traj, path, robot, urdf), file=sys.stderr)
    return robot


def _recorded_as(meta) -> str:
    """How a run was recorded, from its metadata: base and mimic joints."""
    base = meta.get("floating_base")
    parts = [] if not isinstance(base, bool) else [
        f"with a {'floating' if base else 'fixed'} base (floating_base: {str(base).lower()})"]
    if isinstance(meta.get("mimic"), str):
        parts.append(f"mimic {meta['mimic']!r}")
    return " and ".join(parts)


def _flags_to_drop(args, meta) -> list[str]:
    """The base and mimic flags given to play that differ from the recording's metadata."""
    options = model_options(args)
    drop = []
    base = meta.get("floating_base")
    if "floating_base" in options and isinstance(base, bool) and options["floating_base"] != base:
        drop.append("--floating-base" if options["floating_base"] else "--fixed-base")
    mimic = meta.get("mimic")
    if "mimic" in options and isinstance(mimic, str) and options["mimic"] != mimic:
        drop.append(f"--mimic {options['mimic']}")
    return drop


def _check_fits(args, path, traj, robot) -> None:
    """Refuse a run that does not fit the loaded robot, saying why.

    Its velocities per sample differ from the robot's (the message says how the run was
    recorded and which base or mimic flag to drop), or a configuration sample has a quaternion
    or (cos, sin) pair that is not unit (the message names the file, the sample and the joint).
    """
    from ..errors import InvalidInput
    meta = getattr(traj, "metadata", None) or {}
    nv = traj.q.shape[1]
    if nv != robot.nv:
        drop = _flags_to_drop(args, meta)
        how = _recorded_as(meta)
        told = (f"; drop {' and '.join(drop)} (play reloads the robot as it was recorded)"
                if drop else "; pass the --urdf and flags it was simulated with")
        raise InvalidInput(f"{path}: recorded {how + ', ' if how else ''}{nv} velocities per "
                           f"sample, but {robot.name} as loaded here has {robot.nv}{told}",
                           path=path)
    config = getattr(traj, "configuration", None)
    if config is not None and robot.nq != robot.nv and config.shape[1] == robot.nq:
        from ..sim.configuration_space import non_unit_sample
        fault = non_unit_sample(robot.model, config)
        if fault is not None:
            sample, joint, what, error = fault
            raise InvalidInput(f"{path}: the configuration at sample {sample} (t = "
                               f"{traj.t[sample]:g} s) has a {what} of joint {joint!r} that is "
                               f"not unit (| |u| - 1 | = {error:.3g} > 1e-06): a damaged or "
                               "edited recording", path=path, joint=joint)


def run(args) -> int:
    """Run ``urdfdyn play``; returns the exit code."""
    from .._util.files import check_outputs
    from ..errors import InvalidInput
    from ..viz import export_html, play

    videos = [(flag, path) for flag, path in (("--mp4", args.mp4), ("--gif", args.gif)) if path]
    if not args.html and not args.live and not args.plot and not videos:
        raise InvalidInput("give --html PATH, --live, --mp4 PATH, --gif PATH, --plot PNG (a "
                           "batch file), or several")
    if args.max_runs < 1:
        raise InvalidInput(f"--max-runs must be >= 1, got {args.max_runs}")
    if not (args.fps > 0):
        raise InvalidInput(f"--fps must be > 0, got {args.fps}")
    outputs = [("--html", args.html), ("--plot", args.plot), *videos]
    inputs = [("a trajectory", p) for p in args.trajectories] + [("the URDF", args.urdf)]
    check_outputs(outputs, inputs)     # before any work
    if videos:
        _check_video(args, videos)
    from ..viz.frames import MAX_FRAMES
    max_frames = MAX_FRAMES if args.max_frames is None else args.max_frames
    if max_frames < 1:
        raise InvalidInput(f"--max-frames must be >= 1, got {max_frames}")
    trajectories = [load_trajectory(p) for p in args.trajectories]
    if args.plot:
        _plot_batches(args, trajectories)
        if not args.html and not args.live and not videos:
            return 0
    robot = _robot_for(args, trajectories)
    for path, traj in zip(args.trajectories, trajectories, strict=True):
        _check_fits(args, path, traj[0] if hasattr(traj, "status") else traj, robot)
    meshes = [(f"the mesh {g.name!r}", g.meshPath) for g in
              (robot.visual_model.geometryObjects if robot.visual_model is not None else [])
              if g.meshPath and os.path.isfile(g.meshPath)]
    check_outputs(outputs, [("the URDF", robot.urdf.path)] + meshes)
    runs, notes = _expand(_names(args.trajectories), trajectories, args.max_runs)
    for note in notes:
        print(note)
    if args.html:
        export_html(robot, runs, args.html, fps=args.fps, title=args.title,
                    ee_frame=args.ee_frame, max_frames=max_frames)
        print(f"wrote {args.html}: {_what(runs)} of {robot.name}, open it in a browser")
    for flag, path in videos:
        _record(args, robot, runs, flag[2:], path, max_frames)
    if args.live:
        viewer = play(robot, runs, fps=args.fps, open_browser=args.open,
                      ee_frame=args.ee_frame, max_frames=max_frames)
        with viewer:
            print(f"meshcat viewer: {viewer.url}  (Ctrl-C to stop)", flush=True)
            try:
                viewer.wait()
            except KeyboardInterrupt:
                print("stopped", file=sys.stderr)
        if viewer.error is not None:
            raise InvalidInput(f"the live viewer stopped: {viewer.error}")
    return 0


def _check_video(args, videos) -> None:
    """Before any work: the video's format and size, its encoder, Playwright and Chromium."""
    from ..errors import InvalidInput
    from ..viz._chromium import require_browser
    from ..viz.video import check_size, require_encoder, video_format
    for flag, path in videos:
        kind = video_format(path, flag[2:])
        ext = os.path.splitext(path)[1].lower()
        if ext in (".mp4", ".gif") and ext != f".{kind}":
            raise InvalidInput(f"{flag} {path}: the name ends in {ext} but {flag} writes "
                               f"{kind.upper()}; use {flag} {os.path.splitext(path)[0]}.{kind}"
                               f" (or --{ext[1:]} {path})")
        check_size((args.width, args.height), kind)
        require_encoder(kind)
    require_browser()


def _record(args, robot, runs, kind: str, path: str, max_frames: int) -> None:
    """``--mp4``/``--gif`` (``kind`` "mp4"/"gif"): record the video, a bar on a terminal."""
    from ..viz.video import record_video
    from ._options import Progress
    with Progress(unit="frame", description=f"recording {os.path.basename(path)}") as bar:
        record_video(robot, runs, path, fps=args.fps, size=(args.width, args.height),
                     format=kind, title=args.title, ee_frame=args.ee_frame,
                     max_frames=max_frames, progress=bar)
    print(f"wrote {path}: {kind.upper()}, {args.width}x{args.height} px at {args.fps:g} fps, "
          f"{_what(runs)} of {robot.name}")


def _what(runs) -> str:
    """``the trajectory`` for one run, ``an overlay of K runs`` for several."""
    return "the trajectory" if len(runs) == 1 else f"an overlay of {len(runs)} runs"


def _plot_batches(args, loaded) -> None:
    """``--plot``: the spread of the (one) batch file given."""
    from ..errors import InvalidInput
    from ..sim.trajectory_batch import TrajectoryBatch
    from ..viz.batch_plots import plot_batch
    batches = [b for b in loaded if isinstance(b, TrajectoryBatch)]
    if len(batches) != 1 or len(loaded) != 1:
        raise InvalidInput("--plot plots the spread of one batch file (urdfdyn simulate "
                           "--samples B -o runs.npz); give that file alone")
    plot_batch(batches[0], args.plot, title=args.title)
    print(f"wrote {args.plot}: the spread of {len(batches[0])} runs")
