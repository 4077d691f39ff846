"""Shared fixtures and the hypothesis profiles.

Shared helpers live in the ``tests/support`` package (tolerances and random states in
``support.numerics``, hypothesis strategies in ``support.strategies``, random URDFs in
``support.urdfgen``, fuzzing in ``support.fuzz``, playback helpers in ``support.playback``, the
Chromium launcher in ``support.chromium``); test modules import from there, never from each other
or from this file.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

import urdfdyn as ud
from support.chromium import browser_session
from support.strategies import reference_for

# CI and plain runs are reproducible (derandomized); HYPOTHESIS_PROFILE=explore searches anew
# with many more examples.
settings.register_profile("default", derandomize=True, max_examples=100, deadline=None)
settings.register_profile("explore", max_examples=1000, derandomize=False, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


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


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium, one per test module (see ``support.chromium.browser_session``)."""
    yield from browser_session()
