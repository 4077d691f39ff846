"""Files are safe: outputs only to regular files (symlinks written through), never onto the run's
inputs, written before anything is printed; broken pipes keep outputs and exit codes; special
files given as inputs are refused at once.

Every CLI call has a timeout (tests/support/special_files.py), so a regression that blocks on a
FIFO fails here instead of hanging the suite.
"""

from __future__ import annotations

import os
import pathlib
import stat

import numpy as np
import pytest

import urdfdyn as ud
from support.special_files import (
    WRONG_ENGINE,
    call_with_timeout,
    kind_of,
    make_fifo,
    run_main,
    run_shell_pipeline,
    run_with_closed_stdout,
    unix_socket,
)
from urdfdyn._util.files import atomic_write_text, check_outputs
from urdfdyn._util.inputs import open_regular, read_regular
from urdfdyn.errors import InvalidTrajectory, InvalidUrdf, OutputError, UrdfDynError
from urdfdyn.model.urdf_text import read_urdf

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF2 = str(ROOT / "urdf" / "planar_2dof.urdf")
SHORT = ("--duration", "0.02", "--dt", "0.01", "--quiet")   # a two-step run


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def urdf(tmp_path):
    """A copy of the 2-DOF arm in tmp_path (so tests may try to overwrite it)."""
    path = tmp_path / "arm.urdf"
    path.write_bytes(pathlib.Path(URDF2).read_bytes())
    return path


@pytest.fixture
def run_npz(tmp_path, urdf):
    path = tmp_path / "run.npz"
    code, _, err = run_main("simulate", urdf, *SHORT, "-o", path)
    assert code == 0, err
    return path


# ------------------------------------------------------------------ 1. only regular files
def _output_commands(urdf, run_npz):
    """(argv with OUT where the output goes) for every output option of every command."""
    return [
        ("emit", "--dof", "2", "-o", "OUT"),
        ("derive", "--dof", "1", "-o", "OUT"),
        ("simulate", urdf, *SHORT, "-o", "OUT"),
        ("simulate", urdf, *SHORT, "--csv", "OUT"),
        ("simulate", urdf, *SHORT, "--plot", "OUT"),
        ("simulate", urdf, *SHORT, "--html", "OUT"),
        ("check", urdf, "--samples", "2", "--json", "OUT"),
        ("check", urdf, "--samples", "2", "--markdown", "OUT"),
        ("inspect", urdf, "--json", "OUT"),
        ("robots", "--json", "OUT"),
        ("bench", "--dofs", "2", "--json", "OUT"),
        ("bench", "--dofs", "2", "--markdown", "OUT"),
        ("bench", "--dofs", "2", "--plot", "OUT"),
        ("play", run_npz, "--html", "OUT"),
    ]


@pytest.mark.parametrize("target", ["fifo", "devnull", "directory", "socket", "link-to-devnull"])
def test_outputs_onto_special_files_are_refused_and_left_alone(tmp_path, urdf, run_npz, target):
    special = tmp_path / f"special_{target}"
    with unix_socket(tmp_path / "sock") as sock:
        path = {"fifo": lambda: make_fifo(special), "devnull": lambda: os.devnull,
                "directory": lambda: (special.mkdir(), str(special))[1],
                "socket": lambda: sock,
                "link-to-devnull": lambda: (special.symlink_to(os.devnull), str(special))[1],
                }[target]()
        before = kind_of(path)
        for argv in _output_commands(urdf, run_npz):
            argv = [path if a == "OUT" else a for a in argv]
            code, _, err = run_main(*argv)
            line = _one_error_line(err)
            assert code == 2, (argv, err)
            assert path in line and "cannot write" in line, line
            assert kind_of(path) == before, f"{argv} replaced {path}"
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)     # /dev/null is still a device


def test_atomic_writes_refuse_every_special_file_kind(tmp_path):
    fifo = make_fifo(tmp_path / "fifo")
    with unix_socket(tmp_path / "sock") as sock:
        for path, kind in ((fifo, "FIFO"), (os.devnull, "character device"),
                           (str(tmp_path), "directory"), (sock, "socket")):
            with pytest.raises(OutputError, match=kind) as info:
                call_with_timeout(atomic_write_text, path, "x")
            assert info.value.path == path
    assert kind_of(fifo) == "fifo" and stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert sorted(os.listdir(tmp_path)) == ["fifo", "sock"]     # no temporary left behind


