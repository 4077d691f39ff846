"""The engine contract: every engine is an Engine, one singular-M policy, and a user's engine
wrapped once (batched or single-state alike, shapes checked at every call, derived methods)."""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.numerics import EXACT, rel_err
from support.urdfgen import ZERO_TIP
from urdfdyn.engines.base import Engine
from urdfdyn.engines.registry import build_engine, engine_names
from urdfdyn.engines.tree import TreeDynamics
from urdfdyn.engines.user import UserEngine, wrap_engine
from urdfdyn.errors import EngineError
from urdfdyn.model.robot import from_text


def test_every_builtin_engine_is_an_engine():
    arm = ud.PlanarArm.preset("planar_3dof")
    robot = from_text(arm.to_urdf(), geometry=False)
    engines = [ud.PinocchioDynamics(robot), ud.LagrangianDynamics(arm),
               ud.NewtonEulerDynamics(arm), TreeDynamics(robot)]
    engines += [build_engine(name, robot) for name in engine_names()]
    for engine in engines:
        assert isinstance(engine, Engine), type(engine)
        assert engine.n_dof == 3 and engine.joint_names == ("joint1", "joint2", "joint3")
        assert engine.limits().n == 3 and engine.identity.name == arm.name


def test_planar_engines_take_joint_names_from_the_emitted_urdf():
    arm = ud.PlanarArm.uniform(4)
    names = tuple(from_text(arm.to_urdf(), geometry=False).dof_names)
    for engine in (ud.LagrangianDynamics(arm), ud.NewtonEulerDynamics(arm)):
        assert engine.joint_names == names
        assert engine.arm is not None and not hasattr(engine, "robot")


# ---------------------------------------------------------------------------- singular M
def _massless_tip_robot():
    """A 2-link chain whose tip link ('wrist' moves it) has (numerically) no mass: 5e-324 kg
    and kg·m² are > 0, so a PlanarArm accepts them, and make M singular to working precision."""
    arm = ud.PlanarArm("tip", [ud.Link(mass=1.0, length=0.5, inertia=0.02),
                               ud.Link(mass=5e-324, length=0.5, inertia=5e-324)])
    text = arm.to_urdf().replace('name="joint1"', 'name="shoulder"').replace(
        'name="joint2"', 'name="wrist"')
    return from_text(text, geometry=False)




@pytest.mark.parametrize("batch", [None, 1, 50])
def test_every_engine_names_the_joint_that_moves_no_mass(batch):
    robot = _massless_tip_robot()
    engines = [build_engine(name, robot) for name in engine_names()]
    engines.append(wrap_engine(_SingleState(ud.LagrangianDynamics(_arm(robot))), robot))
    shape = (2,) if batch is None else (batch, 2)
    rng = np.random.default_rng(0)
    q, dq, tau = (rng.uniform(-1, 1, shape) for _ in range(3))
    for engine in engines:
        with pytest.raises(ud.errors.InvalidModel, match="wrist") as info:
            engine.forward_dynamics(q, dq, tau)
        assert info.value.joint == "wrist", engine


def test_an_exactly_massless_joint_in_pinocchio_and_tree():
    robot = from_text(ZERO_TIP, geometry=False)
    for engine in (ud.PinocchioDynamics(robot), TreeDynamics(robot)):
        with pytest.raises(ud.errors.InvalidModel) as info:
            engine.forward_dynamics([0.1, 0.2], [0.0, 0.0], [0.0, 0.0])
        assert info.value.joint == "wrist"


def test_non_finite_states_are_not_a_model_error():
    """A diverging simulation gives NaN states: they pass through (the simulator reports the
    divergence), they do not turn into an InvalidModel."""
    arm = ud.PlanarArm.preset("planar_2dof")
    robot = from_text(arm.to_urdf(), geometry=False)
    for engine in (ud.PinocchioDynamics(robot), ud.LagrangianDynamics(arm),
                   ud.NewtonEulerDynamics(arm), TreeDynamics(robot)):
        out = engine.forward_dynamics([np.nan, 0.0], [0.0, 0.0], [0.0, 0.0])
        assert not np.isfinite(out).all()


