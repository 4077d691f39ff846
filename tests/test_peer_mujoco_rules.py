"""MuJoCo's contact filter and the user's own ``<mujoco>`` element (issue-14 review, findings 2-4).

The pairs the detector predicts are checked against the contacts MuJoCo itself makes when every
collision geometry overlaps every other (huge spheres): exactly the pairs its filters let through.
Tolerances as in test_peer_mujoco.py: 1e-9 relative to the quantity's largest entry (observed
~1e-14); a setting "changes" a quantity when it moves it by > 1e-3 relative (each is built to move
it by >= 1 %).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from support.urdfgen import random_tree_urdf
from urdfdyn.audit.detectors import detect, read_facts
from urdfdyn.audit.peers._mujoco_rules import contact_pairs

mujoco = pytest.importorskip("mujoco")

from test_peer_mujoco import _errors, _write  # noqa: E402
from urdfdyn.audit.peers.mujoco import PEER  # noqa: E402

TOL = 1e-9
BALL = '<collision><geometry><sphere radius="{r}"/></geometry></collision>'
_MASSIVE_ROOT = ('<link name="base"><inertial><mass value="3"/><inertia ixx="0.05" ixy="0" '
                 'ixz="0" iyy="0.04" iyz="0" izz="0.03"/></inertial>{col}</link>')


def _facts(text, floating=False):
    from lxml import etree
    return read_facts(etree.fromstring(text.encode()), floating)


def _with_balls(text, links, radius=5.0, floating=False):
    """``text`` with a sphere of ``radius`` [m] on each of ``links`` (the root included)."""
    col = BALL.format(r=radius)
    root = _MASSIVE_ROOT if floating else '<link name="base">{col}</link>'
    text = text.replace('<link name="base"/>', root.format(col=col if "base" in links else ""))
    for name in links:
        if name != "base":
            text = re.sub(rf'(<link name="{name}">.*?)(  </link>)', rf"\1    {col}\n\2", text,
                          count=1, flags=re.S)
    return text


_IN = r"(?: \(in MuJoCo's body '[^']+'\))?"
_PAIR = re.compile(rf"contact between links '([^']+)'{_IN} and '([^']+)'{_IN}: (.*) "
                   r"\(sampled state\(s\) [^)]*\)$")


def _mujoco_pairs(model):
    """The link pairs in contact as MuJoCo reports them (geom -> URDF link), with the reasons."""
    out = {}
    for note in model.warnings:
        found = _PAIR.match(note)
        if found:
            out[frozenset(found.group(1, 2))] = found.group(3)
    return out


def test_predicted_pairs_are_the_pairs_mujoco_collides(tmp_path):
    """Huge overlapping spheres on random links of random trees (fixed and floating bases):
    MuJoCo's contacts are exactly the prediction (same rigid body, parent filter except at the
    world, a free root moving), and both collided and filtered pairs occur."""
    collided = filtered = 0
    for seed in range(9):
        rng = np.random.default_rng(seed)
        floating = seed % 3 == 2
        text = random_tree_urdf(rng, 5, 3)
        chosen = [n for n in ["base"] + [f"l{k}" for k in range(8)] if rng.uniform() < 0.7]
        text = _with_balls(text, chosen, floating=floating)
        path = _write(tmp_path, text, f"tree{seed}.urdf")
        model = PEER.load(str(path), "as-loaded", floating=floating)
        nv = 6 * floating + len(model.joint_names)   # one state: q = 0 (contacts seen there)
        model.quantities(np.r_[np.zeros(3 * floating), [0.0, 0, 0, 1][:4 * floating],
                               np.zeros(len(model.joint_names))],
                         np.zeros(nv), np.zeros(nv), np.zeros(nv))
        predicted = {frozenset((a, b)): why
                     for a, b, why in contact_pairs(_facts(text, floating))}
        seen = _mujoco_pairs(model)
        assert set(seen) == set(predicted), (seed, sorted(map(sorted, seen)),
                                             sorted(map(sorted, predicted)))
        assert all(seen[p] == predicted[p] for p in seen)
        assert not any("filters let through" in why for why in seen.values())
        collided += len(seen)
        filtered += len(chosen) * (len(chosen) - 1) // 2 - len(seen)
    assert collided >= 10 and filtered >= 10, (collided, filtered)


_CHAIN = """<?xml version="1.0"?>
<robot name="chain">
  <link name="base">{b}</link>
  <link name="l1"><inertial><origin xyz="0 0 0.2"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>{l1}</link>
  <link name="s"><inertial><mass value="0.1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>{s}</link>
  <link name="l2"><inertial><origin xyz="0 0 0.2"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>{l2}</link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="2"/></joint>
  <joint name="mount" type="fixed"><parent link="l1"/><child link="s"/>
    <origin xyz="0 0 0.3"/></joint>
  <joint name="elbow" type="revolute"><parent link="s"/><child link="l2"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="2"/></joint>{mujoco}
