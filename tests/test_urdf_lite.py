"""urdfdyn's yourdfpy-free reading (model/urdf_lite.py) against yourdfpy itself.

Where :func:`lite_robot` gives a model, yourdfpy reads the same file without error and holds the
same values; where :func:`yourdfpy_reads` vouches for a file, yourdfpy reads it. Compared
exactly (tolerance 0): both apply the same conversions to the same attribute strings, so any
difference is a bug, not rounding. The corpus: the repository's URDFs, emitted arms, random trees,
every example-robot-data URDF, and seeded mutations of them (tests/support/fuzz.py's).
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import urdfdyn as ud
from support.fuzz import KINDS, mutate
from support.urdfgen import random_tree_urdf
from urdfdyn.errors import InvalidUrdf, UrdfDynError
from urdfdyn.model import arm_urdf
from urdfdyn.model.urdf_lite import lite_robot, yourdfpy_reads
from urdfdyn.model.urdf_text import parse_urdf_text

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)


def _differences(lite, full) -> list[str]:
    """What the lite model holds differently from yourdfpy's Robot (empty when all agree)."""
    out = []
    if lite.name != full.name:
        out.append(f"name {lite.name!r} != {full.name!r}")
    if [x.name for x in lite.links] != [x.name for x in full.links]:
        out.append("link names")
    for a, b in zip(lite.links, full.links, strict=True):
        if (a.inertial is None) != (b.inertial is None):
            out.append(f"link {a.name} inertial presence")
        elif a.inertial is not None:
            for attr in ("origin", "mass", "inertia"):
                if not _same(getattr(a.inertial, attr), getattr(b.inertial, attr)):
                    out.append(f"link {a.name} inertial {attr}")
        boxes = [(v.geometry.box.size if v.geometry.box is not None else None) for v in a.visuals]
        theirs = [(v.geometry.box.size if v.geometry.box is not None else None)
                  for v in b.visuals]
        if len(boxes) != len(theirs) or not all(map(_same, boxes, theirs)):
            out.append(f"link {a.name} visual boxes")
    if [x.name for x in lite.joints] != [x.name for x in full.joints]:
        out.append("joint names")
    for a, b in zip(lite.joints, full.joints, strict=True):
        for attr in ("type", "parent", "child", "origin", "axis"):
            if not _same(getattr(a, attr), getattr(b, attr)):
                out.append(f"joint {a.name} {attr}")
        for part, attrs in (("limit", ("effort", "velocity", "lower", "upper")),
                            ("dynamics", ("damping", "friction")), ("mimic", ("joint",))):
            mine, theirs = getattr(a, part), getattr(b, part)
            if (mine is None) != (theirs is None):
                out.append(f"joint {a.name} {part} presence")
            elif mine is not None:
                out.extend(f"joint {a.name} {part}.{x}" for x in attrs
                           if not _same(getattr(mine, x), getattr(theirs, x)))
    return out


def _corpus() -> list[tuple[str, str]]:
    texts = [(p.name, p.read_text()) for p in sorted((ROOT / "urdf").glob("*.urdf"))]
    rng = np.random.default_rng(7)
    arm = ud.PlanarArm("dyn", [
        ud.Link(mass=1.0, length=0.5, inertia=0.02, lower=-1.5, upper=2.0, effort=12.5,
                velocity=3.0, damping=0.1, friction=0.05, radius=0.04),
        ud.Link(mass=0.5, length=0.3, inertia=0.01)])
    texts.append(("emitted arm", arm.to_urdf()))
    texts += [(f"random tree {i}", random_tree_urdf(rng)) for i in range(4)]
    from urdfdyn.model.robot_names import robot_entries
    files = sorted({e.urdf for e in robot_entries() if e.urdf is not None})
    texts += [(pathlib.Path(f).name, pathlib.Path(f).read_text(encoding="utf-8")) for f in files]
    return texts


CORPUS = _corpus()


