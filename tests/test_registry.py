"""The engine registry: names the CLI accepts, a new engine in one entry, MODULE:ATTR without
global state, and the README's user engine through `check` and `simulate`."""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.cli.main import main
from urdfdyn.engines import registry
from urdfdyn.engines.base import Engine
from urdfdyn.engines.registry import EngineEntry, build_engine, engine_help, engine_names
from urdfdyn.engines.user import UserEngine
from urdfdyn.model.robot import from_text

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
MYCODE = str(ROOT / "examples" / "mycode.py")


def test_the_registry_lists_the_builtin_engines_and_builds_them():
    assert engine_names() == ("auto", "lagrangian", "newton-euler", "tree", "pinocchio")
    robot = ud.load(URDF2, geometry=False)
    for name in engine_names():
        engine = build_engine(name, robot)
        assert isinstance(engine, Engine), name
        assert engine.joint_names == tuple(robot.dof_names)
    assert engine_help().endswith("or MODULE:ATTR (a user's engine)")
    assert all(name in engine_help() for name in engine_names())


@pytest.mark.parametrize("name", engine_names())
def test_check_accepts_every_registered_engine(capsys, name):
    assert main(["check", URDF2, "--engine", name, "--samples", "20"]) == 0
    assert capsys.readouterr().out.startswith("PASS: ")


@pytest.mark.parametrize("name", engine_names())
def test_simulate_accepts_every_registered_engine(capsys, name):
    assert main(["simulate", URDF2, "--engine", name, "--duration", "0.01", "--quiet"]) == 0
    assert "simulated planar_2dof" in capsys.readouterr().out


def test_entries_know_which_robots_they_apply_to():
    planar, ur5 = ud.load(URDF2, geometry=False), ud.load("ur5", geometry=False)
    applies = {name: entry.applies for name, entry in registry.ENGINES.items()}
    assert applies["lagrangian"](planar) and not applies["lagrangian"](ur5)
    assert applies["tree"] is None and applies["pinocchio"] is None   # floating bases too


@pytest.mark.parametrize("command", ["check", "simulate"])
def test_help_texts_list_the_registry(capsys, command):
    try:
        assert main([command, "--help"]) == 0
    except SystemExit as exc:   # argparse's --help exits 0
        assert exc.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert " ".join(engine_help().split()) in text


def test_an_unknown_engine_names_the_choices(capsys):
    assert main(["simulate", URDF2, "--engine", "bogus", "--duration", "0.01"]) == 2
    err = capsys.readouterr().err
    assert "'bogus' is not one of " + engine_help() in err


def test_one_entry_makes_a_new_engine_usable(monkeypatch, capsys):
    class Toy(ud.PinocchioDynamics):
        name = "toy"

    monkeypatch.setitem(registry.ENGINES, "toy",
                        EngineEntry("toy", lambda robot, **options: Toy(robot, **options),
                                    "a test engine"))
    robot = ud.load(URDF2, geometry=False)
    assert isinstance(build_engine("toy", robot, gravity=1.62), Toy)
    assert "toy" in engine_names() and "toy" in engine_help()
    assert main(["check", URDF2, "--engine", "toy", "--samples", "10"]) == 0
    assert capsys.readouterr().out.startswith("PASS: toy vs pinocchio")


def test_planar_engines_refuse_a_non_planar_robot():
    robot = ud.load("ur5", geometry=False)
    with pytest.raises(ud.errors.InvalidUrdf,
                       match="engine 'lagrangian' handles planar chains only"):
        build_engine("lagrangian", robot)
    assert build_engine("auto", robot).name == "tree"   # auto: tree for anything not planar


# ---------------------------------------------------------------------------- MODULE:ATTR
def test_a_user_file_leaves_sys_path_and_sys_modules_alone():
    robot = ud.load(URDF2, geometry=False)
    path, modules = list(sys.path), set(sys.modules)
    engine = build_engine(f"{MYCODE}:MyDynamics", robot)
    assert sys.path == path and set(sys.modules) == modules
    assert isinstance(engine, UserEngine) and engine.name == "MyDynamics"


def test_a_dotted_module_from_the_current_folder_leaves_sys_path_alone(tmp_path, monkeypatch):
    (tmp_path / "herecode.py").write_text(pathlib.Path(MYCODE).read_text())
    monkeypatch.chdir(tmp_path)
    monkeypatch.delitem(sys.modules, "herecode", raising=False)
    path = list(sys.path)
    robot = ud.load(URDF2, geometry=False)
    try:
        assert build_engine("herecode:MyDynamics", robot).name == "MyDynamics"
        assert sys.path == path
    finally:
        sys.modules.pop("herecode", None)


def test_readme_user_engine_simulates_and_checks(capsys, tmp_path):
    out = tmp_path / "run.npz"
    assert main(["simulate", URDF2, "--engine", f"{MYCODE}:MyDynamics", "--duration", "0.5",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "MyDynamics engine" in text
    user = ud.Trajectory.load(out)
    # the same run on the Lagrangian engine: the user's closed form is exact, the derived
    # forward dynamics is a solve with the user's M, so both runs agree to rounding (1e-9 rad
    # after 500 semi-implicit Euler steps leaves room for the amplified round-off of a
    # chaotic double pendulum over 0.5 s)
    assert main(["simulate", URDF2, "--engine", "lagrangian", "--duration", "0.5",
                 "--torque-limits", "none", "-o", str(tmp_path / "lag.npz")]) == 0
    lag = ud.Trajectory.load(tmp_path / "lag.npz")
    assert np.max(np.abs(user.q - lag.q)) < 1e-9
    capsys.readouterr()
    assert main(["check", URDF2, "--engine", f"{MYCODE}:MyDynamics", "--samples", "100"]) == 0
    assert capsys.readouterr().out.startswith("PASS: MyDynamics vs pinocchio")


def test_joint_names_come_from_the_urdf():
    arm = ud.PlanarArm.preset("planar_2dof")
    text = arm.to_urdf().replace('name="joint1"', 'name="shoulder"').replace(
        'name="joint2"', 'name="elbow"')
    robot = from_text(text, geometry=False)
    for name in ("lagrangian", "newton-euler", "auto", "tree", "pinocchio"):
        assert build_engine(name, robot).joint_names == ("shoulder", "elbow"), name
    planar = build_engine("lagrangian", robot)
    assert planar.identity.urdf_sha256 == robot.sha256
    assert isinstance(planar.arm, ud.PlanarArm) and not hasattr(planar, "robot")
