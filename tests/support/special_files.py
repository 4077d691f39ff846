"""Special files (FIFOs, sockets, device nodes) and ways to run the CLI that cannot hang a test.

A regression that opens a FIFO blocks forever; every call here has a timeout, so such a
regression fails its test instead of hanging the suite.
"""

from __future__ import annotations

import contextlib
import io
import os
import socket
import stat
import subprocess
import sys
import threading

import pytest

SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                   "src")

TIMEOUT = 120.0
"""Seconds a command may take before the test fails as hung (generous: a loaded CI machine)."""


def make_fifo(path) -> str:
    """A named pipe at ``path``; returns it as a string."""
    os.mkfifo(path)
    return str(path)


@contextlib.contextmanager
def unix_socket(path):
    """A bound (listening) Unix socket at ``path`` while the context lasts."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.bind(str(path))
        yield str(path)
    finally:
        sock.close()


def kind_of(path) -> str:
    """``"fifo"``, ``"char"``, ``"dir"``, ``"socket"``, ``"link"`` or ``"file"`` (lstat)."""
    mode = os.lstat(path).st_mode
    for test, name in ((stat.S_ISLNK, "link"), (stat.S_ISFIFO, "fifo"), (stat.S_ISCHR, "char"),
                       (stat.S_ISDIR, "dir"), (stat.S_ISSOCK, "socket"), (stat.S_ISREG, "file")):
        if test(mode):
            return name
    return "other"


def call_with_timeout(fn, *args, timeout: float = TIMEOUT, **kwargs):
    """``fn(*args, **kwargs)`` in a daemon thread; fail the test if it has not returned in time.

    Returns what ``fn`` returned; re-raises what it raised.
    """
    box: dict = {}

    def target():
        try:
            box["value"] = fn(*args, **kwargs)
        except BaseException as exc:   # handed to the caller
            box["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        pytest.fail(f"{getattr(fn, '__name__', fn)}{args} did not return within {timeout:g} s "
                    "(blocked on a special file?)")
    if "error" in box:
        raise box["error"]
    return box.get("value")


def run_main(*argv, timeout: float = TIMEOUT) -> tuple[int, str, str]:
    """``urdfdyn.cli.main(argv)`` in-process with a timeout: (exit code, stdout, stderr)."""
    from urdfdyn.cli.main import main

    out, err = io.StringIO(), io.StringIO()

    def go():
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            return main([str(a) for a in argv])

    code = call_with_timeout(go, timeout=timeout)
    return code, out.getvalue(), err.getvalue()


def env() -> dict:
    """The environment for ``python -m urdfdyn`` subprocesses (this checkout's ``src``)."""
    environ = dict(os.environ, MPLBACKEND="Agg")
    environ["PYTHONPATH"] = SRC + os.pathsep + environ.get("PYTHONPATH", "")
    return environ


def urdfdyn_command(*argv) -> list[str]:
    """The command line of ``python -m urdfdyn ARGV``."""
    return [sys.executable, "-m", "urdfdyn", *[str(a) for a in argv]]


def run_with_closed_stdout(*argv, cwd=None, timeout: float = TIMEOUT) -> tuple[int, str]:
    """Run ``urdfdyn ARGV`` with its stdout a pipe whose reader has already gone.

    Every write to stdout then fails with EPIPE (the reader is closed before the command can
    print). Returns (exit code, stderr).
    """
    proc = subprocess.Popen(urdfdyn_command(*argv), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, env=env(), cwd=cwd)
    assert proc.stdout is not None
    proc.stdout.close()          # the reader leaves at once
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"urdfdyn {' '.join(map(str, argv))} did not finish within {timeout:g} s")
    return proc.returncode, err.decode("utf-8", "replace")


def run_shell_pipeline(command: str, *, cwd=None, timeout: float = TIMEOUT) -> tuple[str, str]:
    """Run a bash pipeline; returns (stdout, stderr). ``URDFDYN`` in it is ``python -m urdfdyn``."""
    cmd = command.replace("URDFDYN", f"{sys.executable} -m urdfdyn")
    try:
        done = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, env=env(),
                              cwd=cwd, timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{command!r} did not finish within {timeout:g} s")
    return done.stdout, done.stderr


WRONG_ENGINE = '''
import urdfdyn as ud


class Wrong:
    """Correct except for gravity with the wrong sign: check must FAIL (exit 1)."""

    def __init__(self, robot):
        self._ne = ud.NewtonEulerDynamics(robot)

    def gravity_vector(self, q):
        return -self._ne.gravity_vector(q)

    def mass_matrix(self, q):
        return self._ne.mass_matrix(q)
'''
"""A user engine module whose cross-check fails (a real exit-1 case)."""
