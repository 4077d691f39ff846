"""The PyBullet peer: both readings against Pinocchio, PyBullet's behaviours, ``fix()``.

Reference: Pinocchio through urdfdyn's loader (``urdfdyn.load(path, geometry=False)``). States
are Pinocchio configurations (mimic joints independent, as PyBullet reads them; continuous joints
as (cos, sin); a floating base as
``(x y z, qx qy qz qw)``), velocities in Pinocchio's convention.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")

import urdfdyn  # noqa: E402
from support.floating import FLOATING_URDF  # noqa: E402
from support.urdfgen import inertial_xml, random_tree_urdf  # noqa: E402
from urdfdyn.audit.peers import get_peers  # noqa: E402
from urdfdyn.audit.peers.pybullet import GRAVITY, PEER  # noqa: E402
from urdfdyn.errors import EngineError  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PLANAR = sorted((ROOT / "urdf").glob("planar_*.urdf"))


def reference(path, floating, q, dq, ddq, tau):
    """Pinocchio's M, g, C·dq, τ, ddq and total mass at one state."""
    import pinocchio as pin

    robot = urdfdyn.load(str(path), floating_base=floating, geometry=False, mimic="independent")
    model = robot.model
    model.gravity.linear[:] = GRAVITY
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.rnea(model, data, q, 0 * dq, 0 * dq)
    return {"M": M, "g": g, "Cdq": pin.rnea(model, data, q, dq, 0 * dq) - g,
            "tau": pin.rnea(model, data, q, dq, ddq), "ddq": pin.aba(model, data, q, dq, tau),
            "mass": sum(i.mass for i in model.inertias)}


def random_state(path, floating, rng):
    import pinocchio as pin

    model = urdfdyn.load(str(path), floating_base=floating, geometry=False,
                          mimic="independent").model
    lo, hi = -np.ones(model.nq), np.ones(model.nq)
    q = pin.randomConfiguration(model, lo, hi)
    return q, *rng.uniform(-2, 2, (3, model.nv))


def errors(path, reading, floating, rng, n_states=3):
    """Largest error of each quantity relative to the larger of 1 (in its unit) and the largest
    entry of Pinocchio's (a 1-DOF arm's C·dq is 0: then the error is absolute); ddq's also
    divided by κ(M), since it is solved through M (the audit judges ddq at 1e-9·κ(M) too: a
    random floating tree's κ(M) ~ 1e2 turned a 1e-11 error in M into 1.2e-9 in ddq on CI)."""
    worst = dict.fromkeys(("M", "g", "Cdq", "tau", "ddq", "mass"), 0.0)
    with PEER.load(str(path), reading, floating=floating) as peer:
        for _ in range(n_states):
            state = random_state(path, floating, rng)
            got = peer.quantities(*state)
            want = reference(path, floating, *state)
            kappa = float(np.linalg.cond(want["M"]))
            for key in ("M", "g", "Cdq", "tau", "ddq"):
                scale = max(np.abs(want[key]).max(), 1.0) * (kappa if key == "ddq" else 1.0)
                worst[key] = max(worst[key], np.abs(getattr(got, key) - want[key]).max() / scale)
            worst["mass"] = abs(peer.total_mass - want["mass"]) / want["mass"]
    return worst


def fixed_copy(tmp_path, text, name="fixed.urdf", floating=False):
    fixed, changes = PEER.fix(text, floating=floating)
    out = tmp_path / name
    out.write_text(fixed)
    return out, changes


def write(tmp_path, text, name="robot.urdf"):
    out = tmp_path / name
    out.write_text(text)
    return out


def test_registered_and_available():
    (peer,) = get_peers(["pybullet"])
    assert peer is PEER and peer.available() is None


