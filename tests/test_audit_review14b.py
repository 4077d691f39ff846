"""The review of issue 14 (b): findings from the sampled states, refusals and singular M tied
to their cause, no quantity discarded for another's failure."""

from __future__ import annotations

import numpy as np
import pytest

from urdfdyn.audit.run import audit_urdf

INERTIAL = ('<inertial><origin xyz="0 0 0.1"/><mass value="{m}"/>\n'
            '      <inertia ixx="{a}" iyy="{a}" izz="{c}" ixy="0" ixz="0" iyz="0"/></inertial>')


def two_links(l1: str, l2: str, lower: float = -2.0, upper: float = 2.0) -> str:
    """A base and two revolute links; ``l1``/``l2`` are the links' bodies."""
    base = INERTIAL.format(m=1, a=0.01, c=0.01)
    limit = f'<limit lower="{lower}" upper="{upper}" effort="10" velocity="2"/>'
    return f"""<?xml version="1.0"?>
<robot name="t">
  <link name="base">
    {base}
  </link>
  <link name="l1">
    {l1}
  </link>
  <link name="l2">
    {l2}
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>{limit}
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>{limit}
  </joint>
</robot>
"""


def _line(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_mujoco_limits_are_observed_at_the_sampled_states_not_at_zero(tmp_path):
    pytest.importorskip("mujoco")
    from urdfdyn.audit.peers.mujoco import PEER

    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    path = tmp_path / "r.urdf"
    path.write_text(two_links(body, body, lower=-3.0, upper=-0.1), encoding="utf-8")  # 0 outside
    model = PEER.load(str(path), "as-loaded", floating=False)
    zero = np.zeros(2)
    model.quantities(np.array([-1.0, -2.0]), zero, zero, zero)     # inside the range
    assert not [e for e in model.explanations if e.code == "mujoco-limit"], model.explanations
    model.quantities(zero, zero, zero, zero)                       # state 1: outside
    limits = [e for e in model.explanations if e.code == "mujoco-limit"]
    assert {e.joint for e in limits} == {"j1", "j2"}
    assert all("sampled state(s) 1:" in e.message for e in limits), limits
    report = audit_urdf(str(path), ["mujoco"], samples=6)            # the audit's own states
    codes = {f.code for f in report.findings}
    assert "mujoco-limit" not in codes and "unexplained" not in codes, \
        [f.message for f in report.findings]


def test_mujoco_massless_moving_body_refusal_is_explained_with_link_and_line(tmp_path):
    pytest.importorskip("mujoco")
    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    text = two_links("", body)       # l1: no <inertial>, no geometry: refused in both readings
    path = tmp_path / "c.urdf"
    path.write_text(text, encoding="utf-8")
    report = audit_urdf(str(path), ["mujoco"], samples=3)
    refusals = [f for f in report.findings if "refuse" in f.quantities]
    assert refusals and all(f.code == "mujoco-massless-body" for f in refusals), \
        [f.message for f in refusals]
    assert {(f.link, f.line) for f in refusals} == {("l1", _line(text, '<link name="l1"'))}


def test_pybullet_singular_mass_matrix_keeps_the_other_quantities(tmp_path):
    pytest.importorskip("pybullet")
    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    bad = INERTIAL.format(m=0, a=0.001, c=0.01)   # mass 0, triangle-violating: PyBullet zeroes it
    text = two_links(body, bad)
    path = tmp_path / "a.urdf"
    path.write_text(text, encoding="utf-8")
    report = audit_urdf(str(path), ["pybullet"], samples=4)
    for result in report.results:
        assert result.status == "disagree", result.error
        assert {"M", "g", "Cdq", "tau"} <= set(result.errors)   # compared despite ddq
        assert "ddq" in result.uncomputed and "ddq" not in result.errors
    singular = [f for f in report.findings if f.code == "pybullet-singular-mass-matrix"]
    assert {f.reading for f in singular} == {"as-loaded", "as-intended"}
    assert all(f.link == "l2" and f.joint == "j2" and f.quantities == ("ddq",)
               and f.line == _line(text, 'ixx="0.001"') for f in singular)
    assert not [f for f in report.findings if not f.explained and "ddq" in f.quantities]


def test_pybullet_missing_mesh_refusal_names_link_element_and_line(tmp_path):
    pytest.importorskip("pybullet")
    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    mesh = '<collision><geometry><mesh filename="nope/missing.stl"/></geometry></collision>'
    text = two_links(body + "\n    " + mesh, body)
    path = tmp_path / "f.urdf"
    path.write_text(text, encoding="utf-8")
    report = audit_urdf(str(path), ["pybullet"], samples=2)
    assert all(r.status == "failed" for r in report.results)
    assert not report.unexplained, [f.message for f in report.unexplained]
    found = [f for f in report.findings if f.code == "pybullet-missing-mesh"]
    assert {f.reading for f in found} == {"as-loaded", "as-intended"}
    assert all(f.link == "l1" and f.line == _line(text, "missing.stl") for f in found)


def test_mujoco_refusal_text_and_finding_name_the_same_line(tmp_path):
    pytest.importorskip("mujoco")
    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    bad = INERTIAL.format(m=1, a=0.001, c=0.01)       # triangle inequality violated
    text = two_links(body, bad)
    path = tmp_path / "b.urdf"
    path.write_text(text, encoding="utf-8")
    report = audit_urdf(str(path), ["mujoco"], samples=2)
    line = _line(text, 'ixx="0.001"')                 # the <inertia> element at fault
    assert all(f"link 'l2' (line {line})" in r.error for r in report.results)
    assert {f.line for f in report.findings} == {line}


def test_users_inertiafromgeom_and_what_mujoco_did_per_link_are_one_finding(tmp_path):
    pytest.importorskip("mujoco")
    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    box = '<collision><geometry><box size="0.1 0.1 0.2"/></geometry></collision>'
    text = two_links(body + "\n    " + box, body).replace(
        '<robot name="t">', '<robot name="t">\n  <mujoco><compiler inertiafromgeom="true"/>'
        "</mujoco>")
    path = tmp_path / "k.urdf"
    path.write_text(text, encoding="utf-8")
    report = audit_urdf(str(path), ["mujoco"], samples=3)
    loaded = [f for f in report.findings if f.reading == "as-loaded"]
    setting = [f for f in loaded if "inertiafromgeom=" in f.message]
    assert len(setting) == 1 and setting[0].code == "mujoco-user-setting", \
        [f.message for f in loaded]
    assert setting[0].line == _line(text, "inertiafromgeom") and "'l1'" in setting[0].message
    assert not report.unexplained, [f.message for f in report.unexplained]


def test_a_peer_returning_ddq_at_some_states_only_is_loud(tmp_path):
    """A peer that returns no ddq at some states without saying why: the column is not silently
    blank, the reading disagrees and an UNEXPLAINED finding says how many states it computed."""
    import dataclasses

    from support.fake_peer import FakePeer

    class Partial(FakePeer):
        def load(self, urdf_path, reading, *, floating):
            model = super().load(urdf_path, reading, floating=floating)
            inner, calls = model.quantities, []

            def quantities(q, dq, ddq, tau):
                calls.append(1)
                got = inner(q, dq, ddq, tau)
                return dataclasses.replace(got, ddq=None) if len(calls) % 2 else got

            model.quantities = quantities
            return model

    body = INERTIAL.format(m=1, a=0.01, c=0.01)
    path = tmp_path / "p.urdf"
    path.write_text(two_links(body, body), encoding="utf-8")
    report = audit_urdf(str(path), [Partial("pybullet", "none")], samples=4, isolate=False)
    result = next(r for r in report.results if r.reading == "as-intended")
    assert result.status == "disagree" and "ddq" in result.uncomputed
    assert "returned ddq at 2 of 4 states" in result.uncomputed["ddq"]
    assert any(not f.explained and "ddq" in f.quantities for f in report.findings)
