"""A live meshcat viewer: :func:`play` -> :class:`LiveViewer` (``.url``, ``.close()``).

meshcat 0.3.2's own server binds its ZeroMQ socket to 127.0.0.1 but its web server to every
interface (tornado's ``listen(port)``), so urdfdyn starts the same server
(``meshcat.servers.zmqserver.main``) in a subprocess whose web server listens on 127.0.0.1 only.
A port in use is skipped by meshcat (7000, 7001, ...); the URL reported is the one the server
actually bound. The subprocess exits on :meth:`LiveViewer.close`, on interpreter exit (atexit), and
by itself when its parent process dies (a watchdog thread), so no server outlives the viewer.

Only loopback requests are served: in the subprocess, before meshcat builds its app, meshcat's
page handler (``StaticFileHandlerNoCache``) and WebSocket handler (``WebSocketHandler``) get a
``prepare`` that refuses, with
403, any request whose ``Host`` is not ``127.0.0.1:PORT``, ``localhost:PORT`` or ``[::1]:PORT``
(PORT: the port the server bound) or whose ``Origin`` (when present) is not ``http://`` one of
those; the WebSocket handler's ``check_origin`` applies the same rule. A page on another origin,
or one reached by DNS rebinding (``Host: evil.example`` resolving to 127.0.0.1), so never gets the
scene. The rule is :func:`loopback_refusal`, whose source is the one the server runs.

Nothing here waits for a browser: frames are streamed whether or not a page is open (a page
opened later gets the scene, then the stream).
"""

from __future__ import annotations

import atexit
import inspect
import os
import selectors
import subprocess
import sys
import tempfile
import threading
import time

from ..errors import ViewerError
from .frames import MAX_FRAMES, Frames, build_frames
from .scene import send_animation, send_scene

__all__ = ["LiveViewer", "ViewerError", "play", "start_server", "HOST", "loopback_refusal"]

HOST = "127.0.0.1"

LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
"""Host names a request may carry (with the server's port) in ``Host`` and ``Origin``."""


def loopback_refusal(hosts: list, origins: list, port: int) -> str | None:
    """Why a request to the live server on ``port`` must be refused; ``None`` to serve it.

    A request is served only with exactly one ``Host`` header equal (case-insensitively) to
    ``127.0.0.1:PORT``, ``localhost:PORT`` or ``[::1]:PORT``, and every ``Origin`` header it
    carries (none for a plain page load) equal to ``http://`` followed by one of those. Anything
    else (another name, a missing or other port, ``Origin: null``, https, userinfo, a trailing
    dot or path) is refused: that is what DNS rebinding and cross-site pages send.

    This function is also the server's own check: its source is copied into the server
    subprocess, so it uses nothing but its arguments and builtins.

    Args:
        hosts: the request's ``Host`` header values (a list: a repeated header is refused).
        origins: its ``Origin`` / ``Sec-WebSocket-Origin`` header values, possibly empty.
        port: the port the server listens on.

    Returns:
        A short reason, or ``None`` when the request may be served.
    """
    allowed = [f"{name}:{port}" for name in ("127.0.0.1", "localhost", "[::1]")]
    if len(hosts) != 1:
        return f"{len(hosts)} Host headers (exactly one is required)"
    if not hosts[0].isascii() or hosts[0].lower() not in allowed:   # no Unicode look-alikes
        return f"Host {hosts[0]!r:.80} is not one of {', '.join(allowed)}"
    for origin in origins:
        if not origin.isascii() or origin.lower() not in [f"http://{a}" for a in allowed]:
            return (f"Origin {origin!r:.80} is not one of "
                    f"{', '.join('http://' + a for a in allowed)}")
    return None


