"""Single-state fast paths (one float64 state (n,)) equal the general path they skip.

- PinocchioDynamics: one raw ``pin`` call on the twin model. Against the general path on the
  same state as a (1, n) batch (``pin.aba`` / ``crba`` / ``rnea`` on the engine's own model):
  bitwise for robots whose joints are all revolute or prismatic (the twin is a copy of the model:
  same calls, same numbers); 1e-12 relative to the largest entry with continuous joints (the twin
  computes cos, sin inside Pinocchio, the general path with numpy: each within an ulp, and the
  recursions add only rounding; measured ≤ 3e-14 for FD, ≤ 3e-16 otherwise).
- Lagrangian and Newton–Euler: jitted kernels (numba) against the readable numpy implementation
  (a batch of states, the vectorized path) on random arms n = 1..8. g, τ, M: 1e-12 relative to the
  largest entry (the same formulas summed in another order: rounding only, measured ~1e-15). FD:
  the kernels solve by Cholesky, the numpy path by LU or a batched Cholesky; both are backward
  stable, so they differ by at most ~cond(M)·eps: 1e-13·cond(M) relative (measured ~1e-15·cond).
- Everything else takes the general path unchanged: lists, batches, wrong lengths (the same
  error), singular M (the same InvalidModel), floating bases and mimic joints (no twin).
- Results are new arrays: mutating one changes no later result.
"""

from __future__ import annotations

import numpy as np
import pytest

import urdfdyn as ud
from support.floating import FLOATING_URDF
from support.gripper import gripper_urdf
from support.numerics import rel_err
from support.urdfgen import ZERO_TIP, random_tree_urdf
from urdfdyn.errors import InvalidInput, InvalidModel
from urdfdyn.model.robot import from_text

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
METHODS = ("gravity_vector", "inverse_dynamics", "mass_matrix", "forward_dynamics")
NARGS = {"gravity_vector": 1, "mass_matrix": 1, "inverse_dynamics": 3, "forward_dynamics": 3}
ROUNDING = 1e-12   # see the module docstring


def _args(rng, n, method):
    return tuple(rng.uniform(-2.0, 2.0, n) for _ in range(NARGS[method]))


def _general(engine, method, args):
    """The general path on the same state: a (1, n) batch, row 0."""
    return getattr(engine, method)(*(a[None] for a in args))[0]


def _random_arm(rng, n):
    links = [ud.Link(mass=m, length=L, inertia=k * m * L * L, com_ratio=c)
             for m, L, k, c in zip(rng.uniform(0.1, 5.0, n), rng.uniform(0.1, 2.0, n),
                                   rng.uniform(0.02, 0.5, n), rng.uniform(0.0, 1.0, n),
                                   strict=True)]
    return ud.PlanarArm("random_arm", links, gravity=float(rng.choice([9.81, 3.71, 0.0])))


# ---------------------------------------------------------------------------- Pinocchio
def _pinocchio(name):
    if name == "planar_6dof (continuous)":
        return ud.PinocchioDynamics.from_urdf(ROOT / "urdf" / "planar_6dof.urdf")
    if name == "ur5 (revolute)":
        return ud.PinocchioDynamics(ud.load("ur5"))
    # revolute, continuous and prismatic joints on a random tree
    return ud.PinocchioDynamics(from_text(random_tree_urdf(np.random.default_rng(3), 7, 2),
                                          geometry=False))


PIN_ROBOTS = ("planar_6dof (continuous)", "ur5 (revolute)", "random tree (mixed)")


@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_pinocchio_fast_path_equals_the_general_path(name):
    engine = _pinocchio(name)
    assert engine._one is not None   # the fast path applies to every fixed-base 1-DOF robot
    exact = all(j.nq == 1 for j in engine.model.joints[1:])
    rng = np.random.default_rng(7)
    for _ in range(20):
        for method in METHODS:
            args = _args(rng, engine.n_dof, method)
            fast = getattr(engine, method)(*args)
            general = _general(engine, method, args)
            assert fast.shape == general.shape and fast.dtype == np.float64
            if exact:   # the twin is the model itself: the same Pinocchio calls
                assert np.array_equal(fast, general), method
            else:
                assert rel_err(fast, general) < ROUNDING, method


@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_pinocchio_lists_and_arrays_agree(name):
    engine = _pinocchio(name)
    rng = np.random.default_rng(8)
    for method in METHODS:
        args = _args(rng, engine.n_dof, method)
        as_lists = getattr(engine, method)(*(a.tolist() for a in args))   # the general path
        assert rel_err(getattr(engine, method)(*args), as_lists) < ROUNDING, method


