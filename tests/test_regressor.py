"""Joint-torque regressors: Pinocchio's wrapped (τ = Y·π = RNEA), the planar regressor and base
parameters derived in sympy, and a user's regressor checked column by column (`check --regressor`).
"""

from __future__ import annotations

import json
import pathlib
import re
import shlex
import subprocess
import sys

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.check.regressor import check_regressor
from urdfdyn.cli.main import main
from urdfdyn.errors import EngineError, InvalidInput
from urdfdyn.model.robot import from_text
from urdfdyn.model.robot_names import is_robot_name
from urdfdyn.regressors import base_parameters, parameters, regressor

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
EXAMPLE = str(ROOT / "examples" / "regressor_engine.py")
needs_ur5 = pytest.mark.skipif(not is_robot_name("ur5"), reason="example-robot-data missing")

# Y·π and RNEA are two exact evaluations of the same dynamics: they agree to rounding (~1e-15
# relative to |τ|); 1e-12 leaves room for 6-DOF chains and catches any wrong column or parameter.
TOL = 1e-12


def _random_arm(rng: np.random.Generator, n: int) -> ud.PlanarArm:
    links = []
    for _ in range(n):
        m, L = rng.uniform(0.2, 3.0), rng.uniform(0.2, 1.5)
        links.append(ud.Link(mass=m, length=L, inertia=rng.uniform(0.02, 0.3) * m * L * L,
                             com_ratio=rng.uniform(0.1, 0.9)))
    return ud.PlanarArm(f"arm{n}", links)


def _states(rng, n, batch=20):
    return (rng.uniform(-np.pi, np.pi, (batch, n)), rng.uniform(-2, 2, (batch, n)),
            rng.uniform(-5, 5, (batch, n)))


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@needs_ur5
def test_y_times_pi_is_rnea_on_ur5_batched_and_single():
    robot = ud.load("ur5", geometry=False)
    p = parameters(robot)
    assert len(p) == 60 and p.names[:2] == ("m_shoulder_link", "mcx_shoulder_link")
    assert p.labels[10:12] == ("m2", "m2·c2x")
    q, dq, ddq = _states(np.random.default_rng(0), robot.nv)
    Y = regressor(robot, q, dq, ddq)
    assert Y.shape == (20, 6, 60)
    tau = ud.PinocchioDynamics(robot).inverse_dynamics(q, dq, ddq)
    assert _rel(Y @ p.values, tau) < TOL
    assert np.array_equal(regressor(robot, q[3], dq[3], ddq[3]), Y[3])   # one state: (n, 60)