# ---------------------------------------------------------------------------- UserEngine
def _arm(robot):
    return ud.PlanarArm.from_urdf(robot.urdf)


class _Batched:
    """A user's engine that takes batches (M, C, g only).

    ``calls[method]`` lists ``np.ndim(q)`` of every call the method answered (1: one state,
    2: a batch).
    """

    def __init__(self, engine):
        self.e = engine
        self.calls = {"mass_matrix": [], "coriolis_matrix": [], "gravity_vector": []}

    def mass_matrix(self, q):
        self.calls["mass_matrix"].append(np.ndim(q))
        return self.e.mass_matrix(q)

    def coriolis_matrix(self, q, dq):
        self.calls["coriolis_matrix"].append(np.ndim(q))
        return self.e.coriolis_matrix(q, dq)

    def gravity_vector(self, q):
        self.calls["gravity_vector"].append(np.ndim(q))
        return self.e.gravity_vector(q)


class _SingleState(_Batched):
    """The same methods, refusing anything but one state (like the article's classes); a
    refused call is not counted in ``calls``."""

    def mass_matrix(self, q):
        if np.ndim(q) != 1:
            raise TypeError("one state at a time")
        return super().mass_matrix(q)

    def coriolis_matrix(self, q, dq):
        if np.ndim(q) != 1:
            raise TypeError("one state at a time")
        return super().coriolis_matrix(q, dq)

    def gravity_vector(self, q):
        if np.ndim(q) != 1:
            raise TypeError("one state at a time")
        return super().gravity_vector(q)


def test_single_state_and_batched_user_engines_agree():
    arm = ud.PlanarArm.preset("planar_3dof")
    lag = ud.LagrangianDynamics(arm)
    batched_user, single_user = _Batched(lag), _SingleState(lag)
    batched, single = wrap_engine(batched_user, arm), wrap_engine(single_user, arm)
    assert batched.provided == single.provided == {"mass_matrix", "coriolis_matrix",
                                                   "gravity_vector"}
    rng = np.random.default_rng(7)
    q, dq, x = (rng.uniform(-2, 2, (40, 3)) for _ in range(3))
    # a batched call and one call per state may round differently (other BLAS kernels); 1e-12
    # relative is far below any modelling error and far above that rounding
    for method, args in (("mass_matrix", (q,)), ("coriolis_matrix", (q, dq)),
                         ("gravity_vector", (q,)), ("inverse_dynamics", (q, dq, x)),
                         ("forward_dynamics", (q, dq, x)), ("kinetic_energy", (q, dq)),
                         ("potential_energy", (q,)), ("bias_forces", (q, dq))):
        a, b = getattr(batched, method)(*args), getattr(single, method)(*args)
        assert a.shape == b.shape and rel_err(a, b) < 1e-12, method
    # decided once per method: from now on a batch is one call to the batched engine and one
    # call per state to the single-state one
    for user in (batched_user, single_user):
        for log in user.calls.values():
            log.clear()
    batched.mass_matrix(q)
    single.mass_matrix(q)
    assert batched_user.calls["mass_matrix"] == [2]
    assert single_user.calls["mass_matrix"] == [1] * len(q)


def test_derived_methods_match_the_reference():
    """inverse/forward dynamics, KE and PE derived from the user's M, C and g equal Pinocchio's
    to EXACT (PE by an 8-node Gauss–Legendre line integral of g, exact to rounding here)."""
    arm = ud.PlanarArm.preset("planar_4dof")
    ref = ud.PinocchioDynamics(from_text(arm.to_urdf(), geometry=False), gravity=arm.gravity)
    user = wrap_engine(_SingleState(ud.NewtonEulerDynamics(arm)), ref)
    rng = np.random.default_rng(3)
    q, dq, ddq = (rng.uniform(-3, 3, (25, 4)) for _ in range(3))
    tau = ref.inverse_dynamics(q, dq, ddq)
    assert rel_err(user.inverse_dynamics(q, dq, ddq), tau) < EXACT
    assert rel_err(user.forward_dynamics(q, dq, tau), ddq) < 1e-8   # a solve: κ(M)·eps
    assert rel_err(user.kinetic_energy(q, dq), ref.kinetic_energy(q, dq)) < EXACT
    pe = ref.potential_energy(q) - ref.potential_energy(np.zeros(4))
    assert rel_err(user.potential_energy(q), pe) < EXACT