def test_pinocchio_configuration_input_still_works():
    """A continuous joint's (cos, sin) configuration (nq ≠ nv) is not a twin state: the general
    path converts it, as before (1e-12: the same rounding as above)."""
    engine = _pinocchio("planar_6dof (continuous)")
    rng = np.random.default_rng(9)
    q = rng.uniform(-2, 2, 6)
    Q = engine.robot.q_from_angles(q)
    assert rel_err(engine.mass_matrix(Q), engine.mass_matrix(q)) < ROUNDING
    assert rel_err(engine.gravity_vector(Q), engine.gravity_vector(q)) < ROUNDING


@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_pinocchio_results_are_new_arrays(name):
    engine = _pinocchio(name)
    _no_aliasing(engine, np.random.default_rng(10))


def test_robots_without_a_twin_keep_the_general_path():
    floating = ud.PinocchioDynamics(from_text(FLOATING_URDF, geometry=False,
                                              floating_base=True))
    mimic = ud.PinocchioDynamics(from_text(gripper_urdf(), geometry=False))
    for engine in (floating, mimic):
        assert engine._one is None
        rng = np.random.default_rng(11)
        q, dq, tau = (rng.uniform(-1, 1, engine.n_dof) for _ in range(3))
        # the general path answers one state as before: equal to a (1, n) batch, bitwise
        assert np.array_equal(engine.forward_dynamics(q, dq, tau),
                              engine.forward_dynamics(q[None], dq[None], tau[None])[0])


# ---------------------------------------------------------------------------- planar engines
PLANAR = (ud.LagrangianDynamics, ud.NewtonEulerDynamics)


@pytest.mark.parametrize("Engine", PLANAR, ids=lambda E: E.name)
def test_jitted_kernels_equal_the_numpy_reference(Engine):
    rng = np.random.default_rng(12)
    for n in range(1, 9):
        for _ in range(3):
            engine = Engine(_random_arm(rng, n))
            B = 4   # a batch: the vectorized numpy path, the reference
            q, dq, x = (rng.uniform(-np.pi, np.pi, (B, n)), rng.uniform(-2, 2, (B, n)),
                        rng.uniform(-5, 5, (B, n)))
            ref = {"gravity_vector": engine.gravity_vector(q),
                   "inverse_dynamics": engine.inverse_dynamics(q, dq, x),
                   "mass_matrix": engine.mass_matrix(q),
                   "forward_dynamics": engine.forward_dynamics(q, dq, x)}
            M = ref["mass_matrix"]
            for b in range(B):
                args = {"gravity_vector": (q[b],), "mass_matrix": (q[b],),
                        "inverse_dynamics": (q[b], dq[b], x[b]),
                        "forward_dynamics": (q[b], dq[b], x[b])}
                for method, a in args.items():
                    fast = getattr(engine, method)(*a)
                    tol = ROUNDING
                    if method == "forward_dynamics":
                        tol = 1e-13 * np.linalg.cond(M[b])
                    # g vanishes without gravity: measure it against the size of τ
                    floor = np.max(np.abs(ref["inverse_dynamics"][b]))
                    assert rel_err(fast, ref[method][b], floor) < tol, (method, n)


@pytest.mark.parametrize("Engine", PLANAR, ids=lambda E: E.name)
def test_planar_fast_path_is_the_jitted_kernel(Engine, monkeypatch):
    """The fast path really runs (numba is a dependency), and without numba the numpy path
    answers one state alike (1e-12: rounding only, as above)."""
    from urdfdyn.engines import _planar_jit

    assert _planar_jit.kernels() is not None
    arm = ud.PlanarArm.preset("planar_6dof")
    engine = Engine(arm)
    rng = np.random.default_rng(13)
    args = {m: _args(rng, 6, m) for m in METHODS}
    fast = {m: getattr(engine, m)(*a) for m, a in args.items()}
    monkeypatch.setattr(_planar_jit, "kernels", lambda: None)
    for method, a in args.items():
        assert rel_err(getattr(engine, method)(*a), fast[method]) < ROUNDING, method


@pytest.mark.parametrize("Engine", PLANAR, ids=lambda E: E.name)
def test_planar_lists_and_arrays_agree(Engine):
    engine = Engine(ud.PlanarArm.preset("planar_6dof"))
    rng = np.random.default_rng(14)
    for method in METHODS:
        args = _args(rng, 6, method)
        as_lists = getattr(engine, method)(*(a.tolist() for a in args))
        assert rel_err(getattr(engine, method)(*args), as_lists) < ROUNDING, method


@pytest.mark.parametrize("Engine", PLANAR, ids=lambda E: E.name)
def test_planar_results_are_new_arrays(Engine):
    _no_aliasing(Engine(ud.PlanarArm.preset("planar_6dof")), np.random.default_rng(15))


