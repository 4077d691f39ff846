"""The import audit's core with a fake peer (tests/support/fake_peer.py): findings, UNEXPLAINED
disagreements, absent peers, the CLI's exit codes and JSON. The real peers have their own tests."""

from __future__ import annotations

import importlib.util
import json
import os
import textwrap

import pytest

from support.fake_peer import FakePeer
from urdfdyn.audit.detectors import detect, read_facts
from urdfdyn.audit.run import audit_urdf
from urdfdyn.cli.main import main
from urdfdyn.model.urdf_text import parse_urdf_text

INERTIA = '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.02"/>'


def arm_urdf(tool_inertial: bool = False, *, l1_inertia: str = INERTIA, base: str = "",
             dynamics: str = "") -> str:
    """A 2-joint arm with a fixed tool link (no <inertial> unless ``tool_inertial``)."""
    tool = ('<inertial><mass value="0.5"/>' + INERTIA + "</inertial>") if tool_inertial else ""
    return textwrap.dedent(f"""\
        <?xml version="1.0"?>
        <robot name="arm">
          <link name="base">{base}</link>
          <link name="l1">
            <inertial><origin xyz="0 0 0.2"/><mass value="2"/>
              {l1_inertia}</inertial>
          </link>
          <link name="l2">
            <inertial><origin xyz="0.1 0 0"/><mass value="1"/>
              <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
          </link>
          <link name="tool">{tool}</link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
            <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/>{dynamics}
          </joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
            <origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
            <limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
          <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/>
            <origin xyz="0.3 0 0"/></joint>
        </robot>
        """)