</robot>
"""
BOX = '<collision><origin xyz="0 0 {z}"/><geometry><box size="0.1 0.1 {h}"/></geometry></collision>'


def _chain(base=True, l1=True, s=False, l2=True, mujoco=""):
    return _CHAIN.format(b=BOX.format(z=0, h=0.1) if base else "",
                         l1=BOX.format(z=0.2, h=0.4) if l1 else "",
                         s=BOX.format(z=0, h=0.05) if s else "",
                         l2=BOX.format(z=0.2, h=0.4) if l2 else "", mujoco=mujoco)


def _causes(text, code, floating=False):
    return [c for c in detect(_facts(text, floating)) if c.code == code]


def test_parent_child_pairs_filtered_except_at_the_world():
    pairs = {frozenset((a, b)): why for a, b, why in contact_pairs(_facts(_chain(s=True)))}
    # l1-s one rigid body; s-l2 and l1-l2 parent and child (s is welded to l1)
    assert set(pairs) == {frozenset(p) for p in (("base", "l1"), ("base", "s"), ("base", "l2"))}
    assert "joined by joint 'shoulder'" in pairs[frozenset(("base", "l1"))]
    assert "welded to the world" in pairs[frozenset(("base", "l1"))]
    assert "not adjacent" in pairs[frozenset(("base", "l2"))]
    # a floating root moves: its child is parent-filtered, its grandchild is not
    floating = {frozenset((a, b)) for a, b, _ in contact_pairs(_facts(_chain(), True))}
    assert floating == {frozenset(("base", "l2"))}


def test_no_contact_cause_when_only_filtered_pairs_have_geometry():
    """l1 and l2 (parent and child moving bodies) both have collisions: MuJoCo never collides
    them, so no finding (the old detector fired on any two links with geometry)."""
    text = _chain(base=False)
    assert not _causes(text, "mujoco-contacts")
    fixed, changes = PEER.fix(text)
    assert fixed.count("<collision>") == 2 and not any("<collision>" in c for c in changes)


def test_user_flags_decide_contacts():
    off = '\n  <mujoco><option><flag contact="disable"/></option></mujoco>'
    assert not _causes(_chain(mujoco=off), "mujoco-contacts")
    text, changes = PEER.fix(_chain(mujoco=off))
    assert text.count("<collision>") == 3 and 'contact="disable"' in text
    no_filter = '\n  <mujoco><option><flag filterparent="disable"/></option></mujoco>'
    pairs = {frozenset((a, b)): why for a, b, why in contact_pairs(_facts(_chain(
        base=False, mujoco=no_filter)))}
    assert "filterparent" in pairs[frozenset(("l1", "l2"))]


def test_peer_names_the_links_in_contact_and_fix_removes_only_the_base(tmp_path):
    """base and l1 touch at q = 0 (joined by 'shoulder'; base fused into MuJoCo's world)."""
    path = _write(tmp_path, _chain())
    model = PEER.load(str(path), "as-loaded", floating=False)
    assert not [e for e in model.explanations if e.code == "mujoco-contacts"]  # none asked yet
    n = len(model.joint_names)
    model.quantities(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))   # sampled state 0
    found = [e for e in model.explanations if e.code == "mujoco-contacts"]
    assert len(found) == 1 and found[0].link is None, found     # one finding: all pairs seen
    assert "(state(s) 0)" in found[0].message
    assert "'base' (in MuJoCo's body 'world') and 'l1'" in found[0].message
    assert "joined by joint 'shoulder'" in found[0].message
    assert "non-adjacent" not in found[0].message
    text, changes = PEER.fix(path.read_text())
    removed = [c for c in changes if "<collision> removed" in c]
    assert len(removed) == 1 and removed[0].startswith("link 'base'"), changes
    assert text.count("<collision>") == 2       # the arm keeps its geometry
    fixed = _write(tmp_path, text, "fixed.urdf")
    worst, model = _errors(fixed, "as-loaded", np.random.default_rng(1), ref_path=path)
    assert max(worst.values()) < TOL, worst
    assert not _mujoco_pairs(model)