def test_what_cannot_be_derived_is_a_clear_engine_error():
    class OnlyGravity:
        def gravity_vector(self, q):
            return np.zeros(2)

    engine = wrap_engine(OnlyGravity(), ud.PlanarArm.preset("planar_2dof"))
    assert engine.provided == {"gravity_vector"}
    with pytest.raises(EngineError, match="no forward_dynamics.*mass_matrix"):
        engine.forward_dynamics(np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(EngineError, match="none of the protocol methods"):
        wrap_engine(object(), ud.PlanarArm.preset("planar_2dof"))


@pytest.mark.parametrize("batched", [True, False])
def test_a_wrong_shape_is_caught_at_every_call(batched):
    """After 8 good calls the method returns 3 numbers per state instead of 2: caught at that
    call, not only on the first."""
    calls = []

    class Flaky:
        def gravity_vector(self, q):
            q = np.asarray(q)
            if not batched and q.ndim != 1:
                raise TypeError("one state at a time")
            calls.append(q.ndim)
            out = np.cos(q)
            return np.concatenate([out, out[..., :1]], axis=-1) if len(calls) > 8 else out

    engine = wrap_engine(Flaky(), ud.PlanarArm.preset("planar_2dof"))
    q = np.zeros((3, 2))
    for _ in range(2):
        assert engine.gravity_vector(q).shape == (3, 2)
    wrong = r"gravity_vector returned shape \((3, )?3,?\).*expected"
    with pytest.raises(EngineError, match=wrong):
        for _ in range(10):
            engine.gravity_vector(q)


def test_user_joint_order_is_mapped_by_name():
    arm = ud.PlanarArm.preset("planar_2dof")
    lag = ud.LagrangianDynamics(arm)

    class Reversed:
        joint_names = ("joint2", "joint1")

        def gravity_vector(self, q):
            return lag.gravity_vector(np.asarray(q)[..., ::-1])[..., ::-1]

    engine = wrap_engine(Reversed(), arm)
    assert isinstance(engine, UserEngine) and engine.user_joint_names == ("joint2", "joint1")
    q = np.random.default_rng(1).uniform(-1, 1, (5, 2))
    assert rel_err(engine.gravity_vector(q), lag.gravity_vector(q)) < EXACT


def test_one_state_first_does_not_lock_a_batched_engine_into_a_loop():
    """Simulation calls one state at a time before the energy audit calls a batch: the batch
    must still go through one batched call."""
    arm = ud.PlanarArm.preset("planar_2dof")
    lag = ud.LagrangianDynamics(arm)
    calls = []

    class Counting:
        def gravity_vector(self, q):
            calls.append(np.ndim(q))
            return lag.gravity_vector(q)

    engine = wrap_engine(Counting(), arm)
    engine.gravity_vector(np.zeros(2))
    engine.gravity_vector(np.zeros((50, 2)))
    calls.clear()
    engine.gravity_vector(np.zeros((50, 2)))
    assert calls == [2]


def test_an_object_with_its_own_size_and_names_needs_no_description():
    arm = ud.PlanarArm.preset("planar_2dof")
    lag = ud.LagrangianDynamics(arm)

    class Own:
        n_dof, joint_names = 2, ("a", "b")

        def mass_matrix(self, q):
            return lag.mass_matrix(q)

    engine = wrap_engine(Own(), None)
    assert engine.joint_names == ("a", "b") and engine.limits().n == 2
    with pytest.raises(ud.errors.InvalidInput, match="give the model it is for"):
        wrap_engine(_Batched(lag), None)
