"""urdfdom's number grammar: :func:`read_numbers` agrees with what Pinocchio (urdfdom) reads.

Every case is checked twice: against the table below (what was measured) and against Pinocchio
itself (a tiny URDF with the text in a scalar ``<mass value>`` or a vector ``<origin xyz>``;
urdfdom drops the ``<inertial>`` it cannot read, so the link's mass tells). A hypothesis test
draws random number-like strings and asserts the same agreement, so a spelling nobody listed is
caught too. Lint reads numbers through the same function and reports what urdfdom does.
"""

from __future__ import annotations

import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from urdfdyn._util.capture import capture_stderr
from urdfdyn.lint.inspect import lint_urdf
from urdfdyn.model.urdf_text import parse_urdf_text
from urdfdyn.model.urdfdom_numbers import read_numbers

# (text of a scalar attribute, does urdfdom read it?) -- measured with Pinocchio 4.1
SCALARS = [
    ("1.0", True), ("+1", True), (" 1.0", True), ("\n1.0", True), ("\t1.0", True),
    ("\r1", True), ("\v1", True), ("\f1", True), ("1.", True), (".5", True), ("+.5", True),
    ("0001.5", True), ("1e0", True), ("1E0", True), ("1e+5", True), ("-0", True),
    ("00", True), ("1e-400", True), ("1e-310", True), ("1.7976931348623157e308", True),
    ("1.0 ", False), ("1.0\t", False), ("1.0\n", False), ("1\r", False), ("1.00_0", False),
    ("1_0", False), ("\uff11.0", False), ("\u0661.0", False), ("\u0663", False),
    ("\u00a01.0", False), ("1\u20001", False), ("\u20281", False), ("\u066b5", False),
    ("nan", False), ("NaN", False), ("inf", False), ("-inf", False), ("Infinity", False),
    ("0x1p0", False), ("0x10", False), ("1d0", False), ("1,0", False), ("1e", False),
    ("1e+", False), ("e5", False), (".", False), ("+", False), ("-", False), ("+-1", False),
    ("", False), ("  ", False), ("1.0.0", False), ("1.0abc", False), ("1 1", False),
    ("1e400", False), ("1.8e308", False),
]

# (text of a 3-vector attribute, does urdfdom read it?)
VECTORS = [
    ("0.1 0.2 0.3", True), ("0.1 0.2 0.3 ", True), (" 0.1 0.2 0.3", True),
    ("0.1  0.2 0.3", True), ("\n0.1 0.2 0.3", True), ("0.1 \n0.2 0.3", True),
    ("0.1\n0.2 0.3", False), ("0.1\t0.2 0.3", False), ("0.1 0.2 0.3\n", False),
    ("0.1 0.2", False), ("0.1 0.2 0.3 0.4", False), ("0.1 0.2 nan", False),
    ("0.1 0.2 1_0", False), ("0.1,0.2,0.3", False), ("0.1 0.2 0.3\u00a0", False),
    ("", False), ("   ", False),
]


def _attr(text: str) -> str:
    """``text`` as an XML attribute value both lxml and urdfdom decode to ``text``."""
    out = text.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")
    return "".join(f"&#{ord(c)};" if c in "\t\n\r\v\f" else c for c in out)