_SETTINGS = ('\n  <mujoco>\n    <compiler angle="degree" boundmass="0.3" discardvisual="false"/>\n'
             '    <option gravity="0 0 -5" timestep="0.004">\n'
             '      <flag contact="disable" energy="enable"/>\n    </option>\n  </mujoco>')


def test_user_settings_are_findings_with_their_lines(tmp_path):
    text = _chain(mujoco=_SETTINGS)
    causes = _causes(text, "mujoco-user-setting")
    lines = text.splitlines()
    by_attr = {c.message.split(" sets ")[1].split("=")[0].split()[-1]: c for c in causes}
    assert set(by_attr) == {"gravity", "boundmass"}        # angle, timestep, flags: no effect
    for attr, cause in by_attr.items():
        assert attr in lines[cause.line - 1], (attr, cause.line)
    assert set(by_attr["gravity"].quantities) == {"g", "tau", "ddq"}
    path = _write(tmp_path, text)
    worst, _ = _errors(path, "as-loaded", np.random.default_rng(2))
    assert worst["g"] > 1e-3 and worst["M"] > 1e-3, worst   # 5 m/s²; l2's 0.1 kg -> 0.3 kg


def test_fix_merges_into_the_user_element(tmp_path):
    path = _write(tmp_path, _chain(mujoco=_SETTINGS))
    text, changes = PEER.fix(path.read_text())
    for kept in ('angle="degree"', 'timestep="0.004"', 'contact="disable"', 'energy="enable"',
                 'discardvisual="false"'):
        assert kept in text, kept
    assert 'gravity="0 0 -9.81"' in text and "boundmass" not in text
    assert text.count("<mujoco>") == 1 and text.count("<collision>") == 3
    assert any("gravity='0 0 -5'" in c and "line" in c for c in changes)
    assert any("boundmass='0.3' removed" in c for c in changes)
    fixed = _write(tmp_path, text, "fixed.urdf")
    worst, _ = _errors(fixed, "as-loaded", np.random.default_rng(2), ref_path=path)
    assert max(worst.values()) < TOL, worst


def test_user_inertiafromgeom_true_is_explained_and_fixed(tmp_path):
    mj = '\n  <mujoco><compiler inertiafromgeom="true"/></mujoco>'
    text = _chain(mujoco=mj, base=False)
    assert [c for c in _causes(text, "mujoco-user-setting") if "inertiafromgeom" in c.message]
    path = _write(tmp_path, text)
    worst, model = _errors(path, "as-loaded", np.random.default_rng(3))
    assert worst["M"] > 1e-3, worst
    assert {"l1", "l2"} <= {e.link for e in model.explanations
                            if e.code == "mujoco-inertiafromgeom"}
    fixed_text, changes = PEER.fix(text)
    assert any("inertiafromgeom=\"false\"> (was 'true'" in c for c in changes)
    worst, _ = _errors(_write(tmp_path, fixed_text, "fixed.urdf"), "as-loaded",
                       np.random.default_rng(3), ref_path=path)
    assert max(worst.values()) < TOL, worst


def test_user_fusestatic_false_silences_the_fusestatic_cause():
    mass0 = ('<inertial><mass value="0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
             'iyz="0" izz="0.01"/></inertial>')
    text = _chain().replace('<inertial><mass value="0.1"/>\n    <inertia ixx="0.001" ixy="0" '
                            'ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>', mass0)
    assert _causes(text, "mujoco-fusestatic-drops-tensor")
    off = text.replace("\n</robot>", '\n  <mujoco><compiler fusestatic="false"/></mujoco>\n'
                       "</robot>")
    assert not _causes(off, "mujoco-fusestatic-drops-tensor")


def test_rigid_groups():
    facts = _facts(_chain())
    assert facts.group() == {"base": "world", "l1": "l1", "s": "l1", "l2": "l2"}
    assert facts.group_parent() == {"world": None, "l1": "world", "l2": "l1"}


