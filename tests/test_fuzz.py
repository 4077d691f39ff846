"""Fuzzing: mutated valid URDFs give a valid model or a urdfdyn error with a message, never
another exception type and never a hang. A sample also runs in a subprocess, so that a crash of a
native parser (urdfdom, Pinocchio, lxml) is caught and reported with the offending file instead of
taking the test run down.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from support.fuzz import KINDS, exercise, mutate
from support.urdfgen import VALID_URDF, random_tree_urdf

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"


def _base(index: int, seed: int) -> str:
    if index == 0:
        return VALID_URDF
    rng = np.random.default_rng(seed)
    return random_tree_urdf(rng, int(rng.integers(1, 5)), int(rng.integers(0, 3)))


@settings(max_examples=300, deadline=10_000,   # [ms]: generous; a slow case is a finding
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(base=st.integers(0, 3), seed=st.integers(0, 2**32 - 1),
       kinds=st.lists(st.sampled_from(KINDS), min_size=1, max_size=3))
def test_mutations_give_a_model_or_a_urdfdyn_error(base, seed, kinds):
    rng = np.random.default_rng(seed)
    text = _base(base, seed)
    for kind in kinds:
        try:
            text = mutate(text, kind, rng)
        except Exception:  # an earlier mutation (truncation, garbage) left no XML to edit
            break
    assert exercise(text) in ("ok", "urdfdyn-error")


def test_unmutated_bases_are_valid():
    for index in range(4):
        assert exercise(_base(index, index)) == "ok"


RUNNER = textwrap.dedent("""
    import json, sys
    sys.path[:0] = [sys.argv[1], sys.argv[2]]
    from support.fuzz import exercise
    for path in sys.argv[3:]:
        print(json.dumps({"start": path}), flush=True)
        try:
            outcome = exercise(open(path, encoding="utf-8", errors="replace").read())
        except BaseException as exc:
            outcome = f"other: {type(exc).__name__}: {exc}"[:300]
        print(json.dumps({"file": path, "outcome": outcome}), flush=True)
""")


def _sample(folder: Path, count: int, seed: int) -> list[str]:
    rng = np.random.default_rng(seed)
    paths = []
    for i in range(count):
        text = _base(i % 4, int(rng.integers(2**31)))
        for kind in rng.choice(KINDS, int(rng.integers(1, 4))):
            try:
                text = mutate(text, str(kind), rng)
            except Exception:
                break
        path = folder / f"case_{i:03d}.urdf"
        path.write_text(text, encoding="utf-8")
        paths.append(str(path))
    return paths


def test_a_sample_in_a_subprocess(tmp_path):
    """60 seeded mutations in a child interpreter; a crash (signal) or a hang (timeout) is
    reported with the file that caused it."""
    paths = _sample(tmp_path, 60, seed=20261214)
    try:
        proc = subprocess.run([sys.executable, "-c", RUNNER, str(HERE), str(SRC), *paths],
                              capture_output=True, text=True, timeout=300,
                              env={**os.environ, "PYTHONPATH": str(SRC)})
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout or ""
        last = [json.loads(x) for x in out.splitlines() if x.startswith("{")]
        pytest.fail(f"the fuzz subprocess hung; last file started: "
                    f"{last[-1].get('start') if last else 'none'}")
    records = [json.loads(x) for x in proc.stdout.splitlines() if x.startswith("{")]
    done = {r["file"]: r["outcome"] for r in records if "file" in r}
    if proc.returncode != 0:
        started = [r["start"] for r in records if "start" in r]
        crashed = started[-1] if started else None
        text = Path(crashed).read_text() if crashed else ""
        pytest.fail(f"the fuzz subprocess died with code {proc.returncode} on {crashed}:\n"
                    f"{text[:2000]}\nstderr: {proc.stderr[-2000:]}")
    assert len(done) == len(paths)
    others = {f: o for f, o in done.items() if o not in ("ok", "urdfdyn-error")}
    assert not others, others
    # the sample exercises both outcomes
    assert {"ok", "urdfdyn-error"} <= set(done.values())
