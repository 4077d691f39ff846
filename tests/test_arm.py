"""Link / PlanarArm construction, validation and presets."""

from __future__ import annotations

import math

import pytest

import urdfdyn as ud


def test_article_arm_preset():
    arm = ud.PlanarArm.preset("planar_2dof")
    assert arm.n_dof == 2 and arm.gravity == 9.81 and arm.name == "planar_2dof"
    assert [(k.mass, k.length, k.inertia, k.com_ratio) for k in arm.links] == [
        (1.0, 0.6, 0.03, 0.5), (0.8, 0.5, 0.02, 0.5)]


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_presets_up_to_six(n):
    arm = ud.PlanarArm.preset(f"planar_{n}dof")
    assert arm.n_dof == n
    assert all(k.effort is not None for k in arm.links)  # the audits need motor limits


def test_uniform_rods():
    arm = ud.PlanarArm.uniform(4, mass=2.0, length=0.3)
    assert arm.n_dof == 4 and arm.name == "uniform_4dof"
    assert all(math.isclose(k.inertia, 2.0 * 0.3**2 / 12, rel_tol=1e-15) for k in arm.links)
    assert all(k.com_ratio == 0.5 for k in arm.links)


@pytest.mark.parametrize("field, value, message", [
    ("mass", 0.0, "link 1 mass must be > 0"),
    ("mass", -1.0, "link 1 mass must be > 0"),
    ("length", float("nan"), "link 1 length must be finite"),
    ("inertia", float("inf"), "link 1 inertia must be finite"),
    ("com_ratio", 1.5, r"link 1 com_ratio must be in \[0, 1\]"),
    ("damping", -0.1, "link 1 damping must be >= 0"),
    ("effort", 0.0, "link 1 effort limit must be > 0"),
    ("mass", "heavy", "link 1 mass must be a number"),
])
def test_invalid_link_names_index_and_field(field, value, message):
    good = dict(mass=1.0, length=0.5, inertia=0.02)
    links = [ud.Link(**good), ud.Link(**{**good, field: value})]
    with pytest.raises(ud.errors.InvalidModel, match=message) as info:
        ud.PlanarArm("a", links)
    assert info.value.link == 1 and info.value.field == field


def test_other_invalid_arms():
    link = ud.Link(mass=1.0, length=0.5, inertia=0.02)
    with pytest.raises(ud.errors.InvalidModel, match="at least one link"):
        ud.PlanarArm("a", [])
    with pytest.raises(ud.errors.InvalidModel, match="gravity"):
        ud.PlanarArm("a", [link], gravity=-9.81)
    with pytest.raises(ud.errors.InvalidModel, match="name"):
        ud.PlanarArm("two words", [link])
    with pytest.raises(ud.errors.InvalidModel, match="both lower and upper"):
        ud.PlanarArm("a", [ud.Link(mass=1.0, length=0.5, inertia=0.02, lower=-1.0)])
    with pytest.raises(ud.errors.InvalidModel, match="lower limit 1.0 must be < upper limit -1.0"):
        ud.PlanarArm("a", [ud.Link(mass=1.0, length=0.5, inertia=0.02, lower=1.0, upper=-1.0)])
    with pytest.raises(ud.errors.InvalidModel, match="unknown preset 'nope'; choose one of"):
        ud.PlanarArm.preset("nope")
    with pytest.raises(ud.errors.InvalidModel, match="n_dof"):
        ud.PlanarArm.uniform(0)


def test_arm_is_immutable_and_links_are_a_tuple():
    arm = ud.PlanarArm.preset("planar_2dof")
    assert isinstance(arm.links, tuple)
    with pytest.raises(AttributeError):
        arm.gravity = 1.0
