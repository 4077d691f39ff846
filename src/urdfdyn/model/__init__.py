"""The robot model: URDF text -> a loaded :class:`~urdfdyn.model.robot.Robot`, and planar arms.

Modules, each importing only those above it:

- ``urdf_text``: screening and strict parsing of URDF text (:func:`read_urdf`).
- ``urdf_lite``: what yourdfpy reads of a URDF, without importing yourdfpy.
- ``urdf_tree``: the one walk of a URDF's kinematic tree (roots, parents, depth-first order).
- ``robot_names``: example-robot-data names -> URDF files.
- ``meshes``: ``package://`` and relative mesh paths -> files.
- ``robot``: :func:`load` -> :class:`Robot` (Pinocchio model, joint names, angle conversion).
- ``robot_list``: the robots loadable by name, as a report (``urdfdyn robots``).
- ``link``, ``arm_urdf``, ``arm``: a planar arm's :class:`Link`, its URDF, :class:`PlanarArm`.
"""
