"""Wall time of whole ``urdfdyn`` processes against ``python -c "import numpy, pinocchio"``.

Usage: python scripts/bench_startup.py [--repeats N] [--imports] [--no-bytecode] [--src DIR]
       [--update-readme]

Each command runs as a fresh process (``python -m urdfdyn ...`` with this tree's ``src`` on
``PYTHONPATH``, in a scratch folder), the commands interleaved round-robin ``N`` times (default 10)
so that a busy moment of the shared machine hits all of them alike; the table gives each
command's median and its ratio to the median of the baseline (the import of numpy and Pinocchio,
which every command that computes needs). Issue 12's target: ``check urdf/planar_6dof.urdf``
<= 2 x the baseline.

Bytecode: every process writes and reads its compiled modules in one scratch cache
(``PYTHONPYCACHEPREFIX``), as an installed package has them (pip compiles at install); the
warm-up round fills it. ``--no-bytecode`` runs with ``PYTHONDONTWRITEBYTECODE=1`` instead, so that
every module without a ``.pyc`` beside it (this tree's ``src``) is compiled anew in every process.

``--update-readme`` writes the table between the ``<!-- startup:start -->`` /
``<!-- startup:end -->`` markers of README.md (its Performance section).

``--imports`` also runs every command once under ``python -X importtime`` and prints, per
command, which heavy optional packages it imported (none is wanted where the command does not
need it) and the ten top-level imports that took longest (cumulative [ms]).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANAR = str(ROOT / "urdf" / "planar_6dof.urdf")
BASELINE = "import numpy, pinocchio"
START, END = "<!-- startup:start -->", "<!-- startup:end -->"
HEAVY = ("yourdfpy", "trimesh", "networkx", "scipy", "matplotlib", "meshcat", "tqdm", "xacro",
         "example_robot_data", "numba", "dask")
"""Optional heavy packages: each should be imported only by the commands that need it."""

COMMANDS: list[tuple[str, list[str]]] = [
    ('python -c "import numpy, pinocchio"', ["-c", BASELINE]),
    ("urdfdyn --help", ["-m", "urdfdyn", "--help"]),
    ("urdfdyn check planar_6dof.urdf", ["-m", "urdfdyn", "check", PLANAR]),
    ("urdfdyn inspect planar_6dof.urdf", ["-m", "urdfdyn", "inspect", PLANAR]),
    ("urdfdyn simulate planar_6dof.urdf --duration 0.1",
     ["-m", "urdfdyn", "simulate", PLANAR, "--duration", "0.1"]),
    ("urdfdyn check ur5", ["-m", "urdfdyn", "check", "ur5"]),
]


_ENV: dict[str, str] = {}
"""The environment of the timed processes (set by :func:`main`)."""


def _env(cache: str | None, src: str) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([src, env.get("PYTHONPATH", "")])
    if cache is None:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    else:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = cache
    return env


def run_once(args: list[str], cwd: str, extra: tuple[str, ...] = ()) -> tuple[float, str]:
    """Wall time [s] of one process ``python [extra] args`` and its standard error."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, *extra, *args], cwd=cwd, env=_ENV,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode not in (0, 1):   # 1: a check row failed; still a whole run
        raise SystemExit(f"{args} exited {done.returncode}: {done.stderr.strip()[-400:]}")
    return elapsed, done.stderr


def imports(stderr: str) -> tuple[set[str], list[tuple[float, str]]]:
    """From ``-X importtime`` output: top-level packages imported, and top-level imports by time.

    Returns:
        ``(names of every top-level package imported, [(cumulative ms, name)] of the imports
        done at the top level, slowest first)``.
    """
    packages: set[str] = set()
    top: list[tuple[float, str]] = []
    for line in stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        _, cumulative, name = line.split("|", 2)
        if not cumulative.strip().isdigit():
            continue   # the header line
        module = name.strip()
        packages.add(module.split(".")[0])
        if name.startswith(" ") and not name.startswith("  "):
            top.append((int(cumulative) / 1000.0, module))
    return packages, sorted(top, reverse=True)


def markdown(times: dict[str, list[float]], repeats: int, *, cached: bool) -> str:
    """The Markdown table of medians [s] and ratios to the baseline's median."""
    base = statistics.median(times[COMMANDS[0][0]])
    how = ("bytecode cached, as installed" if cached else
           "no bytecode cache: every module compiled in each process")
    lines = [f"Whole processes, {repeats} interleaved runs each ({how}); ratio = median / median "
             f"of `python -c \"{BASELINE}\"`.", "",
             "| command | median [s] | min [s] | ratio |", "|---|---|---|---|"]
    for label, _ in COMMANDS:
        median = statistics.median(times[label])
        lines.append(f"| `{label}` | {median:.3f} | {min(times[label]):.3f} | "
                     f"{median / base:.2f} |")
    return "\n".join(lines)


def update_readme(table: str) -> None:
    """Replace the text between README.md's start-up markers with ``table``."""
    readme = ROOT / "README.md"
    text = readme.read_text(encoding="utf-8")
    if START not in text or END not in text:
        raise SystemExit(f"README.md has no {START} ... {END} markers")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(f"{head}{START}\n{table}\n{END}{tail}", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--imports", action="store_true",
                        help="also show what each command imports (python -X importtime)")
    parser.add_argument("--update-readme", action="store_true",
                        help="write the table into README.md's Performance section")
    parser.add_argument("--src", default=str(ROOT / "src"),
                        help="the urdfdyn source folder to time (default: this tree's src; "
                             "another checkout's src gives a before/after comparison)")
    parser.add_argument("--no-bytecode", action="store_true",
                        help="compile every module anew in each process (no .pyc cache)")
    args = parser.parse_args(argv)
    times: dict[str, list[float]] = {label: [] for label, _ in COMMANDS}
    with tempfile.TemporaryDirectory() as cwd:
        _ENV.update(_env(None if args.no_bytecode else os.path.join(cwd, "pycache"),
                         os.path.abspath(args.src)))
        for _, command in COMMANDS:   # warm the file cache once, untimed
            run_once(command, cwd)
        for _ in range(args.repeats):
            for label, command in COMMANDS:
                times[label].append(run_once(command, cwd)[0])
        table = markdown(times, args.repeats, cached=not args.no_bytecode)
        print(table)
        if args.update_readme:
            update_readme(table)
        if args.imports:
            for label, command in COMMANDS[1:]:
                _, err = run_once(command, cwd, ("-X", "importtime"))
                packages, top = imports(err)
                heavy = [name for name in HEAVY if name in packages]
                print(f"\n{label}: heavy optional packages: {', '.join(heavy) or 'none'}")
                for ms, name in top[:10]:
                    print(f"  {ms:8.1f} ms  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
