"""Large URDF trees for the resource tests: chains and stars of identical links (plain text)."""

from __future__ import annotations

__all__ = ["chain_urdf", "star_urdf"]

_INERTIAL = ('<inertial><origin xyz="0.05 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" '
             'ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>')


def _robot(name: str, joints: list[tuple[str, str]], kind: str) -> str:
    limit = ('<limit lower="-2" upper="2" effort="10" velocity="3"/>'
             if kind in ("revolute", "prismatic") else "")
    axis = '<axis xyz="0 0 1"/>' if kind != "fixed" else ""
    parts = ['<?xml version="1.0"?>', f'<robot name="{name}">', '  <link name="base"/>']
    for k, (parent, child) in enumerate(joints):
        parts.append(f'  <link name="{child}">{_INERTIAL}</link>')
        parts.append(f'  <joint name="j{k}" type="{kind}"><parent link="{parent}"/>'
                     f'<child link="{child}"/><origin xyz="0.1 0 0"/>{axis}{limit}</joint>')
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def chain_urdf(n: int, kind: str = "revolute", name: str = "chain") -> str:
    """A serial chain base -> l0 -> ... -> l{n-1} of ``n`` joints of type ``kind``."""
    return _robot(name, [("base" if k == 0 else f"l{k - 1}", f"l{k}") for k in range(n)], kind)


def star_urdf(n: int, kind: str = "revolute", name: str = "star") -> str:
    """``n`` links l0 ... l{n-1}, each on its own joint of type ``kind`` from the base."""
    return _robot(name, [("base", f"l{k}") for k in range(n)], kind)
