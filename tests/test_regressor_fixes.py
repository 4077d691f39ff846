"""Review fixes of issue 13 for the regressor check, `derive --dof` and the derivatives' exit code.

Finding 2: a regressor that leaves out an identifiable direction FAILs naming it, even when the
URDF's value of that parameter is 0 (so the least-squares fit at the URDF's π still reproduces
τ); a genuine base regressor and the full layout still PASS. Finding 9: a column scaled by a
factor near 1 prints a factor that is not "1".
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.check.regressor import SPAN_TOLERANCE, check_regressor
from urdfdyn.model.robot import from_text
from urdfdyn.model.robot_names import is_robot_name
from urdfdyn.regressors import base_parameters, parameters, regressor

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
EXAMPLE = str(ROOT / "examples" / "regressor_engine.py")
needs_ur5 = pytest.mark.skipif(not is_robot_name("ur5"), reason="example-robot-data missing")


class _Columns:
    """Pinocchio's own regressor restricted to named columns (each column exact), optionally
    with one column scaled."""

    def __init__(self, robot, names, scale=None):
        self.robot, self.parameter_names = robot, list(names)
        self.cols = [parameters(robot).index(x) for x in names]
        self.scale = scale

    def regressor(self, q, dq, ddq):
        Y = regressor(self.robot, q, dq, ddq)[..., self.cols]
        if self.scale is not None:
            Y[..., self.scale[0]] *= self.scale[1]
        return Y


def _arm(rng, n):
    links = [ud.Link(mass=rng.uniform(0.2, 3.0), length=rng.uniform(0.2, 1.5),
                     inertia=rng.uniform(0.02, 0.3), com_ratio=rng.uniform(0.1, 0.9))
             for _ in range(n)]
    return from_text(ud.PlanarArm(f"arm{n}", links).to_urdf())


def _full_minus(robot, omitted):
    return [x for x in parameters(robot).names if x not in omitted]


@pytest.mark.parametrize("n", [2, 3])
def test_every_omitted_identifiable_planar_column_fails_and_is_named(n):
    robot = _arm(np.random.default_rng(n), n)
    base = base_parameters(n).columns      # the identifiable columns: Iyy, mcx, mcz per link
    ref = parameters(robot)
    full = check_regressor(_Columns(robot, ref.names), robot, samples=30, base=False)
    assert full.passed and not full.missing, full.to_text()
    genuine = check_regressor(_Columns(robot, base), robot, samples=30, base=False)
    assert genuine.passed and genuine.absent, genuine.to_text()   # masses folded: still spans
    sets = [(c,) for c in base] + [tuple(c for c in base if c.startswith("mcz_")),
                                   (base[0], base[-1])]
    for omitted in sets:
        report = check_regressor(_Columns(robot, [c for c in base if c not in omitted]), robot,
                                 samples=30, base=False)
        assert not report.passed, omitted
        assert [m["name"] for m in report.missing] == list(omitted), report.to_text()
        assert report.lost == len(omitted)
        for name in omitted:
            assert f"missing identifiable parameter {ref.labels[ref.index(name)]} ({name})" \
                in report.to_text()
        if all(c.startswith("mcz_") for c in omitted):
            # the URDF's m·c_z are 0: the fitted torques alone would have passed (the old hole)
            assert report.torques[1].passed and "URDF value is 0" in report.to_text()
    # a mass column is a combination of the others: leaving it out of the full layout is fine
    masses = [x for x in ref.names if x.startswith("m_")]
    assert check_regressor(_Columns(robot, _full_minus(robot, masses)), robot, samples=30,
                           base=False).passed


def test_the_reviewers_four_column_regressor_fails_and_the_examples_still_pass():
    robot = ud.load(URDF2, geometry=False)
    four = check_regressor(_Columns(robot, ["Iyy_link1", "mcx_link1", "Iyy_link2",
                                            "mcx_link2"]), robot, samples=40)
    assert not four.passed and four.torques[1].passed, four.to_text()
    assert {m["name"] for m in four.missing} == {"mcz_link1", "mcz_link2"}
    assert {"mcz_link1", "mcz_link2"} <= set(four.base["values"])   # the base table lists them
    for good in ("PlanarRegressor", "PlanarBaseRegressor"):
        report = check_regressor(f"{EXAMPLE}:{good}", robot, samples=40)
        assert report.passed and not report.missing, report.to_text()
    data = four.to_json_data()
    assert data["passed"] is False and data["lost_directions"] == 2


def _independent(Y):
    """Greedy: the columns that each raise the rank (numpy's rank tolerance, not the check's)."""
    keep: list[int] = []
    for k in range(Y.shape[1]):
        if np.linalg.matrix_rank(Y[:, keep + [k]]) > len(keep):
            keep.append(k)
    return keep


@needs_ur5
def test_ur5_base_set_passes_and_dropping_any_independent_column_fails():
    robot = ud.load("ur5", geometry=False)
    ref = parameters(robot)
    rng = np.random.default_rng(5)
    states = (rng.uniform(-np.pi, np.pi, (40, 6)), rng.uniform(-2, 2, (40, 6)),
              rng.uniform(-5, 5, (40, 6)))
    Y = regressor(robot, *states).reshape(-1, len(ref))
    keep = _independent(Y)
    names = [ref.names[k] for k in keep]
    assert check_regressor(_Columns(robot, names), robot, samples=40).passed
    assert check_regressor(_Columns(robot, ref.names), robot, samples=40).passed
    for drop in (names[0], names[len(names) // 2], names[-1], *names[1:3]):
        report = check_regressor(_Columns(robot, [x for x in names if x != drop]), robot,
                                 samples=40)
        assert not report.passed and report.lost == 1, drop
        assert drop in {m["name"] for m in report.missing}, report.to_text()
    two = check_regressor(_Columns(robot, names[2:]), robot, samples=40)
    assert two.lost == 2 and {names[0], names[1]} <= {m["name"] for m in two.missing}


def test_span_tolerance_is_stated_and_between_rounding_and_a_real_direction():
    # rounding leaves ~1e-15 relative residual, a missing direction O(1): 1e-8 separates them
    assert 1e-13 < SPAN_TOLERANCE < 1e-3


@pytest.mark.parametrize("factor", [1 + 1e-6, 1 - 3e-7, 2.0, -1.0, -1.0 + 1e-6])
def test_a_scaled_column_prints_a_factor_that_differs_from_one(factor):
    robot = ud.load(URDF2, geometry=False)
    names = parameters(robot).names
    k = names.index("mcx_link2")
    report = check_regressor(_Columns(robot, names, scale=(k, factor)), robot, samples=30,
                             base=False)
    (line,) = report.failures
    if factor == -1.0:
        assert line.endswith("wrong sign")
    else:
        printed = float(line.rpartition("scaled by ")[2])
        assert printed != 1.0 and printed != -1.0, line
        # the printed factor is the fitted one to its printed digits (relative 1e-5 at least)
        assert abs(printed - factor) <= 1e-5 * abs(factor - round(factor)) + 1e-12, line


# ---- finding 10: `urdfdyn derive` refuses more than MAX_DOF joints unless --force


def _run(capsys, *argv):
    from urdfdyn.cli.main import main
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("n", [9, 100000])
def test_derive_refuses_too_many_joints_at_once(capsys, n):
    from urdfdyn.cli.derive import MAX_DOF
    assert n > MAX_DOF
    code, out, err = _run(capsys, "derive", "--dof", str(n))
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2 and out == "" and len(lines) == 1, err
    assert f"--dof {n} is above derive's limit of {MAX_DOF} joints" in lines[0]
    assert "--force" in lines[0]


def test_derive_refuses_a_large_planar_urdf_and_force_or_the_limit_derives(capsys, tmp_path,
                                                                         monkeypatch):
    import urdfdyn.symbolic as symbolic
    from urdfdyn.cli.derive import MAX_DOF
    from urdfdyn.errors import InvalidInput
    n = MAX_DOF + 1
    urdf = tmp_path / "big.urdf"
    urdf.write_text(ud.PlanarArm("big", [ud.Link(mass=1.0, length=0.3, inertia=0.01)
                                         for _ in range(n)]).to_urdf())
    code, _, err = _run(capsys, "derive", str(urdf))
    assert code == 2 and f"big.urdf is a planar chain of {n} joints, above" in err
    seen = []

    def stop(k):   # the derivation itself (seconds at these sizes) is not what is tested
        seen.append(k)
        raise InvalidInput(f"stopped before planar({k})")
    monkeypatch.setattr(symbolic, "planar", stop)
    for argv, k in ((("--dof", str(MAX_DOF)), MAX_DOF), (("--dof", str(n), "--force"), n),
                    ((str(urdf), "--force"), n)):
        code, _, err = _run(capsys, "derive", *argv)
        assert code == 2 and f"stopped before planar({k})" in err, err
    assert seen == [MAX_DOF, n, n]


# ---- finding 13: a raising derivative method follows `check`'s convention, as the README says

RAISING = '''import numpy as np


class Dyn:
    def __init__(self, arm):
        self.n = arm.n_dof

    def gravity_vector(self, q):
        raise RuntimeError("boom g")


class Deriv:
    def __init__(self, arm):
        self.n = arm.n_dof

    def rnea_derivatives(self, q, dq, ddq):
        raise RuntimeError("boom d")

    def dddq_dtau(self, q, dq, tau):
        raise ValueError("boom inv")


class Half(Deriv):
    def dddq_dtau(self, q, dq, tau):   # M⁻¹ of the engine that is right
        import urdfdyn as ud
        return ud.PinocchioDynamics.from_urdf(URDF).aba_derivatives(q, dq, tau)[2]


def broken(arm):
    raise KeyError("no arm for me")
'''


def test_a_raising_derivative_method_is_a_failed_row_exit_1_like_check(capsys, tmp_path):
    mine = tmp_path / "raising.py"
    mine.write_text(RAISING.replace("URDF)", repr(URDF2) + ")"))
    code, out, _ = _run(capsys, "check", URDF2, "--engine", f"{mine}:Dyn", "--samples", "5")
    assert code == 1 and f"gravity_vector raised RuntimeError: boom g (at {mine}:9)" in out
    code, out, _ = _run(capsys, "check", URDF2, "--derivatives", "--engine", f"{mine}:Deriv",
                        "--samples", "5")
    assert code == 1 and out.startswith("FAIL")
    assert f"rnea_derivatives[0] (∂τ/∂q) raised RuntimeError: boom d (at {mine}:17)" in out
    assert f"raised ValueError: boom inv (at {mine}:20)" in out
    # the methods that work are still compared (and pass): the failure is the raising ones
    code, out, _ = _run(capsys, "check", URDF2, "--derivatives", "--engine", f"{mine}:Half",
                        "--samples", "5")
    assert code == 1
    assert any(line.startswith("∂ddq/∂τ") and "PASS" in line for line in out.splitlines()), out
    for flag in ((), ("--derivatives",)):   # the factory raising: exit 2, one line, its place
        code, out, err = _run(capsys, "check", URDF2, *flag, "--engine", f"{mine}:broken",
                              "--samples", "5")
        lines = [x for x in err.splitlines() if x.strip()]
        assert code == 2 and out == "" and "raised KeyError" in lines[-1], err
        assert f"{mine}:" in lines[-1]


def test_the_readme_states_the_raising_method_convention():
    text = (ROOT / "README.md").read_text()
    flat = " ".join(text.split())
    assert "your engine raised)" not in flat       # the old, wrong claim for methods
    assert ("A method of your engine that raises during `check` or `check --derivatives` is a "
            "FAIL row") in flat
    assert "A derivative method that raises is a FAIL row" in flat
