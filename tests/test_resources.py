"""Bounded resources: DOF and depth limits, no recursion on URDF trees, check's memory budget,
the simulation step bound, and robots without a movable joint (issue 10, point 6).

Every refusal is checked to come before the allocation: the tests run in seconds although the
refused runs would need gigabytes (a 600-DOF ``pinocchio.Data`` alone is ~14 GB).
"""

from __future__ import annotations

import ast
import pathlib
import sys

import numpy as np
import pytest

import urdfdyn as ud
from support.bigtrees import chain_urdf, star_urdf
from urdfdyn.cli.main import main
from urdfdyn.model import limits
from urdfdyn.model.robot import from_text
from urdfdyn.model.urdf_text import parse_urdf_text
from urdfdyn.model.urdf_tree import UrdfTree
from urdfdyn.sim.recorder import MAX_STEPS, RunSettings

SRC = pathlib.Path(__file__).resolve().parents[1] / "src" / "urdfdyn"
ARM2 = str(pathlib.Path(__file__).resolve().parents[1] / "urdf" / "planar_2dof.urdf")


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def _one_line_error(capsys, code=2):
    """The one error line on stderr (urdfdyn's own lint warnings may come before it)."""
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if ": error:" in line]
    assert len(errors) == 1 and err[-1] == errors[0] and "internal error" not in errors[0], err
    assert all(line.startswith("urdfdyn ") and ": warning:" in line for line in err[:-1]), err
    return errors[0]


