"""`urdfdyn robots`, `urdfdyn inspect` and `urdfdyn check` on URDFs that are not planar arms."""

from __future__ import annotations

import json

from support.urdfgen import VALID_URDF
from urdfdyn.cli.main import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_robots_lists_names_with_base_and_dof(capsys, tmp_path):
    out_json = tmp_path / "robots.json"
    code, out, _ = run(capsys, "robots", "--json", str(out_json))
    assert code == 0
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.strip()}
    assert rows["ur5"][1:4] == ["fixed", "6", "6"]
    assert rows["solo12"][1:4] == ["floating", "19", "18"]
    assert rows["double_pendulum_continuous"][1:4] == ["fixed", "4", "2"]
    assert "cassie: described by an SDF file" in out          # the not-loadable list
    data = {r["name"]: r for r in json.loads(out_json.read_text())}
    assert data["panda"]["nv"] == 8 and data["cassie"]["error"]   # a mimic finger: coupled


def test_inspect_a_stock_robot(capsys, tmp_path):
    report = tmp_path / "ur5.json"
    code, out, _ = run(capsys, "inspect", "ur5", "--json", str(report))
    assert code == 0
    assert "fixed base, 11 links, 10 joints (6 moving)" in out
    assert "shoulder_pan_joint (revolute, axis [0, 0, 1]" in out
    assert "upper_arm_link" in out and "PASS: no errors" in out
    data = json.loads(report.read_text())
    assert data["passed"] and data["robot"] == "ur5"
    assert abs(data["total_mass"] - sum(link["mass"] for link in data["links"])) < 1e-12


