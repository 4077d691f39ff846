"""Outputs checked at every call (issue 10, point 4): complex, object, boolean, ragged, scalar or
wrongly shaped outputs of a user's engine (duck-typed or an Engine subclass) or of a controller
are an error row (crosscheck) or an error (simulate) at whichever call they come, never converted
with a numpy warning or broadcast to every joint."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import urdfdyn as ud
from urdfdyn.errors import EngineError, InvalidInput
from urdfdyn.model.robot import from_text

ARM = ud.PlanarArm.preset("planar_2dof")
LAG = ud.LagrangianDynamics(ARM)
REF = ud.PinocchioDynamics(from_text(ARM.to_urdf(), geometry=False), gravity=ARM.gravity)

BAD = {   # what a user's code may return instead of a float array, and the words that say so
    "scalar": (lambda good: 0.0, r"returned shape \(\)"),
    "complex": (lambda good: good + 1000j, "returned complex values"),
    "object": (lambda good: np.array(good.tolist(), dtype=object), "returned an object array"),
    "bool": (lambda good: good > 0, "returned booleans"),
    "ragged": (lambda good: [1.0, [2.0, 3.0]], "not an array of numbers"),
    "short": (lambda good: good[..., :1], r"returned shape \((\d+, )?1,?\)"),
}

LATER = 12
"""The call from which the outputs go bad: after the batch decision and a few good calls."""


class LateBad:
    """A correct one-state-at-a-time engine whose outputs go bad from call LATER on."""

    n_dof, joint_names = 2, ("joint1", "joint2")

    def __init__(self, kind):
        self.bad, self.calls = BAD[kind][0], 0

    def _out(self, good):
        self.calls += 1
        return self.bad(good) if self.calls >= LATER else good

    def forward_dynamics(self, q, dq, tau):
        if np.ndim(q) != 1:
            raise TypeError("one state at a time")
        return self._out(LAG.forward_dynamics(q, dq, tau))

    def mass_matrix(self, q):
        if np.ndim(q) != 1:
            raise TypeError("one state at a time")
        return self._out(LAG.mass_matrix(q))


class LateBadEngine(ud.LagrangianDynamics):
    """A user's Engine subclass (not wrapped by urdfdyn) whose forward dynamics goes bad."""

    def __init__(self, kind):
        super().__init__(ARM)
        self.bad, self.calls = BAD[kind][0], 0

    def forward_dynamics(self, q, dq, tau):
        self.calls += 1
        good = super().forward_dynamics(q, dq, tau)
        return self.bad(good) if self.calls >= LATER else good


@pytest.mark.parametrize("kind", sorted(BAD))
def test_a_bad_output_at_a_later_call_is_an_error_row(kind):
    with warnings.catch_warnings():
        warnings.simplefilter("error")        # no ComplexWarning: refused, not converted
        report = ud.crosscheck(LateBad(kind), REF, samples=30)
    assert not report.passed
    errors = [r for r in report.rows if r.error]
    assert errors and all(r.required and not r.passed for r in errors)
    text = " ".join(d for r in errors for d in r.diagnosis)
    assert pytest.importorskip("re").search(BAD[kind][1], text), text


@pytest.mark.parametrize("kind", sorted(BAD))
@pytest.mark.parametrize("engine", [LateBad, LateBadEngine])
def test_a_bad_forward_dynamics_later_in_a_simulation_is_an_engine_error(kind, engine):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(EngineError, match=BAD[kind][1]) as info:
            ud.simulate(engine(kind), [0.3, -0.2], duration=0.1, dt=1e-3)
    assert "forward_dynamics" in str(info.value)


def test_an_engine_subclass_that_raises_names_its_file_and_line():
    class Raises(ud.LagrangianDynamics):
        def forward_dynamics(self, q, dq, tau):
            raise ZeroDivisionError("tip")

    with pytest.raises(EngineError, match=r"forward_dynamics raised ZeroDivisionError: tip "
                                          r"\(at .*test_user_outputs.py:\d+\)"):
        ud.simulate(Raises(ARM), [0.3, -0.2], duration=0.01)


CONTROL_BAD = {
    "scalar": (1.0, r"returned shape \(\) at t = 0.005 s"),
    "long": (np.ones(3), r"returned shape \(3,\) at t = 0.005 s"),
    "column": (np.ones((2, 1)), r"returned shape \(2, 1\)"),
    "complex": (np.ones(2) + 1j, "returned complex values"),
    "object": (np.array([1.0, 2.0], dtype=object), "returned an object array"),
    "list": ([1.0, 2.0], None),    # a list of two numbers is fine
    "int": (np.array([1, 2]), None),
}


@pytest.mark.parametrize("kind", sorted(CONTROL_BAD))
@pytest.mark.parametrize("integrator", ["semi_implicit_euler", "rk4"])
def test_a_controller_output_is_checked_at_every_step(kind, integrator):
    """Good for the first 5 steps (t < 5 ms), then the bad value: caught at step 5."""
    value, words = CONTROL_BAD[kind]

    def controller(q, dq, t):
        return value if t >= 0.005 - 1e-12 else np.zeros(2)

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if words is None:
            traj = ud.simulate(LAG, [0.3, -0.2], duration=0.01, dt=1e-3, controller=controller,
                               integrator=integrator, torque_limits=None)
            assert np.array_equal(traj.tau[-1], np.asarray(value, dtype=float))
            return
        with pytest.raises(InvalidInput, match=words):
            ud.simulate(LAG, [0.3, -0.2], duration=0.01, dt=1e-3, controller=controller,
                        integrator=integrator)


def test_the_controller_at_the_final_sample_is_checked_too():
    def controller(q, dq, t):
        return np.zeros(2) + (1j if t > 0.0095 else 0)

    words = r"controller returned complex values \(dtype complex128\) at t = 0.01 s"
    with pytest.raises(InvalidInput, match=words):
        ud.simulate(LAG, [0.3, -0.2], duration=0.01, dt=1e-3, controller=controller)