@pytest.mark.parametrize("path", PLANAR, ids=lambda p: p.stem)
def test_planar_after_fix_equals_pinocchio(tmp_path, path):
    # the planar arms' base_link and tip have no <inertial>: PyBullet gives each 1 kg
    rng = np.random.default_rng(1)
    text = path.read_text()
    missing = len(re.findall(r"<link name=\"[^\"]+\"\s*/>", text)) + \
        sum("<inertial" not in block for block in re.findall(r"<link .*?</link>", text, re.S))
    with PEER.load(str(path), "as-intended", floating=False) as raw:
        assert sum("No inertial data" in w for w in raw.warnings) == missing > 0
        want = reference(path, False, *random_state(path, False, rng))["mass"]
        # 1 kg per missing <inertial> but the fixed root's (PyBullet reports a fixed root's
        # mass as 0), to the rounding of a sum of masses
        assert raw.total_mass == pytest.approx(want + missing - 1, abs=1e-12)
    fixed, changes = fixed_copy(tmp_path, text)
    assert sum("no <inertial>" in c for c in changes) == missing
    worst = errors(fixed, "as-intended", False, rng)
    # diagonal tensors, no rotations: only the rounding of two recursions (~1e-15); ddq adds
    # the conditioning of M, so 1e-10 there
    assert max(worst[k] for k in ("M", "g", "Cdq", "tau", "mass")) < 1e-12, worst
    assert worst["ddq"] < 1e-10, worst


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_tree_as_intended(tmp_path, seed):
    rng = np.random.default_rng(seed)
    path = write(tmp_path, random_tree_urdf(rng, n_moving=4, n_fixed=2))
    raw = errors(path, "as-intended", False, rng)
    # every link has products of inertia and a rotated inertial origin: PyBullet's Jacobi
    # diagonalisation stops early; measured <= 2e-11 relative on seeds 0-4 (it converges
    # quadratically, so the last sweep leaves far less than its 1e-6·trace stop), 1e-8 allowed
    assert max(raw.values()) < 1e-8, raw    # the fixed root "base" (no <inertial>) counts 0
    fixed, _ = fixed_copy(tmp_path, path.read_text())
    worst = errors(fixed, "as-intended", False, rng)
    # pre-diagonalised: rounding of eigh and of the rpy round trip (~1e-15), ddq with cond(M)
    assert max(worst[k] for k in ("M", "g", "Cdq", "tau", "mass")) < 1e-12, worst
    assert worst["ddq"] < 1e-9, worst
    assert worst["M"] < raw["M"]


def test_ur5_as_intended():
    path = Path(urdfdyn.load("ur5", geometry=False).urdf.path)
    worst = errors(path, "as-intended", False, np.random.default_rng(3))
    # ur5's tensors are diagonal with unrotated frames: nothing for PyBullet to diagonalise,
    # so the two recursions agree to rounding; 1e-10 for ddq (cond(M) of the wrist)
    assert max(worst[k] for k in ("M", "g", "Cdq", "tau", "mass")) < 1e-12, worst
    assert worst["ddq"] < 1e-10, worst


def test_panda_products_of_inertia_until_fixed(tmp_path):
    robot = urdfdyn.load("panda", geometry=False, mimic="independent")
    path = Path(robot.urdf.path)
    raw = errors(path, "as-intended", False, np.random.default_rng(3))
    # every panda link has products of inertia: PyBullet's Jacobi diagonalisation leaves
    # 3e-11 to 5e-11 relative in M (measured); far below its 1e-6·trace stop because the last
    # sweep converges quadratically; 1e-9 allowed. The fixed root's 0.63 kg read as 0 (mass).
    assert 1e-13 < raw["M"] < 1e-9, raw
    fixed = tmp_path / "panda.urdf"
    fixed.write_text(PEER.fix(robot.urdf.text)[0])
    worst = {}
    with PEER.load(str(fixed), "as-intended", floating=False,
                   package_dirs=robot.package_dirs) as peer:
        q = np.random.default_rng(4).uniform(-1, 1, robot.nv)
        want = reference(path, False, q, q, q, q)
        got = peer.quantities(q, q, q, q)
        for key in ("M", "g", "Cdq", "tau"):
            worst[key] = np.abs(getattr(got, key) - want[key]).max() / np.abs(want[key]).max()
    # principal axes in the file: rounding only
    assert max(worst.values()) < 1e-13, worst


@pytest.mark.parametrize("which", ["floater", "tree"])
def test_floating_base_converted_exactly(tmp_path, which):
    rng = np.random.default_rng(7)
    text = FLOATING_URDF if which == "floater" else random_tree_urdf(rng, 3, 1).replace(
        '<link name="base"/>', f'<link name="base">\n{inertial_xml(rng)}  </link>')
    path = write(tmp_path, text)
    worst = errors(path, "as-intended", True, rng)
    # the base convention (PyBullet: inertial-frame (ω, v), angular first, forces returned
    # first, classical base acceleration) converted exactly; what is left is PyBullet's
    # diagonalisation of tilted tensors (<= 2e-11 measured) and ddq's conditioning
    assert max(worst.values()) < 1e-9, worst
    fixed, changes = fixed_copy(tmp_path, text, floating=True)
    root = "torso" if which == "floater" else "base"
    assert not any(f"{root}_inertia" in c for c in changes)   # the free root keeps its mass
    after = errors(fixed, "as-intended", True, rng)
    # pre-diagonalised: rounding (~1e-15) and ddq's conditioning
    assert max(after[k] for k in ("M", "g", "Cdq", "tau", "mass")) < 1e-12, after


