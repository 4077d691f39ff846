"""The live viewer: meshcat's server on 127.0.0.1 only, the URL answers, frames stream in real
time, no browser is waited for, and close() / context exit / Ctrl-C leave no process behind."""

from __future__ import annotations

import asyncio
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import threading
import time
import urllib.request

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import Traj, gone, sine
from urdfdyn.viz import Frames, play

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def robot():
    return ud.load(ROOT / "urdf" / "planar_2dof.urdf")


def listening(port: int) -> list:
    """Local addresses (hex, as in /proc/net/tcp*) listening on ``port``."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = pathlib.Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.rsplit(":", 1)
            if state == "0A" and int(hex_port, 16) == port:
                found.append(address)
    return found


def port_of(url: str) -> int:
    return int(url.split("//", 1)[1].split("/", 1)[0].rsplit(":", 1)[1])


def test_url_answers_on_localhost_only_and_close_leaves_nothing(robot, capsys):
    viewer = play(robot, sine(2), fps=30)
    try:
        assert capsys.readouterr().out == ""  # the library prints nothing; the CLI prints the URL
        assert viewer.url.startswith("http://127.0.0.1:") and viewer.url.endswith("/static/")
        with urllib.request.urlopen(viewer.url, timeout=5) as response:
            assert response.status == 200 and b"meshcat" in response.read().lower()
        for port in (port_of(viewer.url), port_of(viewer.zmq_url)):
            addresses = listening(port)
            assert addresses, port
            # 0100007F is 127.0.0.1; never 00000000 (0.0.0.0) or :: (all interfaces)
            assert set(addresses) <= {"0100007F", "0000000000000000FFFF00000100007F"}, addresses
        assert viewer.is_running and viewer.error is None
    finally:
        pid = viewer.pid
        viewer.close()
    assert gone(pid) and not viewer.is_running
    viewer.close()  # idempotent


def test_context_manager_and_port_in_use(robot):
    with play(robot, sine(2)) as first:
        with play(robot, sine(2)) as second:
            assert port_of(first.url) != port_of(second.url)  # meshcat skipped the busy port
            for v in (first, second):
                with urllib.request.urlopen(v.url, timeout=5) as response:
                    assert response.status == 200
            pids = first.pid, second.pid
    assert all(gone(pid) for pid in pids)


def _collect(url: str, seconds: float) -> list:
    """Messages a browser would receive over meshcat's websocket for ``seconds``."""
    import umsgpack
    from tornado.ioloop import IOLoop
    from tornado.websocket import websocket_connect

    ws_url = "ws://" + url.split("//", 1)[1].split("/", 1)[0] + "/"

    async def run():
        conn = await websocket_connect(ws_url)
        out, end = [], time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                message = await asyncio.wait_for(conn.read_message(),
                                                 max(0.01, end - time.monotonic()))
            except asyncio.TimeoutError:
                break
            if message is None:
                break
            out.append((time.monotonic(), umsgpack.unpackb(message)))
        conn.close()
        return out

    return IOLoop().run_sync(run)


def ramp(nv: int, duration: float, rate: float = 100.0) -> Traj:
    """Joint angles growing linearly (0.3 rad/s): every frame's pose is different, so a streamed
    transform names the frame it came from."""
    t = np.arange(int(round(duration * rate)) + 1) / rate
    return Traj(t, 0.3 * t[:, None] * np.linspace(1.0, 0.4, nv))


def frame_indices(messages, frames: Frames, node: int) -> list:
    """The frame number of every ``set_transform`` of ``node`` received, in order."""
    path = frames.node_paths[node]
    flat = frames.transforms[:, node].reshape(len(frames.times), 16)
    out = []
    for _, m in messages:
        if m["type"] == "set_transform" and m["path"] == path:
            sent = np.reshape(m["matrix"], (4, 4)).T.reshape(16)  # meshcat sends column-major
            # exact: the frame's float64s travel unchanged through msgpack
            match = np.flatnonzero((flat == sent).all(axis=1))
            assert len(match) == 1, (sent, match)
            out.append(int(match[0]))
    return out


