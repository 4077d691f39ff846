"""Time xacro expansions of growing size, up to and past urdfdyn's limit (MAX_XACRO_ELEMENTS).

Usage: python scripts/bench_xacro.py

Each file is a fan of nested macros (m0 makes one link with an inertial; m1..mK each call the
macro below FAN times), so the link count is FAN**K (about 5 elements created per link). Prints,
per file, the links asked for, the links expanded (or the refusal) and the wall time of
``expand_xacro``. The last rows ask for 10 million links and for 2**40 links through blocks: they
must stop near the limit, in about the time the limit itself takes.
"""

from __future__ import annotations

import pathlib
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from urdfdyn.errors import InvalidUrdf  # noqa: E402
from urdfdyn.model.limits import MAX_XACRO_ELEMENTS  # noqa: E402
from urdfdyn.model.xacro import expand_xacro  # noqa: E402

HEAD = '<?xml version="1.0"?>\n<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
LINK = ('<link name="l${p}"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>')


def fan(levels: int, width: int) -> str:
    lines = [f'<xacro:macro name="m0" params="p">{LINK}</xacro:macro>']
    for k in range(1, levels + 1):
        calls = "".join(f'<xacro:m{k - 1} p="${{p}}_{i}"/>' for i in range(width))
        lines.append(f'<xacro:macro name="m{k}" params="p">{calls}</xacro:macro>')
    lines.append(f'<xacro:m{levels} p="x"/>')
    return "\n".join(lines)


def blocks(levels: int) -> str:
    lines = ['<xacro:macro name="d0" params="*b"><xacro:insert_block name="b"/></xacro:macro>']
    for k in range(1, levels + 1):
        lines.append(f'<xacro:macro name="d{k}" params="*b"><xacro:d{k - 1}><g>'
                     '<xacro:insert_block name="b"/><xacro:insert_block name="b"/></g>'
                     f'</xacro:d{k - 1}></xacro:macro>')
    lines.append(f'<xacro:d{levels}><link name="x"/></xacro:d{levels}>')
    return "\n".join(lines)


def main() -> int:
    cases = [("fan 10^3", fan(3, 10), 10**3), ("fan 10^4", fan(4, 10), 10**4),
             ("fan 20^3", fan(3, 20), 20**3), ("fan 25^3", fan(3, 25), 25**3),
             ("fan 10^7", fan(7, 10), 10**7), ("blocks 2^40", blocks(40), 2**40)]
    print(f"MAX_XACRO_ELEMENTS = {MAX_XACRO_ELEMENTS:,}")
    print(f"{'file':<12} {'links asked':>16} {'result':>22} {'time [s]':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, body, links in cases:
            path = pathlib.Path(tmp) / "big.urdf.xacro"
            path.write_text(HEAD + body + "\n</robot>\n", encoding="utf-8")
            start = time.perf_counter()
            try:
                outcome = f"{expand_xacro(path).text.count('<link '):,} links"
            except InvalidUrdf:
                outcome = f"refused (>{MAX_XACRO_ELEMENTS:,})"
            elapsed = time.perf_counter() - start
            print(f"{name:<12} {links:>16,} {outcome:>22} {elapsed:>9.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
