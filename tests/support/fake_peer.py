"""A fake audit peer: Pinocchio's own numbers on a deliberately changed copy of the URDF.

It stands in for a real peer in the audit's core tests. ``behaviour`` picks the change made in
the *as-loaded* reading (the as-intended reading reads the file literally unless
``intended_too``):

* ``"default-inertial"``: a link without ``<inertial>`` gets 1 kg and a unit inertia (PyBullet's
  behaviour, so the fake is named ``pybullet`` to be explained by that detector);
* ``"gravity"``: gravity 1 % stronger (no detector knows this: UNEXPLAINED);
* ``"drop-joint"``: the last joint is missing from ``joint_names``;
* ``"refuse"``: loading raises;
* ``"crash"``: loading kills the process with SIGSEGV (a peer's C++ crash);
* ``"none"``: no change.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np
from lxml import etree

from urdfdyn.audit.peer import PeerQuantities


def _changed_text(text: str, behaviour: str) -> str:
    if behaviour != "default-inertial":
        return text
    root = etree.fromstring(text.encode())
    for link in root.findall("link"):
        if link.find("inertial") is None:
            inertial = etree.SubElement(link, "inertial")
            etree.SubElement(inertial, "mass", value="1")
            etree.SubElement(inertial, "inertia", ixx="1", ixy="0", ixz="0", iyy="1", iyz="0",
                             izz="1")
    return etree.tostring(root, encoding="unicode")


@dataclass
class FakeModel:
    """A PeerModel backed by PinocchioDynamics on the changed file."""

    peer: str
    reading: str
    joint_names: tuple[str, ...]
    warnings: tuple[str, ...]
    total_mass: float
    floating: bool
    robot: object
    engine: object
    gravity_scale: float

    def quantities(self, q, dq, ddq, tau) -> PeerQuantities:
        robot, engine = self.robot, self.engine
        if self.floating:
            config = robot.q_from_angles(np.concatenate([np.zeros(6), q[7:]]))  # type: ignore
            config[:7] = q[:7]
            q = config
        g = engine.gravity_vector(q) * self.gravity_scale  # type: ignore[attr-defined]
        C = engine.coriolis_matrix(q, dq)  # type: ignore[attr-defined]
        M = engine.mass_matrix(q)  # type: ignore[attr-defined]
        Cdq = C @ dq
        return PeerQuantities(M=M, g=g, Cdq=Cdq, tau=M @ ddq + Cdq + g,
                              ddq=np.linalg.solve(M, tau - Cdq - g))


@dataclass
class FakePeer:
    """A Peer whose as-loaded reading makes one deliberate change (see the module docstring)."""

    name: str = "pybullet"
    behaviour: str = "none"
    intended_too: bool = False
    missing: str | None = None   # the reason available() gives

    def available(self) -> str | None:
        return self.missing

    def load(self, urdf_path: str, reading: str, *, floating: bool) -> FakeModel:
        import urdfdyn as ud

        changed = reading == "as-loaded" or self.intended_too
        behaviour = self.behaviour if changed else "none"
        if behaviour == "refuse":
            raise RuntimeError("fake peer refuses this file")
        if behaviour == "crash":
            import signal
            os.kill(os.getpid(), signal.SIGSEGV)
        with open(urdf_path, encoding="utf-8") as fh:
            text = _changed_text(fh.read(), behaviour)
        fd, tmp = tempfile.mkstemp(suffix=".urdf")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        try:
            robot = ud.load(tmp, floating_base=floating, geometry=False, mimic="independent")
        finally:
            os.unlink(tmp)
        names = tuple(n for n in robot.joint_names if n != "root_joint")
        if behaviour == "drop-joint":
            names = names[:-1]
        inertias = robot.model.inertias
        # as PyBullet's useFixedBase: the links welded to the world (Pinocchio's body 0) massless
        first = 0 if floating else 1
        return FakeModel(peer=self.name, reading=reading, joint_names=names, warnings=(),
                         total_mass=float(sum(inertias[i].mass
                                              for i in range(first, len(inertias)))),
                         floating=floating, robot=robot, engine=ud.PinocchioDynamics(robot),
                         gravity_scale=1.01 if behaviour == "gravity" else 1.0)

    def fix(self, urdf_text: str) -> tuple[str, list[str]]:
        root = etree.fromstring(urdf_text.encode())
        changes = []
        for link in root.findall("link"):
            if link.find("inertial") is None:
                inertial = etree.SubElement(link, "inertial")
                etree.SubElement(inertial, "mass", value="0")
                etree.SubElement(inertial, "inertia", ixx="0", ixy="0", ixz="0", iyy="0",
                                 iyz="0", izz="0")
                changes.append(f"link {link.get('name')!r}: explicit zero <inertial>")
        return etree.tostring(root, encoding="unicode"), changes


# registry targets for CLI tests ("support.fake_peer:EXPLAINED" in urdfdyn.audit.peers.PEERS)
EXPLAINED = FakePeer(name="pybullet", behaviour="default-inertial")
UNEXPLAINED = FakePeer(name="mujoco", behaviour="gravity")
ABSENT = FakePeer(name="drake", missing="drake not installed: pip install urdfdyn[peers]")
