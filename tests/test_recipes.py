"""Engines, robots and trajectories pickle as recipes and come back computing the same bits."""

import pickle
import threading

import numpy as np
import pytest

import urdfdyn as ud
from support.gripper import gripper_urdf
from urdfdyn.engines.recipes import check_sendable, portable_dumps
from urdfdyn.engines.registry import build_engine
from urdfdyn.engines.tree import TreeDynamics
from urdfdyn.engines.user import wrap_engine
from urdfdyn.errors import EngineError, InvalidModel
from urdfdyn.model.robot import from_text
from urdfdyn.model.urdf_text import parse_urdf_text

PLANAR = "urdf/planar_6dof.urdf"


def _same_dynamics(a, b, rng):
    """The two engines give identical bits (the rebuilt engine is the same model, same code)."""
    q, dq, tau = rng.normal(size=(3, 32, a.n_dof))
    assert np.array_equal(a.forward_dynamics(q, dq, tau), b.forward_dynamics(q, dq, tau))
    assert np.array_equal(a.mass_matrix(q), b.mass_matrix(q))
    assert np.array_equal(a.inverse_dynamics(q, dq, tau), b.inverse_dynamics(q, dq, tau))
    assert a.joint_names == b.joint_names and a.identity == b.identity


@pytest.mark.parametrize("name", ["pinocchio", "tree", "lagrangian", "newton-euler"])
def test_registered_engines_round_trip(name):
    engine = build_engine(name, ud.load(PLANAR))
    copy = pickle.loads(pickle.dumps(engine))
    assert type(copy) is type(engine) and copy is not engine
    _same_dynamics(engine, copy, np.random.default_rng(1))


def test_pinocchio_options_travel():
    engine = build_engine("pinocchio", ud.load(PLANAR, geometry=False), gravity=3.5, threads=2)
    copy = pickle.loads(pickle.dumps(engine))
    assert (copy.gravity, copy.threads) == (3.5, 2)
    assert copy.robot.visual_model is None   # loaded without geometry: rebuilt without it
    _same_dynamics(engine, copy, np.random.default_rng(2))


@pytest.mark.parametrize("floating", [False, True])
def test_coupled_mimic_tree_round_trip(floating):
    robot = from_text(gripper_urdf(), geometry=False, floating_base=floating)
    engine = build_engine("tree", robot)
    copy = pickle.loads(pickle.dumps(engine))
    assert type(copy).__name__ == "CoupledTreeDynamics" and copy.mimics == engine.mimics
    rng = np.random.default_rng(3)
    q, dq = rng.normal(size=(2, 16, engine.n_dof))
    assert np.array_equal(engine.mass_matrix(q), copy.mass_matrix(q))
    assert np.array_equal(engine.bias_forces(q, dq), copy.bias_forces(q, dq))


def test_tree_from_text_pickles_its_state():
    engine = TreeDynamics(parse_urdf_text(ud.load(PLANAR).urdf.text))   # no robot kept
    _same_dynamics(engine, pickle.loads(pickle.dumps(engine)), np.random.default_rng(4))


def test_robot_is_rebuilt_from_its_text():
    robot = ud.load(PLANAR)
    copy = pickle.loads(pickle.dumps(robot))
    assert copy.model == robot.model and copy.dof_names == robot.dof_names
    assert copy.urdf.text == robot.urdf.text and copy.source == robot.source
    assert copy.visual_model is not None and copy.parser_messages == robot.parser_messages


def test_a_model_changed_after_loading_is_refused():
    robot = ud.load(PLANAR, geometry=False)
    robot.model.inertias[2].mass = 7.0
    with pytest.raises(InvalidModel, match="changed after loading"):
        pickle.loads(pickle.dumps(robot))
    engine = build_engine("pinocchio", ud.load(PLANAR, geometry=False))
    engine.model.inertias[2].mass = 7.0
    with pytest.raises(EngineError, match="cannot be rebuilt.*changed after the engine"):
        check_sendable(engine)


