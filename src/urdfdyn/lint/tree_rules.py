"""Whole-file lint rules (a mixin of :class:`urdfdyn.lint.rules._Linter`): the tree's shape
(roots, parents, loops), joints that move no mass, missing meshes, and what yourdfpy and Pinocchio
make of the file."""

from __future__ import annotations

import numpy as np

_MOVING = ("revolute", "continuous", "prismatic", "floating", "planar")


class _WholeFileChecks:
    """Needs ``self.add``, ``self.urdf``, ``self.package_dirs`` and ``self.floating``."""

    def tree(self, report, link_names):
        parent_of: dict[str, str] = {}
        children: dict[str, list[dict]] = {}
        for j in report.joints:
            child, parent = j["child"], j["parent"]
            if child is None or parent is None:
                continue
            if child in parent_of:
                self.add("error", "multiple-parents", f"link {child!r} is the child of joints "
                         f"{parent_of[child]!r} and {j['name']!r}; a URDF is a tree",
                         link=child, joint=j["name"], line=j["line"])
                continue
            parent_of[child] = j["name"]
            children.setdefault(parent, []).append(j)
        roots = sorted(n for n in link_names if n not in parent_of)
        link_line = {link["name"]: link["line"] for link in report.links}
        if not roots and link_names:
            self.add("error", "no-root", "every link is a child: the joints form a loop")
        elif len(roots) > 1:
            self.add("error", "multiple-roots", f"{len(roots)} links have no parent joint "
                     f"({', '.join(roots)}); a URDF has one root", link=roots[1],
                     line=link_line.get(roots[1]))
        report.root = roots[0] if roots else None
        reached, depth = set(), {}
        stack = [(r, 0) for r in roots]
        while stack:
            name, d = stack.pop()
            if name in reached:
                continue
            reached.add(name)
            for j in children.get(name, []):
                depth[j["name"]] = d
                stack.append((j["child"], d + 1))
        for n in sorted(link_names - reached):
            self.add("error", "unreachable-link", f"link {n!r} is not connected to a root (a "
                     "loop)", link=n, line=link_line.get(n))
        for j in report.joints:
            j["depth"] = depth.get(j["name"])
        # mass below each moving joint: a massless subtree gives a zero row in M
        links = {link["name"]: link for link in report.links}

        def subtree_has_inertia(link_name, seen=()):
            link = links.get(link_name)
            if link is None or link_name in seen:
                return False
            if link["mass"] > 0 or np.any(np.asarray(link["inertia"]) != 0):
                return True
            return any(subtree_has_inertia(j["child"], seen + (link_name,))
                       for j in children.get(link_name, []))

        moving = [j for j in report.joints if j["type"] in _MOVING]
        if not moving:
            self.add("warning", "no-moving-joints", "the robot has no moving joint")
        for j in moving:
            child = links.get(j["child"])
            if child is None:
                continue
            massive = subtree_has_inertia(j["child"])
            if not child["has_inertial"]:
                self.add("error" if not massive else "warning", "no-inertial",
                         f"link moved by joint {j['name']!r} has no <inertial>: Pinocchio "
                         "makes it massless silently" + ("" if massive else
                                                         " and nothing below it has mass, so "
                                                         "M is singular and ABA gives NaN"),
                         link=child["name"], joint=j["name"], line=child["line"])
            elif not massive:
                self.add("error", "massless-subtree", f"joint {j['name']!r} moves no mass: M is "
                         "singular (a zero row) and ABA gives NaN", link=child["name"],
                         joint=j["name"], line=j["line"])
        root = links.get(report.root) if report.root else None
        if root is not None and root["mass"] > 0 and not self.floating:
            self.add("info", "root-inertia", f"the root link has mass {root['mass']:g} kg; with "
                     "a fixed base it does not enter the dynamics", link=root["name"],
                     line=root["line"])

    def meshes(self):
        from ..model.robot_data import mesh_references, package_dirs_for, resolve_mesh

        dirs = package_dirs_for(self.urdf.path, self.package_dirs)
        reported = set()
        for link, kind, filename, line in mesh_references(self.urdf):
            if not filename:
                self.add("error", "missing-mesh", f"{kind} <mesh> has no filename", link=link,
                         line=line)
                continue
            if filename in reported or resolve_mesh(filename, self.urdf.path, dirs):
                continue
            reported.add(filename)
            self.add("error", "missing-mesh", f"{kind} mesh {filename!r} not found (give its "
                     "package folder with --package-dir)" if filename.startswith("package://")
                     else f"{kind} mesh {filename!r} not found", link=link, line=line)

    def parsers(self):
        """What yourdfpy and Pinocchio make of the file: an error if either rejects it."""
        try:
            self.urdf.to_yourdfpy()
        except Exception as exc:
            self.add("error", "yourdfpy-rejects", str(exc))
        try:
            import pinocchio as pin
            if self.floating:
                pin.buildModelFromXML(self.urdf.text, pin.JointModelFreeFlyer())
            else:
                pin.buildModelFromXML(self.urdf.text)
        except Exception as exc:
            self.add("error", "pinocchio-rejects", f"Pinocchio cannot build a model: {exc}")
