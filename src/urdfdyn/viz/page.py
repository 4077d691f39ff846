"""Recorded meshcat commands -> one offline HTML page, each distinct mesh file stored once.

:class:`RecordingWindow` stands in for meshcat's ``ViewerWindow``: ``meshcat.Visualizer`` sends its
commands to it, packed as meshcat's server would send them (msgpack). :func:`static_page` packs
them into one HTML document with meshcat's own ``main.min.js`` inlined.

Shared meshes: a ``set_object`` of a mesh file carries the file's bytes inline (meshcat's
``_meshfile`` geometry), so an overlay of four runs of one robot would carry every mesh four
times. The recorder notes where each mesh's packed bytes lie in a command
(:class:`PackedCommand`); the page stores each distinct blob once, in a table keyed by its
SHA-256, and each such command as pieces (its bytes before the mesh, the table key, its bytes
after). The page's script splices the bytes back before meshcat's ``handle_command_bytearray``,
so meshcat receives byte for byte the command it would have received; only the file is smaller.
"""

from __future__ import annotations

import base64
import hashlib
import html as _html
import json
import os

from ..errors import InvalidInput
from .frames import FLOAT32_MAX

__all__ = ["RecordingWindow", "PackedCommand", "static_page", "SHARED_MIN_BYTES", "page_parts",
           "runner_script"]

SHARED_MIN_BYTES = 256
"""Mesh blobs (packed) of at least this many bytes go to the page's shared table; smaller ones
stay inline (a table entry and its key cost ~60 bytes)."""

MESH_TYPES = ("_meshfile", "_meshfile_geometry")
"""meshcat's geometry types that carry a mesh file's bytes in ``data``."""


class PackedCommand(bytes):
    """A packed meshcat command (it *is* the full ``bytes``) that knows where its mesh files lie.

    Attributes:
        meshes: ``(start, end)`` byte offsets of each mesh blob (its msgpack header and payload),
            increasing and disjoint.
    """

    meshes: tuple = ()


def _mesh_spans(lowered: dict, packed: bytes) -> tuple:
    """Byte spans of the mesh-file blobs of a lowered ``set_object`` inside its packed bytes."""
    import umsgpack

    obj = lowered.get("object") if lowered.get("type") == "set_object" else None
    geometries = obj.get("geometries", []) if isinstance(obj, dict) else []
    spans, start = [], 0
    for geometry in geometries:
        if not isinstance(geometry, dict) or geometry.get("type") not in MESH_TYPES:
            continue
        blob = umsgpack.packb(geometry.get("data"))
        if len(blob) < SHARED_MIN_BYTES:
            continue
        at = packed.find(blob, start)
        # the blob is kilobytes of file content: a second occurrence would make the split
        # ambiguous, and then the command simply stays inline
        if at < 0 or packed.find(blob, at + 1) >= 0:
            continue
        spans.append((at, at + len(blob)))
        start = at + len(blob)
    return tuple(spans)


class RecordingWindow:
    """A meshcat ``ViewerWindow`` without a server: records the packed commands in order.

    Attributes:
        commands: the packed commands (:class:`PackedCommand`, which are ``bytes``), in order.
    """

    def __init__(self):
        self.commands: list[bytes] = []

    def send(self, command) -> None:
        """Record a meshcat command, packed as meshcat's server would send it.

        Raises:
            InvalidInput: a number beyond float32's range (naming the meshcat path: the run and
                geometry); poses are checked earlier by :func:`~urdfdyn.viz.frames.check_float32`.
        """
        import umsgpack
        lowered = command.lower()
        # float32 is what three.js uses anyway; halves the animation's size.
        try:
            packed = PackedCommand(umsgpack.packb(lowered, force_float_precision="single"))
        except OverflowError:   # struct.pack("f", 1e39)
            path = getattr(command, "path", None)
            where = path.lower() if path is not None else "the scene"   # meshcat Path
            raise InvalidInput(f"meshcat node {where}: a size or position "
                               f"beyond the {FLOAT32_MAX:.3g} the viewer's float32 numbers "
                               "hold (a mesh scale, a primitive's size or the camera distance); "
                               "fix the URDF's numbers") from None
        packed.meshes = _mesh_spans(lowered, packed)
        self.commands.append(packed)

    def get_scene(self) -> str:
        """The recorded commands as a self-contained HTML page."""
        return static_page(self.commands)

    def __repr__(self) -> str:
        return f"<RecordingWindow: {len(self.commands)} commands>"


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")