def _check(text: str, counts: dict[str, int]) -> None:
    try:
        urdf = parse_urdf_text(text)
    except InvalidUrdf:
        counts["refused by the screen"] += 1
        return
    lite, vouched = lite_robot(urdf), yourdfpy_reads(urdf)
    assert vouched or lite is None, "lite_robot read a file yourdfpy_reads does not vouch for"
    try:
        full = urdf.to_yourdfpy().robot
    except InvalidUrdf:
        assert not vouched, "yourdfpy rejects a file yourdfpy_reads vouched for"
        counts["yourdfpy rejects"] += 1
        return
    counts["vouched" if vouched else "asked yourdfpy"] += 1
    if lite is not None:
        counts["lite model"] += 1
        assert _differences(lite, full) == []


def test_lite_reading_equals_yourdfpy_on_real_files():
    counts = {k: 0 for k in ("refused by the screen", "yourdfpy rejects", "vouched",
                             "asked yourdfpy", "lite model")}
    for _, text in CORPUS:
        _check(text, counts)
    # every planar arm and most stock robots are read without yourdfpy (the point of the module)
    assert counts["lite model"] >= 7 and counts["vouched"] >= len(CORPUS) // 2, counts


@pytest.mark.parametrize("kind", KINDS)
def test_lite_reading_equals_yourdfpy_on_mutations(kind):
    rng = np.random.default_rng(KINDS.index(kind) + 100)
    counts = {k: 0 for k in ("refused by the screen", "yourdfpy rejects", "vouched",
                             "asked yourdfpy", "lite model")}
    small = [text for name, text in CORPUS if len(text) < 60_000]
    for _ in range(60):
        text = small[int(rng.integers(len(small)))]
        for _ in range(int(rng.integers(1, 4))):   # one to three mutations on top of each other
            try:
                text = mutate(text, kind, rng)
            except Exception:   # the mutation itself cannot apply (text already broken)
                break
        _check(text, counts)
    assert sum(v for k, v in counts.items() if k != "lite model") == 60   # each one judged


BAD = ("abc", "", "1_0", " 0.5 ", "nan", "inf", "1e400", "0 0", "0 0 0 0", "1,0,0", "0x1",
       "-0", "+.5", "\u0661", "0 -1 0", "0 0 0")


def _mutated_arm(rng) -> str:
    """planar_3dof with one attribute of a joint or link element set to a tricky value."""
    from lxml import etree
    root = etree.fromstring((ROOT / "urdf" / "planar_3dof.urdf").read_bytes())
    elements = [e for e in root.iter() if isinstance(e.tag, str) and e.attrib and e is not root]
    e = elements[int(rng.integers(len(elements)))]
    attr = str(rng.choice(list(e.attrib) + ["xyz", "rpy", "damping", "friction"]))
    e.set(attr, str(rng.choice(BAD)))
    return etree.tostring(root, encoding="unicode")


def _outcome(text: str):
    try:
        name, links = arm_urdf.arm_from_urdf_parts(parse_urdf_text(text))
    except UrdfDynError as exc:
        return type(exc).__name__, str(exc), exc.joint, exc.link, exc.line
    return name, links


def test_planar_arm_reading_is_unchanged_without_yourdfpy(monkeypatch):
    """PlanarArm.from_urdf's result or error (message, joint, link, line) is the same through
    the lite reading as through yourdfpy, on arms with one attribute set to a tricky value."""
    rng = np.random.default_rng(12)
    texts = [_mutated_arm(rng) for _ in range(150)]
    texts = [t for t in texts if _screens(t)]
    fast = [_outcome(t) for t in texts]
    monkeypatch.setattr(arm_urdf, "robot_model", lambda urdf: urdf.to_yourdfpy().robot)
    slow = [_outcome(t) for t in texts]
    assert fast == slow
    ok = sum(isinstance(f[1], list) for f in fast)
    assert 0 < ok < len(texts)   # both readings and refusals were compared


def _screens(text: str) -> bool:
    try:
        parse_urdf_text(text)
    except InvalidUrdf:
        return False
    return True