def test_inspect_exit_1_on_errors_and_names_the_place(capsys, tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text(VALID_URDF.replace('izz="0.025"', 'izz="0.035"'))
    code, out, _ = run(capsys, "inspect", str(path))
    assert code == 1
    assert "ERROR triangle-inequality (link l1, line 8)" in out and "FAIL" in out


def test_inspect_warnings_only_exit_0(capsys, tmp_path):
    path = tmp_path / "warn.urdf"
    path.write_text(VALID_URDF.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 2"/>'))
    code, out, _ = run(capsys, "inspect", str(path), "--quiet")
    assert code == 0 and "warn  non-unit-axis (joint j1" in out and "tree:" not in out


def test_inspect_bad_input_exit_2(capsys, tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text(VALID_URDF[:300])                     # truncated: malformed XML
    code, _, err = run(capsys, "inspect", str(path))
    assert code == 2 and "malformed XML" in err and f"{path}:" in err   # file:line: message
    code, _, err = run(capsys, "inspect", "not_a_robot")
    assert code == 2 and "example-robot-data" in err
    path.write_text('<!DOCTYPE r [<!ENTITY x "y">]>' + VALID_URDF.split("?>", 1)[1])
    code, _, err = run(capsys, "inspect", str(path))
    assert code == 2 and "DOCTYPE" in err


def test_inspect_missing_mesh_and_package_dir(capsys, tmp_path):
    (tmp_path / "share" / "pkg").mkdir(parents=True)
    (tmp_path / "share" / "pkg" / "m.stl").write_text("solid t\nendsolid t\n")
    path = tmp_path / "mesh.urdf"
    path.write_text(VALID_URDF.replace(
        '<link name="l2">',
        '<link name="l2"><visual><geometry><mesh filename="package://pkg/m.stl"/></geometry>'
        '</visual>'))
    code, out, _ = run(capsys, "inspect", str(path), "--quiet")
    assert code == 1 and "missing-mesh" in out and "package://pkg/m.stl" in out
    code, out, _ = run(capsys, "inspect", str(path), "--quiet", "--package-dir",
                       str(tmp_path / "share"))
    assert code == 0 and "missing-mesh" not in out


def test_check_tree_engine_on_a_user_urdf(capsys, tmp_path):
    path = tmp_path / "two_link.urdf"
    path.write_text(VALID_URDF)
    code, out, _ = run(capsys, "check", str(path), "--engine", "tree", "--samples", "50")
    assert code == 0 and out.startswith("PASS: tree vs pinocchio, 2 DOF")


def test_planar_engines_refuse_floating_and_non_planar(capsys):
    code, _, err = run(capsys, "check", "solo12", "--engine", "lagrangian")
    assert code == 2 and "floating base" in err
    code, _, err = run(capsys, "check", "ur5", "--engine", "newton-euler")
    assert code == 2 and "planar chains only" in err
    code, out, _ = run(capsys, "check", "solo12", "--engine", "tree", "--samples", "20")
    assert code == 0 and out.startswith("PASS: tree vs pinocchio, 18 DOF")   # a free flyer


def test_floating_base_user_file(capsys, tmp_path):
    path = tmp_path / "r.urdf"
    path.write_text(VALID_URDF)
    code, out, _ = run(capsys, "inspect", str(path), "--floating-base", "--quiet")
    # a massless root makes the free flyer's rotation about j1 and j1 one motion (M singular)
    assert code == 1 and "floating base" in out and "massless-floating-base" in out
    path.write_text(VALID_URDF.replace('<link name="base"/>', '<link name="base"><inertial><mass '
                                       'value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" '
                                       'iyz="0" izz="0.1"/></inertial></link>'))
    code, out, _ = run(capsys, "inspect", str(path), "--floating-base", "--quiet")
    assert code == 0 and "floating base" in out
    code, out, _ = run(capsys, "check", str(path), "--floating-base", "--engine", "tree",
                       "--samples", "20")
    assert code == 0 and out.startswith("PASS: tree vs pinocchio, 8 DOF")


def test_robots_notes_the_upstream_ur3_mapping(capsys):
    code, out, _ = run(capsys, "robots")
    ur3 = next(line for line in out.splitlines() if line.startswith("ur3 "))
    assert "UR5Loader" in ur3


def test_inspect_prints_the_reports_own_text(capsys, tmp_path):
    """The command only prints: its output is the report's to_text (and --quiet's)."""
    from urdfdyn.lint.inspect import inspect_urdf

    path = tmp_path / "robot.urdf"
    path.write_text(VALID_URDF)
    report = inspect_urdf(str(path))
    assert run(capsys, "inspect", str(path))[1] == report.to_text() + "\n"
    assert run(capsys, "inspect", str(path), "--quiet")[1] == report.to_text(quiet=True) + "\n"


def test_check_points_at_the_inspect_command_with_the_base_it_loaded(capsys):
    """planar_2dof with a floating base: its massless base link is a model error; `check`
    refuses the singular model (exit 2) and its hint is the inspect command that shows the
    error (with --floating-base, without which inspect would find nothing)."""
    import pathlib

    urdf = str(pathlib.Path(__file__).resolve().parent.parent / "urdf" / "planar_2dof.urdf")
    assert main(["check", urdf, "--floating-base", "--engine", "tree", "--samples", "20"]) == 2
    err = capsys.readouterr().err
    assert "massless-floating-base" in err and "M(q) is singular" in err
    assert f"details: urdfdyn inspect {urdf} --floating-base)" in err
    assert main(["inspect", urdf, "--floating-base", "--quiet"]) == 1
    assert "massless-floating-base" in capsys.readouterr().out


def test_inspect_header_of_a_robot_whose_mimic_joints_cannot_be_coupled(capsys):
    """talos_full: the header must not say "coupled" while the findings say they cannot be."""
    code = main(["inspect", "talos_full", "--quiet"])
    out = capsys.readouterr().out
    header = out.splitlines()[0]
    assert code != 0 and "ERROR bad-mimic" in out
    assert "mimic joints coupled" not in header and "not coupled" in header
    main(["inspect", "talos_full", "--quiet", "--mimic", "independent"])
    freed = capsys.readouterr().out.splitlines()[0]
    # the coupled header counts what the only loadable model (--mimic independent) has
    dof, rest = header.split(" DOF (")
    dof, mimics = dof.rsplit(" ", 1)[1], rest.split(" ")[0]
    assert f"{dof} DOF ({mimics} mimic joints independent)" in freed