def page_parts(commands, *, share_meshes: bool = True) -> tuple:
    """(mesh table {key: base64 blob}, commands as base64 strings or piece lists).

    A command with shared meshes becomes ``[bytes, key, bytes, key, ..., bytes]``: even entries
    are base64 bytes, odd entries keys of the table. Plain ``bytes`` commands (or
    ``share_meshes=False``) stay one base64 string each.
    """
    table: dict[str, str] = {}
    out: list = []
    for command in commands:
        spans = getattr(command, "meshes", ()) if share_meshes else ()
        if not spans:
            out.append(_b64(bytes(command)))
            continue
        pieces, last = [], 0
        for start, end in spans:
            blob = bytes(command[start:end])
            key = hashlib.sha256(blob).hexdigest()[:24]
            table.setdefault(key, _b64(blob))
            pieces += [_b64(bytes(command[last:start])), key]
            last = end
        pieces.append(_b64(bytes(command[last:])))
        out.append(pieces)
    return table, out


_RUNNER = """var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {
  var meshes = %s;
  var commands = %s;
  function decode(text) {
    var raw = atob(text), bytes = new Uint8Array(raw.length);
    for (var j = 0; j < raw.length; j++) bytes[j] = raw.charCodeAt(j);
    return bytes;
  }
  var blobs = {};   // each shared mesh decoded once
  for (var i = 0; i < commands.length; i++) {
    var command = commands[i];
    if (typeof command === "string") {
      viewer.handle_command_bytearray(decode(command));
      continue;
    }
    var parts = [], size = 0;
    for (var k = 0; k < command.length; k++) {
      var part;
      if (k %% 2) {
        if (!(command[k] in blobs)) blobs[command[k]] = decode(meshes[command[k]]);
        part = blobs[command[k]];
      } else {
        part = decode(command[k]);
      }
      parts.push(part);
      size += part.length;
    }
    var whole = new Uint8Array(size), at = 0;
    for (var p = 0; p < parts.length; p++) { whole.set(parts[p], at); at += parts[p].length; }
    viewer.handle_command_bytearray(whole);
  }
})();"""


def runner_script(commands, *, share_meshes: bool = True) -> str:
    """The page script that creates ``viewer`` in ``#meshcat-pane`` and runs ``commands``.

    Each distinct mesh file is stored once (see :func:`page_parts`); the script rebuilds every
    command's exact bytes before meshcat's ``handle_command_bytearray``.
    """
    table, packed = page_parts(commands, share_meshes=share_meshes)
    return _RUNNER % (json.dumps(table, indent=0), json.dumps(packed, indent=0))


def static_page(commands, *, title: str = "MeshCat", overlay: str = "",
                share_meshes: bool = True) -> str:
    """One self-contained HTML document: meshcat's ``main.min.js`` inlined, then the commands.

    Args:
        commands: packed meshcat commands (``bytes``; a :class:`PackedCommand` from
            :class:`RecordingWindow` has its mesh files stored once in the page).
        title: the page's ``<title>``.
        overlay: HTML put before meshcat's pane (e.g. the legend).
        share_meshes: store each distinct mesh file once (``False``: every command inline, as
            meshcat's own static page does).
    """
    from meshcat.servers.zmqserver import VIEWER_ROOT

    with open(os.path.join(VIEWER_ROOT, "main.min.js"), encoding="utf-8") as handle:
        script = handle.read().replace("</script", "<\\/script")
    runner = runner_script(commands, share_meshes=share_meshes)
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{_html.escape(title)}</title>
<style>body {{margin: 0;}} #meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}</style>
</head>
<body>
{overlay}
<div id="meshcat-pane"></div>
<script>
{script}
</script>
<script>
{runner}
</script>
</body>
</html>
"""