_SERVER = r"""
import os, sys, threading, time
import tornado.web
_PORT = []
_listen = tornado.web.Application.listen
def _local_listen(self, port, address="", **kwargs):
    server = _listen(self, port, address="127.0.0.1", **kwargs)
    _PORT.append(port)  # reached only once the bind succeeded
    return server
tornado.web.Application.listen = _local_listen
_parent = os.getppid()
def _watchdog():
    while os.getppid() == _parent:
        time.sleep(0.5)
    os._exit(0)
threading.Thread(target=_watchdog, daemon=True).start()
sys.argv = ["meshcat-server"]
import meshcat.servers.zmqserver as _zs
""" + inspect.getsource(loopback_refusal) + r"""
def _request_refusal(handler):
    headers = handler.request.headers
    origins = headers.get_list("Origin") + headers.get_list("Sec-Websocket-Origin")
    return loopback_refusal(headers.get_list("Host"), origins, _PORT[-1])
def _prepare(self):
    why = _request_refusal(self)
    if why is not None:
        raise tornado.web.HTTPError(403, "refused a non-loopback request: %s", why)
def _check_origin(self, origin):
    return _request_refusal(self) is None
# patched on meshcat's own classes (its WebSocketHandler's super() call names the module global,
# so a subclass bound to that name would recurse)
_zs.StaticFileHandlerNoCache.prepare = _prepare
_zs.WebSocketHandler.prepare = _prepare
_zs.WebSocketHandler.check_origin = _check_origin
_zs.main()
"""


def _read_urls(proc, timeout: float) -> tuple:
    """Read ``zmq_url=...`` and ``web_url=...`` from the server's stdout, without blocking."""
    fd = proc.stdout.fileno()
    sel = selectors.DefaultSelector()
    sel.register(fd, selectors.EVENT_READ)
    buffer = b""
    deadline = time.monotonic() + timeout
    try:
        while b"web_url=" not in buffer or not buffer.split(b"web_url=", 1)[1].count(b"\n"):
            left = deadline - time.monotonic()
            if left <= 0 or proc.poll() is not None:
                why = (f"exit code {proc.poll()}" if proc.poll() is not None
                       else f"no URL after {timeout:g} s")
                raise ViewerError(f"the meshcat server did not start ({why})")
            if sel.select(timeout=min(left, 0.2)):
                chunk = os.read(fd, 4096)
                if not chunk:  # end of output: the server is exiting
                    proc.wait(max(0.0, min(left, 2.0)))
                    continue
                buffer += chunk
    finally:
        sel.close()
    lines = dict(line.split("=", 1) for line in buffer.decode().splitlines() if "=" in line)
    return lines["zmq_url"].strip(), lines["web_url"].strip()


def start_server(timeout: float = 20.0):
    """Start meshcat's server on 127.0.0.1 -> (process, zmq_url, web_url, None).

    The server's stderr goes to a temporary file that is read if the start fails and removed as
    soon as it succeeds (the last item is kept for the callers' unpacking).
    """
    log = tempfile.NamedTemporaryFile(prefix="urdfdyn-meshcat-", suffix=".log", delete=False)
    proc = subprocess.Popen([sys.executable, "-u", "-c", _SERVER], stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=log, start_new_session=True)
    log.close()
    try:
        zmq_url, web_url = _read_urls(proc, timeout)
    except BaseException as exc:
        _stop(proc)
        if isinstance(exc, ViewerError):
            with open(log.name, encoding="utf-8", errors="replace") as handle:
                tail = handle.read()[-500:].strip()
            os.unlink(log.name)
            raise ViewerError(f"{exc}; server log: {tail or '(empty)'}") from None
        os.unlink(log.name)
        raise
    # the server is up: its log is only read on a failed start, so remove the name now (the child
    # keeps its open descriptor); nothing is left in /tmp however the parent ends
    os.unlink(log.name)
    return proc, zmq_url, web_url, None


def _stop(proc, grace: float = 3.0) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(grace)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()


