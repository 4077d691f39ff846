"""The model checked is the model in the file: fidelity check, namespaces, encodings, xacro, stderr.

* every valid random URDF passes the fidelity check (fixed and floating base), so the check
  never refuses a good file;
* a number mutated into any spelling urdfdom does not read makes ``load`` fail naming the link
  or joint and the line;
* when urdfdyn's reading and Pinocchio's model differ (simulated by checking the model built
  from a mutated file against the reading of the original), the difference names the element;
* foreign namespaces, xacro and non-UTF-8 encodings are refused at read time;
* urdfdom's raw stderr never reaches the terminal: the CLI prints one line.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from support.urdfgen import VALID_URDF, random_tree_urdf
from urdfdyn._util.capture import capture_stderr
from urdfdyn.errors import InvalidUrdf
from urdfdyn.model.fidelity import check_fidelity, find_difference
from urdfdyn.model.robot import _check_structure, from_text, load
from urdfdyn.model.urdf_text import parse_urdf_text, read_urdf

SRC = os.path.join(os.path.dirname(__file__), os.pardir, "src")

# spellings Python's float() reads (or nearly) and urdfdom does not (see test_number_grammar)
BAD_SPELLINGS = ["{} ", "{}\t", "{}&#10;", "{}_0", "\uff11{}", "nan", "inf", "0x1p0", "{}e",
                 "{},0", "{}\u00a0", "+-{}"]

# (original text in VALID_URDF, the number to respell, what the error must name)
SITES = [
    ('<mass value="1.5"/>', "1.5", ("link", "l1")),
    ('ixx="0.01"', "0.01", ("link", "l1")),
    ('<origin xyz="0.1 0 0" rpy="0 0.3 0"/>', "0.3", ("link", "l1")),
    ('<mass value="0.2"/>', "0.2", ("link", "tip")),
    ('<origin xyz="0.3 0 0" rpy="0.2 0 0.1"/>', "0.3", ("joint", "j2")),
    ('<axis xyz="0 0 1"/>', "1", ("joint", "j1")),
    ('<limit lower="-2" upper="2" effort="10" velocity="3"/>', "10", ("joint", "j1")),
]


def _build(text: str, floating: bool = False):
    with capture_stderr() as said:
        model = (pin.buildModelFromXML(text, pin.JointModelFreeFlyer()) if floating
                 else pin.buildModelFromXML(text))
    return model, said


def _respell(site: str, number: str, spelling: str) -> str:
    bad = spelling.format(number)
    mutated = site.replace(f"{number}\"", f"{bad}\"", 1) if f"{number}\"" in site else \
        site.replace(f"{number} ", f"{bad} ", 1)
    assert mutated != site, (site, number)  # the test's own table, not input validation
    return VALID_URDF.replace(site, mutated, 1)


@given(st.integers(0, 2**32 - 1), st.integers(1, 7), st.integers(0, 4), st.booleans())
def test_every_valid_random_urdf_passes_the_fidelity_check(seed, n_moving, n_fixed, floating):
    text = random_tree_urdf(np.random.default_rng(seed), n_moving, n_fixed)
    urdf = parse_urdf_text(text)
    model, said = _build(text, floating)
    assert find_difference(model, urdf, _check_structure(urdf), said.one_line()) is None
    robot = from_text(text, floating_base=floating, geometry=False)
    assert robot.parser_messages == ()


def test_the_example_robots_pass_the_fidelity_check():
    for name in ("ur5", "panda", "talos_arm", "solo12", "double_pendulum"):
        assert load(name, geometry=False).nv > 0


# in a vector a space after a number separates numbers (urdfdom reads it): not a bad spelling
BAD_CASES = [(site, number, where, spelling) for site, number, where in SITES
             for spelling in BAD_SPELLINGS
             if not (spelling == "{} " and ("xyz=" in site or "rpy=" in site))]


@pytest.mark.parametrize(("site", "number", "where", "spelling"), BAD_CASES)
def test_a_number_urdfdom_cannot_read_makes_load_fail_naming_it(site, number, where, spelling):
    text = _respell(site, number, spelling)
    with pytest.raises(InvalidUrdf) as info:
        from_text(text, geometry=False)
    kind, name = where
    assert getattr(info.value, kind) == name
    assert info.value.line is not None
    assert f"{kind} {name}" in str(info.value)


@pytest.mark.parametrize("spelling", BAD_SPELLINGS)
def test_the_fidelity_check_catches_a_dropped_inertial_lint_missed(spelling):
    good = parse_urdf_text(VALID_URDF)
    reading = _check_structure(good)            # what urdfdyn read from the good file
    text = _respell('<mass value="1.5"/>', "1.5", spelling)
    model, said = _build(text)                  # what urdfdom built from the bad one
    assert model.inertias[1].mass == 0.0        # urdfdom dropped the <inertial>
    with pytest.raises(InvalidUrdf) as info:
        check_fidelity(model, parse_urdf_text(text), reading, said.one_line())
    message = str(info.value)
    assert info.value.link == "l1" and info.value.line is not None
    assert "urdfdom ignored the <inertial> of link l1" in message
    assert "mass 0 kg where the file says 1.5 kg" in message
    assert "not a number urdfdom reads" in message or "overflows" in message
    assert "\n" not in message


def test_a_dropped_inertial_of_a_merged_link_names_that_link():
    good = parse_urdf_text(VALID_URDF)
    text = _respell('<mass value="0.2"/>', "0.2", "{} ")
    model, said = _build(text)
    found = find_difference(model, parse_urdf_text(text), _check_structure(good), "")
    assert found is not None and found.link == "tip"
    assert "merged by fixed joints" in found.message and "l2, tip" in found.message


@pytest.mark.parametrize(("old", "new", "joint", "words"), [
    ('<axis xyz="1 0 0"/>', '<axis xyz="0 1 0"/>', "j2", "axis"),
    ('<origin xyz="0.4 0 0"/>', '<origin xyz="0.5 0 0"/>', "tip_joint", "places it"),
    ('<origin xyz="0 0 0.1" rpy="0 0 0"/>', '<origin xyz="0 0 0.1" rpy="0 0 1"/>', "j1",
     "different rotation"),
    ('type="prismatic"', 'type="revolute"', "j2", "axis"),
])
def test_the_fidelity_check_catches_a_joint_read_differently(old, new, joint, words):
    good = parse_urdf_text(VALID_URDF)
    model, _ = _build(VALID_URDF.replace(old, new, 1))
    found = find_difference(model, good, _check_structure(good), "")
    assert found is not None and found.joint == joint and words in found.message


def test_the_fidelity_check_catches_a_changed_inertia_and_limit():
    good = parse_urdf_text(VALID_URDF)
    model, _ = _build(VALID_URDF.replace('izz="0.025"', 'izz="0.026"', 1))
    found = find_difference(model, good, _check_structure(good), "")
    assert found is not None and found.link == "l1" and "rotational inertia" in found.message
    model, _ = _build(VALID_URDF)
    effort = model.effortLimit
    effort[0] = 11.0
    model.effortLimit = effort
    found = find_difference(model, good, _check_structure(good), "")
    assert found is not None and found.joint == "j1" and "effort limit is 11" in found.message


# ------------------------------------------------------------------ namespaces, xacro, encodings
def test_a_foreign_namespace_element_is_refused_with_its_line():
    text = VALID_URDF.replace(
        '<link name="l1">\n', '<link name="l1">\n    <inertial xmlns="urn:x"><mass value="-1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>\n', 1)
    with pytest.raises(InvalidUrdf, match="namespace 'urn:x'") as info:
        from_text(text, geometry=False)
    assert info.value.line == 5 and info.value.link == "l1"


def test_prefixed_extensions_and_a_xacro_declaration_are_fine():
    text = VALID_URDF.replace(
        '<robot name="two_link">', '<robot name="two_link" xmlns:xacro="http://www.ros.org/wiki/'
        'xacro" xmlns:sensor="urn:sensor">\n  <gazebo><sensor:camera name="c"/></gazebo>', 1)
    assert from_text(text, geometry=False).nv == 2


@pytest.mark.parametrize("text", [
    VALID_URDF.replace('<robot name="two_link">', '<robot name="two_link" xmlns:xacro='
                       '"http://www.ros.org/wiki/xacro">\n  <xacro:property name="a" '
                       'value="1"/>', 1),
    VALID_URDF.replace('<link name="base"/>', '<xacro:arm prefix="left"/>', 1),  # undeclared
])
def test_xacro_text_is_refused_with_how_to_expand_it(text):
    with pytest.raises(InvalidUrdf, match="this is a xacro file: expand it first"):
        from_text(text, geometry=False)


def test_a_xacro_file_is_refused_with_how_to_expand_it(tmp_path):
    path = tmp_path / "arm.urdf.xacro"
    path.write_text(VALID_URDF.replace('value="1.5"', 'value="${mass}"'), encoding="utf-8")
    with pytest.raises(InvalidUrdf, match=r"xacro my.urdf.xacro > my.urdf"):
        read_urdf(path)


UTF7_DOCTYPE = ('<?xml version="1.0" encoding="UTF-7"?>\n+ADw-!DOCTYPE robot +AFs-+ADw-!ENTITY '
                'x SYSTEM "file:///etc/passwd"+AD4-+AF0-+AD4-\n' + VALID_URDF.split("\n", 1)[1])


@pytest.mark.parametrize(("data", "words"), [
    (VALID_URDF.replace('"1.0"?>', '"1.0" encoding="UTF-16"?>').encode("utf-16"), "UTF-16"),
    (VALID_URDF.replace('"1.0"?>', '"1.0" encoding="UTF-16LE"?>').encode("utf-16-le"),
     "NUL bytes"),
    (VALID_URDF.encode("utf-32"), "UTF-32"),
    (UTF7_DOCTYPE.encode("ascii"), "encoding='UTF-7'"),
    (b"+/v8" + VALID_URDF.encode(), "UTF-7"),
    (VALID_URDF.replace('"1.0"?>', '"1.0" encoding="ISO-8859-1"?>').replace(
        "two_link", "tw\xf6").encode("latin-1"), "ISO-8859-1"),
    (b"\xef\xbb\xbf" + VALID_URDF.replace('"1.0"?>', '"1.0" encoding="UTF-16"?>').encode(),
     "UTF-16"),
    (VALID_URDF.replace("two_link", "tw\udcff").encode("utf-8", "surrogateescape"),
     "not UTF-8"),
])
def test_encodings_other_than_utf8_or_ascii_are_refused(data, words):
    with pytest.raises(InvalidUrdf, match="UTF-8 or ASCII") as info:
        parse_urdf_text(data)
    assert words in str(info.value) and info.value.line is not None


@pytest.mark.parametrize("data", [
    VALID_URDF.encode("ascii"), b"\xef\xbb\xbf" + VALID_URDF.encode(),
    VALID_URDF.replace('"1.0"?>', '"1.0" encoding="us-ascii"?>').encode(),
    VALID_URDF.replace('"1.0"?>', "'1.0' encoding='utf-8'?>").encode(),
])
def test_utf8_and_ascii_are_read(data):
    assert from_text(data, geometry=False).nv == 2


# ------------------------------------------------------------------------------------ stderr
def test_capture_takes_file_descriptor_2_and_gives_it_back():
    with capture_stderr() as said:
        os.write(2, b"Error:   first\n         at line 3 in /x/y.cpp\nsecond\n")
    assert said.messages == ("first", "second") and said.one_line() == "first; second"
    with capture_stderr() as outer:
        with capture_stderr() as inner:
            os.write(2, b"inner\n")
        os.write(2, b"outer\n")
    assert inner.messages == ("inner",) and outer.messages == ("outer",)


def test_parser_messages_of_a_model_that_loads():
    text = VALID_URDF.replace('<link name="base"/>', '<link name="base"><visual><geometry>'
                              '<cone radius="1"/></geometry></visual></link>', 1)
    robot = from_text(text, geometry=False)
    assert any("cone" in m for m in robot.parser_messages)


def _cli(tmp_path, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.path.abspath(SRC), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "urdfdyn", *args], capture_output=True,
                          text=True, env=env, cwd=tmp_path, timeout=120)


@pytest.mark.parametrize("command", ["simulate", "check"])
def test_urdfdoms_raw_stderr_never_reaches_the_terminal(tmp_path, command):
    path = tmp_path / "no_effort.urdf"
    path.write_text(VALID_URDF.replace('effort="10" velocity="3"/>\n  </joint>\n  <joint name'
                                       '="j2"', 'velocity="3"/>\n  </joint>\n  <joint name="j2"',
                                       1), encoding="utf-8")
    done = _cli(tmp_path, command, str(path))
    lines = done.stderr.splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and lines[0].startswith(f"urdfdyn {command}: error: "), done.stderr
    assert "limit has no effort" in lines[0]


def test_inspect_folds_urdfdoms_stderr_into_its_finding(tmp_path):
    path = tmp_path / "no_effort.urdf"
    path.write_text(VALID_URDF.replace(' effort="10" velocity="3"/>', ' velocity="3"/>', 1),
                    encoding="utf-8")
    done = _cli(tmp_path, "inspect", str(path))
    assert done.returncode == 1
    assert "Error:" not in done.stderr and "at line" not in done.stderr
    assert "limit has no effort" in done.stdout


def test_inspect_reports_a_model_that_differs_from_its_reading():
    import urdfdyn.lint.inspect  # noqa: F401 - registers every rule
    from urdfdyn.lint.context import LintContext
    from urdfdyn.lint.registry import ordered
    from urdfdyn.lint.rules_files import parsers

    ctx = LintContext.of(parse_urdf_text(VALID_URDF))
    for rule in ordered():
        if rule.needs is None:
            rule.check(ctx)
    assert not ctx.has_errors
    # lint read the good file; Pinocchio now builds one whose l1 mass urdfdom drops
    ctx.urdf = parse_urdf_text(_respell('<mass value="1.5"/>', "1.5", "{}_0"))
    parsers(ctx)
    (finding,) = [f for f in ctx.findings if f.code == "pinocchio-differs"]
    assert finding.link == "l1" and "ignored the <inertial> of link l1" in finding.message
    assert "Inertial: mass [1.5_0] is not a float" in finding.message


def test_a_saved_trajectory_given_as_a_urdf_is_named_as_such(tmp_path):
    """An .npz passed where a URDF belongs (play --urdf run.npz, view run.npz) is called a saved
    trajectory, not a UTF-16 or binary URDF."""
    import numpy as np

    path = tmp_path / "run.npz"
    np.savez(path, t=np.zeros(3))
    with pytest.raises(InvalidUrdf, match=r"NumPy \.npz archive \(a saved trajectory\?\)"):
        read_urdf(path)
