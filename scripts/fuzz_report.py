"""Run every fuzzer with a large budget and print the counts.

Counts: inputs tried, outcomes (load outcome, exit code per command) and property violations
with the smallest example of each.

    python scripts/fuzz_report.py [--budget N] [--only numbers,namespaces,...] [--json PATH]

The fuzz tests (tests/test_fuzz*.py) run a small sample of the same cases and only the
properties that hold; this script checks them all, including those issue 10 is fixing.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "src")]

FUZZERS = ("numbers", "namespaces", "encodings", "typos", "trees", "npz", "special", "cli",
           "stderr")


def _numbers(folder, budget):
    from support.fuzz_inputs import number_cases
    from support.fuzz_runs import urdf_record
    cases = list(number_cases())
    step = max(1, len(cases) // budget)
    for i, (label, text) in enumerate(cases):
        yield urdf_record(label, text, folder if i % step == 0 else None)


def _namespaces(folder, budget):
    from support.fuzz_inputs import namespace_cases
    from support.fuzz_runs import urdf_record
    for label, text in namespace_cases():
        yield urdf_record(label, text, folder)


def _encodings(folder, budget):
    from support.fuzz_inputs import encoding_cases
    from support.fuzz_runs import urdf_record
    for label, data in encoding_cases():
        must = None
        if "DOCTYPE" in label:
            must = "it holds a DOCTYPE and an entity (hidden from the byte screen)"
        elif "declared" in label and not label.startswith(("utf-8", "ascii")) and \
                "undeclared" not in label:
            must = "issue 10 requires non-UTF-8/ASCII encodings be refused"
        yield urdf_record(label, data, folder, must_refuse=must)


def _typos(folder, budget):
    from support.fuzz_inputs import typo_cases
    from support.fuzz_runs import _findings, urdf_record
    from support.urdfgen import RICH_URDF
    base = _findings(RICH_URDF)
    cases = list(typo_cases())
    step = max(1, len(cases) // budget)
    for i, (label, _line, text) in enumerate(cases):
        yield urdf_record(label, text, folder if i % step == 0 else None, base_findings=base)


def _trees(folder, budget):
    from support.fuzz_inputs import chain_urdf, star_urdf
    from support.fuzz_oracle import CLI_COMMANDS, cli_subprocess
    sizes = [600, 2500, 5000] + ([10000] if budget >= 1000 else [])
    for shape, make in (("chain", chain_urdf), ("star", star_urdf)):
        for n in sizes:
            path = folder / f"{shape}{n}.urdf"
            path.write_text(make(n))
            record = {"label": f"{shape} of {n}", "outcome": "-", "exits": {}, "violations": {}}
            for command in CLI_COMMANDS:
                code, last = cli_subprocess([command[0], str(path), *command[1:]],
                                            timeout=300, memory_bytes=4 << 30)
                record["exits"][command[0]] = code
                if code not in (0, 1, 2):
                    record["violations"][f"exit {command[0]}"] = f"{code}: {last}"
            yield record


def _npz(folder, budget):
    from support.fuzz_files import npz_cases, valid_trajectory, write_bomb, write_npz
    from support.fuzz_oracle import cli_subprocess
    urdf, npz = valid_trajectory(folder)
    cases = list(npz_cases(npz))
    for i, (label, members) in enumerate(cases):
        path = write_npz(folder / f"case{i}.npz", members)
        # the metadata names the URDF; other cases give it (so the array checks are reached)
        extra = [] if label.startswith("metadata") else ["--urdf", str(urdf)]
        argv = ["play", str(path), "--html", str(folder / "out.html"), *extra]
        # every play in a child with 3 GB of address space: some cases are memory bombs
        code, last = cli_subprocess(argv, timeout=90, memory_bytes=3 << 30)
        name = "play --urdf" if extra else "play"
        record = {"label": label, "outcome": "-", "exits": {name: code}, "violations": {}}
        if code not in (0, 1, 2):
            record["violations"][f"exit {name}"] = f"{code}: {last}"
        yield record
    bomb = write_bomb(folder / "bomb.npz", npz, 4 << 30)
    code, last = cli_subprocess(["play", str(bomb), "--html", str(folder / "out.html")],
                                timeout=300, memory_bytes=2 << 30)
    record = {"label": f"metadata inflating to 4 GiB ({bomb.stat().st_size} B file)",
              "outcome": "-", "exits": {"play": code}, "violations": {}}
    if code != 2:
        record["violations"]["exit play"] = f"{code}: {last} (expected 2 before inflating)"
    yield record


def _special(folder, budget):
    from support.fuzz_files import kind_of, special_inputs, special_outputs
    from support.fuzz_oracle import CLI_COMMANDS, cli_subprocess
    from support.urdfgen import RICH_URDF
    inputs = special_inputs(folder)
    for name, path in inputs.items():
        commands = [*CLI_COMMANDS, ("play", "--html", str(folder / "o.html"))]
        for command in commands:
            code, last = cli_subprocess([command[0], str(path), *command[1:]], timeout=20)
            record = {"label": f"{name} as the input of {command[0]}", "outcome": "-",
                      "exits": {command[0]: code}, "violations": {}}
            if code != 2:
                record["violations"][f"exit {command[0]}"] = f"{code}: {last} (expected 2)"
            yield record
    urdf = folder / "robot.urdf"
    urdf.write_text(RICH_URDF)
    for option in ("-o", "--csv", "--plot", "--html"):
        names = [*special_outputs(Path(tempfile.mkdtemp(dir=folder))), "the input URDF"]
        for name in names:   # a fresh special file for every run
            path = urdf if name == "the input URDF" else \
                special_outputs(Path(tempfile.mkdtemp(dir=folder)))[name]
            before = kind_of(path)
            content = path.read_bytes() if before == "file" else None
            code, last = cli_subprocess(["simulate", str(urdf), "--duration", "0.01", "--quiet",
                                         option, str(path)], timeout=30)
            after = kind_of(path)
            record = {"label": f"simulate {option} onto {name}", "outcome": "-",
                      "exits": {"simulate": code}, "violations": {}}
            if code not in (0, 1, 2):
                record["violations"]["exit simulate"] = f"{code}: {last}"
            if after != before:
                record["violations"]["kept"] = f"the {before} became a {after} (exit {code})"
            elif content is not None and path.read_bytes() != content:
                record["violations"]["kept"] = f"the input was overwritten (exit {code})"
                path.write_text(RICH_URDF)
            if before == "symlink" and after == "symlink" and code == 0 and \
                    (path.parent / "target.bin").read_bytes() == b"keep":
                record["violations"]["kept"] = "exit 0 but nothing written through the link"
            yield record


def _cli(folder, budget):
    """The old mutation fuzzer (support.fuzz) through the three commands."""
    import numpy as np

    from support.fuzz import KINDS, mutate
    from support.fuzz_runs import urdf_record
    from support.urdfgen import RICH_URDF, random_tree_urdf
    rng = np.random.default_rng(20261216)
    for i in range(budget):
        text = RICH_URDF if i % 2 else random_tree_urdf(rng, int(rng.integers(1, 5)),
                                                        int(rng.integers(0, 3)))
        kinds = [str(k) for k in rng.choice(KINDS, int(rng.integers(1, 4)))]
        for kind in kinds:
            try:
                text = mutate(text, kind, rng)
            except Exception:
                break
        yield urdf_record(f"mutation #{i} {'+'.join(kinds)}", text, folder)


def _stderr(folder, budget):
    """Issue 10 point 7: an error is one line on stderr (urdfdom's raw messages folded in)."""
    from support.fuzz_inputs import FOREIGN_STYLES, number_cases
    from support.fuzz_oracle import child_run
    cases = list(number_cases(styles=tuple(FOREIGN_STYLES)))
    step = max(1, len(cases) // max(1, budget // 10))
    for label, text in cases[::step]:
        path = folder / "case.urdf"
        path.write_text(text)
        for command in ("inspect", "simulate"):
            code, lines = child_run([command, str(path), "--duration", "0.01", "--quiet"]
                                    if command == "simulate" else [command, str(path)])
            record = {"label": label, "outcome": "-", "exits": {command: code},
                      "violations": {}}
            if len(lines) > 1:
                record["violations"][f"one line {command}"] = \
                    f"{len(lines)} stderr lines, first: {lines[0][:120]!r}"
            yield record


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=300,
                        help="cases run through the CLI per fuzzer (default 300)")
    parser.add_argument("--only", help=f"comma list of {', '.join(FUZZERS)}")
    parser.add_argument("--json", help="also write every record as JSON lines")
    args = parser.parse_args(argv)
    chosen = args.only.split(",") if args.only else list(FUZZERS)
    out = open(args.json, "w") if args.json else None
    failed = 0
    for name in chosen:
        with tempfile.TemporaryDirectory() as tmp:
            fn = globals()[f"_{name}"]
            outcomes: collections.Counter = collections.Counter()
            exits: collections.Counter = collections.Counter()
            worst: dict[str, dict] = {}
            count = 0
            for record in fn(Path(tmp), args.budget):
                count += 1
                outcomes[record["outcome"]] += 1
                for command, code in record["exits"].items():
                    exits[f"{command}={code}"] += 1
                for prop in record["violations"]:
                    seen = worst.get(prop, {}).get("_n", 0)
                    if prop not in worst or len(record["label"]) < len(worst[prop]["label"]):
                        worst[prop] = dict(record)     # the shortest label: the simplest case
                    worst[prop]["_n"] = seen + 1
                if out:
                    out.write(json.dumps(record, default=str) + "\n")
            print(f"== {name}: {count} inputs; load {dict(outcomes)}; exits {dict(exits)}")
            for prop, record in sorted(worst.items()):
                failed += 1
                print(f"   VIOLATION {prop} ({record['_n']} inputs), e.g. {record['label']}: "
                      f"{record['violations'][prop]}")
            sys.stdout.flush()
    if out:
        out.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
