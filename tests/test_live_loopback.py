"""The live viewer serves only loopback requests: a DNS-rebinding ``Host`` or a foreign ``Origin``
gets 403 for the page and for the WebSocket, loopback ones are served (a real server; raw HTTP
over a socket to 127.0.0.1 only, every read with a timeout)."""

from __future__ import annotations

import base64
import pathlib
import socket

import numpy as np
import pytest

import urdfdyn as ud
from support.playback import gone, sine
from urdfdyn.viz import play
from urdfdyn.viz.live import loopback_refusal

ROOT = pathlib.Path(__file__).resolve().parent.parent
TIMEOUT = 5.0   # [s] per socket operation: a server that hangs fails the test, never blocks it
REFUSED = (400, 403)
"""403 from urdfdyn's check; tornado answers 400 itself to a malformed Host (``user@...``)."""


@pytest.fixture(scope="module")
def viewer():
    robot = ud.load(ROOT / "urdf" / "planar_2dof.urdf")
    v = play(robot, sine(2), fps=30)
    yield v
    pid = v.pid
    v.close()
    assert gone(pid)


def port_of(url: str) -> int:
    return int(url.split("//", 1)[1].split("/", 1)[0].rsplit(":", 1)[1])


def status(port: int, path: str, headers: list[tuple[str, str]], *, websocket: bool) -> int:
    """Send one raw HTTP/1.1 request to 127.0.0.1:port; return the response's status code."""
    lines = [f"GET {path} HTTP/1.1"] + [f"{k}: {v}" for k, v in headers]
    if websocket:
        key = base64.b64encode(b"urdfdyn-test-key").decode()
        lines += ["Upgrade: websocket", "Connection: Upgrade", f"Sec-WebSocket-Key: {key}",
                  "Sec-WebSocket-Version: 13"]
    else:
        lines += ["Connection: close"]
    request = ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1")
    with socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT) as conn:
        conn.settimeout(TIMEOUT)
        conn.sendall(request)
        data = b""
        while b"\r\n" not in data:
            chunk = conn.recv(4096)
            if not chunk:
                break
            data += chunk
    first = data.split(b"\r\n", 1)[0].decode("latin-1")
    assert first.startswith("HTTP/1.1 "), first
    return int(first.split()[1])


def loopback_hosts(port: int) -> list[str]:
    return [f"127.0.0.1:{port}", f"localhost:{port}", f"LocalHost:{port}", f"[::1]:{port}"]


def evil_hosts(port: int) -> list[str]:
    """What DNS rebinding, proxies and sloppy matchers produce: none is this server."""
    return ["evil.example", f"evil.example:{port}", "127.0.0.1", f"127.0.0.1:{port + 1}",
            "localhost", f"localhost.:{port}", f"127.0.0.1.evil.example:{port}",
            f"user@127.0.0.1:{port}", f"0.0.0.0:{port}", f"127.0.0.2:{port}",
            f"localhost.evil.example:{port}", f"[::ffff:127.0.0.1]:{port}", ""]


def evil_origins(port: int) -> list[str]:
    return ["http://evil.example", f"http://evil.example:{port}", "null",
            f"https://127.0.0.1:{port}", f"http://127.0.0.1:{port + 1}", "http://127.0.0.1",
            f"http://127.0.0.1:{port}.evil.example", f"http://localhost:{port}/",
            f"file://localhost:{port}", f"ws://127.0.0.1:{port}"]


@pytest.mark.parametrize("websocket", [True, False], ids=["websocket", "page"])
def test_loopback_host_and_origin_are_served(viewer, websocket):
    port = port_of(viewer.url)
    path = "/" if websocket else "/static/"
    ok = 101 if websocket else 200   # switching protocols / the page
    for host in loopback_hosts(port):
        assert status(port, path, [("Host", host)], websocket=websocket) == ok, host
        for origin in (f"http://127.0.0.1:{port}", f"http://localhost:{port}"):
            got = status(port, path, [("Host", host), ("Origin", origin)], websocket=websocket)
            assert got == ok, (host, origin)


