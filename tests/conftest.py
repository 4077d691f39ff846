"""Shared fixtures and strategies.

Tolerances used across the tests (relative to the largest magnitude of the quantity compared):
- ``EXACT = 1e-10`` for closed-form/recursive engines against Pinocchio: both are exact
  algorithms, so they differ only by rounding (measured ~1e-15; 1e-10 is the issue's bound).
- finite-difference checks use central differences with step 1e-6: truncation O(h²) ~ 1e-12,
  rounding O(eps/h) ~ 1e-10, hence ``FD_TOL = 1e-7``.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import settings, strategies as st

import urdfdyn as ud
from urdfdyn.model.robot import from_text

# CI and plain runs are reproducible (derandomized); HYPOTHESIS_PROFILE=explore searches anew
# with many more examples.
settings.register_profile("default", derandomize=True, max_examples=100, deadline=None)
settings.register_profile("explore", max_examples=1000, derandomize=False, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

EXACT = 1e-10
FD_TOL = 1e-7


def rel_err(actual, expected, floor: float = 0.0) -> float:
    """max |actual − expected| / max(max |expected|, floor).

    ``floor`` is the size of the quantity the compared one is part of, for quantities that can
    vanish identically (C·dq of an arm whose last COM sits on its joint, g without gravity).
    """
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = max(float(np.max(np.abs(expected))), floor)
    return float(np.max(np.abs(actual - expected)) / (scale if scale > 0 else 1.0))


@st.composite
def arms(draw, min_dof: int = 1, max_dof: int = 8):
    """Random planar arms: n = 1..8, masses 0.1–5 kg, lengths 0.1–2 m, inertias
    (0.02–0.5)·m·L² (thin rod is 1/12 ≈ 0.083), com ratios in [0, 1]."""
    n = draw(st.integers(min_dof, max_dof))
    unit = st.floats(0.0, 1.0, allow_nan=False)
    links = []
    for _ in range(n):
        m = 0.1 + 4.9 * draw(unit)
        L = 0.1 + 1.9 * draw(unit)
        links.append(ud.Link(mass=m, length=L, inertia=(0.02 + 0.48 * draw(unit)) * m * L * L,
                             com_ratio=draw(unit)))
    return ud.PlanarArm("random_arm", links, gravity=draw(st.sampled_from([9.81, 3.71, 0.0])))


def reference_for(arm) -> "ud.PinocchioDynamics":
    """Pinocchio built from the arm's emitted URDF (gravity passed: URDF does not carry it)."""
    return ud.PinocchioDynamics(from_text(arm.to_urdf()), gravity=arm.gravity)


def states(rng: np.random.Generator, n: int, batch: int = 16):
    """Random (q, dq, ddq) batches: q ~ U(−π, π), dq ~ U(−2, 2), ddq ~ U(−5, 5)."""
    return (rng.uniform(-np.pi, np.pi, (batch, n)), rng.uniform(-2, 2, (batch, n)),
            rng.uniform(-5, 5, (batch, n)))


@pytest.fixture(scope="session")
def arm2():
    return ud.PlanarArm.preset("planar_2dof")


@pytest.fixture(scope="session")
def ref2(arm2):
    return reference_for(arm2)


@pytest.fixture(scope="session")
def arm6():
    return ud.PlanarArm.preset("planar_6dof")


@pytest.fixture(scope="session")
def ref6(arm6):
    return reference_for(arm6)