def test_as_loaded_floating_differs_and_massless_root_refused(tmp_path):
    rng = np.random.default_rng(8)
    path = write(tmp_path, FLOATING_URDF)
    loaded = errors(path, "as-loaded", True, rng, n_states=1)
    # default flags: inertias from the (absent) collision shapes, gravity in the world frame
    assert loaded["M"] > 1e-3 and loaded["g"] > 1e-3
    massless = write(tmp_path, FLOATING_URDF.replace('<mass value="4.0"/>', '<mass value="0"/>'),
                     "massless.urdf")
    with pytest.raises(EngineError, match="root link of mass 0 static"):
        PEER.load(str(massless), "as-intended", floating=True)
    start, end = FLOATING_URDF.index("    <inertial>"), FLOATING_URDF.index("</inertial>") + 11
    bare = FLOATING_URDF[:start] + FLOATING_URDF[end:]      # the torso without <inertial>
    text, changes = PEER.fix(bare, floating=True)
    assert any(c.startswith("link 'torso'") and "cannot fix" in c for c in changes)
    assert text.count("<inertial>") == bare.count("<inertial>")   # left as it was


def one_link(inertia, rpy="0 0 0", root="", mass=2.0, com="0.1 0.05 0.02"):
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    return f"""<?xml version="1.0"?>
<robot name="one">
  <link name="base">{root}</link>
  <link name="arm">
    <inertial>
      <origin xyz="{com}" rpy="{rpy}"/>
      <mass value="{mass!r}"/>
      <inertia ixx="{ixx!r}" ixy="{ixy!r}" ixz="{ixz!r}" iyy="{iyy!r}" iyz="{iyz!r}" izz="{izz!r}"/>
    </inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0.2 0 0"/>
    <axis xyz="0.3 0.5 0.8"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"""


DIAGONAL = (0.3, 0.0, 0.0, 0.2, 0.0, 0.15)
ROOT_INERTIAL = """
    <inertial>
      <origin xyz="0 0 0.1" rpy="0.3 0.2 0.1"/>
      <mass value="3"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.15"/>
    </inertial>
  """


TOOL = """  <link name="tool"/>
  <joint name="tool_mount" type="fixed">
    <parent link="arm"/>
    <child link="tool"/>
    <origin xyz="0.4 0 0"/>
  </joint>
</robot>"""


def test_missing_inertial_is_one_kilogram_until_fixed(tmp_path):
    # "base" (the fixed root) and "tool" have no <inertial>; the tool's 1 kg hangs at 0.4 m
    path = write(tmp_path, one_link(DIAGONAL).replace("</robot>", TOOL))
    with PEER.load(str(path), "as-loaded", floating=False) as peer:
        assert peer.total_mass == 2.0 + 1.0               # exact: masses as given, root 0
        assert any("No inertial data" in w and "tool" in w for w in peer.warnings)
    raw = errors(path, "as-loaded", False, np.random.default_rng(2), n_states=2)
    assert raw["g"] > 1e-2                                # g: masses and COMs only
    fixed, changes = fixed_copy(tmp_path, path.read_text())
    line = path.read_text().splitlines().index('  <link name="tool"/>') + 1
    assert any(c.startswith(f"link 'tool' (line {line}): no <inertial>") for c in changes)
    with PEER.load(str(fixed), "as-loaded", floating=False) as peer:
        assert peer.total_mass == 2.0 and not peer.warnings
    worst = errors(fixed, "as-loaded", False, np.random.default_rng(2), n_states=2)
    assert worst["g"] < 1e-14 and worst["mass"] == 0.0


def test_products_of_inertia_jacobi_error_until_fixed(tmp_path):
    # products below PyBullet's 1e-6·trace stop: its last Jacobi rotation removes the largest,
    # the others are dropped. Only the as-intended reading reads the file's tensor at all.
    path = write(tmp_path, one_link((0.3, 2e-7, 1.5e-7, 0.2, 1e-7, 0.15)))
    raw = errors(path, "as-intended", False, np.random.default_rng(4), n_states=1)
    assert raw["M"] > 1e-8                                # ~5e-7 relative measured
    fixed, changes = fixed_copy(tmp_path, path.read_text())
    assert any("link 'arm'" in c and "principal axes" in c for c in changes)
    worst = errors(fixed, "as-intended", False, np.random.default_rng(4), n_states=1)
    assert worst["M"] < 1e-14                             # rounding of eigh and rpy