@pytest.mark.parametrize("websocket", [True, False], ids=["websocket", "page"])
def test_foreign_host_is_refused(viewer, websocket):
    port = port_of(viewer.url)
    path = "/" if websocket else "/static/"
    for host in evil_hosts(port):
        assert status(port, path, [("Host", host)], websocket=websocket) in REFUSED, host
        # a matching Origin does not help: that is exactly the DNS-rebinding request
        got = status(port, path, [("Host", host), ("Origin", f"http://{host}")],
                     websocket=websocket)
        assert got in REFUSED, host
    # no Host at all, and two Host headers, are refused too
    assert status(port, path, [], websocket=websocket) in REFUSED
    two = [("Host", f"127.0.0.1:{port}"), ("Host", "evil.example")]
    assert status(port, path, two, websocket=websocket) in REFUSED


@pytest.mark.parametrize("websocket", [True, False], ids=["websocket", "page"])
def test_foreign_origin_is_refused_even_with_a_loopback_host(viewer, websocket):
    port = port_of(viewer.url)
    path = "/" if websocket else "/static/"
    for origin in evil_origins(port):
        for header in ("Origin", "Sec-WebSocket-Origin"):
            got = status(port, path, [("Host", f"127.0.0.1:{port}"), (header, origin)],
                         websocket=websocket)
            assert got == 403, (header, origin)


def test_refused_websocket_gets_no_scene_and_the_server_keeps_serving(viewer):
    """A refused handshake is answered 403 and closed; the viewer stays up for loopback."""
    port = port_of(viewer.url)
    assert status(port, "/", [("Host", "evil.example")], websocket=True) == 403
    assert viewer.is_running and viewer.error is None
    assert status(port, "/", [("Host", f"localhost:{port}")], websocket=True) == 101


def test_the_rule_names_what_was_wrong():
    """The rule itself (the same source the server runs): reasons say what and the choices."""
    port = 7000
    assert loopback_refusal([f"127.0.0.1:{port}"], [], port) is None
    assert loopback_refusal([f"[::1]:{port}"], [f"http://[::1]:{port}"], port) is None
    why = loopback_refusal(["evil.example"], [], port)
    assert "evil.example" in why and f"localhost:{port}" in why
    why = loopback_refusal([f"localhost:{port}"], ["http://evil.example"], port)
    assert "Origin" in why and f"http://127.0.0.1:{port}" in why
    assert "2 Host headers" in loopback_refusal(["a", "b"], [], port)
    assert "0 Host headers" in loopback_refusal([], [], port)
    for host in evil_hosts(port):
        assert loopback_refusal([host], [], port) is not None, host
    for origin in evil_origins(port):
        assert loopback_refusal([f"127.0.0.1:{port}"], [origin], port) is not None, origin
    # Unicode look-alikes that lower() or IDNA would fold onto loopback names
    for host in (f"\uff11\uff12\uff17.0.0.1:{port}", f"localhost\uff1a{port}"):
        assert loopback_refusal([host], [], port) is not None, host


def test_the_rule_accepts_exactly_the_loopback_names_under_random_edits():
    """Seeded random edits of the accepted Host/Origin values (a character inserted, deleted or
    replaced, a prefix or suffix): an edit is accepted only when it is again an accepted value
    (up to letter case), so a new spelling trick is refused unless it *is* loopback."""
    rng = np.random.default_rng(10)
    port = 7003
    hosts = [f"{name}:{port}" for name in ("127.0.0.1", "localhost", "[::1]")]
    alphabet = list("abcdefghijklmnopqrstuvwxyz0123456789.:[]@/%-_ ")
    alphabet += ["\t", "\u0131", "\uff0e", "\u212a"]   # dotless i, fullwidth dot, Kelvin sign

    def edit(text: str) -> str:
        i = int(rng.integers(0, len(text) + 1))
        c = str(rng.choice(alphabet))
        kind = int(rng.integers(0, 5))
        if kind == 0:
            return text[:i] + c + text[i:]
        if kind == 1 and i < len(text):
            return text[:i] + text[i + 1:]
        if kind == 2 and i < len(text):
            return text[:i] + c + text[i + 1:]
        return c + text if kind == 3 else text + c

    tried = 0
    for _ in range(3000):
        base = hosts[int(rng.integers(0, 3))]
        host = edit(base)
        ok_host = host.isascii() and host.lower() in hosts
        assert (loopback_refusal([host], [], port) is None) == ok_host, repr(host)
        origin = edit("http://" + base)
        ok_origin = origin.isascii() and origin.lower() in ["http://" + h for h in hosts]
        assert (loopback_refusal([base], [origin], port) is None) == ok_origin, repr(origin)
        tried += 1
    assert tried == 3000