def test_frames_stream_in_playback_order(robot):
    """A browser receives the scene, then the Frames' own transforms, in playback order."""
    with play(robot, ramp(2, duration=5.0), fps=20) as viewer:
        messages = _collect(viewer.url, 3.0)   # [s]: frames arrive even on a loaded machine
        frames = viewer.frames
    kinds = [m["type"] for _, m in messages]
    assert "set_object" in kinds and "set_transform" in kinds
    assert kinds.index("set_object") < len(kinds) - kinds[::-1].index("set_transform") - 1
    indices = frame_indices(messages, frames, 1)
    assert len(indices) >= 2, indices
    # each frame at most once and never backwards (a late frame may be skipped, never replayed)
    assert np.all(np.diff(indices) % len(frames.times) >= 1), indices


class _VirtualClock:
    """The stream's clock, advanced only by its waits: the send schedule without wall time."""

    def __init__(self):
        self.now = 1000.0  # [s], an arbitrary origin, as monotonic() has
        self.wakes = []    # the times the stream asked to be woken at [s]

    def monotonic(self) -> float:
        return self.now

    def event(self):
        clock = self

        class Event(threading.Event):
            def wait(self, timeout=None):
                if timeout is not None:
                    clock.wakes.append(clock.now + timeout)
                    clock.now += max(timeout, 1e-9)  # never stand still on a rounding step
                    timeout = 0.001                  # [s] of real time: close() still stops it
                return super().wait(timeout)

        return Event


def test_stream_schedules_one_frame_every_1_over_fps(robot, monkeypatch):
    """With the viewer's clock replaced by a virtual one, the stream asks to wake at k / fps and
    sends frame k, then k + 1, every frame once: 20 fps from the schedule, not from a rate
    measured on the machine."""
    from types import SimpleNamespace

    from urdfdyn.viz import live

    clock = _VirtualClock()
    monkeypatch.setattr(live, "time", SimpleNamespace(monotonic=clock.monotonic,
                                                      sleep=time.sleep))
    monkeypatch.setattr(live, "threading", SimpleNamespace(
        Thread=threading.Thread, Lock=threading.Lock, Event=clock.event()))
    with play(robot, ramp(2, duration=5.0), fps=20) as viewer:
        messages = _collect(viewer.url, 1.0)
        frames = viewer.frames
    count = len(frames.times)
    # the Frames' timestamps: frame k plays at k / fps (1e-12 s: rounding of k / 20 only)
    np.testing.assert_allclose(frames.times, np.arange(count) / 20.0, rtol=0, atol=1e-12)
    wakes = np.array(clock.wakes) - clock.wakes[0]
    wakes = wakes[np.r_[True, np.diff(wakes) > 1e-6]]  # drop re-waits of a rounding step
    assert len(wakes) > 10, wakes
    # every wake-up is one frame period after the previous one (1e-9 s: float rounding of
    # start + k / fps at a 1000 s origin is ~1e-13 s; the guard step above adds 1e-9 s at most)
    np.testing.assert_allclose(np.diff(wakes), 1 / 20.0, rtol=0, atol=2e-9)
    indices = frame_indices(messages, frames, 1)
    assert len(indices) > 10, indices
    # frame k, then k + 1 (looping): none skipped, none repeated, since virtual time never lags
    assert np.all(np.diff(indices[1:]) % count == 1), indices


def test_animation_mode_sends_one_meshcat_animation(robot):
    with play(robot, ramp(2, duration=2.0), fps=20, stream=False) as viewer:
        messages = _collect(viewer.url, 0.5)
        frames = viewer.frames
    animations = [m for _, m in messages if m["type"] == "set_animation"]
    assert len(animations) == 1 and animations[0]["options"]["play"] is True
    # the animation's own timestamps: keyframe k of every track at k / fps, i.e. frames.times,
    # carrying that frame's position (exact: the same float64s)
    tracks = {a["path"]: a["clip"] for a in animations[0]["animations"]}
    node = frames.node_paths[1]
    assert node in tracks and tracks[node]["fps"] == 20.0
    for track in tracks[node]["tracks"]:
        times = np.array([key["time"] for key in track["keys"]]) / tracks[node]["fps"]
        np.testing.assert_allclose(times, frames.times, rtol=0, atol=1e-12)
        if track["name"] == ".position":
            values = np.array([key["value"] for key in track["keys"]])
            np.testing.assert_array_equal(values, frames.transforms[:, 1, :3, 3])