def test_fixed_root_inertial_rotation_tilts_until_fixed(tmp_path):
    path = write(tmp_path, one_link(DIAGONAL, root=ROOT_INERTIAL))
    # g depends on masses and COMs only, so the as-loaded reading (collision-shape inertias)
    # shows the tilt alone: PyBullet applies world gravity in the root's inertial frame
    raw = errors(path, "as-loaded", False, np.random.default_rng(5), n_states=2)
    assert raw["g"] > 1e-2
    fixed, changes = fixed_copy(tmp_path, path.read_text())
    assert any("link 'base'" in c and "root inertial frame rotated" in c for c in changes)
    worst = errors(fixed, "as-loaded", False, np.random.default_rng(5), n_states=2)
    assert worst["g"] < 1e-14 and worst["mass"] < 1e-15
    intended = errors(path, "as-intended", False, np.random.default_rng(5), n_states=2)
    # the adapter's gravity in that frame: the dynamics agree; the mass lacks the root's 3 kg
    # (PyBullet reports a fixed root's mass as 0), 3/5 of the total
    assert max(intended[k] for k in ("M", "g", "Cdq", "tau", "ddq")) < 1e-10, intended
    assert intended["mass"] == pytest.approx(3.0 / 5.0, abs=1e-15)


def test_triangle_inequality_zero_tensor_cannot_be_fixed(tmp_path):
    path = write(tmp_path, one_link((0.3, 0.0, 0.0, 0.1, 0.0, 0.15)))   # 0.1 + 0.15 < 0.3
    with PEER.load(str(path), "as-intended", floating=False) as peer:
        assert any("Bad inertia tensor" in w and "arm" in w for w in peer.warnings)
        assert [(e.code, e.link) for e in peer.explanations] == \
            [("pybullet-default-inertial", "base"), ("pybullet-triangle-zero", "arm")]
    raw = errors(path, "as-intended", False, np.random.default_rng(6), n_states=1)
    assert raw["M"] > 1e-2                                # the tensor became zero
    fixed, changes = fixed_copy(tmp_path, path.read_text())
    assert any("link 'arm'" in c and "cannot fix" in c for c in changes)
    assert "ixx=\"0.3\"" in fixed.read_text()             # left as the file says


def test_heavy_rotated_link_refused_until_fixed(tmp_path):
    s = 1000.0
    path = write(tmp_path, one_link((0.3 * s, 0.01 * s, 0.02 * s, 0.2 * s, -0.01 * s, 0.15 * s),
                                    mass=1000.0, com="0.1 0.2 0.3", rpy="0.3 0.2 0.1"))
    with pytest.raises(EngineError, match="--fix-for pybullet"):
        errors(path, "as-intended", False, np.random.default_rng(9), n_states=1)
    fixed, changes = fixed_copy(tmp_path, path.read_text())
    assert any("link 'arm'" in c and "arm_inertia" in c for c in changes)
    worst = errors(fixed, "as-intended", False, np.random.default_rng(9))
    assert max(worst[k] for k in ("M", "g", "Cdq", "tau", "mass")) < 1e-12, worst


