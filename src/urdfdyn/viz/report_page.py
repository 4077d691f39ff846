"""The lab report: one offline HTML file with the playback, synchronised plots, audits and tables.

:func:`build_report` lays out, left, meshcat's viewer playing the runs overlaid (one colour per run,
as ``playback.html``), and right, the plots of :mod:`.report_plots` (inline SVG) with a cursor
at the playback time, then the audits, the crosscheck table and the runs' metadata
(:mod:`.report_tables`). Clicking or dragging on a plot pauses the animation and seeks it to the
time under the pointer, so the robot moves with the cursor; the button under the viewer plays
and pauses. Everything is inlined (meshcat's JavaScript, the meshes, the SVG): the page makes no
network request.
"""

from __future__ import annotations

import html
import json
import os

from .frames import MAX_FRAMES, build_frames
from .page import runner_script
from .report_plots import report_figure
from .report_tables import audits_html, check_html, metadata_html
from .scene import RUN_COLOURS, RecordingWindow, send_animation, send_scene

__all__ = ["build_report", "write_report"]

_STYLE = """
body {margin: 0; font: 13px/1.45 sans-serif; color: #222; background: #fff;}
#urdfdyn-report {display: flex; align-items: flex-start;}
#urdfdyn-view {position: sticky; top: 0; width: 42vw; height: 100vh; flex: none;}
#meshcat-pane {width: 100%; height: 100%; overflow: hidden;}
#urdfdyn-bar {position: absolute; left: 8px; bottom: 8px; z-index: 10; background:
  rgba(255,255,255,0.85); padding: 4px 8px; border-radius: 4px; font-size: 13px;}
#urdfdyn-bar button {font-size: 12px; margin-right: 6px;}
#urdfdyn-side {flex: 1; min-width: 0; padding: 6px 16px 40px;}
#urdfdyn-plots svg {width: 100%; height: auto; cursor: crosshair; touch-action: none;
  user-select: none;}
h1 {font-size: 19px; margin: 6px 0;} h2 {font-size: 16px; margin: 18px 0 6px;
  border-bottom: 1px solid #ddd;} h3 {font-size: 14px; margin: 10px 0 4px;}
table {border-collapse: collapse; margin: 4px 0 8px; font-size: 12px;}
th, td {border: 1px solid #ddd; padding: 2px 6px; text-align: left;}
th {background: #f4f4f4;} td code {font-size: 11px;}
.ok {color: #1a7f37; font-weight: bold;} .bad {color: #c62828; font-weight: bold;}
.warning {color: #8a5a00;} .note, .src, .hint {color: #666;}
.swatch {display: inline-block; width: 11px; height: 11px; margin-right: 6px;
  border-radius: 2px; vertical-align: -1px;}
"""

