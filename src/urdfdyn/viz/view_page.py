"""``urdfdyn view``: one offline page of a robot with a slider per joint, and its inertia.

The page is meshcat's viewer (as :func:`urdfdyn.viz.export_html` writes it) with the robot at
q = 0 and a panel of sliders. A static page cannot call Python, so forward kinematics runs in
the page: a small JavaScript function over the :class:`~urdfdyn.viz.view_model.ViewModel`
(joint placements, kinds, axes, mimic couplings; each node's placement in its joint's frame)
sets the meshcat transforms whenever a slider moves. With ``inertia=True`` each link with a mass
gets its centre of mass (a sphere), its inertia-equivalent box or ellipsoid (the uniform body
with the link's mass and principal moments, in the principal axes, translucent), and each joint
a triad and an axis arrow; each family is one folder of meshcat's controls tree
(``view/com``, ``view/inertia``, ``view/joint_frames``, ``view/joint_axes``), toggled there.
The lint findings of the robot's URDF (the plausibility estimates among them) are listed in
the page.
"""

from __future__ import annotations

import html as _html
import json
import os

import numpy as np

from .frames import build_frames
from .scene import RecordingWindow, scene_centre, send_scene, static_page
from .view_model import ViewModel, principal_frame, view_model

__all__ = ["build_view_html", "export_view", "INERTIA_SHAPES", "INERTIA_OPACITY"]

INERTIA_SHAPES = ("box", "ellipsoid")
INERTIA_OPACITY = 0.35
"""Opacity of the inertia boxes and ellipsoids: the link stays visible through them."""

_JS = r"""
(function () {
  var VIEW = __VIEW__;
  function mul(a, b) {
    var c = new Array(16);
    for (var i = 0; i < 4; i++) for (var j = 0; j < 4; j++) {
      var s = 0;
      for (var k = 0; k < 4; k++) s += a[4 * i + k] * b[4 * k + j];
      c[4 * i + j] = s;
    }
    return c;
  }
  function motion(kind, u, q) {
    if (kind === "prismatic")
      return [1, 0, 0, u[0] * q, 0, 1, 0, u[1] * q, 0, 0, 1, u[2] * q, 0, 0, 0, 1];
    if (kind !== "revolute") return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
    var c = Math.cos(q), s = Math.sin(q), t = 1 - c, x = u[0], y = u[1], z = u[2];
    return [t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0,
            t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0,
            t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0, 0, 0, 0, 1];
  }
  // world pose (row-major 4x4) of every node for the slider values q
  function fk(q) {
    var oMi = [], out = {};
    VIEW.joints.forEach(function (j) {
      var v = 0;
      if (j.slider !== null) v = q[j.slider];
      else if (j.mimic) v = j.mimic[1] * q[j.mimic[0]] + j.mimic[2];
      var parent = j.parent < 0 ? motion("fixed") : oMi[j.parent];
      oMi.push(mul(mul(parent, j.placement), motion(j.kind, j.axis, v)));
    });
    VIEW.nodes.forEach(function (n) {
      out[n.path] = n.joint < 0 ? n.placement : mul(oMi[n.joint], n.placement);
    });
    return out;
  }
  function inputs() { return document.querySelectorAll("#urdfdyn-sliders input"); }
  function values() {
    return Array.prototype.map.call(inputs(), function (e) { return e.valueAsNumber; });
  }
  function apply(q) {
    var poses = fk(q);
    Object.keys(poses).forEach(function (path) {
      var m = poses[path], col = [];
      for (var j = 0; j < 4; j++) for (var i = 0; i < 4; i++) col.push(m[4 * i + j]);
      viewer.scene_tree.find(path.split("/").filter(function (s) { return s; }))
        .set_transform(col);
    });
    viewer.set_dirty();
    Array.prototype.forEach.call(inputs(), function (e, k) {
      e.nextSibling.textContent = q[k].toFixed(3) + " " + VIEW.sliders[k].unit;
    });
  }
  window.urdfdynView = {model: VIEW, fk: fk, apply: apply, values: values,
                        update: function () { apply(values()); }};
  document.addEventListener("DOMContentLoaded", function () {
    var box = document.getElementById("urdfdyn-sliders");
    VIEW.sliders.forEach(function (s, k) {
      var row = document.createElement("div"), label = document.createElement("label");
      var input = document.createElement("input"), shown = document.createElement("span");
      label.textContent = s.name;
      input.type = "range"; input.min = s.lower; input.max = s.upper;
      input.step = (s.upper - s.lower) / 2000; input.value = s.value;
      input.setAttribute("data-joint", s.name);
      input.addEventListener("input", window.urdfdynView.update);
      row.appendChild(label); row.appendChild(input); row.appendChild(shown);
      box.appendChild(row);
    });
    var zero = document.getElementById("urdfdyn-zero");
    zero.addEventListener("click", function () {
      Array.prototype.forEach.call(inputs(), function (e, k) { e.value = VIEW.sliders[k].value; });
      window.urdfdynView.update();
    });
    window.urdfdynView.update();
  });
})();
"""