# ---------------------------------------------------------------- DOF and depth limits
def test_a_5000_link_chain_inspects_with_size_warnings(tmp_path, capsys):
    """No recursion on the tree anywhere inspect goes; Pinocchio (recursive in C++, it would
    crash near 3,800 links) is not asked and the report says why. Measured: ~3 s unloaded."""
    path = _write(tmp_path, "chain5000.urdf", chain_urdf(5000))
    assert main(["inspect", path, "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "5001 links deep" in out and f"more than the {limits.MAX_TREE_DEPTH}" in out
    assert "5000 degrees of freedom" in out


@pytest.mark.parametrize("command", [["check", "--samples", "2"],
                                     ["simulate", "--duration", "0.01"],
                                     ["inspect"]])
def test_every_command_refuses_or_reads_a_deep_chain(tmp_path, capsys, command):
    path = _write(tmp_path, "deep.urdf", chain_urdf(limits.MAX_TREE_DEPTH, kind="fixed"))
    code = main([command[0], path, *command[1:]])
    if command[0] == "inspect":
        assert code == 0   # 0 DOF, valid: a warning only
        assert "links deep" in capsys.readouterr().out
        return
    assert code == 2
    line = _one_line_error(capsys)
    assert f"{limits.MAX_TREE_DEPTH + 1} links deep" in line and "inspect" in line


def test_the_depth_limit_is_the_number_of_links_on_the_longest_path():
    for n in (0, 1, 7, limits.MAX_TREE_DEPTH - 1):
        assert limits.tree_depth(parse_urdf_text(chain_urdf(n))) == n + 1
    assert limits.tree_depth(parse_urdf_text(star_urdf(50))) == 2
    # the deepest tree that loads: MAX_TREE_DEPTH links (fixed joints: no DOF, no Data cost)
    robot = from_text(chain_urdf(limits.MAX_TREE_DEPTH - 1, kind="fixed"), geometry=False)
    assert robot.nv == 0


@pytest.mark.parametrize("urdf", [chain_urdf(limits.MAX_DOF + 1), star_urdf(10_000)],
                         ids=["chain-257", "star-10000"])
@pytest.mark.parametrize("command", [["check", "--samples", "2"],
                                     ["simulate", "--duration", "0.01"]])
def test_too_many_dof_is_refused_before_pinocchio_builds(tmp_path, capsys, urdf, command):
    """Before: MemoryError (600 links) or the kernel's OOM killer (10,000-joint star)."""
    path = _write(tmp_path, "big.urdf", urdf)
    assert main([command[0], path, *command[1:]]) == 2
    line = _one_line_error(capsys)
    assert "degrees of freedom" in line and f"the {limits.MAX_DOF} urdfdyn loads" in line
    assert "GiB" in line and "inspect" in line


def test_dof_count_matches_pinocchio_and_counts_the_floating_base(tmp_path):
    rng = np.random.default_rng(3)
    from support.urdfgen import random_tree_urdf
    for _ in range(5):
        text = random_tree_urdf(rng, n_moving=int(rng.integers(1, 8)),
                                n_fixed=int(rng.integers(0, 4)))
        urdf = parse_urdf_text(text)
        for floating in (False, True):
            robot = from_text(text, geometry=False, floating_base=floating)
            assert limits.count_dof(urdf, floating=floating) == robot.nv
    assert limits.count_dof(parse_urdf_text(chain_urdf(limits.MAX_DOF - 5)), floating=True) \
        == limits.MAX_DOF + 1
    with pytest.raises(ud.errors.InvalidUrdf, match="degrees of freedom"):
        from_text(chain_urdf(limits.MAX_DOF - 5), geometry=False, floating_base=True)


_MEASURE = """
import sys
import pinocchio as pin
sys.path.insert(0, sys.argv[1])
from support.bigtrees import chain_urdf
def peak():   # VmHWM: this process image's resident high-water mark (ru_maxrss is inherited)
    with open("/proc/self/status") as f:
        return next(int(x.split()[1]) * 1024 for x in f if x.startswith("VmHWM:"))
model = pin.buildModelFromXML(chain_urdf(int(sys.argv[2])))
before = peak()
data = model.createData()
print(peak() - before)
"""


@pytest.mark.skipif(not pathlib.Path("/proc/self/status").exists(), reason="needs Linux /proc")
def test_the_data_estimate_bounds_what_pinocchio_allocates():
    """The estimate behind MAX_DOF matches Pinocchio: the peak memory createData adds (in a fresh
    process; the binding returns Data by copy, so the peak is ~2× the ~35 B·nv³ it keeps) lies
    between half the estimate and the estimate (measured 66-86 B·nv³ for nv = 50..300; the
    estimate is 72 B·nv³ plus lower terms). A Pinocchio whose Data shrinks or grows fails this
    test, and MAX_DOF should then follow."""
    import subprocess
    nv = 120
    out = subprocess.run([sys.executable, "-c", _MEASURE, str(pathlib.Path(__file__).parent),
                          str(nv)], capture_output=True, text=True, check=True).stdout
    measured = int(out.split()[-1])
    estimate = limits.pinocchio_data_bytes(nv)
    assert estimate / 2 <= measured <= estimate, (measured, estimate)
    assert limits.pinocchio_data_bytes(limits.MAX_DOF) <= 1.2 * 2**30
    assert limits.pinocchio_data_bytes(600) > 13e9


def test_no_function_in_urdfdyn_calls_itself():
    """Recursion depth grows with the input (a URDF tree, a nested file): every walk is a loop.
    A function calling itself by name (or a method calling ``self.<its name>``) is a new member
    of the class this test catches. ``to_jsonable`` walks urdfdyn's own report dicts (depth
    fixed by the code), never file input."""
    allowed = {("_util/jsonio.py", "to_jsonable")}
    found = []
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        methods = {id(f) for c in ast.walk(tree) if isinstance(c, ast.ClassDef)
                   for f in c.body if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))}
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            local = {a.asname or a.name for node in ast.walk(func)
                     if isinstance(node, (ast.Import, ast.ImportFrom)) for a in node.names}
            for call in ast.walk(func):
                if not isinstance(call, ast.Call):
                    continue
                f = call.func
                if id(func) in methods:
                    hit = (isinstance(f, ast.Attribute) and f.attr == func.name
                           and isinstance(f.value, ast.Name) and f.value.id in ("self", "cls"))
                else:
                    hit = isinstance(f, ast.Name) and f.id == func.name and f.id not in local
                if hit and (str(path.relative_to(SRC)), func.name) not in allowed:
                    found.append(f"{path.relative_to(SRC)}:{func.lineno} {func.name}")
    assert found == []