_SCRIPT = """
(function () {
  var NS = "http://www.w3.org/2000/svg";
  var map = JSON.parse(document.getElementById("urdfdyn-plot-map").textContent);
  var svg = document.querySelector("#urdfdyn-plots svg");
  var readout = document.getElementById("urdfdyn-time");
  var button = document.getElementById("urdfdyn-play");
  var pane = document.getElementById("meshcat-pane");
  var resize = viewer.set_3d_pane_size.bind(viewer);
  viewer.set_3d_pane_size = function (w, h) {   // meshcat sizes to the window's height
    resize(w === undefined ? pane.offsetWidth : w, h === undefined ? pane.offsetHeight : h);
  };
  viewer.set_3d_pane_size();
  var cursors = map.boxes.map(function (b) {
    var line = document.createElementNS(NS, "line");
    line.setAttribute("class", "urdfdyn-cursor");
    line.setAttribute("y1", b[1]); line.setAttribute("y2", b[3]);
    line.setAttribute("stroke", "#000"); line.setAttribute("stroke-width", "1.2");
    line.setAttribute("pointer-events", "none");
    svg.appendChild(line);
    return line;
  });
  function xOf(i, t) {
    var b = map.boxes[i];
    return b[0] + (t - map.t0) / (map.t1 - map.t0) * (b[2] - b[0]);
  }
  function timeAt(i, x) {
    var b = map.boxes[i], u = (x - b[0]) / (b[2] - b[0]);
    return map.t0 + Math.max(0, Math.min(1, u)) * (map.t1 - map.t0);
  }
  function now() {
    var t = 0, a = viewer.animator.actions;
    for (var k = 0; k < a.length; k++) t = Math.max(t, a[k].time);
    return t;
  }
  function draw(t) {
    for (var i = 0; i < cursors.length; i++) {
      var x = xOf(i, Math.min(t, map.t1));
      cursors[i].setAttribute("x1", x); cursors[i].setAttribute("x2", x);
    }
    readout.textContent = "t = " + t.toFixed(3) + " s";
    button.textContent = viewer.animator.playing ? "pause" : "play";
  }
  var shown = null, playing = null;
  function tick() {
    var t = now();
    if (t !== shown || viewer.animator.playing !== playing) {
      draw(t); shown = t; playing = viewer.animator.playing;
    }
    requestAnimationFrame(tick);
  }
  function point(evt) {
    var p = svg.createSVGPoint();
    p.x = evt.clientX; p.y = evt.clientY;
    return p.matrixTransform(svg.getScreenCTM().inverse());
  }
  function hit(p) {
    for (var i = 0; i < map.boxes.length; i++) {
      var b = map.boxes[i];
      if (p.x >= b[0] && p.x <= b[2] && p.y >= b[1] && p.y <= b[3]) return i;
    }
    return -1;
  }
  function seekTo(t) {
    viewer.animator.pause();
    viewer.animator.seek(t);
    viewer.animator.display_progress(now());
    draw(now());
  }
  var dragging = -1;
  svg.addEventListener("pointerdown", function (e) {
    var p = point(e), i = hit(p);
    if (i < 0) return;
    dragging = i;
    svg.setPointerCapture(e.pointerId);
    seekTo(timeAt(i, p.x));
    e.preventDefault();
  });
  svg.addEventListener("pointermove", function (e) {
    if (dragging >= 0) seekTo(timeAt(dragging, point(e).x));
  });
  function release() { dragging = -1; }
  svg.addEventListener("pointerup", release);
  svg.addEventListener("pointercancel", release);
  button.addEventListener("click", function () {
    if (viewer.animator.playing) viewer.animator.pause(); else viewer.animator.play();
  });
  window.urdfdynReport = {map: map, xOf: xOf, timeAt: timeAt, seek: seekTo, time: now};
  requestAnimationFrame(tick);
})();
"""


def _meshcat_script() -> str:
    from meshcat.servers.zmqserver import VIEWER_ROOT

    with open(os.path.join(VIEWER_ROOT, "main.min.js"), encoding="utf-8") as handle:
        return handle.read().replace("</script", "<\\/script")


def _commands(robot, frames) -> list:
    import meshcat

    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    send_scene(vis, robot, frames, robot_visible=True, traces=True)
    send_animation(vis, frames, play=True, loop=True)
    return window.commands


def _describe(traj) -> str:
    meta = traj.metadata or {}
    parts = [str(meta[k]) for k in ("controller", "integrator") if meta.get(k)]
    if meta.get("dt"):
        parts.append(f"dt {float(meta['dt']):g} s")
    parts.append(f"{float(traj.t[-1] - traj.t[0]):.2f} s")
    return ", ".join(parts)


def _header(robot, runs: dict, colours: dict, title: str, frames) -> str:
    esc = html.escape
    items = "".join(f'<li><span class="swatch" style="background:{colours[name]}"></span>'
                    f"<b>{esc(name)}</b> {esc(_describe(traj))}</li>"
                    for name, traj in runs.items())
    from .. import __version__
    return (f"<h1>{esc(title)}</h1><p>robot <b>{esc(robot.name)}</b> ({robot.nv} joints), "
            f"{len(runs)} run{'s' if len(runs) != 1 else ''}, playback {frames.duration:.2f} s at "
            f"{frames.fps:g} fps, trace: {esc(frames.ee_frame)}; urdfdyn {esc(__version__)}</p>"
            f'<ul style="list-style:none;padding-left:0;margin:4px 0">{items}</ul>')


