"""URDF mutations and the pipeline the fuzz tests run on them (also used in a subprocess)."""

from __future__ import annotations

import numpy as np
from lxml import etree

BAD_VALUES = ("nan", "inf", "-inf", "-1", "0", "", "abc", "1e308", "-1e308", "1 2", "1e-320",
              "0x10", "1,5", " ", "1 2 3 4", "NaN NaN NaN", "9" * 400, "-0")
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical",
               "", "REVOLUTE", "ball")
KINDS = ("value", "drop-attribute", "drop-element", "joint-type", "reference", "truncate",
         "duplicate", "garbage", "swap-tags")


def mutate(text: str, kind: str, rng: np.random.Generator) -> str:
    """One mutation of valid URDF ``text``; deterministic given ``rng``'s state."""
    if kind == "truncate":
        return text[:int(rng.integers(0, len(text)))]
    if kind == "garbage":
        at = int(rng.integers(0, len(text)))
        junk = "".join(chr(int(c)) for c in rng.integers(32, 127, int(rng.integers(1, 12))))
        return text[:at] + junk + text[at:]
    root = etree.fromstring(text.encode())
    elements = [e for e in root.iter() if isinstance(e.tag, str) and e is not root]
    if kind == "joint-type":
        joints = root.findall("joint")
        joints[int(rng.integers(len(joints)))].set("type", str(rng.choice(JOINT_TYPES)))
    elif kind == "reference":
        refs = [e for e in elements if e.tag in ("parent", "child", "mimic")]
        if refs:
            e = refs[int(rng.integers(len(refs)))]
            names = [x.get("name") for x in root.iter("link", "joint")] + ["ghost", ""]
            e.set("link" if e.tag != "mimic" else "joint", str(rng.choice(names)))
    elif kind == "swap-tags":
        e = elements[int(rng.integers(len(elements)))]
        e.tag = str(rng.choice(["link", "joint", "inertial", "origin", "axis", "limit", "mass"]))
    else:
        with_attrs = [e for e in elements if e.attrib]
        e = (with_attrs or elements)[int(rng.integers(len(with_attrs or elements)))]
        if kind == "value" and e.attrib:
            e.set(str(rng.choice(list(e.attrib))), str(rng.choice(BAD_VALUES)))
        elif kind == "drop-attribute" and e.attrib:
            del e.attrib[str(rng.choice(list(e.attrib)))]
        elif kind == "drop-element":
            e.getparent().remove(e)
        elif kind == "duplicate":
            e.getparent().append(etree.fromstring(etree.tostring(e)))
    return etree.tostring(root, encoding="unicode")


def exercise(text: str) -> str:
    """Screen, lint, load, build the tree engine and evaluate it once.

    Returns ``"ok"`` (a valid model) or ``"urdfdyn-error"``; any other exception propagates.
    Values such as 1e308 are finite, hence accepted, and overflow in the dynamics: NaN results are
    the expected outcome there, not a finding, so numpy's overflow warnings are silenced.
    """
    from urdfdyn.engines.pinocchio import PinocchioDynamics
    from urdfdyn.engines.registry import build_engine
    from urdfdyn.errors import UrdfDynError
    from urdfdyn.lint.inspect import lint_urdf
    from urdfdyn.model.robot import from_text
    from urdfdyn.model.urdf_text import parse_urdf_text

    try:
        with np.errstate(over="ignore", invalid="ignore"):
            lint_urdf(parse_urdf_text(text))
            robot = from_text(text, geometry=False)
            ref = PinocchioDynamics(robot)
            q = np.full(ref.n_dof, 0.3)
            ref.mass_matrix(q)
            ref.inverse_dynamics(q, q, q)
            tree = build_engine("tree", robot)   # mimic joints as loaded (coupled)
            q = np.full(tree.n_dof, 0.3)
            tree.inverse_dynamics(q, q, q)
            tree.forward_dynamics(q, q, q)
        return "ok"
    except UrdfDynError as exc:
        assert str(exc), "a urdfdyn error must carry a message"
        return "urdfdyn-error"