class LiveViewer:
    """A running meshcat server streaming a playback.

    Use as a context manager or call :meth:`close`.

    Attributes:
        url: the viewer's web address (``http://127.0.0.1:<port>/static/``).
        zmq_url: the server's command socket.
        frames: the :class:`~urdfdyn.viz.Frames` being played.
        visualizer: the ``meshcat.Visualizer`` (send your own objects through it, from the
            thread that created the viewer only while ``stream=False``).
        pid: the server process id.
    """

    def __init__(self, robot, frames: Frames, *, stream: bool = True, timeout: float = 5.0,
                 server_timeout: float = 20.0):
        import meshcat
        import zmq
        from meshcat.visualizer import ViewerWindow

        self.frames = frames
        self._closed = False
        self._lock = threading.Lock()
        self._stop_event = threading.Event()
        self._thread = None
        self.error: BaseException | None = None
        self._proc, self.zmq_url, self.url, _ = start_server(server_timeout)
        self.pid = self._proc.pid
        atexit.register(self.close)
        try:
            window = ViewerWindow.__new__(ViewerWindow)  # meshcat's window, without its print
            window.server_proc, window.zmq_url, window.web_url = self._proc, self.zmq_url, self.url
            socket = ViewerWindow.context.socket(zmq.REQ)
            for option in (zmq.RCVTIMEO, zmq.SNDTIMEO):
                socket.setsockopt(option, int(timeout * 1000))  # never hang on a dead server
            socket.setsockopt(zmq.LINGER, 0)
            socket.connect(self.zmq_url)
            window.zmq_socket = socket
            self._socket = socket
            self.visualizer = meshcat.Visualizer(window=window)
            send_scene(self.visualizer, robot, frames)
            if stream:
                self._thread = threading.Thread(target=self._stream, name="urdfdyn-live",
                                                daemon=True)
                self._thread.start()
            else:
                send_animation(self.visualizer, frames)
        except BaseException:
            self.close()
            raise

    def _stream(self) -> None:
        """Send frame k at wall time k / fps after the start, looping; skip late frames."""
        frames = self.frames
        count = len(frames.times)
        moving = frames.moving_nodes()
        nodes = [self.visualizer[frames.node_paths[n]] for n in moving]
        # send_scene already placed the robot at frame 0: stream from frame 1, so a browser that
        # connects before the first tick never receives frame 0 twice (scene, then stream)
        start, last = time.monotonic(), 0
        try:
            while not self._stop_event.is_set():
                elapsed = time.monotonic() - start
                k = int(elapsed * frames.fps) % count
                if k != last:
                    with self._lock:
                        for node, n in zip(nodes, moving, strict=True):
                            node.set_transform(frames.transforms[k, n])
                    last = k
                next_time = start + (int(elapsed * frames.fps) + 1) / frames.fps
                self._stop_event.wait(max(0.0, next_time - time.monotonic()))
        except BaseException as exc:  # the server died: record it, stop streaming
            self.error = exc

    @property
    def is_running(self) -> bool:
        """True while the server process is alive."""
        return not self._closed and self._proc.poll() is None

    def wait(self, timeout: float | None = None) -> None:
        """Block until ``timeout`` seconds pass, the server or the stream stops, or Ctrl-C.

        Ctrl-C is re-raised.
        """
        end = None if timeout is None else time.monotonic() + timeout
        while (self.is_running and self.error is None
               and (end is None or time.monotonic() < end)):
            time.sleep(0.1)

    def close(self) -> None:
        """Stop streaming and shut the server subprocess down (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._stop_event.set()
        if self._thread is not None:
            self._thread.join(5.0)
        socket = getattr(self, "_socket", None)
        if socket is not None:
            socket.close(linger=0)
        _stop(self._proc)
        atexit.unregister(self.close)

    def __enter__(self) -> "LiveViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.is_running else "closed"
        return f"<LiveViewer {self.url} ({state}, {len(self.frames.times)} frames)>"


def play(robot, trajectories, fps: float = 30.0, open_browser: bool = False, *,
         ee_frame: str | None = None, stream: bool = True,
         max_frames: int = MAX_FRAMES) -> LiveViewer:
    """Play trajectories in a live meshcat viewer on 127.0.0.1; returns at once.

    The URL is ``viewer.url`` (also in its repr); ``urdfdyn play --live`` prints it.

    Args:
        robot: a :class:`urdfdyn.Robot`.
        trajectories: a trajectory, a ``(t, q)`` tuple, or a ``{name: trajectory}`` dict.
        fps: frame rate [1/s].
        open_browser: also open the URL in the default web browser.
        ee_frame: frame whose path is traced.
        stream: send the frames in real time from a background thread (looping); ``False``
            sends one meshcat animation that the browser plays (with its controls).
        max_frames: most frames (see :func:`~urdfdyn.viz.frames.build_frames`).

    Returns:
        :class:`LiveViewer` (``.url``, ``.close()``, a context manager).
    """
    frames = build_frames(robot, trajectories, fps, ee_frame=ee_frame, max_frames=max_frames)
    viewer = LiveViewer(robot, frames, stream=stream)
    if open_browser:
        import webbrowser
        webbrowser.open(viewer.url, new=2)
    return viewer
