"""MuJoCo's rules read from a URDF's facts: the link pairs it can collide, the user's settings.

Which of the user's own ``<mujoco>`` settings change the dynamics, which link pairs pass
MuJoCo's contact filters. No ``mujoco`` import: the detectors, the ``--fix-for mujoco`` copy and
the adapter's explanations share these. Checked against MuJoCo's sources (``xml_urdf.cc``,
``engine_collision_driver.c``) and MuJoCo 4.1: the URDF importer reads only ``<compiler>``,
``<option>`` (with ``<flag>``) and ``<size>`` of a ``<mujoco>`` element (no
``<contact><exclude>``, no ``<default>``: a pair cannot be excluded from a URDF), gives every
``<collision>`` geom contype = conaffinity = 1 and every ``<visual>`` 0, and forces radians.
"""

from __future__ import annotations

import numpy as np

from urdfdyn.audit.facts import WORLD, UrdfFacts

__all__ = ["mj_setting", "contact_pairs", "contact_cover", "user_settings", "ALL", "INERTIAL"]

ALL = ("M", "g", "Cdq", "tau", "ddq", "mass")
INERTIAL = ("M", "Cdq", "tau", "ddq")


def _principal(link) -> np.ndarray:
    return np.linalg.eigvalsh(link.inertia if link.inertia is not None else np.zeros((3, 3)))


def mj_setting(f: UrdfFacts, key: str, default: str) -> str:
    """The user's ``<mujoco>`` setting ``key`` (lower case), or MuJoCo's URDF default."""
    return f.mujoco.get(key, (default, 0))[0].strip().lower()


def contact_pairs(f: UrdfFacts) -> list[tuple[str, str, str]]:
    """The link pairs whose collision geometry MuJoCo can bring into contact, and why.

    MuJoCo's rules (``engine_collision_driver.c``, ``filterBodyPair``): every URDF collision
    geom has contype = conaffinity = 1, so the bitmask passes; geoms of one rigid body (links
    joined by fixed joints, or all welded to the world) never collide; a body and its parent body
    are excluded (the parent filter) unless one of them is welded to the world; option flags
    ``contact``/``constraint="disable"`` turn every contact off, ``filterparent="disable"`` the
    parent filter. Whether a pair touches depends on the state.

    Returns:
        (link a, link b, why no filter excludes them), a before b in file order.
    """
    if "disable" in (mj_setting(f, "flag.contact", "enable"),
                     mj_setting(f, "flag.constraint", "enable")):
        return []
    parent_filter = mj_setting(f, "flag.filterparent", "enable") != "disable"
    group, up = f.group(), f.group_parent()
    joined = {frozenset((j.parent, j.child)): j.name for j in f.joints.values()}
    colliding = [link.name for link in f.links.values() if link.collisions]
    out = []
    for i, a in enumerate(colliding):
        for b in colliding[i + 1:]:
            ga, gb = group[a], group[b]
            family = up.get(ga) == gb or up.get(gb) == ga
            if ga == gb or (parent_filter and family and WORLD not in (ga, gb)):
                continue
            joint = joined.get(frozenset((a, b)))
            how = f"joined by joint {joint!r}" if joint else "parent and child bodies"
            if family and not parent_filter:
                why = f"{how}; the user's filterparent=\"disable\" turns MuJoCo's parent filter off"
            elif family:
                why = (f"{how}, but MuJoCo's parent filter does not apply to a body welded to "
                       "the world")
            else:
                why = "not adjacent in MuJoCo's body tree: no filter excludes them"
            out.append((a, b, why))
    return out


def contact_cover(f: UrdfFacts, pairs: list[tuple[str, str, str]]) -> list[str]:
    """Few links whose collision geometry, removed, breaks every pair.

    Greedy: the link in most pairs first, a link welded to the world before a moving one.
    """
    left, group, chosen = [(a, b) for a, b, _ in pairs], f.group(), []
    while left:
        count: dict[str, int] = {}
        for pair in left:
            for name in pair:
                count[name] = count.get(name, 0) + 1
        best = max(count, key=lambda n: (count[n], group[n] == WORLD))
        chosen.append(best)
        left = [p for p in left if best not in p]
    return chosen


def user_settings(f: UrdfFacts) -> list[tuple[str, str, int, tuple[str, ...], str,
                                                str | None]]:
    """The user's ``<mujoco>`` settings that change the dynamics MuJoCo reads.

    Settings with no effect here are left out: ``angle`` (MuJoCo reads a URDF in radians
    whatever it says), ``discardvisual`` (URDF visuals have contype 0 and density 0),
    ``timestep``/``integrator`` (not in M, g, C·dq, mj_inverse or mj_forward's qacc), flags that
    turn forces off (the literal reading has none). ``fusestatic`` and ``inertiafromgeom="auto"``
    are MuJoCo's URDF defaults, found by the other detectors.

    Returns:
        (key, value, line, quantities, what it does, the value ``--fix-for mujoco`` writes or
        ``None``: the attribute removed).
    """
    out: list[tuple[str, str, int, tuple[str, ...], str, str | None]] = []

    def num(key: str) -> float:
        try:
            return float(f.mujoco[key][0])
        except (KeyError, ValueError):
            return 0.0

    masses = [link.mass for link in f.links.values() if link.inertial_line is not None]
    moments = [_principal(link) for link in f.links.values() if link.inertia is not None]
    unbalanced = any(w[0] + w[1] < w[2] * (1 - 1e-12) for w in moments)
    for key, (value, line) in f.mujoco.items():
        v = value.strip().lower()
        effect = {
            "compiler.inertiafromgeom": (v == "true", ALL, "every link's mass and inertia "
                                         "computed from its geometry, <inertial> ignored",
                                         "false"),
            "compiler.balanceinertia": (v == "true" and unbalanced, INERTIAL, "tensors "
                                        "violating A + B >= C changed", "false"),
            "compiler.boundmass": (num(key) > 0 and any(m < num(key) for m in masses), ALL,
                                   f"masses below {value} kg raised to it", None),
            "compiler.boundinertia": (num(key) > 0 and any(w[0] < num(key) for w in moments),
                                      INERTIAL, f"principal moments below {value} raised",
                                      None),
            "compiler.settotalmass": (num(key) > 0, ALL, f"every mass scaled so they sum to "
                                      f"{value} kg", None),
            "compiler.alignfree": (v == "true" and f.floating, ALL, "the free joint's frame "
                                   "moved to the root's inertial frame", "false"),
            "option.gravity": (_floats3(value) != (0.0, 0.0, -9.81), ("g", "tau", "ddq"),
                               f"gravity ({value}) m/s² instead of 9.81 along -z",
                               "0 0 -9.81"),
            "option.density": (num(key) > 0, ("tau", "ddq"), f"a medium of density {value} "
                               "kg/m³ (buoyancy and drag forces)", "0"),
            "option.viscosity": (num(key) > 0, ("tau", "ddq"), f"a medium of viscosity "
                                 f"{value} (drag forces)", "0"),
            "flag.gravity": (v == "disable", ("g", "tau", "ddq"), "gravity off", None),
            "flag.invdiscrete": (v == "enable", ("tau",), "mj_inverse in discrete time "
                                 "(the integrator's implicit terms)", None),
        }.get(key)
        if effect is not None and effect[0]:
            out.append((key, value, line, effect[1], effect[2], effect[3]))
    return out


def _floats3(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split())
    except ValueError:
        return ()
