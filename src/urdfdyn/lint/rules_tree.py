"""Lint rules on the whole tree: one root, one parent per link, no loops, mass below each joint.

The tree is walked once, by :class:`urdfdyn.model.urdf_tree.UrdfTree`, and kept in ``ctx.tree``.
"""

from __future__ import annotations

import numpy as np

from ..model.urdf_tree import UrdfTree
from .context import LintContext
from .registry import rule

_MOVING = ("revolute", "continuous", "prismatic", "floating", "planar")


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
    """Mass below each moving joint: a massless subtree gives a zero row in M (ABA gives NaN)."""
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
    if not moving:
        ctx.add("warning", "no-moving-joints", "the robot has no moving joint")
    for j in moving:
        child = links.get(j["child"])
        if child is None:
            continue
        has_mass = massive(j["child"])
        if not child["has_inertial"]:
            ctx.add("error" if not has_mass else "warning", "no-inertial",
                    f"link moved by joint {j['name']!r} has no <inertial>: Pinocchio makes it "
                    "massless silently" + ("" if has_mass else " and nothing below it has mass, "
                                           "so M is singular and ABA gives NaN"),
                    link=child["name"], joint=j["name"], line=child["line"])
        elif not has_mass:
            ctx.add("error", "massless-subtree", f"joint {j['name']!r} moves no mass: M is "
                    "singular (a zero row) and ABA gives NaN", link=child["name"],
                    joint=j["name"], line=j["line"])


@rule("root-inertia")
def root_inertia(ctx: LintContext) -> None:
    """A fixed base's root link mass does not enter the dynamics (info)."""
    root = ctx.tree.root if ctx.tree is not None else None
    link = next((row.info for row in ctx.links if row.info["name"] == root), None)
    if link is not None and link["mass"] > 0 and not ctx.floating:
        ctx.add("info", "root-inertia", f"the root link has mass {link['mass']:g} kg; with "
                "a fixed base it does not enter the dynamics", link=link["name"],
                line=link["line"])