_STYLE = """<style>
#urdfdyn-sliders-panel {position:fixed;left:10px;bottom:10px;z-index:10;max-height:45vh;
  overflow-y:auto;background:rgba(255,255,255,0.88);padding:6px 10px;border-radius:4px;
  font:12px/1.5 sans-serif;color:#222}
#urdfdyn-sliders div {display:flex;align-items:center;gap:6px}
#urdfdyn-sliders label {width:11em;overflow:hidden;text-overflow:ellipsis;white-space:nowrap}
#urdfdyn-sliders input {width:14em}
#urdfdyn-findings {position:fixed;left:10px;top:10px;z-index:10;max-width:45vw;max-height:40vh;
  overflow-y:auto;background:rgba(255,255,255,0.88);padding:6px 10px;border-radius:4px;
  font:12px/1.4 sans-serif;color:#222}
#urdfdyn-findings li {margin-bottom:3px}
</style>"""


def _findings_html(robot, report, held) -> str:
    esc = _html.escape
    shown = [f for f in report.findings if f.severity in ("error", "warning")]
    items = "".join(f'<li class="urdfdyn-finding" data-code="{esc(f.code)}"><b>{esc(f.severity)} '
                    f'{esc(f.code)}</b>{" (" + esc(f.where()) + ")" if f.where() else ""}: '
                    f"{esc(f.message)}</li>" for f in shown)
    note = (f"<div>held at their neutral pose (no slider): {esc(', '.join(held))}</div>"
            if held else "")
    return (f'<details id="urdfdyn-findings" open><summary><b>{esc(robot.name)}</b>: '
            f"{robot.nv} DOF, total mass {report.total_mass:.4g} kg · lint (urdfdyn inspect): "
            f"{len(report.errors)} errors, {len(report.warnings)} warnings; the plausibility "
            f"ones are estimates from the geometry</summary>{note}<ul>{items}</ul></details>")


def _send_inertia(vis, view: ViewModel, links, shape: str, size: float) -> None:
    """Objects of the COM spheres, inertia boxes/ellipsoids, joint triads and axes."""
    import meshcat.geometry as mg

    from ..lint.plausibility_geometry import equivalent_box, equivalent_ellipsoid

    rows = {row["name"]: row for row in links}
    axis_length, radius = 2.0 * size, 0.06 * size
    for node in view.nodes:
        if node.what == "com":
            vis[node.path].set_object(mg.Sphere(0.12 * size),
                                      mg.MeshLambertMaterial(color=0x111111))
        elif node.what == "inertia":
            row = rows[node.name]
            moments = principal_frame(row["inertia"])[0]
            if shape == "box":
                geometry = mg.Box(list(np.maximum(equivalent_box(row["mass"], moments), 1e-4)))
            else:
                geometry = mg.Ellipsoid(list(np.maximum(
                    equivalent_ellipsoid(row["mass"], moments), 1e-4)))
            vis[node.path + "/shape"].set_object(geometry, mg.MeshLambertMaterial(
                color=0xffb000, opacity=INERTIA_OPACITY, transparent=True))
        elif node.what == "joint_frames":
            vis[node.path].set_object(mg.triad(axis_length * 0.75))
        elif node.what == "joint_axes":
            axis = view.joints[node.joint].axis
            turn = _y_to(axis)
            shaft, tip = np.eye(4), np.eye(4)
            shaft[:3, :3] = tip[:3, :3] = turn
            shaft[:3, 3], tip[:3, 3] = axis * axis_length / 2, axis * (axis_length + radius * 2)
            material = mg.MeshLambertMaterial(color=0xd4a000)
            vis[node.path + "/shaft"].set_object(mg.Cylinder(axis_length, radius), material)
            vis[node.path + "/shaft"].set_transform(shaft)
            vis[node.path + "/tip"].set_object(mg.Cylinder(radius * 4, radiusTop=0.0,
                                                           radiusBottom=radius * 2.5), material)
            vis[node.path + "/tip"].set_transform(tip)