def _urdf(mass: str = "1.5", xyz: str = "0.1 0.2 0.3") -> str:
    return (f'<robot name="r"><link name="base"/><link name="l1"><inertial>'
            f'<origin xyz="{_attr(xyz)}"/><mass value="{_attr(mass)}"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>'
            '</link><joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            '</robot>')


def _urdfdom_reads(text: str) -> bool:
    """Whether urdfdom keeps the ``<inertial>`` whose mass is ``text``.

    A dropped ``<inertial>`` leaves a zero inertia (a kept one has ixx = 0.01 kg·m², exact to
    rounding; 1e-3 separates the two by orders of magnitude), whatever the mass reads as.
    """
    with capture_stderr():
        model = pin.buildModelFromXML(_urdf(mass=text))
    return abs(model.inertias[1].inertia[0, 0] - 0.01) < 1e-3


def _urdfdom_reads_vector(text: str) -> bool:
    with capture_stderr():
        model = pin.buildModelFromXML(_urdf(xyz=text))
    return model.inertias[1].mass != 0.0


@pytest.mark.parametrize(("text", "readable"), SCALARS)
def test_scalar_grammar_matches_the_measured_table(text, readable):
    values, reason = read_numbers(text, 1)
    assert (values is not None) == readable, reason
    if not readable:
        assert repr(text) in reason and "urdfdom" in reason


@pytest.mark.parametrize(("text", "readable"), VECTORS)
def test_vector_grammar_matches_the_measured_table(text, readable):
    values, reason = read_numbers(text, 3)
    assert (values is not None) == readable, reason


@pytest.mark.parametrize(("text", "readable"),
                         [c for c in SCALARS if "\v" not in c[0] and "\f" not in c[0]])
def test_pinocchio_reads_scalars_as_the_table_says(text, readable):
    # \v and \f are not XML characters (not even as references): only the table covers them
    assert _urdfdom_reads(text) == readable


@pytest.mark.parametrize(("text", "readable"), VECTORS)
def test_pinocchio_reads_vectors_as_the_table_says(text, readable):
    assert _urdfdom_reads_vector(text) == readable


NUMBERISH = st.text(alphabet="0123456789.eE+-_ \t\nx,naifd\u0661\uff11\u00a0", max_size=8)


@given(NUMBERISH)
def test_random_scalar_spellings_agree_with_pinocchio(text):
    values, _ = read_numbers(text, 1)
    assert (values is not None) == _urdfdom_reads(text)


@given(st.lists(NUMBERISH, min_size=3, max_size=3).map(" ".join))
def test_random_vector_spellings_agree_with_pinocchio(text):
    values, _ = read_numbers(text, 3)
    assert (values is not None) == _urdfdom_reads_vector(text)


@pytest.mark.parametrize(("text", "readable"),
                         [c for c in SCALARS if "\v" not in c[0] and "\f" not in c[0]])
def test_lint_reports_what_urdfdom_does_with_a_scalar(text, readable):
    report = lint_urdf(parse_urdf_text(_urdf(mass=text)), parsers=False, meshes=False)
    bad = [f for f in report.errors if f.code in ("bad-number", "non-finite")]
    if readable:
        assert bad == []
    else:
        (finding,) = bad
        assert finding.link == "l1" and finding.line == 1
        assert "<mass value=" in finding.message and "drops the whole <inertial>" in \
            finding.message


def test_lint_reads_literal_whitespace_as_urdfdom_does():
    # lxml turns a literal newline in an attribute into a space; urdfdom keeps it
    text = _urdf().replace('xyz="0.1 0.2 0.3"', 'xyz="0.1\n0.2 0.3"')
    with capture_stderr():
        assert pin.buildModelFromXML(text).inertias[1].mass == 0.0
    report = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False)
    (finding,) = [f for f in report.errors if f.code == "bad-number"]
    assert "'0.1\\n0.2'" in finding.message and finding.link == "l1"


@pytest.mark.parametrize(("element", "consequence"), [
    ('<limit lower="-1 " upper="1" effort="1" velocity="1"/>', "refuses the joint"),
    ('<limit lower="-1" upper="1" effort="1_0" velocity="1"/>', "refuses the joint"),
])
def test_lint_names_the_consequence_for_a_joint_number(element, consequence):
    text = _urdf().replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', element)
    report = lint_urdf(parse_urdf_text(text), parsers=False, meshes=False)
    (finding,) = [f for f in report.errors if f.code == "bad-number"]
    assert finding.joint == "j1" and consequence in finding.message