def test_strided_and_readonly_states():
    """A strided view or a read-only array is still one float64 state: same numbers (bitwise
    for the same code on the same values)."""
    rng = np.random.default_rng(16)
    arm = ud.PlanarArm.preset("planar_6dof")
    for engine in (_pinocchio("ur5 (revolute)"), ud.NewtonEulerDynamics(arm),
                   ud.LagrangianDynamics(arm)):
        n = engine.n_dof
        wide = rng.uniform(-1, 1, (3, 2 * n))
        q, dq, x = wide[0, ::2], wide[1, ::2], wide[2, ::2]
        plain = [np.ascontiguousarray(a) for a in (q, dq, x)]
        frozen = [a.copy() for a in plain]
        for a in frozen:
            a.flags.writeable = False
        for args in ((q, dq, x), frozen):
            assert np.array_equal(engine.forward_dynamics(*args), engine.forward_dynamics(*plain))
            assert np.array_equal(engine.mass_matrix(args[0]), engine.mass_matrix(plain[0]))


# ---------------------------------------------------------------------------- errors
def _engines_6():
    arm = ud.PlanarArm.preset("planar_6dof")
    return [_pinocchio("planar_6dof (continuous)"), ud.LagrangianDynamics(arm),
            ud.NewtonEulerDynamics(arm)]


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros(7), np.zeros((2, 3)), np.zeros(0)],
                         ids=["short", "long", "2-d", "empty"])
def test_wrong_shapes_give_the_general_paths_error(bad):
    """An ndarray of the wrong shape fails exactly as the same values as a list do."""
    good = np.zeros(6)
    for engine in _engines_6():
        for method in METHODS:
            for k in range(NARGS[method]):   # the bad array in each argument position
                args = [good] * NARGS[method]
                with pytest.raises(InvalidInput) as fast:
                    getattr(engine, method)(*(args[:k] + [bad] + args[k + 1:]))
                with pytest.raises(InvalidInput) as general:
                    getattr(engine, method)(*(args[:k] + [bad.tolist()] + args[k + 1:]))
                assert str(fast.value) == str(general.value), (engine, method, k)


def test_other_dtypes_take_the_general_path():
    """float32, int and object arrays are converted by the general path: the same numbers as
    the fast path on the converted float64 state, to rounding (1e-12, as above)."""
    rng = np.random.default_rng(17)
    q = rng.uniform(-1, 1, 6)
    for engine in _engines_6():
        for value in (q.astype(np.float32), np.round(q).astype(int), q.astype(object)):
            expected = engine.gravity_vector(np.asarray(value, dtype=float))
            assert rel_err(engine.gravity_vector(value), expected) < ROUNDING


def _massless_tip():
    arm = ud.PlanarArm("tip", [ud.Link(mass=1.0, length=0.5, inertia=0.02),
                               ud.Link(mass=5e-324, length=0.5, inertia=5e-324)])
    text = arm.to_urdf().replace('name="joint2"', 'name="wrist"')
    robot = from_text(text, geometry=False)
    return [ud.PinocchioDynamics(robot), ud.PinocchioDynamics(from_text(ZERO_TIP,
                                                                        geometry=False)),
            ud.LagrangianDynamics(arm, joint_names=robot.dof_names),
            ud.NewtonEulerDynamics(arm, joint_names=robot.dof_names)]


def test_singular_mass_matrix_raises_the_same_invalid_model():
    rng = np.random.default_rng(18)
    for engine in _massless_tip():
        q, dq, tau = (rng.uniform(-1, 1, 2) for _ in range(3))
        with pytest.raises(InvalidModel) as fast:
            engine.forward_dynamics(q, dq, tau)
        with pytest.raises(InvalidModel) as general:
            engine.forward_dynamics(q[None], dq[None], tau[None])
        assert str(fast.value) == str(general.value) and fast.value.joint == "wrist", engine


def test_non_finite_states_pass_through():
    """NaN in, NaN out (a diverging simulation), as on the general path: not a model error."""
    for engine in _engines_6():
        q = np.zeros(6)
        q[2] = np.nan
        out = engine.forward_dynamics(q, np.zeros(6), np.zeros(6))
        general = engine.forward_dynamics(q[None], np.zeros((1, 6)), np.zeros((1, 6)))[0]
        assert np.array_equal(np.isfinite(out), np.isfinite(general)) and not np.isfinite(
            out).all(), engine


# ---------------------------------------------------------------------------- helpers
def _no_aliasing(engine, rng):
    """A result is not a view of the engine's buffers: the next call does not change it, and
    changing it does not change the next call."""
    n = engine.n_dof
    for method in METHODS:
        a1, a2 = _args(rng, n, method), _args(rng, n, method)
        first = getattr(engine, method)(*a1)
        kept = first.copy()
        second = getattr(engine, method)(*a2)
        assert np.array_equal(first, kept), method            # unchanged by the next call
        assert not np.shares_memory(first, second), method
        first[...] = 1e9                                        # changing it changes nothing
        again = getattr(engine, method)(*a1)
        assert np.array_equal(again, kept), method