def test_a_subclass_with_its_own_constructor_pickles_its_state():
    class Scaled(ud.LagrangianDynamics):   # a user's subclass: its __init__ is not urdfdyn's
        def __init__(self, arm, scale):
            super().__init__(arm)
            self.scale = scale

    engine = Scaled(ud.PlanarArm.from_urdf(PLANAR), 2.0)
    reduced = engine.__reduce_ex__(5)
    assert reduced[0].__name__ == "__newobj__"   # the default reduction, not the recipe
    assert reduced[2]["scale"] == 2.0


def test_user_file_engine_is_sent_by_value():
    robot = ud.load("urdf/planar_2dof.urdf", geometry=False)
    engine = build_engine("examples/mycode.py:MyDynamics", robot)
    check_sendable(engine)   # its module is no longer importable: cloudpickle sends the class
    copy = pickle.loads(portable_dumps(engine))
    _same_dynamics(engine, copy, np.random.default_rng(5))


class _Locked:
    """A user's engine holding a lock, which cannot be pickled."""

    def __init__(self):
        self.lock = threading.Lock()

    def forward_dynamics(self, q, dq, tau):
        return np.asarray(tau, float)


def test_an_unpicklable_user_engine_names_what_cannot_be_sent():
    engine = wrap_engine(_Locked(), ud.load("urdf/planar_2dof.urdf", geometry=False))
    with pytest.raises(EngineError, match=r"cannot be sent.*wrapped\.lock \(lock\)"):
        check_sendable(engine)


def test_trajectory_pickles_with_its_energies():
    engine = build_engine("pinocchio", ud.load(PLANAR, geometry=False))
    run = ud.simulate(engine, np.full(6, 0.2), duration=0.02)
    copy = pickle.loads(pickle.dumps(run))
    assert np.array_equal(copy.q, run.q) and np.array_equal(copy.total_energy, run.total_energy)
    assert copy.metadata == run.metadata


@pytest.mark.parametrize("name", ["pinocchio", "tree"])
def test_a_floating_base_round_trips(name):
    robot = ud.load("examples/floating_box.urdf", floating_base=True, geometry=False)
    engine = build_engine(name, robot)
    copy = pickle.loads(pickle.dumps(engine))
    assert copy.robot.floating_base and copy.joint_names == engine.joint_names
    rng = np.random.default_rng(6)
    q = robot.q_from_angles(rng.normal(size=(8, robot.nv)))   # configurations, unit quaternions
    dq, tau = rng.normal(size=(2, 8, robot.nv))
    assert np.array_equal(engine.forward_dynamics(q, dq, tau), copy.forward_dynamics(q, dq, tau))


def test_a_xacro_robot_travels_as_its_expansion():
    robot = ud.load("tests/data/xacro/robot/arm.urdf.xacro", geometry=False,
                    package_dirs=["tests/data/xacro/packages"],
                    xacro_args=["prefix:=left_", "upper_mass:=3"])
    copy = pickle.loads(pickle.dumps(robot))   # no xacro run: the expanded text is rebuilt
    assert copy.model == robot.model and copy.urdf.path == robot.urdf.path


def test_built_in_controllers_pickle_as_their_recipe():
    """A built-in controller holds the engine's single-state functions (library functions that do
    not pickle); it travels as its factory and arguments and is rebuilt alike: the same torque
    bit for bit, and its fast loop law is back."""
    from urdfdyn.sim.controllers import (
        computed_torque,
        gravity_compensation,
        pd_gravity,
        zero_torque,
    )

    engine = ud.PinocchioDynamics(ud.load("urdf/planar_3dof.urdf", geometry=False))
    rng = np.random.default_rng(5)
    q, dq, target = rng.normal(size=(3, 3))
    for controller in (zero_torque(engine), gravity_compensation(engine),
                       pd_gravity(engine, target, kp=30, kd=4), computed_torque(engine, target)):
        copy = pickle.loads(pickle.dumps(controller))
        np.testing.assert_array_equal(copy(q, dq, 0.1), controller(q, dq, 0.1))
        assert copy.description == controller.description
        assert (copy.loop_law() is None) == (controller.loop_law() is None)
