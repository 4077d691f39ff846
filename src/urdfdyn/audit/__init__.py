"""Import audit: how MuJoCo, PyBullet and Drake read a URDF, compared with Pinocchio.

Peers are optional: every peer package is imported inside a function, so ``import urdfdyn.audit``
imports none of them. :mod:`urdfdyn.audit.peer` holds the interface every adapter implements,
:mod:`urdfdyn.audit.peers` the lazy registry.
"""
