"""Plausibility lint (estimates from the geometry): each warning on a small URDF written here,
none on plausible ones, and what fires on UR5 and Panda (example-robot-data)."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from urdfdyn.lint import rules_plausibility as rp
from urdfdyn.lint.inspect import inspect_urdf, lint_urdf
from urdfdyn.lint.plausibility_geometry import equivalent_box, equivalent_ellipsoid
from urdfdyn.model.urdf_text import parse_urdf_text

ROOT = pathlib.Path(__file__).resolve().parent.parent
CODES = ("com-outside-geometry", "inertia-box-too-large", "implausible-density",
         "inertia-vs-geometry", "twin-links-differ")
SIDE = 0.1                     # the test body: a 0.1 m cube [m]


def cube_inertia(mass: float, side: float = SIDE) -> float:
    """Principal moment [kg·m²] of a uniform cube (each axis alike)."""
    return mass * 2 * side * side / 12


def body(name: str, mass: float, moment: float, com=(0.0, 0.0, 0.0),
         geometry: str = f'<box size="{SIDE} {SIDE} {SIDE}"/>') -> str:
    x, y, z = com
    return (f'<link name="{name}"><inertial><origin xyz="{x} {y} {z}"/><mass value="{mass}"/>'
            f'<inertia ixx="{moment}" ixy="0" ixz="0" iyy="{moment}" iyz="0" izz="{moment}"/>'
            f'</inertial><collision><geometry>{geometry}</geometry></collision></link>')


def robot(*links: str) -> str:
    names = [text.split('"')[1] for text in links]
    joints = "".join(f'<joint name="j{i}" type="revolute"><parent link="base"/><child '
                     f'link="{n}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" '
                     f'velocity="1"/></joint>' for i, n in enumerate(names))
    return f'<robot name="t"><link name="base"/>{"".join(links)}{joints}</robot>'


def codes(text: str, path=None) -> list[str]:
    if path is not None:
        path.write_text(text)
        report = inspect_urdf(str(path))
    else:
        report = lint_urdf(parse_urdf_text(text), parsers=False)
    return [f.code for f in report.findings if f.code in CODES + ("geometry-volume-unknown",)]


def test_a_uniform_cube_of_water_density_raises_nothing():
    assert codes(robot(body("b", 1.0, cube_inertia(1.0)))) == []     # 1000 kg/m³


@pytest.mark.parametrize("link, expected", [
    # the COM half a metre from a 0.1 m cube (margin: 10 % of its 0.17 m diagonal)
    (body("b", 1.0, cube_inertia(1.0), com=(0.5, 0, 0)), ["com-outside-geometry"]),
    # 100× the cube's inertia: the equivalent box is 1 m wide (and 100× the uniform moments)
    (body("b", 1.0, 100 * cube_inertia(1.0)), ["inertia-box-too-large", "inertia-vs-geometry"]),
    # 5×: above the 3× factor, but its equivalent box (0.22 m) is within 2× the diagonal
    (body("b", 1.0, 5 * cube_inertia(1.0)), ["inertia-vs-geometry"]),
    # 50 kg and 0.05 kg in a litre: 50,000 and 50 kg/m³ (inertia uniform for that mass)
    (body("b", 50.0, cube_inertia(50.0)), ["implausible-density"]),
    (body("b", 0.05, cube_inertia(0.05)), ["implausible-density"]),
], ids=["com", "box", "inertia", "dense", "light"])
def test_each_warning_on_a_cube(link, expected):
    report = lint_urdf(parse_urdf_text(robot(link)), parsers=False)
    found = [f for f in report.findings if f.code in CODES]
    assert [f.code for f in found] == expected
    assert all(f.severity == "warning" and f.message.startswith("estimate:") and f.link == "b"
               for f in found)


def test_density_message_carries_the_numbers():
    report = lint_urdf(parse_urdf_text(robot(body("b", 50.0, cube_inertia(50.0)))),
                       parsers=False)
    message = next(f.message for f in report.findings if f.code == "implausible-density")
    assert f"{50.0 / SIDE ** 3:.4g} kg/m³" in message and "osmium" in message


@pytest.mark.parametrize("left, right", [("left_arm", "right_arm"), ("l_foot", "r_foot"),
                                         ("hip_l", "hip_r"), ("LHip", "RHip"),
                                         ("panda_leftfinger", "panda_rightfinger")])
def test_twins_that_disagree(left, right):
    text = robot(body(left, 1.0, cube_inertia(1.0)), body(right, 1.2, cube_inertia(1.2)))
    assert codes(text) == ["twin-links-differ"]
    same = robot(body(left, 1.0, cube_inertia(1.0)), body(right, 1.0, cube_inertia(1.0)))
    assert codes(same) == []


def test_twin_key():
    assert rp.twin_key("left_hip") == ("*_hip", "left")
    assert rp.twin_key("hip_r") == ("hip_*", "right")
    assert rp.twin_key("RHip") == ("*Hip", "right")
    assert rp.twin_key("rotor") is None and rp.twin_key("Roll_link") is None


def _stl(path, *, open_box: bool = False):
    import trimesh
    mesh = trimesh.creation.box(extents=[SIDE] * 3)
    if open_box:   # two triangles removed: no longer watertight
        mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[2:], process=False)
    mesh.export(path)
    return path.name


def test_mesh_density_and_a_mesh_that_is_not_watertight(tmp_path):
    name = _stl(tmp_path / "cube.stl")
    mesh = f'<mesh filename="{name}"/>'
    assert codes(robot(body("b", 50.0, cube_inertia(50.0), geometry=mesh)),
                 tmp_path / "a.urdf") == ["implausible-density"]
    assert codes(robot(body("b", 1.0, cube_inertia(1.0), geometry=mesh)),
                 tmp_path / "b.urdf") == []
    name = _stl(tmp_path / "open.stl", open_box=True)
    report = inspect_urdf(str(_write(tmp_path / "c.urdf", robot(
        body("b", 50.0, cube_inertia(50.0), geometry=f'<mesh filename="{name}"/>')))))
    unknown = [f for f in report.findings if f.code == "geometry-volume-unknown"]
    assert len(unknown) == 1 and unknown[0].severity == "info"
    assert "not watertight" in unknown[0].message
    assert "implausible-density" not in report.codes()   # no volume: not estimated


def _write(path, text):
    path.write_text(text)
    return path


def test_a_missing_mesh_is_not_judged(tmp_path):
    report = inspect_urdf(str(_write(tmp_path / "m.urdf", robot(
        body("b", 50.0, cube_inertia(50.0), geometry='<mesh filename="gone.stl"/>')))))
    assert "missing-mesh" in report.codes("error")
    skipped = [f for f in report.findings if f.code == "plausibility-skipped"]
    assert len(skipped) == 1 and "not found" in skipped[0].message
    assert not set(CODES) & set(report.codes())


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "urdf").glob("planar_*.urdf")))
def test_the_repo_planar_arms_are_plausible(name):
    report = inspect_urdf(str(ROOT / "urdf" / f"{name}.urdf"))
    assert not set(CODES) & set(report.codes())


def test_equivalent_bodies_give_back_the_moments():
    """A box's (ellipsoid's) own moments give back its sides (semi-axes), to rounding."""
    rng = np.random.default_rng(15)
    for _ in range(20):
        mass, (a, b, c) = rng.uniform(0.1, 10), rng.uniform(0.01, 2, 3)
        box = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        assert np.allclose(equivalent_box(mass, box), [a, b, c], rtol=1e-12)  # sqrt rounding
        ell = mass / 5 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        assert np.allclose(equivalent_ellipsoid(mass, ell), [a, b, c], rtol=1e-12)


def _erd(name):
    from urdfdyn.model.robot_names import is_robot_name
    try:
        return inspect_urdf(name) if is_robot_name(name) else None
    except Exception:   # example-robot-data not installed
        return None


def test_ur5_wrists():
    """UR5's wrist links: their inertias are those of a 0.6 m radius cylinder (ur_description's
    cylinder_inertial with radius 0.6 for 0.06), and their COM is at the joint origin, outside
    their meshes: genuine. Nothing else fires."""
    report = _erd("ur5")
    if report is None:
        pytest.skip("example-robot-data not installed")
    found = [f for f in report.findings if f.code in CODES]
    assert {f.link for f in found} == {"wrist_1_link", "wrist_2_link", "wrist_3_link"}
    assert {f.code for f in found} == {"com-outside-geometry", "inertia-box-too-large",
                                       "inertia-vs-geometry"}
    rows = {row["name"]: row for row in report.links}
    for link in ("wrist_1_link", "wrist_2_link", "wrist_3_link"):   # I = m (3 r² + h²) / 12
        row = rows[link]
        side = np.sort(row["principal_moments"])[0]
        radius = np.sqrt((12 * side / row["mass"] - 0.12 ** 2) / 3)   # h = 0.12 m
        assert radius == pytest.approx(0.6, rel=1e-3)   # the file's 6-digit numbers


def test_panda_links():
    """Panda (franka_description's published inertias): link1's two large moments (0.70 kg·m²)
    are far above what its collision shell filled uniformly with its 5 kg gives, link2's and
    link7's several times; masses (densities) and COMs are plausible."""
    report = _erd("panda")
    if report is None:
        pytest.skip("example-robot-data not installed")
    found = [f for f in report.findings if f.code in CODES]
    assert {f.code for f in found} == {"inertia-box-too-large", "inertia-vs-geometry"}
    assert {f.link for f in found} == {"panda_link1", "panda_link2", "panda_link7"}


@pytest.mark.filterwarnings("error")    # no overflow or NaN warning either
@pytest.mark.parametrize("shape, skipped", [
    ('<box size="1e300 1e300 1e300"/>', True), ('<sphere radius="1e200"/>', True),
    ('<box size="-1 1 1"/>', True), ('<cylinder radius="-1" length="1"/>', True),
    ('<box size="0 0 0"/>', False), ('<box size="1e-300 1e-300 1e-300"/>', False)])
def test_absurd_sizes_are_skipped_not_crashed_on(shape, skipped):
    report = lint_urdf(parse_urdf_text(robot(body("b", 1.0, 1.0, geometry=shape))),
                       parsers=False)
    assert ("plausibility-skipped" in report.codes()) == skipped
