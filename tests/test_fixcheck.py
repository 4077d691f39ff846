"""``urdfdyn audit --fix-for PEER``: the copy is compared with the original and audited, and every
finding left is either excused (no file change removes it) or a failure (exit 1).

Small URDFs written here trigger each case per peer: a copy that passes, a copy that is a
different robot (Drake's zeroed mass-0 tensor and lowered triangle moment), and what no file
change can fix (a triangle violation for MuJoCo and PyBullet, PyBullet's default inertia from the
collision shapes).
"""

from __future__ import annotations

import json
import textwrap

import pytest

from urdfdyn.audit.explain import Finding
from urdfdyn.audit.fixcheck import classify, fix_copy
from urdfdyn.audit.unfixable import why_unfixable
from urdfdyn.cli.main import main

BOX = '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>'
SAMPLES = 3   # every behaviour here moves a quantity at every state: 3 states find it


def arm(*, tip: str = "", l2_inertia: str = BOX, dynamics: str = "", base: str = "") -> str:
    """A 2-joint arm; ``tip`` is the body of a link fixed to l2 (none: no <inertial>).

    l2's COM is off j2's axis, so M stays regular when a peer zeroes l2's tensor.
    """
    return textwrap.dedent(f"""\
        <?xml version="1.0"?>
        <robot name="arm">
          <link name="base">{base}</link>
          <link name="l1">
            <inertial><origin xyz="0 0 0.2"/><mass value="2"/>{BOX}</inertial>
          </link>
          <link name="l2">
            <inertial><origin xyz="0 0.1 0"/><mass value="1"/>{l2_inertia}</inertial>
          </link>
          <link name="tip">{tip}</link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
            <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/>{dynamics}
          </joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
            <origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
            <limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
          <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/>
            <origin xyz="0.3 0 0"/></joint>
        </robot>
        """)


MASS0_TENSOR = ('<inertial><mass value="0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" '
                'iyz="0" izz="0.001"/></inertial>')
"""A mass-0 link with a non-zero tensor: Drake's 1 kg sphere, MuJoCo's fusestatic drops it."""
TRIANGLE = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/>'
"""0.01 + 0.01 < 0.05: no body has it."""


def _run(tmp_path, text: str, peer: str):
    pytest.importorskip({"drake": "pydrake"}.get(peer, peer))
    source = tmp_path / "arm.urdf"
    source.write_text(text, encoding="utf-8")
    out = tmp_path / f"arm.{peer}.urdf"
    return fix_copy(str(source), peer, str(out), samples=SAMPLES, seed=1)


def test_drake_same_robot_passes(tmp_path):
    """Damping set to 0 and a `world` link added: urdfdyn reads the same robot; Drake passes."""
    report = _run(tmp_path, arm(dynamics='<dynamics damping="0.3"/>'), "drake")
    assert report.same_robot and not report.reasons
    # both sides are the same numbers read the same way: rounding only (<= 1e-12 relative)
    assert report.largest_change <= 1e-12
    assert report.reading_verdict("as-loaded") == "pass"
    assert report.reading_verdict("as-intended") == "pass"
    assert report.exit_code == 0 and not report.left
    assert "the copy reads as the original" in report.to_text()
    # what M, g, C·dq do not show is still said: the damping urdfdyn simulate --damping uses
    assert any("'j1': dynamics.damping 0.3 -> 0" in x for x in report.other)
    assert any("link 'world'" in x for x in report.other)


def test_drake_different_robot_names_the_link(tmp_path):
    """The zeroed mass-0 tensor changes M: a different robot, the link and the fix named."""
    report = _run(tmp_path, arm(tip=MASS0_TENSOR), "drake")
    assert not report.same_robot
    assert report.largest_change > 1e-6   # 1e-3 kg·m² of a ~0.1 kg·m² M: far above rounding
    assert any(r.startswith("link 'tip': inertia") and "tensor set to zero" in r
               for r in report.reasons)
    assert report.reading_verdict("as-loaded") == "pass" and report.exit_code == 0
    assert "the copy is a different robot: max change" in report.to_text()


def test_drake_triangle_is_a_different_robot(tmp_path):
    report = _run(tmp_path, arm(l2_inertia=TRIANGLE), "drake")
    assert not report.same_robot and report.exit_code == 0
    assert any("link 'l2'" in r and "triangle" in r for r in report.reasons)
    assert report.reading_verdict("as-intended") == "pass"


def test_pybullet_same_robot_default_inertia_cannot(tmp_path):
    """The missing <inertial> fixed; PyBullet's default loading still ignores the tensors."""
    report = _run(tmp_path, arm(l2_inertia='<inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" '
                                           'iyz="0" izz="0.04"/>'), "pybullet")
    assert report.same_robot   # pre-diagonalised: the same tensor to rounding
    assert report.reading_verdict("as-intended") == "pass"
    assert report.reading_verdict("as-loaded") in ("pass", "cannot")
    for left in report.left:
        assert left.kind != "failure", left
    assert report.exit_code == 0