def build_report(robot, runs: dict, *, check: dict | None = None, check_source: str = "",
                 files: dict | None = None, fps: float = 30.0, title: str | None = None,
                 ee_frame: str | None = None, max_frames: int = MAX_FRAMES) -> str:
    """The lab report of ``runs`` as one HTML document (see the module docstring).

    Args:
        robot: the :class:`urdfdyn.Robot` the runs were simulated with.
        runs: ``{name: Trajectory}``, at least one, of that robot (legend order).
        check: a crosscheck report's JSON (:func:`~urdfdyn.viz.report_tables.read_check_json`).
        check_source: where ``check`` came from (shown next to its verdict).
        files: ``{name: file}`` the runs were read from (shown in the metadata table).
        fps: playback frame rate [1/s].
        title: the report's heading (default ``"<robot>: lab report"``).
        ee_frame: frame whose path is traced.
        max_frames: most frames of the playback (see :func:`~urdfdyn.viz.frames.build_frames`).

    Raises:
        InvalidInput: as :func:`~urdfdyn.viz.frames.build_frames` and
            :func:`~urdfdyn.viz.scene.send_scene`.
    """
    esc = html.escape
    frames = build_frames(robot, runs, fps, ee_frame=ee_frame, max_frames=max_frames)
    colours = {name: RUN_COLOURS[i % len(RUN_COLOURS)] for i, name in enumerate(runs)}
    if len(runs) == 1:   # the playback keeps the URDF's colours and traces in orange
        from .scene import SINGLE_TRACE
        colours = {name: SINGLE_TRACE for name in runs}
    commands = _commands(robot, frames)
    svg, plot_map = report_figure(runs, colours)
    heading = title or f"{robot.name}: lab report"
    runner = runner_script(commands)   # each mesh file once, however many runs
    sections = [_header(robot, runs, colours, heading, frames),
                '<h2>Plots</h2><p class="hint">click or drag on a plot to move the robot to '
                "that time; the black line is the playback time</p>",
                f'<div id="urdfdyn-plots">{svg}</div>',
                f'<section id="urdfdyn-audits">{audits_html(runs, colours)}</section>']
    if check is not None:
        sections.append(f'<section id="urdfdyn-check">{check_html(check, check_source)}'
                        "</section>")
    sections.append(f'<section id="urdfdyn-meta">{metadata_html(runs, colours, files)}'
                    "</section>")
    plot_json = json.dumps(plot_map.to_dict()).replace("</", "<\\/")
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{esc(heading)}</title>
<style>{_STYLE}</style>
</head>
<body>
<div id="urdfdyn-report">
<div id="urdfdyn-view"><div id="meshcat-pane"></div>
<div id="urdfdyn-bar"><button id="urdfdyn-play" type="button">pause</button>
<span id="urdfdyn-time">t = 0.000 s</span></div></div>
<div id="urdfdyn-side">
{chr(10).join(sections)}
</div>
</div>
<script type="application/json" id="urdfdyn-plot-map">{plot_json}</script>
<script>
{_meshcat_script()}
</script>
<script>
{runner}
</script>
<script>{_SCRIPT}</script>
</body>
</html>
"""


def write_report(robot, runs: dict, path: str | os.PathLike, **options) -> str:
    """Write :func:`build_report` ``(robot, runs, **options)`` to ``path`` atomically.

    Returns:
        ``path`` as a string.
    """
    from .._util.files import atomic_write_text

    text = build_report(robot, runs, **options)
    path = os.fspath(path)
    atomic_write_text(path, text)
    return path
