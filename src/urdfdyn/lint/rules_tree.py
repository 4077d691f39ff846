"""Lint rules on the whole tree: one root, one parent per link, no loops, mass below each joint.

The tree is walked once, by :class:`urdfdyn.model.urdf_tree.UrdfTree`, and kept in ``ctx.tree``.
"""

from __future__ import annotations

import numpy as np

from ..engines.base import MASSLESS_RATIO
from ..model.urdf_tree import UrdfTree
from .context import LintContext
from .registry import rule
from .rules_links import _rpy

_MOVING = ("revolute", "continuous", "prismatic", "floating", "planar")
_AXIS = ("revolute", "continuous", "prismatic")


@rule("multiple-parents", "no-root", "multiple-roots", "unreachable-link")
def tree_shape(ctx: LintContext) -> None:
    """One root, one parent joint per link, every link reached (no loop); joint depths."""
    kept = [row.info for row in ctx.joints
            if row.info["child"] is not None and row.info["parent"] is not None]
    tree = UrdfTree.build(sorted(ctx.link_names),
                          [(j["name"], j["parent"], j["child"]) for j in kept])
    ctx.tree = tree
    line_of = {row.info["name"]: row.info["line"] for row in ctx.links}
    for edge, first in tree.conflicts:
        ctx.add("error", "multiple-parents", f"link {edge.child!r} is the child of joints "
                f"{first!r} and {edge.joint!r}; a URDF is a tree", link=edge.child,
                joint=edge.joint, line=kept[edge.index]["line"])
    if not tree.roots and ctx.link_names:
        ctx.add("error", "no-root", "every link is a child: the joints form a loop")
    elif len(tree.roots) > 1:
        ctx.add("error", "multiple-roots", f"{len(tree.roots)} links have no parent joint "
                f"({', '.join(tree.roots)}); a URDF has one root", link=tree.roots[1],
                line=line_of.get(tree.roots[1]))
    for name in tree.unreachable:
        ctx.add("error", "unreachable-link", f"link {name!r} is not connected to a root (a "
                "loop)", link=name, line=line_of.get(name))
    for row in ctx.joints:
        row.info["depth"] = tree.depth.get(row.info["name"])


@rule("no-moving-joints", "no-inertial", "massless-subtree")
def mass_below_joints(ctx: LintContext) -> None:
    """Mass moved by each moving joint: none gives a zero row in M (singular; ABA gives NaN).

    A revolute or continuous joint moves mass when its subtree has inertia about the joint axis
    (point masses on the axis, with no inertia about it, move nothing); a prismatic joint when
    the subtree has mass (:func:`axis_inertias`). The engines refuse such a model with the same
    joint named (:func:`urdfdyn.engines.base.singular_mass_error`, same threshold). A coupled
    mimic joint has no row of its own in M: only a missing ``<inertial>`` is reported for it.
    """
    links = {row.info["name"]: row.info for row in ctx.links}
    tree = ctx.tree if ctx.tree is not None else UrdfTree.build(ctx.link_names, ())

    own = {name: bool(link["mass"] > 0 or np.any(np.asarray(link["inertia"]) != 0))
           for name, link in links.items()}
    below = dict(own)                      # the link or a defined link below it has mass
    for edge in reversed(tree.order):      # children before their parents
        if below.get(edge.child) and edge.parent in links:   # an undefined link cuts the path
            below[edge.parent] = True

    def massive(link_name: str) -> bool:
        if link_name in tree.reached:
            return bool(below.get(link_name))
        seen, stack = set(), [link_name]   # a link in a loop: walk it (each link once)
        while stack:
            name = stack.pop()
            if name in seen or name not in links:
                continue
            if own[name]:
                return True
            seen.add(name)
            stack.extend(e.child for e in tree.children(name))
        return False

    moving = [row.info for row in ctx.joints if row.info["type"] in _MOVING]
    if not moving and not ctx.floating:   # a free body: its base is its six DOF
        ctx.add("warning", "no-moving-joints", "the robot has no moving joint")
    moved = axis_inertias(ctx, tree)
    for j in moving:
        child = links.get(j["child"])
        if child is None:
            continue
        if ctx.mimic == "coupled" and j.get("mimic"):   # no row of its own in M
            if not child["has_inertial"]:
                ctx.add("warning", "no-inertial", f"link moved by mimic joint {j['name']!r} "
                        "has no <inertial>: Pinocchio makes it massless silently",
                        link=child["name"], joint=j["name"], line=child["line"])
            continue
        has_mass = massive(j["child"])
        value = moved.get(j["name"])
        moves = has_mass if value is None else value[0]
        if not child["has_inertial"]:
            ctx.add("error" if not moves else "warning", "no-inertial",
                    f"link moved by joint {j['name']!r} has no <inertial>: Pinocchio makes it "
                    "massless silently" + ("" if moves else " and nothing below it has mass, "
                                           "so M is singular and ABA gives NaN"),
                    link=child["name"], joint=j["name"], line=child["line"])
        elif moves and value is not None and not value[2]:
            ctx.add("warning", "massless-subtree", f"joint {j['name']!r} moves no mass at q = 0 "
                    "(the mass below it lies on its axis there): M is singular at q = 0, "
                    "though not at every configuration", link=child["name"], joint=j["name"],
                    line=j["line"])
        elif not moves:
            why = ""
            if has_mass and value is not None:
                why = (f": the mass below it ({value[1]:.6g} kg) has no inertia about the axis "
                       "worth the name (its diagonal of M is at most "
                       f"{MASSLESS_RATIO:g} of the largest at every configuration tried: a point "
                       "mass on the axis, or a negligible one)"
                       if j["type"] != "prismatic" else ": the links below it have no mass")
            ctx.add("error", "massless-subtree", f"joint {j['name']!r} moves no mass{why}: M is "
                    "singular (a zero row) and ABA gives NaN", link=child["name"],
                    joint=j["name"], line=j["line"])


