"""Benchmark the HTML export: time and size for planar_6dof at 30 fps, 10 s and 60 s.

Usage: python scripts/bench_playback.py [--repeat 3]

Prints export time (best of --repeat), file size, and the size that grows with the playback:
bytes per frame and per animated node-frame (fixed part = meshcat's inlined viewer + the scene).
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
from urdfdyn.viz import build_frames, export_html  # noqa: E402


def motion(duration: float, nv: int, rate: float = 1000.0):
    t = np.arange(int(duration * rate) + 1) / rate
    phase = np.linspace(0, np.pi, nv)
    return t, 0.8 * np.sin(1.3 * t[:, None] + phase) + 0.3 * np.sin(3.1 * t[:, None])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fps", type=float, default=30.0)
    args = parser.parse_args()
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
    return 0


def _timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


if __name__ == "__main__":
    sys.exit(main())
