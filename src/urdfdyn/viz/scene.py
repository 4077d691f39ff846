"""Frames -> meshcat commands: geometry, materials, animation, camera, and the static HTML page.

Scene layout (every path under ``/urdfdyn``, which is shifted so the robot sits at the origin the
camera looks at; meshcat 0.3.2's orbit controls always look at the world origin)::

    /urdfdyn/<run>/robot/<geometry>          animated: the rigid pose oMg of Frames.transforms
    /urdfdyn/<run>/robot/<geometry>/shape    the meshcat object; static transform = mesh scale
                                             (or the cylinder axis fix z -> meshcat's y)
    /urdfdyn/<run>/trace                     end-effector path (a line)

:class:`RecordingWindow` and :func:`static_page` (re-exported here) live in
:mod:`urdfdyn.viz.page`: the offline page, with each distinct mesh file stored once however many
runs draw it.
"""

from __future__ import annotations

import html as _html
import math
import os

import numpy as np

from ..errors import InvalidInput, InvalidUrdf
from .frames import ROOT, Frames, _node_name, check_float32
from .page import RecordingWindow, static_page

__all__ = ["RecordingWindow", "geometry_object", "RUN_COLOURS", "send_scene", "send_animation",
           "camera_pose", "legend_html", "static_page"]

RUN_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf", "#e377c2",
               "#8c564b"]
"""Overlay colours, one per run (matplotlib's tab10 order)."""

OVERLAY_OPACITY = 0.55
"""Opacity of every run after the first when several are overlaid."""

_CYLINDER_FIX = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
"""meshcat/three.js cylinders run along y; coal/URDF cylinders along z."""

MESH_FORMATS = (".stl", ".dae", ".obj")


def _hex_to_int(colour: str) -> int:
    return int(colour.lstrip("#"), 16)


def _rgb_int(rgba) -> int:
    r, g, b = (min(255, max(0, int(round(float(c) * 255)))) for c in rgba[:3])
    return (r << 16) + (g << 8) + b


def _mesh_geometry(path: str, ext: str, name: str):
    """The meshcat geometry of the mesh file ``path`` (``ext`` one of :data:`MESH_FORMATS`).

    The file is read once, as a regular file (a FIFO or device swapped in since the robot was
    loaded is refused, never blocks); text formats keep undecodable bytes as U+FFFD.
    """
    import meshcat.geometry as mg
    import umsgpack

    from .._util.inputs import read_regular

    if not os.path.exists(path):
        raise InvalidUrdf(f"mesh file not found: {path} (visual {name!r}); check the "
                          "filename or the package:// folders (package_dirs)")
    data = read_regular(path, what=f"a mesh file (visual {name!r})", error=InvalidUrdf)
    if ext == ".stl":   # as meshcat's StlMeshGeometry.from_file: raw bytes as a uint8 array
        _, extcode = mg.threejs_type(np.uint8)
        return mg.MeshGeometry(umsgpack.Ext(extcode, data), "stl")
    return mg.MeshGeometry(data.decode("utf-8", errors="replace"), ext[1:])


def geometry_object(geom):
    """A Pinocchio ``GeometryObject`` -> (meshcat geometry, static 4×4 intrinsic transform).

    Raises:
        InvalidUrdf: a mesh file that does not exist (the message names it) or an unknown format.
        InvalidInput: a geometry type meshcat cannot draw.
    """
    import meshcat.geometry as mg

    path = geom.meshPath or ""
    ext = os.path.splitext(path)[1].lower()
    scale = np.diag([*np.asarray(geom.meshScale, float).ravel()[:3], 1.0])
    if ext in MESH_FORMATS:
        return _mesh_geometry(path, ext, geom.name), scale
    if ext and "/" in path.replace("\\", "/"):
        raise InvalidUrdf(f"mesh format {ext!r} not supported by the viewer: {path} "
                          f"(visual {geom.name!r}); use one of {', '.join(MESH_FORMATS)}")
    shape = geom.geometry
    kind = type(shape).__name__
    if kind == "Box":
        return mg.Box(list(2.0 * np.asarray(shape.halfSide, float))), np.eye(4)
    if kind == "Sphere":
        return mg.Sphere(float(shape.radius)), np.eye(4)
    if kind == "Ellipsoid":
        return mg.Ellipsoid(list(np.asarray(shape.radii, float))), np.eye(4)
    if kind in ("Cylinder", "Capsule"):  # a capsule is drawn as its cylinder
        return mg.Cylinder(2.0 * float(shape.halfLength), float(shape.radius)), _CYLINDER_FIX
    if kind == "Cone":
        return (mg.Cylinder(2.0 * float(shape.halfLength), radiusTop=0.0,
                            radiusBottom=float(shape.radius)), _CYLINDER_FIX)
    raise InvalidInput(f"visual {geom.name!r}: geometry type {kind} cannot be drawn "
                       "(supported: box, sphere, cylinder, capsule, cone, ellipsoid, "
                       "STL/DAE/OBJ meshes)")