def test_user_flags_turning_damping_off_keep_the_dynamics_element(tmp_path):
    """<flag damper/frictionloss="disable"/>: MuJoCo applies no damping or frictionloss, so no
    finding and the fix leaves <dynamics> as it is (other tools read it)."""
    flags = ('\n  <mujoco><option><flag damper="disable" frictionloss="disable" '
             'contact="disable"/></option></mujoco>')
    text = _chain(mujoco=flags).replace('<limit lower="-2" upper="2" effort="5" velocity="2"/>'
                                        '</joint>\n  <joint name="mount"',
                                        '<limit lower="-2" upper="2" effort="5" velocity="2"/>'
                                        '<dynamics damping="2" friction="1"/></joint>\n'
                                        '  <joint name="mount"', 1)
    assert 'damping="2"' in text
    assert not _causes(text, "mujoco-damping-friction")
    assert _causes(text.replace(flags, ""), "mujoco-damping-friction")
    fixed_text, changes = PEER.fix(text)
    assert 'damping="2" friction="1"' in fixed_text and not any("dynamics" in c for c in changes)
    path = _write(tmp_path, text)
    worst, model = _errors(path, "as-loaded", np.random.default_rng(4))
    assert not {"mujoco-damping", "mujoco-frictionloss"} & {e.code for e in model.explanations}
    fixed = _write(tmp_path, fixed_text, "fixed.urdf")
    worst, _ = _errors(fixed, "as-loaded", np.random.default_rng(4), ref_path=path)
    assert max(worst.values()) < TOL, worst


def test_moving_pairs_turn_contacts_off_in_the_users_option(tmp_path):
    """A floating root and its grandchild collide: no link welded to the world breaks the pair,
    so the fix merges <flag contact="disable"/> into the user's <option> and keeps every
    <collision> (and the user's timestep)."""
    text = _chain(mujoco='\n  <mujoco><option timestep="0.004"/></mujoco>')
    text = text.replace('<link name="base">', '<link name="base"><inertial><mass value="2"/>'
                        '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>'
                        '</inertial>', 1)
    assert [(a, b) for a, b, _ in contact_pairs(_facts(text, True))] == [("base", "l2")]
    fixed_text, changes = PEER.fix(text, floating=True)
    assert fixed_text.count("<collision>") == 3 and fixed_text.count("<option") == 1
    assert 'timestep="0.004"' in fixed_text and 'contact="disable"' in fixed_text
    assert any("'base'-'l2'" in c and "primitive <collision> shapes kept" in c for c in changes)
    path = _write(tmp_path, text)
    fixed = _write(tmp_path, fixed_text, "fixed.urdf")
    worst, model = _errors(fixed, "as-loaded", np.random.default_rng(5), floating=True,
                           ref_path=path)
    assert max(worst.values()) < TOL, worst
    assert not _mujoco_pairs(model)


def test_contacts_off_copy_drops_collision_meshes_keeps_primitives():
    """With contacts off in the copy, a collision <mesh> changes no dynamics but MuJoCo still
    compiles it (and refuses a thin one: "mesh volume is too small"), so the copy drops the
    collision meshes and keeps the primitive shapes and every <visual>."""
    text = _chain(mujoco='\n  <mujoco><option><flag contact="disable"/></option></mujoco>')
    mesh = ('<collision><geometry><mesh filename="package://x/thin.stl"/></geometry></collision>'
            '<visual><geometry><mesh filename="package://x/thin.stl"/></geometry></visual>')
    text = text.replace('<link name="l2">', '<link name="l2">' + mesh, 1)
    before = text.count("<collision>")
    fixed, changes = PEER.fix(text)
    assert fixed.count("<collision>") == before - 1 and "thin.stl" in fixed   # the visual stays
    assert fixed.count("<visual>") == text.count("<visual>")
    assert any("1 <collision> mesh(es) removed" in c and "'l2'" in c for c in changes)
    # contacts on and no pair MuJoCo can collide: the meshes stay (contacts with other objects)
    kept, _ = PEER.fix(_chain(base=False).replace('<link name="l2">', '<link name="l2">' + mesh))
    assert kept.count("thin.stl") == 2
