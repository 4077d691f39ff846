"""``urdfdyn simulate``: run a URDF forward in time with a controller; save, plot, audit."""

from __future__ import annotations

import sys

from ..engines.registry import engine_help
from ._model_options import add_model_options, model_options


def _gain_help(which: str) -> str:
    from ..sim.controller_registry import CONTROLLERS
    return ", ".join(f"{getattr(e, which):g} for {name}" for name, e in CONTROLLERS.items()
                     if getattr(e, which) is not None)


def register(sub) -> None:
    """Add the ``simulate`` subcommand to the CLI's subparsers ``sub``."""
    p = sub.add_parser(
        "simulate", help="simulate a URDF with a controller",
        description="Simulate a robot from (q0, dq0) and print energy and torque audits. "
                    "Vectors are comma lists (one number per joint). Exit 0 ok, 1 the run "
                    "diverged, 2 bad input. --samples B (or --initial-states FILE) runs a "
                    "batch of initial states at once and prints the spread of outcomes (exit 1 "
                    "when any run diverged).")
    p.add_argument("urdf", metavar="URDF", help="URDF file or example-robot-data name "
                                               "(urdfdyn robots lists them)")
    add_model_options(p)
    p.add_argument("--q0", help="initial joint angles [rad] (default: zeros, moved inside the "
                                "joint limits where zero is outside them). A floating base "
                                "takes either nv numbers, its first six the tangent vector of "
                                "pin.integrate from the neutral pose (position + rotation "
                                "vector only when the rotation is 0), or Pinocchio's nq "
                                "numbers: x, y, z [m], quaternion qx, qy, qz, qw, then the "
                                "joints")
    p.add_argument("--dq0", help="initial joint velocities [rad/s] (default: zeros); a floating "
                                 "base's first six are its velocity in its own frame: vx, vy, vz "
                                 "[m/s], wx, wy, wz [rad/s]")
    p.add_argument("--gravity", metavar="G", help="gravity [m/s²], magnitude along -z (default "
                                                  "9.81; 0: a floating base floats freely)")
    p.add_argument("--duration", default="5", help="simulated time [s] (default 5)")
    p.add_argument("--dt", default="1e-3", help="time step [s] (default 1e-3)")
    from ..sim.controller_registry import CONTROLLERS
    p.add_argument("--integrator", default="semi-implicit-euler",
                   help="explicit-euler, semi-implicit-euler (default), rk4, implicit-midpoint")
    p.add_argument("--engine", default="pinocchio",
                   help=f"{engine_help()} (default pinocchio)")
    p.add_argument("--controller", default="zero", help=f"{', '.join(CONTROLLERS)} (default zero)")
    p.add_argument("--target", help="target angles [rad] for pd / computed-torque")
    p.add_argument("--ramp", help="computed-torque: seconds of the min-jerk path from q0 to "
                                  "target (default: half the duration)")
    p.add_argument("--kp", help="proportional gain, one number or a comma list "
                                f"(default {_gain_help('kp')})")
    p.add_argument("--kd", help=f"derivative gain (default {_gain_help('kd')})")
    p.add_argument("--torque-limits", default="urdf",
                   help="urdf (default: the URDF's effort limits), none, or a comma list [N·m] "
                        "(one number for all; on a floating base one per actuated joint, "
                        "or nv with the base's six first)")
    p.add_argument("--damping", action="store_true",
                   help="apply the URDF's <dynamics> damping and friction")
    p.add_argument("--record-every", default="1", help="record every k-th step (default 1)")
    p.add_argument("-o", "--output", metavar="NPZ", help="write the trajectory (.npz)")
    p.add_argument("--plot", metavar="PNG", help="plot angles, velocities and torques (PNG); "
                                                 "the energy plot goes next to it")
    p.add_argument("--csv", metavar="CSV", help="write the trajectory as CSV")
    p.add_argument("--html", metavar="HTML", help="write a self-contained playback page "
                                                  "(meshcat, opens offline)")
    p.add_argument("--fps", default="30", help="playback frame rate for --html (default 30)")
    p.add_argument("--allow-outside-meshes", action="store_true",
                   help="with --html, read mesh files outside the URDF's folder and the "
                        "--package-dir folders (refused by default)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    from ._batch_options import add_batch_options
    add_batch_options(p)
    p.set_defaults(run=run)


def _number(text, what, kind=float):
    from ..errors import InvalidInput
    try:
        return kind(text)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must be a number, got {text!r}") from None


def _vector(text, n, what, *, allow_scalar=False):
    import numpy as np

    from ..errors import InvalidInput
    if text is None:
        return None
    try:
        values = [float(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise InvalidInput(f"{what} must be a comma list of numbers, got {text!r}") from None
    if n is None:   # any length: the caller checks it
        return np.array(values)
    if allow_scalar and len(values) == 1:
        return np.full(n, values[0])
    if len(values) != n:
        raise InvalidInput(f"{what} needs {n} numbers (one per joint), got {len(values)}")
    return np.array(values)


def _q0(text, robot, n):
    """``--q0``: n joint angles, or for a non-vector robot also Pinocchio's nq configuration."""
    from ..errors import InvalidInput
    nq = int(robot.nq)
    if text is None or robot.is_fixed_base or nq == n:
        return _vector(text, n, "--q0")
    values = _vector(text, None, "--q0")
    if len(values) not in (n, nq):
        raise InvalidInput(f"--q0 needs {n} numbers (joint angles; the base's six the tangent "
                           f"vector from its neutral pose) or {nq} (Pinocchio's configuration: "
                           f"x, y, z, qx, qy, qz, qw, then the joints) for {robot.name}, got "
                           f"{len(values)}")
    if len(values) == nq:   # unit quaternion checked (within 1e-6), never normalised
        from ..model.configuration import as_configuration
        return as_configuration(robot, values, name="--q0")
    return values


def _torque_limits(text, robot, n):
    """``--torque-limits``: ``"urdf"``, ``None`` or limits (n,) [N·m].

    A floating base may take one number per actuated joint (n − 6): its six base entries are
    then unlimited (nothing actuates them, the controller's torque there is 0).
    """
    import numpy as np

    from ..errors import InvalidInput
    lim = text.strip().lower()
    if lim in ("none", "urdf"):
        return None if lim == "none" else "urdf"
    if not robot.floating_base:
        return _vector(lim, n, "--torque-limits", allow_scalar=True)
    values = _vector(lim, None, "--torque-limits")
    if len(values) == 1:
        return np.full(n, values[0])
    if len(values) == n - 6:
        return np.concatenate([np.full(6, np.inf), values])
    if len(values) != n:
        raise InvalidInput(f"--torque-limits needs {n - 6} numbers (one per actuated joint) or "
                           f"{n} (the floating base's six first, unactuated) for {robot.name}, "
                           f"got {len(values)}")
    return values


def _controller(args, engine, q0, n, duration):
    """The ``--controller`` from the registry, and its target [rad] (or ``None``)."""
    from ..errors import InvalidInput
    from ..sim.controller_registry import CONTROLLERS, make_controller

    kind = args.controller.strip().lower().replace("_", "-")
    if kind not in CONTROLLERS:
        raise InvalidInput(f"unknown controller {args.controller!r}; choose one of: "
                           f"{', '.join(CONTROLLERS)}")
    entry = CONTROLLERS[kind]
    if not entry.needs_target:   # options of the laws with a target are not read
        return make_controller(kind, engine, q0=q0), None
    target = _vector(args.target, n, "--target")
    if target is None:
        raise InvalidInput(f"--controller {kind} needs --target (one angle per joint)")
    kp = _vector(args.kp, n, "--kp", allow_scalar=True)
    kd = _vector(args.kd, n, "--kd", allow_scalar=True)
    ramp = duration / 2 if args.ramp is None else _number(args.ramp, "--ramp")
    return make_controller(kind, engine, q0=q0, target=target, kp=kp, kd=kd, ramp=ramp), target


GRAVITY_ENGINES = ("pinocchio", "tree")
"""Engines built with another gravity (``--gravity``); the planar ones read it from their arm."""


def _gravity_option(args) -> dict:
    """``{"gravity": G}`` for :func:`build_engine` when ``--gravity`` is given, else ``{}``."""
    from ..errors import InvalidInput
    if args.gravity is None:
        return {}
    g = _number(args.gravity, "--gravity")
    if not (g >= 0 and g < float("inf")):
        raise InvalidInput(f"--gravity is a magnitude along -z [m/s²], >= 0 and finite; got "
                           f"{args.gravity}")
    if args.engine not in GRAVITY_ENGINES:
        if g == 9.81:
            return {}
        raise InvalidInput(f"--gravity {g:g} needs --engine {' or '.join(GRAVITY_ENGINES)} "
                           f"(engine {args.engine!r} takes its gravity from its own model)")
    return {"gravity": g}


def _refuse_base_controller(args, robot) -> None:
    """A controller on a floating base: refused (nothing actuates or holds the base)."""
    from ..errors import InvalidInput
    kind = args.controller.strip().lower().replace("_", "-")
    if robot.floating_base and kind != "zero":
        raise InvalidInput(f"--controller {kind} drives the joints against the base, but "
                           f"{robot.name} has a floating base that nothing holds (no contacts, "
                           "no actuator on the base: it would fall or spin away); weld the root "
                           "with --fixed-base, or use --controller zero", joint="root_joint")


def _warning_lines(warnings, floating: bool = False) -> tuple[list[str], list[str]]:
    """The run's sanity warnings: lines of the summary (stdout) and one line each for stderr."""
    if not warnings:
        what = "energy, momentum" if floating else "energy"
        return [f"sanity: no warnings ({what}, step, position and velocity limits)"], []
    summary = [f"sanity warnings ({len(warnings)}):"]
    summary += [f"  {warning.kind}: {warning.message}" for warning in warnings]
    return summary, [f"urdfdyn simulate: warning: {warning.message}" for warning in warnings]


def _final_lines(traj, robot, n) -> list[str]:
    """The final state: joint values, and a floating base's position and quaternion."""
    units = traj.metadata.get("joint_units") or ["rad"] * n
    values = list(zip(traj.q[-1], units, strict=True))
    if not (robot.floating_base and traj.configuration is not None):
        return ["final q: " + ", ".join(f"{x:.6g} {u}" for x, u in values)]
    joints = ", ".join(f"{x:.6g} {u}" for x, u in values[6:]) or "none (one free body)"
    base = traj.configuration[-1]
    return [f"final q (joints only; the base on the next line): {joints}",
            f"final base: position {base[0]:.6g}, {base[1]:.6g}, {base[2]:.6g} m; "
            f"quaternion (x, y, z, w) {base[3]:.6g}, {base[4]:.6g}, {base[5]:.6g}, "
            f"{base[6]:.6g}"]


def run(args) -> int:
    """Run ``urdfdyn simulate``; returns the exit code (1 when the run diverged)."""
    import os

    import numpy as np

    from .._util.files import check_outputs
    from ..engines.registry import build_engine
    from ..errors import SimulationDiverged
    from ..model.robot import load
    from ..sim.integrators import get_integrator
    from ..sim.sanity import run_warnings
    from ..sim.simulator import simulate
    from ..viz.plots import plot_energy, plot_trajectory

    energy_png = None
    if args.plot:
        root, ext = os.path.splitext(args.plot)
        energy_png = f"{root}_energy{ext or '.png'}"
    outputs = [("-o", args.output), ("--plot", args.plot),
               ("--plot's energy plot", energy_png), ("--csv", args.csv), ("--html", args.html)]
    source = args.urdf if os.path.exists(args.urdf) else None
    check_outputs(outputs, [("the URDF", source)])   # now, not after a long run
    duration = _number(args.duration, "--duration")
    fps = _number(args.fps, "--fps")
    if not fps > 0:
        from ..errors import InvalidInput
        raise InvalidInput(f"--fps must be > 0, got {args.fps}")
    dt = _number(args.dt, "--dt")
    record_every = _number(args.record_every, "--record-every", int)
    integrator = get_integrator(args.integrator)   # unknown name -> InvalidInput (exit 2)
    # meshes are loaded only for the playback page
    robot = load(args.urdf, geometry=bool(args.html),
                 allow_outside_meshes=args.allow_outside_meshes, **model_options(args))
    meshes = [(f"the mesh {g.name!r}", g.meshPath) for g in
              (robot.visual_model.geometryObjects if robot.visual_model is not None else [])
              if g.meshPath and os.path.isfile(g.meshPath)]
    check_outputs(outputs, [("the URDF", robot.urdf.path)] + meshes)   # a robot name's file
    from ._options import Progress, report_auto_choice, warn_lint_errors
    warn_lint_errors(robot, "simulate")
    report_auto_choice(args.engine, robot, "simulate")
    from ._batch_options import thread_option
    engine = build_engine(args.engine, robot, **_gravity_option(args), **thread_option(args))
    n = engine.n_dof
    _refuse_base_controller(args, robot)
    q0 = _q0(args.q0, robot, n)
    lines: list[str] = []   # printed once every output file is written
    if q0 is None:  # zeros, moved inside the joint limits where zero is outside them
        q0 = np.clip(np.zeros(n), *engine.limits().position)
        moved = [f"{name} = {x:g}"
                 for name, x in zip(engine.joint_names, q0, strict=True) if x != 0]
        if moved:
            lines.append("--q0 not given: zeros, except inside the joint limits "
                         + ", ".join(moved) + " rad")
    dq0 = _vector(args.dq0, n, "--dq0")
    if robot.floating_base and getattr(engine, "gravity", None) == 0 and dq0 is None:
        lines.append("note: nothing will move in this run: a floating base without gravity "
                     "that starts at rest (no --dq0) and gets no torque stays where it is; give "
                     "--dq0 (the base's vx, vy, vz, wx, wy, wz first) to make it tumble")
    controller, target = _controller(args, engine, q0, n, duration)
    torque_limits = _torque_limits(args.torque_limits, robot, n)
    progress = Progress(not args.quiet)
    from ..model.xacro import wants_xacro
    from_xacro = os.path.isfile(args.urdf) and wants_xacro(args.urdf, args.xacro or None,
                                                           args.xacro_arg)
    # the file play reloads: a xacro file itself (its expanded text has no file of its own)
    urdf_file = args.urdf if from_xacro else robot.urdf.path
    meta = {"urdf": os.path.abspath(urdf_file) if urdf_file else args.urdf, "xacro": from_xacro,
            "source": args.urdf, "package_dirs": [os.path.abspath(d) for d in
                                                  args.package_dir or []],
            "urdf_sha256": robot.sha256, "robot": robot.name, "mimic": robot.mimic,
            "xacro_args": list(getattr(args, "xacro_arg", None) or [])}
    from ..sim.momentum import known_gravity
    if robot.floating_base and known_gravity(engine) is None and ":" in args.engine:
        # a user's engine that keeps no gravity: judged with the one urdfdyn describes to it
        # (and checks it against), as --gravity may not change it
        from ..engines.description import RobotDescription
        meta["gravity"] = RobotDescription.__dataclass_fields__["gravity"].default
        lines.append(f"note: {engine.name} keeps no gravity; its momentum is judged with "
                     f"g = {meta['gravity']:g} m/s², the gravity of the description urdfdyn "
                     "gives user engines")
    from ._simulate_batch import run_batch, wants_batch
    if wants_batch(args):   # a Monte-Carlo batch: its own summary and outputs
        ramp = duration / 2 if args.ramp is None else _number(args.ramp, "--ramp")
        return run_batch(args, robot, engine, q0, dq0, dict(
            duration=duration, dt=dt, integrator=integrator, record_every=record_every,
            torque_limits=torque_limits, damping=bool(args.damping) or None, metadata=meta,
            target=target, kp=_vector(args.kp, n, "--kp", allow_scalar=True),
            kd=_vector(args.kd, n, "--kd", allow_scalar=True), ramp=ramp), lines)
    try:
        traj = simulate(engine, q0, dq0, duration, dt, controller=controller,
                        integrator=integrator, record_every=record_every,
                        torque_limits=torque_limits, damping=bool(args.damping) or None,
                        progress=progress, metadata=meta, robot=robot)
    except SimulationDiverged as exc:
        progress.close()
        partial = bool(args.output and exc.trajectory is not None)
        if partial:
            exc.trajectory.save(args.output)   # the file first, then the words
        print(f"urdfdyn simulate: {exc} (smaller --dt, or check the model: urdfdyn inspect "
              f"{args.urdf})", file=sys.stderr)
        if partial:
            print(f"urdfdyn simulate: partial trajectory written to {args.output}",
                  file=sys.stderr)
        if lines:
            print("\n".join(lines))
        return 1
    progress.close()
    simulated = traj.metadata["steps"] * dt
    if abs(simulated - duration) > 1e-9 * duration:
        lines.append(f"note: --duration {duration:g} s is not a whole number of --dt {dt:g} s "
                     f"steps; ran {traj.metadata['steps']} steps = {simulated:g} s")
    energy, torques = traj.energy_audit(), traj.torque_audit()
    joints = f"{n - 6} joint{'' if n == 7 else 's'}"
    size = f"{n} velocities: the base's 6, {joints}" if robot.floating_base else f"{n} joints"
    lines.append(f"simulated {robot.name} ({size}) for {traj.t[-1] - traj.t[0]:g} s: "
                 f"{traj.metadata['steps']} steps of {dt:g} s, {integrator.name}, "
                 f"{engine.name} engine, {traj.metadata['controller']}")
    lines += _final_lines(traj, robot, n)
    if target is not None:
        lines.append(f"final tracking error |q* - q|: {np.linalg.norm(target - traj.q[-1]):.3e}"
                     " rad")
    lines.append(energy.to_text())
    momentum = traj.momentum_audit()
    if momentum is not None:
        lines.append(momentum.to_text())
    lines.append(torques.to_text())
    summary, warned = _warning_lines(run_warnings(traj, duration), momentum is not None)
    lines += summary
    # every output file is written before anything is printed: a reader that stops early
    # (`| head -1`) never costs a file
    for path, write in ((args.output, traj.save), (args.csv, traj.to_csv)):
        if path:
            write(path)
            lines.append(f"wrote {path}")
    if args.plot:
        plot_trajectory(traj, args.plot)
        plot_energy(traj, energy_png)
        lines.append(f"wrote {args.plot}, {energy_png}")
    if args.html:
        from ..viz import export_html
        export_html(robot, traj, args.html, fps=fps)
        lines.append(f"wrote {args.html}")
    print("\n".join(lines))
    for line in warned:
        print(line, file=sys.stderr)
    return 0
