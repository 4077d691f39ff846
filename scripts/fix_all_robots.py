"""`urdfdyn audit NAME --fix-for PEER` on every fixed-base example-robot-data robot: one table.

For every fixed-base robot urdfdyn can load by name and every installed peer, the copy
(:func:`urdfdyn.audit.fixcheck.fix_copy`) is written to a temporary folder, compared with the
original as urdfdyn reads both, and audited with the peer. One Markdown row per robot and peer:
whether the copy is the same robot (else its largest relative change), the verdict of each
reading (pass / cannot: only what no file change removes is left / FAIL), and the codes left.

Usage: python scripts/fix_all_robots.py [--samples N] [--seed S] [--only NAME,NAME]
    [--peers mujoco,pybullet,drake] [--floating]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time


def main(argv: list[str] | None = None) -> int:
    """Fix, compare and audit every robot for every peer; print the table and a summary."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", default="", help="comma-separated robot names")
    parser.add_argument("--peers", default="mujoco,pybullet,drake")
    parser.add_argument("--floating", action="store_true", help="floating-base robots instead")
    args = parser.parse_args(argv)
    from urdfdyn.audit.fixcheck import fix_copy
    from urdfdyn.errors import UrdfDynError
    from urdfdyn.model.robot_names import robot_entries

    only = {x.strip() for x in args.only.split(",") if x.strip()}
    peers = [p.strip() for p in args.peers.split(",") if p.strip()]
    base = "floating" if args.floating else "fixed"
    print(f"`urdfdyn audit NAME --fix-for PEER`: the copy vs the original ({base} base, "
          f"urdfdyn's reading of both), then the copy's audit "
          f"with {args.samples} random states (seed {args.seed})\n")
    print("| robot | peer | copy vs original | as-loaded | as-intended | left on the copy |")
    print("|---|---|---|---|---|---|")
    counts: dict[str, int] = {}
    skipped: list[str] = []
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        for entry in robot_entries():
            if (only and entry.name not in only) or entry.floating != args.floating:
                continue
            if entry.urdf is None:
                skipped.append(f"{entry.name}: {' '.join(entry.note.split())}")
                continue
            for peer in peers:
                out = os.path.join(folder, f"{entry.name}.{peer}.urdf")
                try:
                    r = fix_copy(entry.name, peer, out, samples=args.samples, seed=args.seed,
                                 load_options={"floating_base": args.floating})
                except UrdfDynError as exc:
                    skipped.append(f"{entry.name} ({peer}): {str(exc).splitlines()[0][:160]}")
                    continue
                same = "same" if r.same_robot else f"different ({r.largest_change:.1e})"
                loaded, intended = r.reading_verdict("as-loaded"), r.reading_verdict("as-intended")
                left = sorted({x.finding.code + {"cannot": "", "covered": " (covered)",
                                                 "failure": " (NOT FIXED)"}[x.kind]
                               for x in r.left})
                key = "FAIL" if r.exit_code else (
                    "passes as-loaded" if loaded == "pass" else
                    "passes as-intended" if intended == "pass" else "cannot")
                counts[f"{peer}: {key}"] = counts.get(f"{peer}: {key}", 0) + 1
                if not r.same_robot:
                    counts[f"{peer}: different robot"] = counts.get(
                        f"{peer}: different robot", 0) + 1
                print(f"| {entry.name} | {peer} | {same} | {loaded} | {intended} | "
                      f"{', '.join(left) or '-'} |")
                sys.stdout.flush()
    print("\nsummary:")
    for key in sorted(counts):
        print(f"- {key}: {counts[key]}")
    if skipped:
        print(f"\nnot fixed ({len(skipped)}):")
        for line in skipped:
            print(f"- {line}")
    print(f"\n({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