def test_readme_block_runs_and_prints_its_output():
    import subprocess
    import sys

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("### The PyBullet peer", 1)[1].split("\n### ", 1)[0]
    code, shown = re.findall(r"```python\n(.*?)\n```\n\n?```(?:text)?\n(.*?)\n```", section,
                             re.S)[0]
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, timeout=300, env={"PYTHONPATH": str(ROOT / "src"),
                                                         "PATH": "/usr/bin:/bin"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == shown.strip()


def test_load_prints_nothing(tmp_path, capfd):
    path = write(tmp_path, one_link((0.3, 0.0, 0.0, 0.1, 0.0, 0.15)))
    with PEER.load(str(path), "as-loaded", floating=False) as peer:
        assert peer.warnings
    out, err = capfd.readouterr()
    assert out == "" and err == ""


MIMIC = """<?xml version="1.0"?>
<robot name="gripper">
  <link name="base"/>
  <link name="palm">
    <inertial><origin xyz="0.05 0 0.02"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial>
  </link>
  <link name="left">
    <inertial><origin xyz="0 0.02 0.05"/><mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/></inertial>
  </link>
  <link name="right">
    <inertial><origin xyz="0 -0.02 0.05"/><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0012"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="base"/><child link="palm"/><origin xyz="0 0 0.1" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="finger" type="prismatic">
    <parent link="palm"/><child link="left"/><origin xyz="0.1 0.03 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/>
  </joint>
  <joint name="finger_mimic" type="prismatic">
    <parent link="palm"/><child link="right"/><origin xyz="0.1 -0.03 0"/>
    <axis xyz="0 1 0.2"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/>
    <mimic joint="finger" multiplier="-0.7" offset="0.01"/>
  </joint>
</robot>
"""


def test_coupled_mimic_joint_follows_its_master(tmp_path):
    from urdfdyn.engines.pinocchio import PinocchioDynamics

    path = write(tmp_path, MIMIC)
    robot = urdfdyn.load(str(path), geometry=False)       # coupled: nv = 2
    engine = PinocchioDynamics(robot)
    rng = np.random.default_rng(11)
    with PEER.load(str(path), "as-intended", floating=False, mimic="coupled") as peer:
        assert peer.joint_names == robot.dof_names == ("wrist", "finger")
        for _ in range(3):
            q, dq, ddq, tau = rng.uniform(-1, 1, (4, 2)) * [1.0, 0.1]
            got = peer.quantities(q, dq, ddq, tau)
            # diagonal tensors, unrotated: rounding of two recursions and of Pᵀ M P
            np.testing.assert_allclose(got.M, engine.mass_matrix(q), rtol=0, atol=1e-14)
            np.testing.assert_allclose(got.tau, engine.inverse_dynamics(q, dq, ddq), rtol=0,
                                       atol=1e-13)
            np.testing.assert_allclose(got.ddq, engine.forward_dynamics(q, dq, tau), rtol=0,
                                       atol=1e-11)


def test_mimic_joint_independent_by_default(tmp_path):
    from urdfdyn.engines.pinocchio import PinocchioDynamics

    path = write(tmp_path, MIMIC)
    robot = urdfdyn.load(str(path), geometry=False, mimic="independent")
    engine = PinocchioDynamics(robot)
    q = np.random.default_rng(12).uniform(-0.1, 0.1, 3)
    with PEER.load(str(path), "as-intended", floating=False) as peer:
        assert peer.joint_names == ("wrist", "finger", "finger_mimic")
        # diagonal tensors, unrotated: rounding of two recursions
        np.testing.assert_allclose(peer.quantities(q, q, q, q).M, engine.mass_matrix(q),
                                   rtol=0, atol=1e-14)


CUBE_STL = """solid cube
""" + "".join(f"facet normal 0 0 0\n outer loop\n  vertex {a}\n  vertex {b}\n  vertex {c}\n "
              f"endloop\nendfacet\n" for a, b, c in [("0 0 0", "0.1 0 0", "0 0.1 0"),
                                                      ("0 0 0", "0 0 0.1", "0.1 0 0"),
                                                      ("0 0 0", "0 0.1 0", "0 0 0.1"),
                                                      ("0.1 0 0", "0 0 0.1", "0 0.1 0")]) + \
    "endsolid cube\n"


def test_package_meshes_resolved_for_pybullet(tmp_path):
    # a package:// mesh in a package folder PyBullet's own search (the folders above the URDF)
    # does not reach: PyBullet fails to load the file unless it reads the resolved copy
    mesh = tmp_path / "share" / "pkg" / "meshes" / "box.stl"
    mesh.parent.mkdir(parents=True)
    mesh.write_text(CUBE_STL)
    (tmp_path / "robot").mkdir()
    geometry = ('<collision><geometry><mesh filename="package://pkg/meshes/box.stl"/>'
                '</geometry></collision>')
    text = one_link(DIAGONAL).replace("</inertial>\n  </link>", f"</inertial>\n{geometry}</link>")
    path = write(tmp_path / "robot", text)
    import pybullet

    with PEER.load(str(path), "as-intended", floating=False,
                   package_dirs=(str(tmp_path / "share"),)) as peer:
        assert peer.joint_names == ("j",)
    from urdfdyn.audit.peers._pybullet_io import quiet

    client = pybullet.connect(pybullet.DIRECT)
    try:
        with quiet(), pytest.raises(pybullet.error):      # PyBullet alone cannot find it
            pybullet.loadURDF(str(path), useFixedBase=True, physicsClientId=client)
    finally:
        pybullet.disconnect(client)
