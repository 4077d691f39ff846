"""Lint a URDF (``urdfdyn inspect``): rules as registered functions over one context.

Modules, each importing only those above it:

- ``findings``: :class:`Finding`, :class:`InspectReport` (renders itself), tolerances.
- ``context``: :class:`LintContext`, what every rule reads and reports to.
- ``registry``: the ``@rule`` decorator and the ordered rule list.
- ``rules_names``, ``rules_links``, ``rules_joints``, ``rules_tree``, ``rules_plausibility``,
  ``rules_files``: the rules, one family per module (``plausibility_geometry``: a link's
  geometry as volume, centroid and inertia, for ``rules_plausibility``).
- ``inspect``: :func:`lint_urdf` and :func:`inspect_urdf`, which run the rules.
"""