def test_parameter_order_and_frame_are_pinocchios():
    """π per body = [m, m·c, I about the joint origin (parallel-axis), tensor order xx xy yy xz yz
    zz], the frame Pinocchio's toDynamicParameters uses (checked here on a full tensor)."""
    import pinocchio as pin
    inertia = pin.Inertia.Random()
    m, c, Ic = inertia.mass, np.asarray(inertia.lever), np.asarray(inertia.inertia)
    Io = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))
    expected = [m, *(m * c), Io[0, 0], Io[0, 1], Io[1, 1], Io[0, 2], Io[1, 2], Io[2, 2]]
    # rounding of a 3×3 product of O(1) numbers: 1e-12
    assert np.allclose(inertia.toDynamicParameters(), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_planar_symbolic_regressor_equals_pinocchios_and_y_pi_is_rnea(n):
    from urdfdyn.regressors.planar_regressor import planar_regressor
    rng = np.random.default_rng(n)
    arm = _random_arm(rng, n)
    robot = from_text(arm.to_urdf())   # continuous joints: q is (cos, sin) inside Pinocchio
    assert robot.nq == 2 * n
    p = parameters(robot)
    q, dq, ddq = _states(rng, n, batch=5)
    Y = regressor(robot, q, dq, ddq)
    assert _rel(Y @ p.values, ud.PinocchioDynamics(robot).inverse_dynamics(q, dq, ddq)) < TOL
    sym = planar_regressor(n)
    import sympy as sp
    f = sp.lambdify([sym.c, sym.s, sym.dq, sym.ddq, sym.l, sym.gravity], sym.Y, "numpy")
    lengths = [link.length for link in arm.links]
    used = set()
    for b in range(len(q)):
        Ys = np.array(f(np.cos(q[b]), np.sin(q[b]), dq[b], ddq[b], lengths, 9.81), dtype=float)
        for k, (kind, i) in enumerate(sym.kinds):
            col = p.names.index(f"{kind}_link{i}")
            used.add(col)
            # the same polynomial evaluated two ways: rounding only
            assert np.allclose(Ys[:, k], Y[b][:, col], rtol=0, atol=1e-12 * np.abs(Y).max())
    others = [k for k in range(len(p)) if k not in used]
    assert np.abs(Y[..., others]).max() == 0.0   # planar motion: the other columns vanish


def test_base_parameters_of_the_2dof_arm_are_the_textbook_ones():
    import sympy as sp
    base = base_parameters(2)
    assert base.columns == ("Iyy_link1", "mcx_link1", "mcz_link1", "Iyy_link2", "mcx_link2",
                            "mcz_link2")
    assert base.folded == ("m_link1", "m_link2")
    m1, m2, l1, r1, r2, I1, I2 = sp.symbols("m1 m2 l1 r1 r2 I1 I2", positive=True)
    # the textbook fixture (e.g. Khalil & Dombre, planar 2R): ZZ1R, MX1R, MY1R, ZZ2, MX2, MY2
    textbook = [I1 + m1 * r1**2 + m2 * l1**2, m1 * r1 + m2 * l1, 0, I2 + m2 * r2**2, m2 * r2, 0]
    for got, want in zip(base.parameters, textbook, strict=True):
        assert sp.simplify(got.physical - want) == 0, got.column
    assert "I1 + m1·r1² + m2·l1²" in base.to_text()


@pytest.mark.parametrize("n", [2, 3, 4])
def test_base_regressor_times_base_parameters_is_rnea(n):
    rng = np.random.default_rng(10 + n)
    arm = _random_arm(rng, n)
    robot = from_text(arm.to_urdf())
    p = parameters(robot)
    base = base_parameters(n, links=p.links)
    assert len(base.parameters) == 3 * n
    values = base.values(p.as_dict(), [link.length for link in arm.links])
    q, dq, ddq = _states(rng, n)
    Y = regressor(robot, q, dq, ddq)
    cols = [p.names.index(c) for c in base.columns]
    tau = ud.PinocchioDynamics(robot).inverse_dynamics(q, dq, ddq)
    assert _rel(Y[..., cols] @ values, tau) < TOL
    # and the base columns are independent: full column rank on the samples
    assert np.linalg.matrix_rank(Y[..., cols].reshape(-1, len(cols))) == 3 * n


class _Reference:
    """A user regressor that is Pinocchio's (full layout), with optional damage."""

    def __init__(self, robot, damage=None):
        self.robot, self.damage = robot, damage

    def regressor(self, q, dq, ddq):
        Y = np.array(regressor(self.robot, q, dq, ddq))
        if self.damage is not None:
            self.damage(Y)
        return Y


def _flip(k):
    def damage(Y):
        Y[..., k] *= -1
    return damage


def _swap(a, b):
    def damage(Y):
        Y[..., [a, b]] = Y[..., [b, a]]
    return damage


def _zero(k):
    def damage(Y):
        Y[..., k] = 0.0
    return damage


def _scale(k, s):
    def damage(Y):
        Y[..., k] *= s
    return damage


@needs_ur5
@pytest.mark.parametrize("damage, expected", [
    (_flip(11), ["column m2·c2x (mcx_upper_arm_link): wrong sign"]),
    (_swap(12, 13), ["column m2·c2y (mcy_upper_arm_link): swapped with column m2·c2z",
                     "column m2·c2z (mcz_upper_arm_link): swapped with column m2·c2y"]),
    (_zero(26), ["column I3yy (Iyy_forearm_link): missing"]),
    (_scale(30, 2.0), ["column m4 (m_wrist_1_link): scaled by 2"]),
])
def test_broken_ur5_regressors_are_named_by_column(damage, expected):
    robot = ud.load("ur5", geometry=False)
    good = check_regressor(_Reference(robot), robot, samples=30)
    assert good.passed, good.to_text()
    report = check_regressor(_Reference(robot, damage), robot, samples=30)
    assert not report.passed
    assert len(report.failures) == len(expected)
    for line, want in zip(report.failures, expected, strict=True):
        assert line.startswith(want), report.to_text()
    # the torque row fails exactly when the damage changes Y·π (UR5's m2·c2x is 0: no change)
    rng = np.random.default_rng(1)
    Y = regressor(robot, *_states(rng, robot.nv, batch=5))
    broken = Y.copy()
    damage(broken)
    pi = parameters(robot).values
    changed = np.abs((broken - Y) @ pi).max() > 1e-6 * np.abs(Y @ pi).max()  # O(1) or exactly 0
    assert report.torques[1].passed == (not changed)


def test_the_example_regressors_pass_and_the_typo_is_named():
    robot = ud.load(URDF2, geometry=False)
    good = check_regressor(f"{EXAMPLE}:PlanarRegressor", robot, samples=50)
    assert good.passed and good.base is not None, good.to_text()
    typo = check_regressor(f"{EXAMPLE}:PlanarRegressorWithATypo", robot, samples=50)
    assert typo.failures == ["column m2·c2z (mcz_link2): wrong sign"]
    base = check_regressor(f"{EXAMPLE}:PlanarBaseRegressor", robot, samples=50)
    assert base.passed and base.absent == ["m_link2"], base.to_text()
    assert base.torques[1].quantity.startswith("your Y·π (π fitted)")


class _Subset:
    def __init__(self, robot, names, damage=None):
        self.inner, self.parameter_names = _Reference(robot, damage), list(names)
        self.cols = [parameters(robot).index(x) for x in names]

    def regressor(self, q, dq, ddq):
        return self.inner.regressor(q, dq, ddq)[..., self.cols]


def test_a_subset_that_cannot_span_the_torques_fails_and_labels_are_accepted():
    robot = from_text(_random_arm(np.random.default_rng(3), 2).to_urdf())
    base = base_parameters(2).columns
    ok = check_regressor(_Subset(robot, ["I1yy", "m1*c1x", *base[2:]]), robot, samples=40)
    assert ok.passed, ok.to_text()
    short = check_regressor(_Subset(robot, base[:-2] + ("mcz_link2",)), robot, samples=40)
    assert not short.passed and not short.torques[1].passed   # mcx_link2 missing: τ not spanned
    assert "mcx_link2" in short.absent


def test_bad_parameter_names_and_shapes_are_clear_errors():
    robot = from_text(_random_arm(np.random.default_rng(4), 2).to_urdf())
    with pytest.raises(InvalidInput, match="'mass_link1' is not a parameter.*valid: m_<link>"):
        check_regressor(_Named(["mass_link1"]), robot, samples=3)
    with pytest.raises(InvalidInput, match="names mcx_link1 twice"):
        check_regressor(_Named(["mcx_link1", "m1·c1x"]), robot, samples=3)
    with pytest.raises(EngineError, match="returns 2 columns and has no parameter_names"):
        check_regressor(_Named(None, columns=2), robot, samples=3)
    with pytest.raises(EngineError, match=r"returned shape \(3,\) for one state"):
        check_regressor(_Named(None, columns=None), robot, samples=3)


class _Named:
    def __init__(self, names, columns=-1):
        self.columns = len(names) if columns == -1 else columns
        if names is not None:
            self.parameter_names = names

    def regressor(self, q, dq, ddq):
        return np.zeros(3) if self.columns is None else np.zeros((2, self.columns))


def test_cli_end_to_end(tmp_path, capsys):
    out = tmp_path / "report.json"
    code = main(["check", URDF2, "--engine", f"{EXAMPLE}:PlanarRegressor", "--regressor",
                 "--samples", "40", "--json", str(out)])
    text = capsys.readouterr().out
    assert code == 0 and text.startswith("PASS") and "I1 + m1·r1² + m2·l1²" in text
    data = json.loads(out.read_text())
    assert data["passed"] and len(data["columns"]) == 8 and data["base_parameters"]["n"] == 2
    code = main(["check", URDF2, "--engine", f"{EXAMPLE}:PlanarRegressorWithATypo",
                 "--regressor", "--samples", "40"])
    assert code == 1 and "column m2·c2z (mcz_link2): wrong sign" in capsys.readouterr().out
    assert main(["check", URDF2, "--regressor", "--samples", "10"]) == 0   # Pinocchio's own
    assert "Iyy_link1  I1yy + m2·l1²" in capsys.readouterr().out
    assert main(["check", URDF2, "--engine", "lagrangian", "--regressor"]) == 2
    assert "--regressor needs --engine MODULE:ATTR" in capsys.readouterr().err
    assert main(["check", URDF2, "--engine", f"{EXAMPLE}:PlanarRegressor", "--regressor",
                 "--derivatives"]) == 2
    assert "give one" in capsys.readouterr().err
    assert main(["check", URDF2, "--engine", f"{EXAMPLE}:Nope", "--regressor"]) == 2
    assert "has no attribute 'Nope'" in capsys.readouterr().err


@needs_ur5
def test_cli_on_ur5_with_a_users_module(tmp_path, capsys):
    mine = tmp_path / "mycode.py"
    mine.write_text("import urdfdyn as ud\nfrom urdfdyn.regressors import regressor\n"
                    "class MyRegressor:\n"
                    "    def __init__(self, description):\n"
                    "        self.robot = description.robot\n"
                    "    def regressor(self, q, dq, ddq):\n"
                    "        Y = regressor(self.robot, q, dq, ddq).copy()\n"
                    "        Y[..., 11] *= -1\n"
                    "        return Y\n")
    code = main(["check", "ur5", "--engine", f"{mine}:MyRegressor", "--regressor",
                 "--samples", "20"])
    out = capsys.readouterr().out
    assert code == 1 and "column m2·c2x (mcx_upper_arm_link): wrong sign" in out


def _readme_commands():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Regressors", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```bash\n(.*?)\n```", section, flags=re.S)
    out = []
    for block in blocks:
        for line in block.replace("\\\n", " ").splitlines():
            command, _, comment = line.partition("#")
            if command.strip():
                code = int(m.group(1)) if (m := re.search(r"exit (\d)", comment)) else 0
                out.append((shlex.split(command), code))
    return out