@pytest.mark.parametrize("peer", ["pybullet", "mujoco"])
def test_triangle_cannot_be_fixed(tmp_path, peer):
    """PyBullet zeroes the tensor, MuJoCo refuses it: excused with the reason, exit 0."""
    report = _run(tmp_path, arm(l2_inertia=TRIANGLE), peer)
    assert report.same_robot   # the fix leaves the tensor as it is
    assert report.reading_verdict("as-intended") == "cannot"
    intended = [x for x in report.left if x.finding.reading == "as-intended"]
    assert intended and all(x.kind == "cannot" and "A + B >= C" in x.reason for x in intended)
    assert report.exit_code == 0
    assert "cannot be fixed in the file" in report.to_text()


def test_mujoco_mass0_tensor_same_robot_passes(tmp_path):
    report = _run(tmp_path, arm(tip=MASS0_TENSOR, dynamics='<dynamics damping="0.3"/>'),
                  "mujoco")
    assert report.same_robot and report.exit_code == 0
    assert report.reading_verdict("as-loaded") == "pass"
    assert report.reading_verdict("as-intended") == "pass"


def test_pybullet_fixed_root_mass_moves_to_a_carrier(tmp_path):
    """PyBullet's fixed base drops the root's mass (and keeps the welded tip's): the copy moves
    the root's inertia to a welded carrier link, so even the total mass agrees."""
    heavy = f'<inertial><mass value="3"/>{BOX}</inertial>'
    report = _run(tmp_path, arm(base=heavy, tip=f'<inertial><mass value="0.5"/>{BOX}'
                                                '</inertial>'), "pybullet")
    assert any("root mass 3 kg" in c for c in report.changes)
    assert report.same_robot and report.reading_verdict("as-intended") == "pass"
    assert not any(x.finding.code == "pybullet-fixed-base-mass" for x in report.left)


def test_a_fix_that_leaves_a_behaviour_fails(tmp_path, monkeypatch):
    """A copy that still has what the fix should remove (a no-op fix) is a failure: exit 1."""
    pytest.importorskip("pydrake")
    from urdfdyn.audit.peers.drake import PEER

    monkeypatch.setattr(type(PEER), "fix", lambda self, text, floating=False: (text, []))
    report = _run(tmp_path, arm(tip=MASS0_TENSOR), "drake")
    assert report.same_robot and report.exit_code == 1
    assert any(x.kind == "failure" and x.finding.code == "drake-zero-mass-sphere"
               for x in report.failures)
    assert "NOT FIXED" in report.to_text()


def _finding(code: str, quantities: tuple[str, ...], reading: str = "as-loaded",
             link: str | None = None) -> Finding:
    return Finding("pybullet", reading, code, quantities, "m", link=link)


def test_classify_cannot_or_failure():
    """A fixable behaviour left on the copy fails even beside an unfixable one that names the
    same quantity: the audit lists a behaviour only when its measured effect needs it."""
    found = classify([
        _finding("pybullet-inertia-from-collision", ("M", "tau")),
        _finding("pybullet-jacobi-diagonalisation", ("M",)),           # same quantity: no excuse
        _finding("pybullet-jacobi-diagonalisation", ("M",), "as-intended"),
        _finding("unexplained", ("g",))], floating=False, root="base")
    assert [x.kind for x in found] == ["cannot", "failure", "failure", "failure"]


def test_why_unfixable_floating_root_only():
    missing = _finding("pybullet-default-inertial", ("M",), link="base")
    assert why_unfixable(missing, floating=True, root="base")
    assert why_unfixable(missing, floating=False, root="base") is None
    assert why_unfixable(_finding("unexplained", ("M",)), floating=False, root="base") is None


def test_cli_json_and_exit_codes(tmp_path, capsys):
    pytest.importorskip("pydrake")
    source = tmp_path / "arm.urdf"
    source.write_text(arm(tip=MASS0_TENSOR), encoding="utf-8")
    out, js = tmp_path / "arm.drake.urdf", tmp_path / "fix.json"
    assert main(["audit", str(source), "--fix-for", "drake", "-o", str(out), "--samples",
                 str(SAMPLES), "--json", str(js)]) == 0
    text = capsys.readouterr().out
    assert "the copy is a different robot" in text and "as-loaded (its defaults) PASS" in text
    data = json.loads(js.read_text())
    assert data["same_robot"] is False and data["readings"]["as-loaded"] == "pass"
    assert data["exit_code"] == 0 and data["audit"]["passed"] is True
    assert main(["audit", str(source), "--fix-for", "drake"]) == 2
