"""xacro sources: expansion (args, properties, macros, includes), errors, `urdfdyn expand`, CLI."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import urdfdyn as ud
from support.urdfgen import VALID_URDF
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidInput, InvalidUrdf
from urdfdyn.lint.inspect import inspect_urdf
from urdfdyn.model.xacro import expand_xacro, parse_xacro_args

DATA = Path(__file__).parent / "data" / "xacro"
XACRO = DATA / "robot" / "arm.urdf.xacro"
BY_HAND = DATA / "robot" / "arm.urdf"        # XACRO expanded by hand, prefix:=left_ upper_mass:=3
PACKAGES = DATA / "packages"                  # holds urdfdyn_test_parts, found through $(find)
ARGS = ["prefix:=left_", "upper_mass:=3"]
HEAD = '<?xml version="1.0"?>\n<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _model_values(robot) -> dict:
    """Per joint (by name): the parsed numbers Pinocchio built."""
    model = robot.model
    out = {}
    for i in range(1, model.njoints):
        inertia, placement = model.inertias[i], model.jointPlacements[i]
        j = model.joints[i]
        out[model.names[i]] = np.concatenate([
            [inertia.mass], inertia.lever, inertia.inertia.ravel(), placement.homogeneous.ravel(),
            model.lowerPositionLimit[j.idx_q:j.idx_q + j.nq],
            model.upperPositionLimit[j.idx_q:j.idx_q + j.nq],
            model.effortLimit[j.idx_v:j.idx_v + j.nv], model.velocityLimit[j.idx_v:j.idx_v + j.nv]])
        out[model.names[i] + ".type"] = j.shortname()
    return out


def test_fixture_expands_to_the_hand_expanded_urdf():
    robot = ud.load(XACRO, xacro_args=ARGS, package_dirs=[PACKAGES], geometry=False)
    by_hand = ud.load(BY_HAND, geometry=False)
    assert robot.joint_names == by_hand.joint_names == ("left_shoulder", "left_elbow",
                                                        "left_wrist_roll")
    assert [f.name for f in robot.model.frames] == [f.name for f in by_hand.model.frames]
    ours, theirs = _model_values(robot), _model_values(by_hand)
    assert ours.keys() == theirs.keys()
    for name, value in ours.items():
        if name.endswith(".type"):
            assert value == theirs[name], name
        else:
            # the hand-expanded file writes the same formulas' values to 16-17 digits; xacro
            # prints Python's shortest round-trip repr: they differ by float rounding only
            np.testing.assert_allclose(value, theirs[name], rtol=0, atol=1e-15, err_msg=name)


def test_the_visuals_match_the_hand_expanded_urdf():
    robot = ud.load(XACRO, xacro_args=ARGS, package_dirs=[PACKAGES])
    by_hand = ud.load(BY_HAND)
    ours = {g.name: g for g in robot.visual_model.geometryObjects}
    theirs = {g.name: g for g in by_hand.visual_model.geometryObjects}
    assert ours.keys() == theirs.keys() and len(ours) == 2
    for name, geometry in ours.items():
        # pi / 2 printed by xacro vs written by hand to 17 digits: float rounding only
        np.testing.assert_allclose(geometry.placement.homogeneous,
                                   theirs[name].placement.homogeneous, rtol=0, atol=1e-15)
        assert type(geometry.geometry) is type(theirs[name].geometry)


def test_defaults_apply_and_a_mapping_works_like_the_list():
    robot = ud.load(XACRO, package_dirs=[PACKAGES], geometry=False)   # suffix implies xacro
    assert robot.joint_names == ("shoulder", "elbow", "wrist_roll")
    upper = robot.model.getJointId("shoulder")
    assert robot.model.inertias[upper].mass == 2.0                   # upper_mass's default
    as_list = ud.load(XACRO, xacro_args=ARGS, package_dirs=[PACKAGES], geometry=False)
    as_dict = ud.load(XACRO, xacro_args={"prefix": "left_", "upper_mass": 3},
                      package_dirs=[PACKAGES], geometry=False)
    assert as_list.sha256 == as_dict.sha256                          # the same expanded text
    assert as_list.model.inertias[1].mass == 3.0


def test_the_package_is_found_from_a_folder_above_without_package_dir(tmp_path):
    # $(find pkg) looks in the folders above the xacro file, like package:// meshes
    (tmp_path / "urdfdyn_test_parts").symlink_to(PACKAGES / "urdfdyn_test_parts")
    (tmp_path / "robot").mkdir()
    for name in ("arm.urdf.xacro", "parts"):
        (tmp_path / "robot" / name).symlink_to(XACRO.parent / name)
    robot = ud.load(tmp_path / "robot" / "arm.urdf.xacro", geometry=False)
    assert robot.nv == 3


def _xacro(tmp_path: Path, body: str, name: str = "bad.urdf.xacro") -> Path:
    path = tmp_path / name
    path.write_text(HEAD + body + "\n</robot>\n", encoding="utf-8")
    return path


INCLUDED = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro">\n' \
           '  <xacro:macro name="box" params="name size">\n' \
           '    <link name="${name}"><visual><geometry><box size="${size} ${depth}"/>' \
           '</geometry></visual></link>\n' \
           '  </xacro:macro>\n</robot>\n'


@pytest.mark.parametrize(("body", "file", "line", "words"), [
    ('<link name="a"/>\n<link name="${undefined_width}"/>', "bad.urdf.xacro", 4,
     "undefined_width"),
    ('<link name="a"/>\n<xacro:include filename="missing_part.xacro"/>', "bad.urdf.xacro", 4,
     "missing_part.xacro"),
    ('<link name="a"/>\n\n<xacro:no_such_macro x="1"/>', "bad.urdf.xacro", 5,
     "unknown macro name: xacro:no_such_macro"),
    ('<xacro:include filename="inc.xacro"/>\n<xacro:box name="b" size="1" colour="red"/>',
     "bad.urdf.xacro", 4, 'Invalid parameter "colour"'),
    ('<xacro:include filename="inc.xacro"/>\n<xacro:box name="b"/>', "bad.urdf.xacro", 4,
     "Undefined parameters [size]"),
    ('<link name="$(arg not_declared)"/>', "bad.urdf.xacro", 3, "not_declared"),
    ('<xacro:include filename="inc.xacro"/>\n<xacro:box name="b" size="1"/>', "inc.xacro", 3,
     "name 'depth' is not defined"),                     # in the included macro's body
    ('<xacro:include filename="$(find no_such_package)/x.xacro"/>', "bad.urdf.xacro", 3,
     "no_such_package"),
    ('<link name="a">\n<link name="b"/>', "bad.urdf.xacro", 5, "malformed XML"),
])
def test_errors_name_the_xacro_file_and_line(tmp_path, monkeypatch, body, file, line, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "inc.xacro").write_text(INCLUDED, encoding="utf-8")
    _xacro(tmp_path, body)
    with pytest.raises(InvalidUrdf) as info:
        ud.load("bad.urdf.xacro", geometry=False)
    exc = info.value
    assert (exc.path, exc.line) == (file, line), str(exc)
    message = str(exc)
    assert message.startswith(f"{file}:{line}: xacro: ") and words in message
    assert "\n" not in message and "Traceback" not in message


def test_a_screened_include_names_its_own_file_and_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "inc.xacro").write_text('<?xml version="1.0"?>\n<!DOCTYPE robot>\n<robot/>\n')
    _xacro(tmp_path, '<xacro:include filename="inc.xacro"/>')
    with pytest.raises(InvalidUrdf, match=r"^inc\.xacro:2: a <!DOCTYPE> declaration is not "
                                          r"allowed in a xacro file"):
        ud.load("bad.urdf.xacro", geometry=False)


def test_xacro_args_are_checked(tmp_path):
    with pytest.raises(InvalidInput, match=r"--xacro-arg 'prefix=left_': expected "
                                           r"NAME:=VALUE"):
        ud.load(XACRO, xacro_args=["prefix=left_"], package_dirs=[PACKAGES])
    with pytest.raises(InvalidInput, match=r"--xacro-arg prefx: .* declare no such xacro "
                                           r"argument \(they declare: prefix, upper_mass\)"):
        ud.load(XACRO, xacro_args=["prefx:=left_"], package_dirs=[PACKAGES], geometry=False)
    with pytest.raises(InvalidInput, match="given twice"):
        parse_xacro_args(["prefix:=a", "prefix:=b"])
    assert parse_xacro_args(["empty:=", "eq:=a:=b"]) == {"empty": "", "eq": "a:=b"}
    urdf = tmp_path / "plain.urdf"
    urdf.write_text(VALID_URDF, encoding="utf-8")
    with pytest.raises(InvalidInput, match="is not read as a xacro file; add --xacro"):
        ud.load(urdf, xacro_args=["prefix:=a"])


def test_a_urdf_named_file_with_xacro_in_it_says_how_and_loads_with_xacro(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(VALID_URDF.replace('<robot name="two_link">', '<robot name="two_link" '
                                       'xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
                                       '<xacro:property name="m" value="1.5"/>', 1),
                    encoding="utf-8")
    with pytest.raises(InvalidUrdf, match="this is a xacro file: .*give --xacro"):
        ud.load(path, geometry=False)
    assert ud.load(path, xacro=True, geometry=False).nv == 2


def test_line_numbers_of_the_expanded_text_say_so(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    body = ('<xacro:property name="name" value="j1"/>\n<link name="base"/>\n'
            '<joint name="${name}" type="revolute"><parent link="base"/><child link="nowhere"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    _xacro(tmp_path, body, "dangling.urdf.xacro")
    with pytest.raises(InvalidUrdf) as info:
        ud.load("dangling.urdf.xacro", geometry=False)
    exc = info.value
    assert exc.path == "dangling.urdf.xacro (expanded)" and exc.line is not None
    assert str(exc).startswith(f"dangling.urdf.xacro (expanded):{exc.line}: dangling-joint")
    code, _, _ = run(capsys, "expand", "dangling.urdf.xacro", "-o", "dangling.urdf")
    assert code == 0
    lines = (tmp_path / "dangling.urdf").read_text().splitlines()
    assert '<joint name="j1"' in lines[exc.line - 1]   # the line, in what `expand` wrote
    report = inspect_urdf("dangling.urdf.xacro")
    assert report.path == "dangling.urdf.xacro (expanded)" and not report.passed


def test_eval_has_no_python_builtins_and_xacro_state_is_restored(tmp_path):
    import xacro
    from xacro import substitution_args

    before = (substitution_args._eval_find, substitution_args._eval, xacro.parse,
              xacro.filestack, dict(xacro.substitution_args_context))
    # stock xacro evaluates $(eval ...) with all of Python's builtins: through a property (a
    # $(...) cannot hold a ')'), exec(...) would run any code; urdfdyn gives it a short list
    path = _xacro(tmp_path, '<xacro:property name="code" value="\'exec(&quot;x = 1&quot;, '
                            '{})\'"/>\n<link name="$(eval ${code})"/>')
    with pytest.raises(InvalidUrdf, match=r"bad\.urdf\.xacro:4: xacro: NameError: name 'exec' "
                                          r"is not defined$"):
        ud.load(path, geometry=False)
    ok = _xacro(tmp_path, '<xacro:property name="code" value="\'max(1, 2) * 3\'"/>\n'
                          '<link name="$(eval ${code})"/>', "ok.urdf.xacro")
    assert expand_xacro(ok).text.count('<link name="6"/>') == 1   # the short list still works
    after = (substitution_args._eval_find, substitution_args._eval, xacro.parse,
             xacro.filestack, dict(xacro.substitution_args_context))
    assert after == before


def test_expand_writes_the_text_load_reads(capsys, tmp_path):
    out = tmp_path / "arm.urdf"
    code, printed, _ = run(capsys, "expand", XACRO, *sum((["--xacro-arg", a] for a in ARGS), []),
                           "--package-dir", PACKAGES, "-o", out)
    assert code == 0 and f"wrote {out}" in printed
    robot = ud.load(XACRO, xacro_args=ARGS, package_dirs=[PACKAGES], geometry=False)
    assert out.read_text(encoding="utf-8") == robot.urdf.text
    assert "expanded by urdfdyn from arm.urdf.xacro with prefix:=left_ upper_mass:=3" in \
        robot.urdf.text
    code, printed, _ = run(capsys, "expand", XACRO, "--package-dir", PACKAGES)
    assert code == 0 and printed.startswith("<?xml") and '<link name="base">' in printed


def test_expand_never_writes_over_its_inputs(capsys, tmp_path):
    before = XACRO.read_bytes()
    code, _, err = run(capsys, "expand", XACRO, "--package-dir", PACKAGES, "-o", XACRO)
    assert code == 2 and "is the xacro file this run reads" in err
    include = XACRO.parent / "parts" / "link.xacro"
    code, _, err = run(capsys, "expand", XACRO, "--package-dir", PACKAGES, "-o", include)
    assert code == 2 and "a file the xacro file includes" in err
    assert XACRO.read_bytes() == before and os.path.getsize(include) > 0


def test_inspect_and_check_read_a_xacro_source(capsys):
    code, out, _ = run(capsys, "inspect", XACRO, "--xacro-arg", "prefix:=left_",
                       "--package-dir", PACKAGES)
    assert code == 0, out
    assert "xacro_arm (" + str(XACRO) + " (expanded)): fixed base, 4 links, 3 joints" in out
    assert "left_wrist_roll (revolute" in out and "PASS: no errors" in out
    code, out, err = run(capsys, "check", XACRO, "--xacro-arg", "upper_mass:=3",
                         "--package-dir", PACKAGES)
    assert code == 0, out + err
    code, _, err = run(capsys, "check", XACRO, "--xacro-arg", "mass=3", "--package-dir", PACKAGES)
    assert code == 2 and "--xacro-arg 'mass=3': expected NAME:=VALUE" in err


def test_simulate_records_the_xacro_args_and_play_reads_the_xacro_source(capsys, tmp_path):
    from urdfdyn.sim.trajectory import Trajectory

    run_npz, page = tmp_path / "run.npz", tmp_path / "run.html"
    code, _, err = run(capsys, "simulate", XACRO, "--package-dir", PACKAGES, "--xacro-arg",
                       "upper_mass:=3", "--duration", "0.02", "-o", run_npz, "--quiet")
    assert code == 0, err
    meta = Trajectory.load(run_npz).metadata
    assert meta["source"] == str(XACRO) and meta["xacro_args"] == ["upper_mass:=3"]
    code, out, err = run(capsys, "play", run_npz, "--urdf", XACRO, "--package-dir", PACKAGES,
                         "--xacro-arg", "upper_mass:=3", "--html", page)
    assert code == 0 and page.stat().st_size > 0, err
    code, _, err = run(capsys, "play", run_npz, "--urdf", XACRO, "--package-dir", PACKAGES,
                       "--html", page)          # other arguments: another URDF
    # --urdf plays it anyway (issue 15), saying that it differs and that the dynamics do
    assert code == 0 and "sha256 differs" in err and "the dynamics differ" in err, err
    page.unlink()
    code, _, err = run(capsys, "play", run_npz, "--html", page)   # the recorded file and args
    assert code == 0 and page.stat().st_size > 0, err


def test_from_text_expands_xacro_text_with_includes_from_the_current_folder(tmp_path, monkeypatch):
    from urdfdyn.model.robot import from_text

    monkeypatch.chdir(XACRO.parent)             # parts/link.xacro is relative to it
    text = XACRO.read_text(encoding="utf-8")
    robot = from_text(text, xacro=True, xacro_args=ARGS, package_dirs=[PACKAGES], geometry=False)
    from_file = ud.load(XACRO, xacro_args=ARGS, package_dirs=[PACKAGES], geometry=False)
    assert robot.urdf.path == "<string> (expanded)" and robot.joint_names == from_file.joint_names
    ours, theirs = robot.urdf.text, from_file.urdf.text     # the same, after the banners
    assert ours[ours.index("<robot"):] == theirs[theirs.index("<robot"):]
    with pytest.raises(InvalidUrdf, match="this is a xacro file"):
        from_text(text, geometry=False)           # xacro text needs xacro=True


def test_what_xacro_prints_is_kept_as_messages_not_printed(tmp_path, capfd):
    path = _xacro(tmp_path, '<xacro:include filename="no_match_*.xacro"/>\n'
                            '<link name="base"/><link name="l1"/>\n'
                            '<joint name="j1" type="continuous"><parent link="base"/>'
                            '<child link="l1"/><axis xyz="0 0 1"/></joint>')
    expansion = expand_xacro(path)
    assert any("matched no files" in m for m in expansion.messages), expansion.messages
    robot = ud.load(path, geometry=False)
    assert robot.parser_messages[:len(expansion.messages)] == expansion.messages
    out, err = capfd.readouterr()
    assert "matched no files" not in out + err