def run_style(frames: Frames, run_index: int) -> tuple:
    """(colour '#rrggbb' or None for the URDF's own colours, opacity) of a run."""
    if len(frames.runs) == 1:
        return None, 1.0
    return RUN_COLOURS[run_index % len(RUN_COLOURS)], 1.0 if run_index == 0 else OVERLAY_OPACITY


SINGLE_TRACE = "#ff7f0e"
"""Trace colour of a single run (its robot keeps the URDF's colours): orange on meshcat's blue."""


def trace_colour(frames: Frames, run_index: int) -> str:
    if len(frames.runs) == 1:
        return SINGLE_TRACE
    return RUN_COLOURS[run_index % len(RUN_COLOURS)]


def _geometry_bounds(robot, frames: Frames):
    """Per node: its geometry's local bounding-box centre [m] (N, 3) and radius [m] (N,).

    Mesh scale included (coal's local AABB of the shape or mesh).
    """
    objects = list(robot.visual_model.geometryObjects)
    centres, radii = [], []
    for g in frames.node_geometry:
        obj = objects[int(g)]
        scale = np.asarray(getattr(obj, "meshScale", np.ones(3)), dtype=float)
        try:
            obj.geometry.computeLocalAABB()
            centre = np.asarray(obj.geometry.aabb_center, dtype=float) * scale
            radius = float(obj.geometry.aabb_radius) * float(np.max(np.abs(scale)))
        except (AttributeError, RuntimeError):   # a shape coal cannot bound: its origin only
            centre, radius = np.zeros(3), 0.0
        centres.append(centre)
        radii.append(radius if np.isfinite(radius) else 0.0)
    return np.array(centres).reshape(-1, 3), np.array(radii)


def scene_centre(frames: Frames, robot=None) -> tuple:
    """(centre [m] (3,), radius [m]): a sphere around everything the playback shows.

    It bounds every node of every frame (with its geometry's extent when ``robot`` is given, so
    meshes are not clipped), every trace point and the world origin (where the base usually is).
    """
    nodes = frames.transforms[:, :, :3, 3].reshape(-1, 3)
    pieces = [nodes, frames.traces.reshape(-1, 3), np.zeros((1, 3))]
    if robot is not None and frames.transforms.shape[1]:
        local, radius = _geometry_bounds(robot, frames)
        R, t = frames.transforms[:, :, :3, :3], frames.transforms[:, :, :3, 3]
        world = np.einsum("fnij,nj->fni", R, local) + t            # (F, N, 3)
        pieces += [(world - radius[:, None]).reshape(-1, 3),
                   (world + radius[:, None]).reshape(-1, 3)]
    points = np.concatenate(pieces)
    low, high = points.min(axis=0), points.max(axis=0)
    centre = (low + high) / 2
    radius = max(float(np.linalg.norm(high - low)) / 2, 0.2)
    return centre, radius


def camera_pose(frames: Frames, fov_deg: float = 75.0, robot=None) -> tuple:
    """(scene shift [m] (3,), camera offset [m] (3,) from the look-at point, in world axes).

    Planar scenes (thin along y, like urdfdyn's x–z arms) are viewed from −y; others obliquely.
    The distance fits the bounding sphere in meshcat's 75° vertical field of view (15 % margin).
    """
    centre, radius = scene_centre(frames, robot)
    points = frames.transforms[:, :, :3, 3].reshape(-1, 3)
    extent = points.max(axis=0) - points.min(axis=0)
    if extent[1] < 0.05 * max(extent[0], extent[2], 1e-9):
        direction = np.array([0.0, -1.0, 0.25])
    else:
        direction = np.array([1.0, -1.4, 0.7])
    direction /= np.linalg.norm(direction)
    distance = 1.15 * radius / math.tan(math.radians(fov_deg) / 2) + 0.1
    return -centre, direction * distance