def test_the_tree_walk_handles_a_chain_deeper_than_pythons_recursion_limit():
    n = 30_000
    tree = UrdfTree.build([f"l{k}" for k in range(n)],
                          [(f"j{k}", f"l{k}", f"l{k + 1}") for k in range(n - 1)])
    assert len(tree.order) == n - 1 and max(tree.depth.values()) == n - 2


# ---------------------------------------------------------------- check's memory budget
def test_check_refuses_samples_that_exceed_the_memory_budget(capsys):
    n = 40
    fits = limits.CHECK_MEMORY_BUDGET // limits.crosscheck_bytes(n, 1)
    limits.check_crosscheck_memory(n, int(fits))          # at the budget: accepted
    with pytest.raises(ud.errors.InvalidInput, match=f"--samples {fits} or fewer"):
        limits.check_crosscheck_memory(n, int(fits) + 1)
    # through the command: refused before the states are drawn (2 DOF would need 2e12 samples)
    samples = limits.CHECK_MEMORY_BUDGET // limits.crosscheck_bytes(2, 1) + 1
    assert main(["check", ARM2, "--samples", str(samples)]) == 2
    line = _one_line_error(capsys)
    assert "budget" in line and "--samples" in line


# ---------------------------------------------------------------- simulation step count
@pytest.mark.parametrize("duration, dt, every", [(1e6, 1e-3, 10**9), (1e300, 1e-300, 1),
                                                (float(MAX_STEPS) + 1, 1.0, MAX_STEPS)])
def test_the_step_count_is_bounded_whatever_is_recorded(ref2, duration, dt, every):
    with pytest.raises(ud.errors.InvalidInput, match="steps, more than the 1e\\+08 allowed"):
        ud.simulate(ref2, [0.1, 0.2], duration=duration, dt=dt, record_every=every)


def test_the_step_bound_holds_for_integrators_run_directly():
    with pytest.raises(ud.errors.InvalidInput, match="steps must be an integer"):
        RunSettings(dt=1e-3, steps=MAX_STEPS + 1, torque_limits=np.full(2, np.inf))
    assert RunSettings(dt=1e-3, steps=MAX_STEPS, torque_limits=np.full(2, np.inf)).steps


def test_simulate_cli_refuses_too_many_steps(capsys):
    code = main(["simulate", ARM2, "--duration", "1e7", "--record-every", "1000000000"])
    assert code == 2
    assert "allowed in one run" in _one_line_error(capsys)


# ---------------------------------------------------------------- no movable joint
NO_JOINT = {
    "one-link": '<robot name="rock"><link name="base"/></robot>',
    "welded": ('<robot name="statue"><link name="base"/><link name="body">'
               '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
               'iyz="0" izz="0.01"/></inertial></link><joint name="weld" type="fixed">'
               '<parent link="base"/><child link="body"/></joint></robot>'),
}


@pytest.mark.parametrize("name", NO_JOINT)
@pytest.mark.parametrize("command", [["check"], ["check", "--engine", "tree"],
                                     ["simulate", "--duration", "0.01"],
                                     ["simulate", "--engine", "tree", "--duration", "0.01"]])
def test_a_robot_without_movable_joints_is_a_clear_error(tmp_path, capsys, name, command):
    path = _write(tmp_path, f"{name}.urdf", NO_JOINT[name])
    assert main([command[0], path, *command[1:]]) == 2
    line = _one_line_error(capsys)
    assert "has no movable joint: nothing to " + command[0] in line


@pytest.mark.parametrize("name", NO_JOINT)
def test_the_api_refuses_a_robot_without_movable_joints(name):
    reference = ud.PinocchioDynamics(from_text(NO_JOINT[name], geometry=False))
    with pytest.raises(ud.errors.InvalidInput, match="nothing to check"):
        ud.crosscheck(reference, reference, samples=3)
    with pytest.raises(ud.errors.InvalidInput, match="nothing to simulate"):
        ud.simulate(reference, [], duration=0.01, dt=1e-3)
