#!/usr/bin/env python3
"""Regenerate the committed planar arms urdf/planar_2dof.urdf ... urdf/planar_6dof.urdf.

Usage: python scripts/emit_urdfs.py [--check]

--check exits 1 (and changes nothing) when a committed file differs from what the emitter
produces; tests/test_urdf_files.py runs the same comparison.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

from urdfdyn._util.files import atomic_write_text
from urdfdyn.model.arm import PRESETS, PlanarArm

URDF_DIR = pathlib.Path(__file__).resolve().parent.parent / "urdf"


def expected() -> dict[pathlib.Path, str]:
    """File path -> the text the emitter produces for it."""
    return {URDF_DIR / f"{name}.urdf": PlanarArm.preset(name).to_urdf() for name in PRESETS}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report stale files")
    args = parser.parse_args(argv)
    stale = []
    for path, text in expected().items():
        current = path.read_text(encoding="utf-8") if path.exists() else None
        if current == text:
            continue
        stale.append(path)
        if not args.check:
            URDF_DIR.mkdir(exist_ok=True)
            atomic_write_text(path, text)
            print(f"wrote {path.relative_to(URDF_DIR.parent)}")
    if args.check and stale:
        print("stale: " + ", ".join(str(p.name) for p in stale), file=sys.stderr)
        return 1
    if not stale:
        print("urdf/ is up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