@rule("bad-mimic")
def mimic_order(ctx: LintContext) -> None:
    """Coupled mimic joints come after their master in the depth-first joint order.

    Pinocchio adds joints depth first (children by joint name, as urdfdom sorts them) and can
    couple a mimic joint only to a master it has already added.
    """
    if ctx.mimic != "coupled" or ctx.tree is None:
        return
    place = {edge.joint: k for k, edge in enumerate(ctx.tree.order)}
    for row in ctx.joints:
        target, name = row.info.get("mimic"), row.info["name"]
        if target is None or target == name or name not in place or target not in place:
            continue
        if place[target] > place[name]:
            mimic = row.el.find("mimic")
            ctx.add("error", "bad-mimic", f"mimics {target!r}, which comes after it in the "
                    "depth-first joint order Pinocchio builds (children by joint name): "
                    "Pinocchio cannot couple it (rename or move the joints so the master comes "
                    "first, or use --mimic independent)", joint=name,
                    line=mimic.sourceline if mimic is not None else row.info["line"])


_SAMPLES = 3
"""Configurations :func:`axis_inertias` tries: q = 0 and random ones (seeded)."""


def axis_inertias(ctx: LintContext, tree: UrdfTree) -> dict[str, tuple[bool, float, bool]]:
    """Per revolute, continuous and prismatic joint: does it move mass, and the mass below it.

    A joint moves no mass when its diagonal entry of M (:func:`diagonal_of_m`) is at most
    :data:`~urdfdyn.engines.base.MASSLESS_RATIO` times the largest entry of any joint in every
    configuration tried, the test the engines apply to M.

    Returns:
        ``{joint: (moves mass, mass below it [kg], moves mass at q = 0)}``; empty when a
        number needed is unreadable (a ``bad-number`` was reported) or nothing is reached from
        a root.
    """
    values, below = diagonal_of_m(ctx, tree)
    scale = max((float(np.max(np.abs(v))) for v in values.values()), default=0.0)
    return {name: (bool(np.any(np.abs(v) > MASSLESS_RATIO * scale)), below[name],
                   bool(abs(v[0]) > MASSLESS_RATIO * scale)) for name, v in values.items()}


