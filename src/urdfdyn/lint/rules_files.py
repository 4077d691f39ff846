"""Lint rules on what the file refers to and how parsers read it: meshes, yourdfpy, Pinocchio."""

from __future__ import annotations

from types import SimpleNamespace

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


@rule("yourdfpy-rejects", "pinocchio-rejects", "pinocchio-differs", needs="parsers")
def parsers(ctx: LintContext) -> None:
    """What yourdfpy and Pinocchio make of the file: an error if either rejects it.

    Also an error when the model Pinocchio builds differs from what lint read
    (:mod:`urdfdyn.model.fidelity`).
    """
    try:
        ctx.urdf.to_yourdfpy()
    except Exception as exc:  # yourdfpy raises many kinds; each is a finding
        ctx.add("error", "yourdfpy-rejects", str(exc))
    from .._util.capture import capture_stderr
    with capture_stderr() as said:   # urdfdom prints its own errors on fd 2: fold them in
        try:
            import pinocchio as pin
            if ctx.floating:
                model = pin.buildModelFromXML(ctx.urdf.text, pin.JointModelFreeFlyer())
            else:
                model = pin.buildModelFromXML(ctx.urdf.text)
            error = None
        except Exception as exc:  # Pinocchio raises ValueError/RuntimeError
            error = exc
    if error is not None:
        detail = f" [urdfdom: {said.one_line()}]" if said.one_line() else ""
        ctx.add("error", "pinocchio-rejects",
                f"Pinocchio cannot build a model: {' '.join(str(error).split())}{detail}")
        return
    from ..model.fidelity import find_difference
    reading = SimpleNamespace(links=[r.info for r in ctx.links],
                              joints=[r.info for r in ctx.joints])
    found = find_difference(model, ctx.urdf, reading, said.one_line())
    if found is not None:
        ctx.add("error", "pinocchio-differs", found.message, link=found.link, joint=found.joint,
                line=found.line)