def test_a_symlink_is_written_through_to_its_target(tmp_path):
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    target = real_dir / "arm.urdf"
    target.write_text("old")
    os.chmod(target, 0o640)
    link = tmp_path / "link.urdf"
    link.symlink_to(target)
    chain = tmp_path / "chain.urdf"                     # a link to the link
    chain.symlink_to(link)
    code, out, err = run_main("emit", "--dof", "2", "-o", chain)
    assert code == 0, err
    assert kind_of(link) == "link" and kind_of(chain) == "link"    # the links stay links
    assert os.readlink(link) == str(target)
    assert "<robot" in target.read_text()                          # the target got the content
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640           # and kept its permissions
    assert sorted(os.listdir(tmp_path)) == ["chain.urdf", "link.urdf", "real"]
    assert os.listdir(real_dir) == ["arm.urdf"]                     # no temporary file left
    dangling = tmp_path / "dangling.urdf"
    dangling.symlink_to(real_dir / "new.urdf")
    assert run_main("emit", "--dof", "2", "-o", dangling)[0] == 0
    assert kind_of(dangling) == "link" and "<robot" in (real_dir / "new.urdf").read_text()


# ------------------------------------------------------------- 2. never onto the run's inputs
def test_an_output_onto_the_runs_input_is_refused_before_any_work(tmp_path, urdf, run_npz):
    hard = tmp_path / "hard.urdf"
    os.link(urdf, hard)
    alias = tmp_path / "alias.urdf"
    alias.symlink_to(urdf)
    module = tmp_path / "wrong.py"
    module.write_text(WRONG_ENGINE)
    npz_before = run_npz.read_bytes()
    urdf_before = urdf.read_bytes()
    long_run = ("--duration", "1e9", "--quiet")      # a regression would run (and time out)
    cases = [
        (("simulate", urdf, *long_run, "-o", urdf), "the URDF"),
        (("simulate", urdf, *long_run, "--csv", alias), "the URDF"),
        (("simulate", urdf, *long_run, "--html", hard), "the URDF"),
        (("simulate", urdf, *long_run, "-o", tmp_path / "a.npz", "--csv", tmp_path / "a.npz"),
         "same file"),
        (("simulate", urdf, *long_run, "-o", tmp_path / "b.png", "--plot", tmp_path / "b.png"),
         "same file"),
        (("simulate", urdf, *long_run, "--plot", tmp_path / "c.png", "--csv",
          tmp_path / "c_energy.png"), "same file"),          # the energy plot goes next to it
        (("play", run_npz, "--html", run_npz), "a trajectory"),
        (("play", run_npz, "--urdf", urdf, "--html", urdf), "the URDF"),
        (("check", urdf, "--json", urdf), "the URDF"),
        (("check", urdf, "--engine", f"{module}:Wrong", "--markdown", module),
         "the engine module"),
        (("check", urdf, "--json", tmp_path / "r", "--markdown", tmp_path / "r"), "same file"),
        (("inspect", urdf, "--json", hard), "the URDF"),
        (("bench", "--json", tmp_path / "b", "--plot", tmp_path / "b"), "same file"),
    ]
    for argv, what in cases:
        code, out, err = run_main(*argv)
        line = _one_error_line(err)
        assert code == 2 and what in line, (argv, err)
        assert out == ""
    assert urdf.read_bytes() == urdf_before and run_npz.read_bytes() == npz_before
    assert module.read_text() == WRONG_ENGINE
    # nothing was written: only the files made above are there
    assert sorted(p.name for p in tmp_path.iterdir()) == ["alias.urdf", "arm.urdf", "hard.urdf",
                                                          "run.npz", "wrong.py"]


def test_a_robot_names_urdf_and_meshes_are_inputs_too(tmp_path):
    robot = ud.load("double_pendulum", geometry=True)
    mesh = robot.visual_model.geometryObjects[0].meshPath
    with pytest.raises(OutputError, match="the mesh"):
        check_outputs([("--html", mesh)], [(f"the mesh {g.name!r}", g.meshPath)
                                           for g in robot.visual_model.geometryObjects])
    with pytest.raises(OutputError, match="the URDF"):
        check_outputs([("-o", robot.urdf.path)], [("the URDF", robot.urdf.path)])


# ------------------------------------------------- 3. outputs first, then printing; pipes
def _outputs_of(tmp_path):
    return [tmp_path / "run.npz", tmp_path / "run.png", tmp_path / "run_energy.png",
            tmp_path / "run.csv"]


def test_simulate_into_a_closed_pipe_writes_every_file_and_exits_0(tmp_path, urdf):
    code, err = run_with_closed_stdout("simulate", urdf, *SHORT, "-o", "run.npz", "--plot",
                                       "run.png", "--csv", "run.csv", cwd=tmp_path)
    assert code == 0, err
    assert "Traceback" not in err and "BrokenPipe" not in err and "Exception ignored" not in err
    for path in _outputs_of(tmp_path):
        assert path.stat().st_size > 0, path
    assert ud.Trajectory.load(tmp_path / "run.npz").q.shape == (3, 2)


def test_simulate_piped_into_head_writes_both_files(tmp_path, urdf):
    out, err = run_shell_pipeline(f"URDFDYN simulate {urdf} {' '.join(SHORT)} -o run.npz "
                                  "--plot run.png | head -1; echo \"status ${PIPESTATUS[0]}\"",
                                  cwd=tmp_path)
    assert out.splitlines()[-1] == "status 0", (out, err)
    assert "Traceback" not in err
    assert (tmp_path / "run.npz").is_file() and (tmp_path / "run.png").is_file()


def test_a_broken_pipe_keeps_a_failing_exit_code(tmp_path, urdf):
    (tmp_path / "wrong.py").write_text(WRONG_ENGINE)
    code, err = run_with_closed_stdout("check", urdf, "--engine", "wrong.py:Wrong", "--samples",
                                       "20", "--json", "report.json", cwd=tmp_path)
    assert code == 1, err                     # the FAIL is kept, not turned into 0
    assert "Traceback" not in err and (tmp_path / "report.json").is_file()
    code, err = run_with_closed_stdout("inspect", tmp_path / "nothing.urdf", cwd=tmp_path)
    assert code == 2 and "no such file" in err


class _ClosedPipe:
    """A stdout whose reader has gone: every write raises BrokenPipeError."""

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self):
        raise BrokenPipeError(32, "Broken pipe")


@pytest.mark.parametrize("argv_of, expected", [
    (lambda d: ["emit", "--dof", "2"], 0),
    (lambda d: ["emit", "--dof", "2", "-o", d / "out.urdf"], 0),
    (lambda d: ["inspect", d / "bad.urdf"], 1),
    (lambda d: ["inspect", d / "missing.urdf"], 2),
    (lambda d: ["--help"], 0),
])
def test_every_exit_code_survives_a_broken_stdout(tmp_path, monkeypatch, argv_of, expected):
    from urdfdyn.cli.main import main

    text = pathlib.Path(URDF2).read_text().replace('<mass value="', '<mass value="-', 1)
    (tmp_path / "bad.urdf").write_text(text)       # a negative mass: an inspect error (exit 1)
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    assert main([str(a) for a in argv_of(tmp_path)]) == expected
    if "-o" in argv_of(tmp_path):
        assert (tmp_path / "out.urdf").is_file()


def test_outputs_are_written_before_anything_is_printed(tmp_path, urdf, monkeypatch):
    """At the first write to stdout, every output file already exists."""
    from urdfdyn.cli.main import main

    outputs = _outputs_of(tmp_path)
    seen = []

    class Watch:
        def write(self, text):
            if text.strip():
                seen.append([p.is_file() for p in outputs])
            return len(text)

        def flush(self):
            pass

    monkeypatch.setattr("sys.stdout", Watch())
    argv = ["simulate", str(urdf), *SHORT, "-o", str(outputs[0]), "--plot", str(outputs[1]),
            "--csv", str(outputs[3])]
    assert main(argv) == 0
    assert seen and all(all(row) for row in seen), seen
    seen.clear()
    json_out = tmp_path / "r.json"
    assert main(["inspect", str(urdf), "--json", str(json_out)]) == 0
    outputs[:] = [json_out]
    assert all(all(row) for row in seen)


# ------------------------------------------------------ 4. non-regular inputs refused at once
@pytest.mark.parametrize("kind", ["fifo", "chardev", "directory", "socket"])
def test_special_files_as_inputs_are_refused_at_once(tmp_path, urdf, run_npz, kind):
    with unix_socket(tmp_path / "sock") as sock:
        special = {"fifo": lambda: make_fifo(tmp_path / "x.urdf"), "chardev": lambda: "/dev/zero",
                   "directory": lambda: str(tmp_path), "socket": lambda: sock}[kind]()
        word = {"fifo": "FIFO", "chardev": "character device", "directory": "directory",
                "socket": "socket"}[kind]
        cases = [("inspect", special), ("check", special), ("simulate", special, *SHORT),
                 ("play", special, "--html", tmp_path / "p.html"),          # as a trajectory
                 ("play", run_npz, "--urdf", special, "--html", tmp_path / "p.html"),
                 ("check", urdf, "--engine", f"{special}:Engine")]          # a user module
        if kind == "directory":
            cases.pop()     # a folder is no module file: refused with another message
        for argv in cases:
            code, _, err = run_main(*argv)
            line = _one_error_line(err)
            assert code == 2 and special in line and word in line, (argv, err)
        for loader, error in ((ud.load, InvalidUrdf), (read_urdf, InvalidUrdf),
                              (ud.inspect_urdf, InvalidUrdf),
                              (ud.Trajectory.load, InvalidTrajectory)):
            with pytest.raises(error, match=word) as info:
                call_with_timeout(loader, special)
            assert info.value.path == special
    assert not (tmp_path / "p.html").exists()


def test_a_fifo_swapped_in_after_the_check_is_refused_on_the_descriptor(tmp_path, monkeypatch):
    """The stat check and the open race; the fstat of the opened descriptor closes it."""
    fifo = make_fifo(tmp_path / "late.urdf")
    monkeypatch.setattr("urdfdyn._util.inputs.require_regular", lambda *a, **k: None)
    with pytest.raises(UrdfDynError, match="FIFO"):
        call_with_timeout(open_regular, fifo)          # O_NONBLOCK: the open itself cannot block
    with pytest.raises(InvalidUrdf, match="FIFO"):
        call_with_timeout(read_regular, fifo, error=InvalidUrdf)


def test_regular_inputs_still_read_and_size_limits_hold(tmp_path, run_npz):
    path = tmp_path / "data.bin"
    path.write_bytes(bytes(range(256)) * 4)
    assert read_regular(path) == path.read_bytes()
    with pytest.raises(UrdfDynError, match="1024 bytes, more than the 1000"):
        read_regular(path, limit=1000)
    link = tmp_path / "link.bin"
    link.symlink_to(path)
    assert read_regular(link, limit=1024) == path.read_bytes()   # a symlink to a file is fine
    traj = ud.Trajectory.load(run_npz)           # read through the one checked descriptor
    assert traj.q.shape == (3, 2) and np.all(np.isfinite(traj.q))


@pytest.mark.parametrize("how", ["dotted", "path"])
def test_a_fifo_engine_module_is_refused_not_imported(tmp_path, urdf, monkeypatch, how):
    monkeypatch.chdir(tmp_path)
    make_fifo(tmp_path / "fifomod.py")
    spec = "fifomod:Engine" if how == "dotted" else f"{tmp_path / 'fifomod.py'}:Engine"
    code, _, err = run_main("check", urdf, "--engine", spec)
    if how == "path":
        assert code == 2 and "fifomod.py" in err and "FIFO" in err, err
    else:     # Python's own finder looks at regular files only: no such module, never a hang
        assert code == 2 and "fifomod" in err, err


def test_demo_out_onto_a_special_file_is_refused(tmp_path):
    fifo = make_fifo(tmp_path / "out")
    for path, word in ((fifo, "FIFO"), (os.devnull, "character device")):
        code, _, err = run_main("demo", "--out", path)
        assert code == 2 and word in _one_error_line(err), err
    assert kind_of(fifo) == "fifo" and stat.S_ISCHR(os.stat(os.devnull).st_mode)