def diagonal_of_m(ctx: LintContext, tree: UrdfTree
                  ) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """The diagonal of M from the URDF numbers, per revolute, continuous or prismatic joint.

    The entry is the inertia of the joint's subtree about the joint axis [kg·m²] (revolute,
    continuous) or the subtree's mass [kg] (prismatic), with every joint at q = 0 (sample 0)
    and at :data:`_SAMPLES` − 1 random configurations (a seeded generator): angles in
    [−π, π] rad, prismatic offsets in [−0.2π, 0.2π] m.

    Returns:
        ``({joint: entries, shape (samples,)}, {joint: mass below it [kg]})``; both empty when
        a number needed is unreadable or no joint is reached from a root.
    """
    links = {row.info["name"]: row.info for row in ctx.links}
    joints = {row.info["name"]: row.info for row in ctx.joints}
    edges = [e for e in tree.order if e.joint in joints]
    for e in edges:
        j = joints[e.joint]
        if j["xyz"] is None or j["rpy"] is None or (j["type"] in _AXIS and j["axis"] is None):
            return {}, {}
    if not edges:
        return {}, {}
    rng = np.random.default_rng(0)
    S = _SAMPLES
    eye = np.broadcast_to(np.eye(3), (S, 3, 3))
    R = {name: eye for name in tree.roots}
    p = {name: np.zeros((S, 3)) for name in tree.roots}
    mass = {n: float(links[n]["mass"]) if n in links else 0.0 for n in tree.reached}
    h: dict[str, np.ndarray] = {}
    J: dict[str, np.ndarray] = {}
    frames: dict[str, tuple[np.ndarray, np.ndarray, str]] = {}
    for e in edges:
        j = joints[e.joint]
        Rp, pp = R[e.parent], p[e.parent]
        Ro = Rp @ _rpy(j["rpy"])
        origin = pp + Rp @ np.asarray(j["xyz"], float)
        kind, Rc, pc = j["type"], Ro, origin
        if kind in _AXIS:
            axis = np.asarray(j["axis"], float)
            norm = float(np.linalg.norm(axis))
            axis = axis / norm if norm > 0 else axis
            a_w = Ro @ axis
            move = rng.uniform(-np.pi, np.pi, S) * (np.arange(S) > 0)
            if kind == "prismatic":
                pc = origin + move[:, None] * 0.2 * a_w
            else:
                Rc = Ro @ _about(axis, move)
            frames[str(e.joint)] = (origin, a_w, kind)
        R[e.child], p[e.child] = Rc, pc
    for name in tree.reached:
        info = links.get(name)
        if info is None or name not in R:
            h[name], J[name] = np.zeros((S, 3)), np.zeros((S, 3, 3))
            continue
        c = p[name] + R[name] @ np.asarray(info["com"], float)
        inertia = R[name] @ np.asarray(info["inertia"], float) @ np.swapaxes(R[name], -1, -2)
        m = mass[name]
        h[name] = m * c
        J[name] = inertia + m * (np.einsum("si,si->s", c, c)[:, None, None] * np.eye(3)
                                 - np.einsum("si,sj->sij", c, c))
    for e in reversed(edges):            # subtree sums, children before parents
        if e.parent not in links or e.child not in links:
            continue                     # an undefined link cuts the path (Pinocchio fails)
        mass[e.parent] += mass[e.child]
        h[e.parent] = h[e.parent] + h[e.child]
        J[e.parent] = J[e.parent] + J[e.child]
    values: dict[str, np.ndarray] = {}
    for e in edges:
        if str(e.joint) not in frames:
            continue
        origin, a, kind = frames[str(e.joint)]
        m, hs, Js = mass[e.child], h[e.child], J[e.child]
        if kind == "prismatic":
            values[str(e.joint)] = np.full(S, m)
            continue
        ap, ah = np.einsum("si,si->s", a, origin), np.einsum("si,si->s", a, hs)
        values[str(e.joint)] = (np.einsum("si,sij,sj->s", a, Js, a)
                           - 2 * np.einsum("si,si->s", hs, origin)
                           + m * np.einsum("si,si->s", origin, origin) + 2 * ah * ap - m * ap**2)
    child = {str(e.joint): e.child for e in edges}
    return values, {name: mass[child[name]] for name in values}


def _about(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotations by ``angles`` (S,) [rad] about the unit ``axis`` (3,): (S, 3, 3) (Rodrigues)."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)


@rule("root-inertia")
def root_inertia(ctx: LintContext) -> None:
    """A fixed base's root link mass does not enter the dynamics (info)."""
    root = ctx.tree.root if ctx.tree is not None else None
    link = next((row.info for row in ctx.links if row.info["name"] == root), None)
    if link is not None and link["mass"] > 0 and not ctx.floating:
        ctx.add("info", "root-inertia", f"the root link has mass {link['mass']:g} kg; with "
                "a fixed base it does not enter the dynamics", link=link["name"],
                line=link["line"])


@rule("massless-floating-base")
def massless_floating_base(ctx: LintContext) -> None:
    """A floating base that moves no mass of its own, with one moving joint: M(q) is singular.

    The base body is the root link and every link fixed to it. When it has no mass and no
    inertia, its pose and the one moving joint below it are redundant (turning or sliding the
    base along that joint while the joint moves back moves nothing with mass), so M(q) is
    singular at every state; with no moving joint and no mass the robot has no inertia at all.
    With two or more moving joints on a massless base M is regular in general, and nothing is
    reported.
    """
    tree = ctx.tree
    if not ctx.floating or tree is None or tree.root is None:
        return
    links = {row.info["name"]: row.info for row in ctx.links}
    joints = {row.info["name"]: row.info for row in ctx.joints}
    base, stack, moving = [], [tree.root], []
    while stack:
        name = stack.pop()
        base.append(name)
        for edge in tree.children(name):
            kind = joints.get(str(edge.joint), {}).get("type")
            if kind == "fixed":
                stack.append(edge.child)
            elif kind in _MOVING:
                moving.append(str(edge.joint))
    massive = [name for name in base if name in links and (
        links[name]["mass"] > 0 or np.any(np.asarray(links[name]["inertia"]) != 0))]
    if massive or len(moving) > 1:
        return
    root = links.get(tree.root, {})
    what = f"link {tree.root!r}" if len(base) == 1 else \
        f"links {', '.join(repr(b) for b in base)} (fixed together)"
    if moving:
        why = (f"its one moving joint {moving[0]!r} and the base's own motion along that joint "
               "are redundant: M(q) is singular at every state")
    else:
        why = "the robot has no mass to move: M(q) is zero"
    ctx.add("error", "massless-floating-base", f"the floating base ({what}) has no mass or "
            f"inertia and {why}; give the base an <inertial> or load it with a fixed base",
            link=tree.root, joint=moving[0] if moving else None, line=root.get("line"))
