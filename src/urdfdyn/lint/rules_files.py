"""Lint rules on what the file refers to and how parsers read it: meshes, yourdfpy, Pinocchio."""

from __future__ import annotations

from ..model.limits import MAX_DOF, count_dof, pinocchio_depth_problem, tree_depth
from ..model.meshes import mesh_references, package_dirs_for, resolve_mesh
from .context import LintContext
from .registry import rule


@rule("missing-mesh", needs="meshes")
def meshes(ctx: LintContext) -> None:
    """Every ``<mesh>`` names a file that exists (``package://`` through the package folders)."""
    urdf = ctx.urdf
    dirs = package_dirs_for(urdf.path, ctx.package_dirs)
    reported = set()
    for link, kind, filename, line in mesh_references(urdf):
        if not filename:
            ctx.add("error", "missing-mesh", f"{kind} <mesh> has no filename", link=link,
                    line=line)
            continue
        if filename in reported or resolve_mesh(filename, urdf.path, dirs):
            continue
        reported.add(filename)
        ctx.add("error", "missing-mesh", f"{kind} mesh {filename!r} not found (give its "
                "package folder with --package-dir)" if filename.startswith("package://")
                else f"{kind} mesh {filename!r} not found", link=link, line=line)


@rule("size-limit")
def size_limits(ctx: LintContext) -> None:
    """A tree deeper or with more DOF than urdfdyn loads (:mod:`urdfdyn.model.limits`).

    A warning: the file may be right, but ``check``, ``simulate`` and ``play`` refuse it, and
    Pinocchio is not asked about a tree deeper than its recursive parser handles.
    """
    problem = pinocchio_depth_problem(tree_depth(ctx.urdf))
    if problem:
        ctx.add("warning", "size-limit", f"{problem}: Pinocchio was not asked whether it "
                "accepts the file; check, simulate and play refuse it")
    nv = count_dof(ctx.urdf, floating=ctx.floating)
    if nv > MAX_DOF:
        ctx.add("warning", "size-limit", f"{nv} degrees of freedom, more than the {MAX_DOF} "
                "urdfdyn loads (Pinocchio's Data grows as nv³): check, simulate and play "
                "refuse it")


@rule("yourdfpy-rejects", "pinocchio-rejects", needs="parsers")
def parsers(ctx: LintContext) -> None:
    """What yourdfpy and Pinocchio make of the file: an error if either rejects it."""
    try:
        ctx.urdf.to_yourdfpy()
    except Exception as exc:  # yourdfpy raises many kinds; each is a finding
        ctx.add("error", "yourdfpy-rejects", str(exc))
    if pinocchio_depth_problem(tree_depth(ctx.urdf)):
        return   # its C++ parser would overflow the stack; size_limits said so
    try:
        import pinocchio as pin
        if ctx.floating:
            pin.buildModelFromXML(ctx.urdf.text, pin.JointModelFreeFlyer())
        else:
            pin.buildModelFromXML(ctx.urdf.text)
    except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with urdfdom's message
        ctx.add("error", "pinocchio-rejects", f"Pinocchio cannot build a model: {exc}")