def test_ctrl_c_stops_the_server(tmp_path):
    script = tmp_path / "live.py"
    script.write_text(textwrap.dedent(f"""
        import numpy as np, sys
        import urdfdyn as ud
        robot = ud.load({str(ROOT / 'urdf' / 'planar_2dof.urdf')!r})
        t = np.linspace(0, 2, 101)
        with ud.play(robot, (t, np.sin(t)[:, None] * [0.5, 0.5])) as v:
            print(v.pid, v.url, flush=True)
            try:
                v.wait()
            except KeyboardInterrupt:
                print("interrupted", flush=True)
    """))
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep
               + os.environ.get("PYTHONPATH", ""))
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                             env=env)
    try:
        pid, url = child.stdout.readline().split()
        with urllib.request.urlopen(url, timeout=5) as response:
            assert response.status == 200
        child.send_signal(signal.SIGINT)
        assert child.wait(20) == 0
        assert "interrupted" in child.stdout.read()
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        child.stdout.close()
    assert gone(int(pid))


def test_server_exits_when_its_parent_is_killed(tmp_path):
    """Even SIGKILL of the Python process (no atexit) does not leave a server behind."""
    script = tmp_path / "orphan.py"
    script.write_text(textwrap.dedent(f"""
        import time, numpy as np
        import urdfdyn as ud
        robot = ud.load({str(ROOT / 'urdf' / 'planar_2dof.urdf')!r})
        v = ud.play(robot, (np.array([0.0, 1.0]), np.zeros((2, 2))))
        print(v.pid, flush=True)
        time.sleep(60)
    """))
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep
               + os.environ.get("PYTHONPATH", ""))
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                             env=env)
    pid = None
    try:
        pid = int(child.stdout.readline())
        child.kill()
        child.wait()
        deadline = time.monotonic() + 10
        while not gone(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
            try:
                os.waitpid(pid, os.WNOHANG)  # not our child: only init reaps it
            except ChildProcessError:
                pass
        assert gone(pid) or _zombie(pid)
    finally:
        child.stdout.close()
        if pid is not None and not gone(pid) and not _zombie(pid):
            os.kill(pid, signal.SIGKILL)


def _zombie(pid: int) -> bool:
    try:
        return pathlib.Path(f"/proc/{pid}/stat").read_text().split(")")[1].split()[0] == "Z"
    except OSError:
        return False


def test_server_that_does_not_start_is_a_clear_error(robot, monkeypatch, tmp_path):
    """A meshcat whose server fails at start (here a stand-in package found first on the
    server's PYTHONPATH) gives a ViewerError with the exit code and the server's own message."""
    fake = tmp_path / "meshcat" / "servers"
    fake.mkdir(parents=True)
    (fake.parent / "__init__.py").write_text("")
    (fake / "__init__.py").write_text("")
    (fake / "zmqserver.py").write_text("import sys\nprint('no port for you', file=sys.stderr)\n"
                                       "sys.exit(3)\n")
    monkeypatch.setenv("PYTHONPATH",
                       os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    with pytest.raises(ud.UrdfDynError, match=r"did not start \(exit code 3\).*no port for you"
                       ) as info:
        play(robot, sine(2))
    assert type(info.value).__name__ == "ViewerError"  # wherever the class lives (errors.py)


def test_no_server_log_is_left_in_tmp(robot, tmp_path, monkeypatch):
    """The server's log file is removed once the server is up, however the parent ends."""
    import glob
    import tempfile
    # a temporary folder of this test's own: other test runs on the machine start servers too
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    pattern = os.path.join(tempfile.gettempdir(), "urdfdyn-meshcat-*.log")
    with play(robot, sine(2)):
        assert glob.glob(pattern) == []
    assert glob.glob(pattern) == []
