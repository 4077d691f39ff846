"""Benchmark the HTML export: time and size for planar_6dof at 30 fps, 10 s and 60 s; overlays.

Usage: python scripts/bench_playback.py [--repeat 3] [--fps 30] [--overlay-seconds 10]
       [--only growth|overlay]

Prints export time (best of --repeat), file size, and the size that grows with the playback:
bytes per frame and per animated node-frame (fixed part = meshcat's inlined viewer + the scene).
Then the overlay sizes: one run and four overlaid runs of the same length, for planar_2dof and
the UR5 of example-robot-data (DAE meshes; skipped if it is not installed), with each mesh file
stored once in the page (the default) and inlined once per run (``share_meshes=False``), and the
ratio four runs / one run (issue 15 asks <= 1.3 for the UR5).
Motion is synthetic (a sum of sines per joint), which is what a simulated run looks like to the
exporter: it only sees (t, q).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

import urdfdyn as ud  # noqa: E402
from urdfdyn.viz import build_frames, build_html, export_html  # noqa: E402


def motion(duration: float, nv: int, rate: float = 1000.0, phase_shift: float = 0.0):
    t = np.arange(int(duration * rate) + 1) / rate
    phase = np.linspace(0, np.pi, nv) + phase_shift
    return t, 0.8 * np.sin(1.3 * t[:, None] + phase) + 0.3 * np.sin(3.1 * t[:, None])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--overlay-seconds", type=float, default=10.0,
                        help="length of each run of the overlay sizes [s]")
    parser.add_argument("--only", choices=("growth", "overlay"))
    args = parser.parse_args()
    if args.only != "overlay":
        growth(args)
    if args.only != "growth":
        overlay_sizes(args.overlay_seconds, args.fps)
    return 0


def growth(args) -> None:
    """Export time and size of planar_6dof at 1, 10 and 60 s."""
    robot = ud.load(ROOT / "urdf" / "planar_6dof.urdf")
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for duration in (1.0, 10.0, 60.0):
            traj = motion(duration, robot.nv)
            path = os.path.join(folder, f"run{duration:g}.html")
            times = [_timed(lambda traj=traj, path=path: export_html(robot, traj, path,
                                                                   fps=args.fps))
                     for _ in range(args.repeat)]
            best = min(times)
            if duration == 1.0:
                print(f"first export (imports of meshcat included): {times[0]:.3f} s")
            frames = build_frames(robot, traj, fps=args.fps)
            flat = frames.transforms.reshape(len(frames.times), len(frames.node_paths), -1)
            moving = int(sum(np.ptp(flat[:, n], axis=0).max() > 1e-12
                             for n in range(flat.shape[1])))
            rows.append((duration, len(frames.times), moving, os.path.getsize(path), best))
    print(f"planar_6dof, {args.fps:g} fps, record rate 1 kHz, best of {args.repeat}")
    print(f"{'duration':>8} {'frames':>6} {'nodes':>5} {'bytes':>10} {'MB':>6} {'export s':>8}")
    for d, f, n, size, t in rows:
        print(f"{d:8.0f} {f:6d} {n:5d} {size:10d} {size / 1e6:6.2f} {t:8.3f}")
    (_, f1, n1, s1, _), (_, f2, _, s2, _) = rows[1], rows[2]
    per_frame = (s2 - s1) / (f2 - f1)
    print(f"growth 10 s -> 60 s: {per_frame:.0f} bytes per frame, "
          f"{per_frame / n1:.1f} bytes per animated node per frame "
          f"(position + quaternion as float32 msgpack, base64 in the page)")
    print(f"fixed part (viewer JS + scene): ~{s1 - per_frame * f1:.0f} bytes")


def _ur5():
    try:
        import example_robot_data
    except ImportError:
        return None
    rel = "ur_description/urdf/ur5_robot.urdf"
    urdf = pathlib.Path(example_robot_data.getModelPath(rel)) / rel
    return ud.load(urdf, package_dirs=[str(urdf.parents[2].parent.parent)])


def overlay_sizes(duration: float, fps: float) -> None:
    """Page bytes of one run and of four overlaid runs (same length), meshes shared or not."""
    robots = [("planar_2dof", ud.load(ROOT / "urdf" / "planar_2dof.urdf")), ("ur5", _ur5())]
    print(f"\noverlays: runs of {duration:g} s at {fps:g} fps, legend and traces on")
    print(f"{'robot':>12} {'runs':>4} {'shared MB':>9} {'inline MB':>9} {'x one run':>9}")
    for name, robot in robots:
        if robot is None:
            print(f"{name:>12}  skipped: example-robot-data is not installed")
            continue
        one = None
        for count in (1, 4):
            runs = {f"run{i}": motion(duration, robot.nv, phase_shift=i) for i in range(count)}
            frames = build_frames(robot, runs, fps=fps)
            shared = len(build_html(robot, frames).encode("utf-8"))
            inline = len(build_html(robot, frames, share_meshes=False).encode("utf-8"))
            one = one or shared
            print(f"{name:>12} {count:4d} {shared / 1e6:9.2f} {inline / 1e6:9.2f} "
                  f"{shared / one:9.3f}")


def _timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


if __name__ == "__main__":
    sys.exit(main())
