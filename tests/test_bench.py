"""The benchmark at a tiny size: structure of its outputs, never its times."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.bench import (
    DEFAULT_DOFS,
    DEFAULT_MAX_DOF,
    ENGINES,
    QUANTITIES,
    TEXTBOOK,
    Target,
    batch_for,
    default_dofs,
    run_bench,
)
from urdfdyn.cli import bench as cli_bench
from urdfdyn.cli.main import main

TINY = dict(batch=40, repeats=2, single_calls=3, memory_dof=3, memory_states=40)


@pytest.fixture(scope="module")
def tiny():
    return run_bench([2, 3], **TINY)


def test_result_structure(tiny):
    keys = {(t.engine, t.quantity, t.mode, t.n) for t in tiny.timings}
    assert keys == {(e, q, m, n) for e in ENGINES for q in QUANTITIES
                    for m in ("batch", "single") for n in (2, 3)} | {
        (TEXTBOOK, "inverse_dynamics", m, n) for m in ("batch", "single") for n in (2, 3)}
    for t in tiny.timings:
        assert t.min_s <= t.p25_s <= t.per_state_s <= t.p75_s <= t.max_s
        assert t.repeats == 2 and t.states == (40 if t.mode == "batch" else 3)
    assert {(f.engine, f.quantity, f.mode) for f in tiny.fits} == {
        (e, q, m) for e in ENGINES for q in QUANTITIES for m in ("batch", "single")} | {
        (TEXTBOOK, "inverse_dynamics", m) for m in ("batch", "single")}
    assert all(f.n_min == 2 and f.n_max == 3 and f.span == "all" for f in tiny.fits)
    names = [t.name for t in tiny.targets]
    assert "newton-euler batched ID / pinocchio RNEA" in names
    assert "crosscheck of both engines, 1000 states, wall [s]" in names
    assert {(m.engine, m.quantity) for m in tiny.memory} == {
        (e, q) for e in ("lagrangian", "newton-euler", "pinocchio")
        for q in ("mass_matrix", "coriolis_matrix", "inverse_dynamics", "forward_dynamics")}
    assert all(m.peak_bytes >= m.output_bytes > 0 for m in tiny.memory)
    for key in ("cpu", "cores", "python", "numpy", "pinocchio", "urdfdyn"):
        assert key in tiny.machine


# The bars (ratio to Pinocchio, or seconds of wall time); every other target is reported.
LIMITS = {"newton-euler batched ID / pinocchio RNEA": 1.0,
          "lagrangian batched ID / pinocchio RNEA": 3.0,
          "lagrangian batched M / pinocchio CRBA": 2.0,
          "newton-euler batched M / pinocchio CRBA": 2.0,
          "crosscheck of both engines, 1000 states, wall [s]": 1.0}


def measured_ratio(target) -> tuple[float, float]:
    """The target's ratio recomputed from the timings it reports, and that value's tolerance.

    The per-state times are printed with 3 significant digits (relative rounding <= 0.5 % each,
    so <= 1 % on their quotient); the crosscheck walls to 1 ms each (<= 1 ms on their sum).
    """
    pair = re.search(r"([0-9.]+(?:e[+-]?\d+)?) µs vs ([0-9.]+(?:e[+-]?\d+)?) µs", target.detail)
    if pair:
        engine, reference = map(float, pair.groups())
        return engine / reference, 0.01 * engine / reference
    walls = [float(x) for x in re.findall(r"([0-9.]+) s \((?:PASS|FAIL)\)", target.detail)]
    assert len(walls) == 2, target.detail  # lagrangian and newton-euler
    return sum(walls), 1e-3


def test_targets_are_judged_from_their_measurements(tiny):
    """Each target reports what it measured, and is met exactly when that measurement is within
    its limit; the JSON and the text table say the same."""
    assert {t.name for t in tiny.targets} >= set(LIMITS)
    data = json.loads(tiny.to_json())["targets"]
    text = tiny.to_text()
    for t, row in zip(tiny.targets, data, strict=True):
        assert t.limit == LIMITS.get(t.name), t.name
        assert np.isfinite(t.ratio) and t.ratio > 0, t  # a measured value, limit or not
        ratio, tol = measured_ratio(t)
        assert abs(t.ratio - ratio) <= tol, (t, ratio)
        if t.limit is None:
            assert t.met is None
        elif abs(ratio - t.limit) > tol:  # the rounded timings decide the comparison
            assert t.met is (ratio <= t.limit), (t, ratio)
        else:                             # too close to the limit for 3 digits to decide
            assert t.met is (t.ratio <= t.limit), t
        assert row["name"] == t.name and row["met"] is t.met and row["ratio"] == t.ratio
        status = {True: "met", False: "NOT MET", None: "(report)"}[t.met]
        assert any(t.name in line and status in line for line in text.splitlines()), t.name


def test_a_target_is_met_up_to_its_limit():
    assert Target("x", 0.99, 1.0, "").met is True
    assert Target("x", 1.0, 1.0, "").met is True    # the limit itself is within it
    assert Target("x", 1.01, 1.0, "").met is False
    assert Target("x", 1e9, None, "").met is None   # no limit: reported only


def test_json_has_stable_keys(tiny):
    data = json.loads(tiny.to_json())
    assert data["schema"] == "urdfdyn.bench/1"
    assert set(data) == {"schema", "machine", "config", "timings", "fits", "targets", "memory",
                         "memory_bound_bytes"}
    assert set(data["memory"][0]) == {"engine", "quantity", "n", "states", "peak_bytes",
                                      "output_bytes", "within_bound"}
    assert set(data["timings"][0]) == {"engine", "quantity", "mode", "n", "per_state_s", "p25_s",
                                       "p75_s", "min_s", "max_s", "repeats", "states", "path"}
    assert set(data["fits"][0]) == {"engine", "quantity", "mode", "exponent", "n_min", "n_max",
                                    "span"}
    assert set(data["targets"][0]) == {"name", "ratio", "limit", "detail", "met"}
    assert data["config"]["dofs"] == [2, 3] and data["config"]["batch"] == 40


def test_text_and_markdown(tiny):
    text = tiny.to_text()
    for title in ("Per-state time [µs], per state in a batch", "single-state calls",
                  "Growth exponent", "Speed targets", "Peak memory"):
        assert title in text
    md = tiny.to_markdown()
    assert ("| quantity | n | lagrangian | lagrangian-textbook | newton-euler | pinocchio | "
            "lag/pin | lag-tb/pin | ne/pin |") in md
    assert md.count("| inverse_dynamics | 3 |") == 2  # batch and single tables


def test_plot_writes_a_png(tiny, tmp_path):
    path = tmp_path / "bench.png"
    tiny.plot(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_writes_every_output(capsys, tmp_path):
    paths = {k: tmp_path / f"b.{k}" for k in ("json", "md", "png")}
    code = main(["bench", "--dofs", "2,3", "--batch", "40", "--repeats", "2",
                 "--single-calls", "3", "--memory-dof", "0", "--no-targets", "--no-progress",
                 "--json", str(paths["json"]), "--markdown", str(paths["md"]),
                 "--plot", str(paths["png"])])
    out = capsys.readouterr().out
    assert code == 0 and "Growth exponent" in out and "Speed targets" not in out
    assert "| mass_matrix | 2 |" in paths["md"].read_text()
    assert json.loads(paths["json"].read_text())["targets"] == []
    assert paths["md"].read_text().startswith("- machine:")
    assert paths["png"].stat().st_size > 1000


def test_cli_bad_input(capsys):
    assert main(["bench", "--dofs", "2,x", "--no-progress"]) == 2
    assert "--dofs" in capsys.readouterr().err
    with pytest.raises(ud.errors.InvalidInput, match="batch must be >= 1"):
        run_bench([2], batch=0)


def test_default_dofs():
    assert default_dofs() == (2, 3, 4, 6, 8, 12, 16, 24, 32, 40, 50) == DEFAULT_DOFS
    assert default_dofs(24) == (2, 3, 4, 6, 8, 12, 16, 24)
    assert default_dofs(10)[-1] == 10 and default_dofs(1) == (1,)
    # the CLI's default (kept there so the parser builds without importing the bench)
    assert cli_bench.DEFAULT_MAX_DOF == DEFAULT_MAX_DOF == default_dofs()[-1]


def test_batch_shrinks_beyond_24_links():
    assert batch_for(16, 10_000) == 10_000 and batch_for(2, 10_000) == 10_000
    assert batch_for(32, 10_000) == 2_500          # (16/32)² of the batch
    assert batch_for(100, 100) == 64 and batch_for(100, 10) == 10   # a floor, never above


def test_memory_is_measured_at_the_largest_n():
    result = run_bench([2, 3], batch=40, repeats=1, single_calls=2, targets=False)
    assert {m.n for m in result.memory} == {3}
    assert result.config["memory_dof"] == 3 and result.config["memory_states"] == 40