def line_of(text: str, needle: str) -> int:
    """1-based line of the first line containing ``needle``."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.fixture
def write(tmp_path):
    def _write(text: str, name: str = "arm.urdf") -> str:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return str(path)
    return _write


def test_explained_difference_names_link_line_and_remedy(write):
    text = arm_urdf()
    report = audit_urdf(write(text), [FakePeer("pybullet", "default-inertial")], samples=5,
                        isolate=False)
    loaded, intended = report.results
    assert loaded.status == "disagree" and intended.status == "agree"
    # 1 kg on a link the file says is massless changes the total mass by 1/3 of 3 kg: far above
    # the 1e-9 tolerance, while the as-intended reading is Pinocchio itself (~1e-15)
    assert loaded.errors["mass"] > 1e-3 and intended.errors["mass"] <= 1e-9
    by_code = {f.code: f for f in report.findings}
    # the 1 kg, emulated, accounts for every differing quantity: PyBullet's default inertia (from
    # collision shapes), which the fake does not do, is left with nothing to explain and is not
    # listed (issue 14's review: an explanation is checked against the size of the effect)
    assert {"pybullet-default-inertial"} == set(by_code)
    assert by_code["pybullet-default-inertial"].check == "emulated"
    assert {"M", "g", "mass"} <= set(by_code["pybullet-default-inertial"].quantities)
    finding = by_code["pybullet-default-inertial"]
    assert finding.link == "tool" and finding.line == line_of(text, '<link name="tool">')
    assert "--fix-for pybullet" in finding.remedy
    assert report.passed and report.exit_code() == 0
    assert report.to_text().startswith("PASS")


def test_unexplained_difference_is_the_first_line(write):
    text = arm_urdf(tool_inertial=True)      # nothing any detector knows for this file
    report = audit_urdf(write(text), [FakePeer("mujoco", "gravity")], samples=5, isolate=False)
    assert [f.code for f in report.findings] == ["unexplained"]
    assert set(report.findings[0].quantities) == {"g", "tau", "ddq"}
    assert report.to_text().splitlines()[0].startswith("UNEXPLAINED")
    assert report.to_markdown().splitlines()[0].startswith("**UNEXPLAINED")
    assert not report.passed and report.exit_code() == 1


def test_as_intended_disagreement_fails_even_when_explained(write):
    peer = FakePeer("pybullet", "default-inertial", intended_too=True)
    report = audit_urdf(write(arm_urdf()), [peer], samples=3, isolate=False)
    assert not report.unexplained and not report.passed
    assert report.to_text().startswith("FAIL")


def test_missing_joint_and_refusal_are_findings_not_crashes(write):
    path = write(arm_urdf(tool_inertial=True))
    report = audit_urdf(path, [FakePeer("mujoco", "drop-joint"), FakePeer("drake", "refuse")],
                        samples=3, isolate=False)
    status = {(r.peer, r.reading): r for r in report.results}
    assert status["mujoco", "as-loaded"].status == "joints"
    assert status["mujoco", "as-loaded"].missing_joints == ("j2",)
    assert status["drake", "as-loaded"].status == "failed"
    assert "fake peer refuses" in status["drake", "as-loaded"].error
    assert {(f.peer, f.code) for f in report.unexplained} == {("mujoco", "unexplained"),
                                                              ("drake", "unexplained")}


def test_absent_peer_is_reported_with_the_install_hint(write):
    hint = "drake not installed: pip install urdfdyn[peers]"
    report = audit_urdf(write(arm_urdf()), [FakePeer("drake", missing=hint)], samples=2,
                        isolate=False)
    assert [r.status for r in report.results] == ["absent", "absent"]
    assert report.passed and hint in report.to_text()
    assert json.loads(report.to_json())["absent"] == [{"peer": "drake", "hint": hint}]


def test_floating_base_states_reach_the_peer_in_pinocchios_convention(write):
    body = '<inertial><mass value="3"/>' + INERTIA + "</inertial>"
    path = write(arm_urdf(tool_inertial=True, base=body))
    report = audit_urdf(path, [FakePeer("mujoco")], samples=4,
                        load_options={"floating_base": True}, isolate=False)
    assert report.floating and all(r.status == "agree" for r in report.results)
    # the fake computes with Pinocchio on the same file: only rounding may differ (1e-9)
    assert max(max(r.errors.values()) for r in report.results) <= 1e-9


def test_a_peer_that_crashes_is_a_failed_reading_not_the_end(write):
    path = write(arm_urdf())
    report = audit_urdf(path, [FakePeer("mujoco", "crash"), FakePeer("pybullet")], samples=2)
    status = {(r.peer, r.reading): r for r in report.results}
    assert status["mujoco", "as-loaded"].status == "failed"
    assert "crashed (SIGSEGV)" in status["mujoco", "as-loaded"].error
    assert status["mujoco", "as-intended"].status == "agree"   # its own process: unaffected
    assert status["pybullet", "as-loaded"].status == "agree"
    assert report.unexplained[0].peer == "mujoco"


def _codes(text: str, floating: bool = False, coupled: bool = True) -> dict[str, object]:
    causes = detect(read_facts(parse_urdf_text(text).root, floating, coupled=coupled))
    return {c.code: c for c in causes}


def test_detectors_find_each_known_behaviour():
    zero = '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>'
    text = arm_urdf().replace('<mass value="1"/>', '<mass value="0"/>')   # l2: mass 0, tensor
    assert "drake-zero-mass-sphere" in _codes(text)
    triangle = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.5"/>'
    codes = _codes(arm_urdf(l1_inertia=triangle))
    assert {"drake-triangle-sphere", "pybullet-triangle-zero",
            "mujoco-triangle-refuses"} <= set(codes)
    products = '<inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.1" iyz="0" izz="0.02"/>'
    cause = _codes(arm_urdf(l1_inertia=products))["pybullet-jacobi-diagonalisation"]
    assert cause.link == "l1"     # type: ignore[attr-defined]
    rotated = '<inertial><origin rpy="0 0 0.5"/><mass value="1"/>' + zero + "</inertial>"
    assert "pybullet-root-inertial-rotation" in _codes(arm_urdf(base=rotated))
    assert "pybullet-root-inertial-rotation" not in _codes(arm_urdf(base=rotated), True)
    damped = arm_urdf(dynamics='<dynamics damping="0.5" friction="0.1"/>')
    cause = _codes(damped)["mujoco-damping-friction"]
    assert cause.joint == "j1"    # type: ignore[attr-defined]
    assert cause.line == line_of(damped, "<dynamics")   # type: ignore[attr-defined]
    assert "drake-free-root" in _codes(arm_urdf())
    assert "drake-free-root" not in _codes(arm_urdf(), True)
    rod = '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0"/>'
    assert "mujoco-singular-inertia" in _codes(arm_urdf(l1_inertia=rod))
    # an indefinite tensor (tiago's antennas: a moment of -3.5e-8) is not a rod: not physical
    indefinite = '<inertia ixx="-3.5e-8" ixy="0" ixz="0" iyy="3.5e-8" iyz="0" izz="9e-8"/>'
    found = _codes(arm_urdf(l1_inertia=indefinite))
    assert "mujoco-singular-inertia" not in found and "mujoco-triangle-refuses" in found
    cause = _codes(arm_urdf())["pybullet-inertia-from-collision"]
    assert cause.readings == ("as-loaded",) and "URDF_USE_INERTIA_FROM_FILE" in cause.remedy
    heavy_root = arm_urdf(base='<inertial><mass value="3"/>' + INERTIA + "</inertial>")
    assert "pybullet-fixed-base-mass" in _codes(heavy_root)
    assert "pybullet-fixed-base-mass" not in _codes(heavy_root, True)
    assert "pybullet-floating-gravity" in _codes(heavy_root, True)
    assert "pybullet-floating-gravity" not in _codes(heavy_root)
    mesh = '<collision><geometry><mesh filename="l1.stl"/></geometry></collision></link>'
    assert _codes(arm_urdf().replace("</link>", mesh, 1))["mujoco-mesh-compile"].link == "base"
    # MuJoCo's URDF default discards visuals: a visual mesh is compiled only if told not to
    visual = '<visual><geometry><mesh filename="l1.stl"/></geometry></visual></link>'
    assert "mujoco-mesh-compile" not in _codes(arm_urdf().replace("</link>", visual, 1))
    keep = visual + '<mujoco><compiler discardvisual="false"/></mujoco>'
    assert "mujoco-mesh-compile" in _codes(arm_urdf().replace("</link>", keep, 1))
    mimic = arm_urdf().replace('<origin xyz="0 0 0.4"/>',
                               '<origin xyz="0 0 0.4"/><mimic joint="j1"/>')
    cause = _codes(mimic)["pybullet-mimic-independent"]
    assert cause.joint == "j2" and "--mimic independent" in cause.remedy  # type: ignore
    assert "pybullet-mimic-independent" not in _codes(mimic, coupled=False)
    fixed_mimic = arm_urdf().replace('<origin xyz="0.3 0 0"/>',
                                     '<origin xyz="0.3 0 0"/><mimic joint="j1"/>')
    assert _codes(fixed_mimic)["drake-fixed-mimic-refuses"].joint == "tool_joint"  # type: ignore
    unknown = mimic.replace('<mimic joint="j1"/>', '<mimic joint="j9"/>')
    assert _codes(unknown)["drake-unknown-mimic-refuses"].joint == "j2"  # type: ignore


@pytest.fixture
def fake_registry(monkeypatch):
    from urdfdyn.audit import peers

    monkeypatch.setattr(peers, "PEERS", {"pybullet": "support.fake_peer:EXPLAINED",
                                         "mujoco": "support.fake_peer:UNEXPLAINED",
                                         "drake": "support.fake_peer:ABSENT"})


def test_cli_exit_codes_and_json(write, tmp_path, capsys, fake_registry):
    path = write(arm_urdf())
    out = tmp_path / "audit.json"
    assert main(["audit", path, "--peers", "pybullet,drake", "--samples", "3",
                 "--json", str(out), "--markdown", str(tmp_path / "a.md")]) == 0
    text = capsys.readouterr().out
    assert text.startswith("PASS") and "drake not installed" in text
    data = json.loads(out.read_text())
    assert data["passed"] is True and data["findings"][0]["link"] == "tool"
    assert main(["audit", path, "--peers", "mujoco", "--samples", "3"]) == 1
    assert capsys.readouterr().out.startswith("UNEXPLAINED")
    assert main(["audit", path, "--peers", "bullet"]) == 2
    assert "valid choices: pybullet, mujoco, drake" in capsys.readouterr().err
    assert main(["audit", path, "--samples", "0"]) == 2
    assert main(["audit", path, "--fix-for", "pybullet"]) == 2


def test_cli_fix_for_writes_a_copy_that_passes(write, tmp_path, capsys, fake_registry):
    path = write(arm_urdf())
    fixed = tmp_path / "arm.pybullet.urdf"
    assert main(["audit", path, "--fix-for", "pybullet", "-o", str(fixed),
                 "--samples", "3"]) == 0
    text = capsys.readouterr().out
    assert "link 'tool': explicit zero <inertial>" in text
    assert f"pybullet reading {fixed}: as-loaded (its defaults) PASS; as-intended PASS" in text
    assert "the copy reads as the original: max change" in text
    assert "<inertial>" in fixed.read_text().split('name="tool"')[1]


PEER_PACKAGES = {"mujoco": "mujoco", "pybullet": "pybullet", "drake": "pydrake"}


@pytest.mark.skipif(os.environ.get("URDFDYN_REQUIRE_PEERS") != "1",
                    reason="the peers are required only where URDFDYN_REQUIRE_PEERS=1 (.ci/run)")
def test_ci_has_every_peer():
    missing = [name for name, module in PEER_PACKAGES.items()
               if importlib.util.find_spec(module) is None]
    assert missing == [], f"URDFDYN_REQUIRE_PEERS=1 but not installed: {missing}"


def test_cli_bad_source_is_exit_2(tmp_path, write, capsys):
    assert main(["audit", str(tmp_path / "missing.urdf")]) == 2
    assert "no such file" in capsys.readouterr().err
    rigid = write('<robot name="rigid"><link name="a"/></robot>', "rigid.urdf")
    assert main(["audit", rigid]) == 2
    assert "no movable joint: nothing to audit" in capsys.readouterr().err
    assert main(["audit", write(arm_urdf()), "--samples", str(10**12)]) == 2
    assert "budget" in capsys.readouterr().err


def _registered():
    from urdfdyn.audit.peers import peer_names
    return list(peer_names())


@pytest.mark.parametrize("name", _registered())
def test_every_registered_peer_reads_a_plain_arm_as_intended(name, write):
    """End to end with the real peers (after the merge): a file no detector flags (every link
    has an <inertial>, diagonal tensors, no geometry, no <dynamics>) agrees as intended and
    leaves nothing unexplained."""
    pytest.importorskip(PEER_PACKAGES[name])
    report = audit_urdf(write(arm_urdf(tool_inertial=True)), [name], samples=4)
    intended = [r for r in report.results if r.reading == "as-intended"]
    assert [r.status for r in intended] == ["agree"], report.to_text()
    assert not report.unexplained, report.to_text()