def send_scene(vis, robot, frames: Frames, *, robot_visible: bool = True,
               traces: bool = True) -> None:
    """Send objects, materials, the initial pose, traces and the camera to a meshcat Visualizer."""
    import meshcat.geometry as mg
    import meshcat.transformations as tf

    if robot.visual_model.ngeoms == 0:
        raise InvalidInput(f"{robot.name} has no <visual> geometry: nothing to draw (add "
                           "<visual> elements to the URDF's links)")
    check_float32(robot, frames)
    shift, camera = camera_pose(frames, robot=robot)
    shifted = tf.translation_matrix(shift)
    vis[f"/{ROOT}"].set_transform(shifted)
    vis["/Axes"].set_transform(shifted)
    # meshcat's grid is a three.js GridHelper turned +90° about x into the x-y plane
    vis["/Grid"].set_transform(shifted @ tf.rotation_matrix(math.pi / 2, [1, 0, 0]))
    vis["/Cameras/default"].set_transform(np.eye(4))
    # the camera sits in /Cameras/default/rotated (a +90° turn about x): world (x, y, z) = local
    # (x, -z, y)
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(camera[0]), float(camera[2]), float(-camera[1])])
    geoms = frames.node_geometry
    cache = {}
    for node, path in enumerate(frames.node_paths):
        r = int(frames.node_run[node])
        geom = robot.visual_model.geometryObjects[int(geoms[node])]
        if geoms[node] not in cache:
            cache[geoms[node]] = geometry_object(geom)
        shape, intrinsic = cache[geoms[node]]
        colour, opacity = run_style(frames, r)
        rgba = np.asarray(geom.meshColor, float)
        material = mg.MeshPhongMaterial(
            color=_hex_to_int(colour) if colour else _rgb_int(rgba),
            opacity=float(opacity if colour else rgba[3]))
        vis[path + "/shape"].set_object(shape, material)
        vis[path + "/shape"].set_transform(intrinsic)
        vis[path].set_transform(frames.transforms[0, node])
    for r, run in enumerate(frames.runs):
        base = f"/{ROOT}/{_node_name(run.name)}"
        if traces and frames.traces.shape[1] > 1:
            points = frames.traces[r].T.astype(np.float32)
            vis[base + "/trace"].set_object(mg.Line(
                mg.PointsGeometry(points),
                mg.LineBasicMaterial(color=_hex_to_int(trace_colour(frames, r)), linewidth=2)))
        if not robot_visible:
            vis[base + "/robot"].set_property("visible", False)


def send_animation(vis, frames: Frames, *, play: bool = True, loop: bool = True) -> None:
    """Build one meshcat ``Animation`` of every moving node and send it (``set_animation``).

    Nodes whose pose never changes (a fixed base) get no track: they keep their static pose.
    """
    from meshcat.animation import Animation

    anim = Animation(default_framerate=frames.fps)
    moving = frames.moving_nodes()
    if not moving and frames.node_paths:  # a still robot: one constant track keeps the clip
        moving = [0]
    for k in range(len(frames.times)):
        with anim.at_frame(vis, k) as frame:
            for n in moving:
                frame[frames.node_paths[n]].set_transform(frames.transforms[k, n])
    vis.set_animation(anim, play=play, repetitions=math.inf if loop else 1)


def _describe(run) -> str:
    meta = run.metadata
    parts = [str(meta[k]) for k in ("controller", "integrator", "engine")
             if meta.get(k) and str(meta[k]) != run.name]
    if meta.get("dt"):
        parts.append(f"dt {float(meta['dt']):g} s")
    parts.append(f"{run.duration:.2f} s")
    return ", ".join(parts)


def legend_html(robot_name: str, frames: Frames, title: str | None) -> str:
    """A small fixed ``<div>`` overlay: title, robot, fps, and one swatch per run."""
    esc = _html.escape
    heading = title or f"{robot_name}: {', '.join(r.name for r in frames.runs)}"
    rows = []
    for r, run in enumerate(frames.runs):
        colour = run_style(frames, r)[0] or trace_colour(frames, r)
        rows.append(f'<div class="urdfdyn-run"><span class="urdfdyn-swatch" '
                    f'style="background:{colour}"></span><b>{esc(run.name)}</b> '
                    f'<span>{esc(_describe(run))}</span></div>')
    return (
        '<div id="urdfdyn-legend" style="position:fixed;left:10px;top:10px;z-index:10;'
        'background:rgba(255,255,255,0.85);padding:6px 10px;border-radius:4px;'
        'font:13px/1.4 sans-serif;color:#222;pointer-events:none;max-width:45vw">'
        f'<div style="font-weight:bold">{esc(heading)}</div>'
        f'<div>robot {esc(robot_name)} · {frames.duration:.2f} s at {frames.fps:g} fps · '
        f'trace: {esc(frames.ee_frame)}</div>'
        + "".join(rows) +
        '<style>.urdfdyn-swatch{display:inline-block;width:10px;height:10px;margin-right:5px;'
        'border-radius:2px}</style></div>')