def test_readme_regressor_commands_run_as_pasted(capsys):
    commands = _readme_commands()
    assert len(commands) >= 2
    for argv, code in commands:
        assert argv[0] == "urdfdyn"
        assert main(argv[1:]) == code, argv
        capsys.readouterr()


def test_readme_regressor_python_block_runs():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Regressors", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)\n```", section, flags=re.S)
    assert blocks
    for block in blocks:
        result = subprocess.run([sys.executable, "-c", block], cwd=ROOT, capture_output=True,
                                text=True, timeout=300,
                                env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"})
        assert result.returncode == 0, result.stderr


def test_importing_the_check_does_not_import_sympy():
    code = ("import sys, urdfdyn.check.regressor, urdfdyn.regressors.user_regressor, "
            "urdfdyn.cli._check_regressor; print('sympy' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"},
                            timeout=120)
    assert result.stdout.strip() == "False", result.stderr


@pytest.mark.parametrize("n", [2, 3])
def test_planar_regressor_agrees_with_the_symbolic_reference(n):
    """Two independent sympy derivations: Y·π (this module, from the Lagrangian in the
    regressor's parameters) and M·ddq + C·dq + g of urdfdyn.symbolic (in m, l, r, I)."""
    symbolic = pytest.importorskip("urdfdyn.symbolic")
    import sympy as sp

    from urdfdyn.regressors.planar_base import _physical_values
    from urdfdyn.regressors.planar_regressor import planar_regressor
    reg, ref = planar_regressor(n), symbolic.planar(n)
    tau_ref = ref.M * sp.Matrix(ref.ddq) + ref.C * sp.Matrix(ref.dq) + ref.g
    trig = {**{reg.c[i]: sp.cos(ref.q[i]) for i in range(n)},
            **{reg.s[i]: sp.sin(ref.q[i]) for i in range(n)},
            **{reg.dq[i]: ref.dq[i] for i in range(n)},
            **{reg.ddq[i]: ref.ddq[i] for i in range(n)}}
    physical = _physical_values(n)
    tau_mine = (reg.Y * sp.Matrix([physical.get(p, p) for p in reg.params])).xreplace(trig)
    args = [*ref.q, *ref.dq, *ref.ddq, *ref.parameters()]
    f_ref, f_mine = sp.lambdify(args, tau_ref, "numpy"), sp.lambdify(args, tau_mine, "numpy")
    rng = np.random.default_rng(n)
    for _ in range(5):
        x = list(rng.uniform(-2, 2, 3 * n)) + list(rng.uniform(0.1, 2.0, len(args) - 3 * n))
        a, b = np.array(f_mine(*x), dtype=float), np.array(f_ref(*x), dtype=float)
        # two exact formulas evaluated in floating point: rounding only
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_misnamed_extra_and_wrong_columns_are_told_apart():
    robot = from_text(_random_arm(np.random.default_rng(5), 2).to_urdf())
    p = parameters(robot)
    k = {name: p.index(name) for name in ("mcx_link2", "mcy_link2", "Iyy_link2", "mcz_link2")}

    def damage(Y):
        Y[..., k["mcx_link2"]] = Y[..., k["Iyy_link2"]]      # misnamed: it is I2yy's column
        Y[..., k["mcy_link2"]] = 1.0                         # zero in the reference
        Y[..., k["mcz_link2"]] += 0.5                        # an added constant: just wrong
    report = check_regressor(_Reference(robot, damage), robot, samples=20, base=False)
    assert report.failures == [
        "column m2·c2x (mcx_link2): equals column I2yy (Iyy_link2): swapped or misnamed",
        "column m2·c2y (mcy_link2): extra (nonzero where the reference is zero)",
        "column m2·c2z (mcz_link2): wrong"], report.to_text()
    assert report.base is None


def test_coupled_mimic_joints_and_failing_user_code_are_clear_errors(tmp_path, capsys):
    from support.gripper import gripper_urdf
    from urdfdyn.errors import UnsupportedJoint
    from urdfdyn.regressors.reference import ReferenceRegressor
    coupled = from_text(gripper_urdf(), mimic="coupled")
    with pytest.raises(UnsupportedJoint, match="coupled mimic joint.*--mimic independent") as err:
        check_regressor(ReferenceRegressor(coupled), coupled, samples=3)
    assert err.value.joint == "finger_mimic"
    independent = from_text(gripper_urdf(), mimic="independent")
    assert check_regressor(ReferenceRegressor(independent), independent, samples=10).passed
    mine = tmp_path / "broken.py"
    mine.write_text("class R:\n    def __init__(self, arm):\n        pass\n\n"
                    "    def regressor(self, q, dq, ddq):\n        return 1 / 0\n")
    assert main(["check", URDF2, "--engine", f"{mine}:R", "--regressor"]) == 2
    err_text = capsys.readouterr().err
    assert "raised ZeroDivisionError" in err_text and f"{mine}:6" in err_text