def _y_to(axis) -> np.ndarray:
    """A rotation (3, 3) taking +y (meshcat's cylinder axis) to the unit vector ``axis``."""
    y, a = np.array([0.0, 1.0, 0.0]), np.asarray(axis, float)
    v, c = np.cross(y, a), float(y @ a)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1 + c)


def build_view_html(robot, *, inertia: bool = False, shape: str = "box",
                    title: str | None = None, report=None) -> str:
    """The HTML document of the view page (see :func:`export_view`)."""
    import meshcat

    from ..errors import InvalidInput
    from ..lint.inspect import lint_urdf

    if shape not in INERTIA_SHAPES:
        raise InvalidInput(f"inertia shape must be one of {', '.join(INERTIA_SHAPES)}, "
                           f"got {shape!r}")
    if robot.visual_model is None:
        raise InvalidInput(f"{robot.name} was loaded without geometry (geometry=False): "
                           "nothing to draw; load it with its geometry")
    if report is None:
        report = lint_urdf(robot.urdf, package_dirs=robot.package_dirs, parsers=False,
                           floating_base=robot.floating_base, mimic=robot.mimic)
    still = (np.array([0.0, 1.0]), np.zeros((2, robot.nv)))
    frames = build_frames(robot, {"view": still}, fps=1.0)
    links = [row for row in report.links if row["has_inertial"] and row["mass"] > 0]
    view = view_model(robot, frames.node_paths, frames.node_geometry,
                      links=links if inertia else (), frames=inertia)
    # frame 0 must be the sliders' start (0, or a limit when 0 is outside)
    if np.any(view.values() != 0):
        angles = np.zeros(robot.nv)
        for slider, value in zip(view.sliders, view.values(), strict=True):
            angles[robot.dof_names.index(slider.name)] = value
        frames = build_frames(robot, {"view": (still[0], np.vstack([angles, angles]))}, fps=1.0)
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    send_scene(vis, robot, frames, traces=False)
    if inertia:
        size = max(0.04 * scene_centre(frames, robot)[1], 0.005)
        _send_inertia(vis, view, links, shape, size)
    text = json.dumps(view.to_dict()).replace("</", "<\\/")
    panel = ('<div id="urdfdyn-sliders-panel"><b>joints</b> <button id="urdfdyn-zero">'
             'reset</button><div id="urdfdyn-sliders"></div></div>')
    overlay = (_STYLE + _findings_html(robot, report, view.held) + panel
               + "<script>" + _JS.replace("__VIEW__", text) + "</script>")
    return static_page(window.commands, title=title or f"{robot.name}: urdfdyn view",
                       overlay=overlay)


def export_view(robot, path, *, inertia: bool = False, shape: str = "box",
                title: str | None = None, report=None) -> str:
    """Write the view page of ``robot`` as one self-contained, offline HTML file.

    Args:
        robot: a :class:`urdfdyn.Robot` loaded with its geometry.
        path: output file; written atomically.
        inertia: also draw each link's centre of mass and inertia-equivalent body, and each
            joint's frame and axis (see the module).
        shape: ``"box"`` or ``"ellipsoid"``: the inertia-equivalent body drawn.
        title: the page title.
        report: the robot's :class:`~urdfdyn.lint.findings.InspectReport` (default: linted
            here, mesh files and plausibility estimates included).

    Returns:
        ``path`` as a string.

    Raises:
        InvalidInput: a robot without visual geometry, a bad ``shape``, or a size beyond what
            meshcat's float32 numbers hold. InvalidUrdf: a mesh file is missing.
    """
    from .._util.files import atomic_write_text

    text = build_view_html(robot, inertia=inertia, shape=shape, title=title, report=report)
    path = os.fspath(path)
    atomic_write_text(path, text)
    return path
