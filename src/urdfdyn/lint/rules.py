"""The lint rules behind :func:`urdfdyn.lint.inspect.lint_urdf`: one pass over the screened XML.

Each ``_Linter`` method checks one kind of element and appends :class:`~urdfdyn.lint.inspect.Finding`
objects; numbers are parsed here (not by a URDF parser), so unreadable or non-finite values are
reported with their line instead of being dropped.
"""

from __future__ import annotations

import math

import numpy as np

from .tree_rules import _WholeFileChecks
from .inspect import INERTIA_ATOL, INERTIA_RTOL, Finding, InspectReport

_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


class _Linter(_WholeFileChecks):
    def __init__(self, urdf, package_dirs, floating):
        self.urdf, self.root_el = urdf, urdf.root
        self.package_dirs, self.floating = package_dirs, floating
        self.findings: list[Finding] = []

    def add(self, severity, code, message, *, link=None, joint=None, line=None):
        self.findings.append(Finding(severity, code, message, link, joint, line))

    def numbers(self, element, attr, count, default, what, *, link=None, joint=None):
        """Parse ``count`` numbers from ``element.get(attr)``; report and return None if bad."""
        if element is None:
            return np.array(default, float)
        text = element.get(attr)
        if text is None:
            return np.array(default, float)
        try:
            values = np.array([float(x) for x in text.split()], float)
        except ValueError:
            self.add("error", "bad-number", f"{what} {attr}={text!r} is not {count} number(s)",
                     link=link, joint=joint, line=element.sourceline)
            return None
        if len(values) != count:
            self.add("error", "bad-number", f"{what} {attr}={text!r} has {len(values)} numbers, "
                     f"expected {count}", link=link, joint=joint, line=element.sourceline)
            return None
        if not np.all(np.isfinite(values)):
            self.add("error", "non-finite", f"{what} {attr}={text!r} is not finite (NaN or "
                     "inf)", link=link, joint=joint, line=element.sourceline)
            return None
        return values

    # ------------------------------------------------------------------ links
    _SHAPES = {"box": (("size", 3),), "cylinder": (("radius", 1), ("length", 1)),
               "sphere": (("radius", 1),), "mesh": (("scale", 3),),
               "capsule": (("radius", 1), ("length", 1))}

    def geometry(self, el, name):
        """Numbers of <visual>/<collision>: urdfdom drops an element it cannot read, silently."""
        for kind in ("visual", "collision"):
            for part in el.iterchildren(kind):
                origin = part.find("origin")
                self.numbers(origin, "xyz", 3, [0, 0, 0], f"{kind} origin", link=name)
                self.numbers(origin, "rpy", 3, [0, 0, 0], f"{kind} origin", link=name)
                geometry = part.find("geometry")
                if geometry is None:
                    self.add("error", "missing-element", f"<{kind}> has no <geometry>",
                             link=name, line=part.sourceline)
                    continue
                for shape in geometry:
                    for attr, count in self._SHAPES.get(shape.tag, ()):
                        values = self.numbers(shape, attr, count, [1] * count,
                                              f"{kind} {shape.tag}", link=name)
                        # a negative mesh scale mirrors the mesh (left/right parts): fine
                        if values is not None and shape.tag != "mesh" and np.any(values < 0):
                            self.add("error", "bad-number", f"{kind} {shape.tag} {attr} "
                                     f"{values.tolist()} is negative", link=name,
                                     line=shape.sourceline)

    def link(self, el):
        name = el.get("name")
        info = {"name": name, "line": el.sourceline, "mass": 0.0, "com": [0.0, 0.0, 0.0],
                "inertia": np.zeros((3, 3)).tolist(), "principal_moments": [0.0, 0.0, 0.0],
                "has_inertial": False}
        self.geometry(el, name)
        inertial = el.find("inertial")
        if inertial is None:
            return info
        info["has_inertial"] = True
        where = dict(link=name)
        origin = inertial.find("origin")
        xyz = self.numbers(origin, "xyz", 3, [0, 0, 0], "inertial origin", **where)
        rpy = self.numbers(origin, "rpy", 3, [0, 0, 0], "inertial origin", **where)
        mass_el = inertial.find("mass")
        inertia_el = inertial.find("inertia")
        if mass_el is None or mass_el.get("value") is None:
            self.add("error", "missing-element", "<inertial> has no <mass value=...>",
                     line=inertial.sourceline, **where)
            return info
        mass = self.numbers(mass_el, "value", 1, [0], "mass", **where)
        if inertia_el is None:
            self.add("error", "missing-element", "<inertial> has no <inertia>",
                     line=inertial.sourceline, **where)
            return info
        comps = {}
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            if inertia_el.get(key) is None:
                self.add("error", "missing-element", f"<inertia> has no {key}",
                         line=inertia_el.sourceline, **where)
                return info
            value = self.numbers(inertia_el, key, 1, [0], "inertia", **where)
            if value is None:
                return info
            comps[key] = float(value[0])
        if mass is None or xyz is None or rpy is None:
            return info
        m = float(mass[0])
        I = np.array([[comps["ixx"], comps["ixy"], comps["ixz"]],
                      [comps["ixy"], comps["iyy"], comps["iyz"]],
                      [comps["ixz"], comps["iyz"], comps["izz"]]])
        R = _rpy(rpy)
        info.update(mass=m, com=xyz.tolist(), inertia=(R @ I @ R.T).tolist())
        moments = np.linalg.eigvalsh(I)
        info["principal_moments"] = moments.tolist()
        line = mass_el.sourceline
        if m < 0:
            self.add("error", "negative-mass", f"mass {m:g} kg is negative", line=line, **where)
        elif m == 0:
            if np.any(I != 0):
                self.add("error", "zero-mass", "mass is 0 but the inertia is not: no physical "
                         "body has that", line=line, **where)
            else:
                self.add("info", "zero-mass", "mass 0 (a massless frame)", line=line, **where)
        self.inertia_checks(moments, name, inertia_el.sourceline, m)
        return info

    def inertia_checks(self, moments, name, line, mass):
        scale = max(float(np.max(np.abs(moments))), 1e-300)
        slack = max(INERTIA_RTOL * scale, INERTIA_ATOL)
        low, mid, high = moments
        shown = ", ".join(f"{x:.6g}" for x in moments)
        if mass == 0 and scale <= 1e-300:
            return
        if low < -slack:
            self.add("error", "inertia-not-positive-definite", f"inertia has a negative "
                     f"principal moment (principal moments {shown} kg·m²)", link=name, line=line)
            return
        if low + mid < high - slack:
            self.add("error", "triangle-inequality", f"principal moments {shown} kg·m² violate "
                     f"the triangle inequality: {low:.6g} + {mid:.6g} < {high:.6g} (no mass "
                     "distribution has them; the pseudo-inertia is not positive definite)",
                     link=name, line=line)
            return
        if low <= slack or low + mid <= high + slack:
            self.add("warning", "singular-inertia", f"principal moments {shown} kg·m² are at the "
                     "physical limit (a point mass, rod or flat plate): the pseudo-inertia is "
                     "only semi-definite", link=name, line=line)

    # ------------------------------------------------------------------ joints
    def joint(self, el, link_names):
        name = el.get("name")
        kind = el.get("type")
        where = dict(joint=name)
        line = el.sourceline
        parent_el, child_el = el.find("parent"), el.find("child")
        parent = parent_el.get("link") if parent_el is not None else None
        child = child_el.get("link") if child_el is not None else None
        info = {"name": name, "type": kind, "parent": parent, "child": child, "line": line,
                "xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "axis": None, "limit": None,
                "mimic": None}
        for tag, value in (("parent", parent), ("child", child)):
            if value is None:
                self.add("error", "missing-element", f"joint has no <{tag} link=...>",
                         line=line, **where)
            elif value not in link_names:
                self.add("error", "dangling-joint", f"{tag} link {value!r} is not defined",
                         line=line, **where)
        if kind not in _JOINT_TYPES:
            self.add("error", "bad-joint-type", f"type {kind!r} is not a URDF joint type; "
                     f"valid: {', '.join(_JOINT_TYPES)}", line=line, **where)
            return info
        origin = el.find("origin")
        xyz = self.numbers(origin, "xyz", 3, [0, 0, 0], "origin", **where)
        rpy = self.numbers(origin, "rpy", 3, [0, 0, 0], "origin", **where)
        info["xyz"] = None if xyz is None else xyz.tolist()
        info["rpy"] = None if rpy is None else rpy.tolist()
        if kind in ("floating", "planar"):
            self.add("warning", "unsupported-joint", f"a {kind} joint: Pinocchio models it, "
                     "urdfdyn's hand engines do not", line=line, **where)
        if kind == "fixed":
            return info
        axis_el = el.find("axis")
        axis = self.numbers(axis_el, "xyz", 3, [1, 0, 0], "axis", **where)
        if axis is not None and kind in ("revolute", "continuous", "prismatic"):
            info["axis"] = axis.tolist()
            norm = float(np.linalg.norm(axis))
            aline = axis_el.sourceline if axis_el is not None else line
            if norm == 0:
                self.add("error", "zero-axis", "axis is (0, 0, 0): the joint moves nothing "
                         "(Pinocchio accepts it and M gets a zero row)", line=aline, **where)
            elif abs(norm - 1) > 1e-9:
                self.add("warning", "non-unit-axis", f"axis {axis.tolist()} has length "
                         f"{norm:.6g}; Pinocchio (urdfdom) normalises it", line=aline, **where)
        limit = el.find("limit")
        if kind in ("revolute", "prismatic"):
            if limit is None:
                self.add("error", "missing-limit", f"a {kind} joint needs <limit> (urdfdom "
                         "rejects it without one)", line=line, **where)
            else:
                self.limits(limit, kind, where)
        if kind == "continuous":
            self.add("info", "continuous-joint", "continuous: Pinocchio stores it as (cos, sin), "
                     "nq = 2 for nv = 1; urdfdyn takes its angle", line=line, **where)
        if limit is not None:
            values = {k: limit.get(k) for k in ("lower", "upper", "effort", "velocity")}
            info["limit"] = values
        mimic = el.find("mimic")
        if mimic is not None:
            target = mimic.get("joint")
            info["mimic"] = target
            self.add("warning", "mimic-joint", f"mimics {target!r}: Pinocchio treats it as an "
                     "independent joint unless built with mimic=True, and urdfdyn's engines do "
                     "not model the constraint", line=mimic.sourceline, **where)
            self.numbers(mimic, "multiplier", 1, [1], "mimic", **where)
            self.numbers(mimic, "offset", 1, [0], "mimic", **where)
            self.mimics.append((name, target, mimic.sourceline))
        return info

    def limits(self, limit, kind, where):
        values = {}
        for key in ("lower", "upper", "effort", "velocity"):
            v = self.numbers(limit, key, 1, [math.nan], "limit", **where)
            values[key] = None if v is None else float(v[0])
        line = limit.sourceline
        for key in ("effort", "velocity"):
            if limit.get(key) is None:
                self.add("warning", "bad-limit", f"<limit> has no {key} (urdfdom requires it)",
                         line=line, **where)
            elif values[key] is not None and values[key] < 0:
                self.add("error", "bad-limit", f"{key} limit {values[key]:g} is negative",
                         line=line, **where)
        lo, hi = values["lower"], values["upper"]
        if lo is not None and hi is not None and not math.isnan(lo) and not math.isnan(hi) \
                and lo > hi:
            self.add("error", "bad-limit", f"lower limit {lo:g} > upper limit {hi:g}",
                     line=line, **where)

    # ------------------------------------------------------------------ the whole file
    def run(self, meshes: bool = True) -> InspectReport:
        u = self.urdf
        root_el = self.root_el
        report = InspectReport(source=u.where, path=u.path, robot=root_el.get("name") or "",
                               floating_base=self.floating)
        self.mimics = []
        link_els = list(root_el.iterchildren("link"))
        joint_els = list(root_el.iterchildren("joint"))
        link_names = set()
        for tag, els, code in (("link", link_els, "duplicate-link"),
                               ("joint", joint_els, "duplicate-joint")):
            seen = {}
            for el in els:
                name = el.get("name")
                if not name:
                    self.add("error", "missing-name", f"a <{tag}> has no name",
                             line=el.sourceline)
                elif name in seen:
                    self.add("error", code, f"{tag} name {name!r} is used twice (lines "
                             f"{seen[name]} and {el.sourceline}); parsers keep one silently",
                             line=el.sourceline, **{tag: name})
                else:
                    seen[name] = el.sourceline
            if tag == "link":
                link_names = set(seen)
        report.links = [self.link(el) for el in link_els if el.get("name")]
        report.joints = [self.joint(el, link_names) for el in joint_els]
        joint_names = {j["name"] for j in report.joints}
        for name, target, line in self.mimics:
            if target not in joint_names:
                self.add("error", "bad-mimic", f"mimics joint {target!r}, which is not defined",
                         joint=name, line=line)
        self.tree(report, link_names)
        if meshes:
            self.meshes()
        report.total_mass = float(sum(max(link["mass"], 0.0) for link in report.links))
        report.findings = self.findings
        return report


def _rpy(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), \
        math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx
