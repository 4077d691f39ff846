"""Lint rules on what the file refers to and how parsers read it: meshes, yourdfpy, Pinocchio."""

from __future__ import annotations

from types import SimpleNamespace

from ..model.limits import MAX_DOF, count_dof, pinocchio_depth_problem, tree_depth
from ..model.meshes import locate_mesh, mesh_references, mesh_roots, package_dirs_for
from ..model.urdf_lite import yourdfpy_reads
from .context import LintContext
from .registry import rule


@rule("missing-mesh", "mesh-outside", needs="meshes")
def meshes(ctx: LintContext) -> None:
    """Every ``<mesh>`` names an existing regular file, inside the allowed folders.

    ``package://`` is found through the package folders; a file outside the URDF's folder and the
    package folders is a warning (loading its geometry needs an opt-in).
    """
    urdf = ctx.urdf
    dirs = package_dirs_for(urdf.path, ctx.package_dirs)
    roots = mesh_roots(urdf.path, ctx.package_dirs)
    reported = set()
    for link, kind, filename, line in mesh_references(urdf):
        if not filename:
            ctx.add("error", "missing-mesh", f"{kind} <mesh> has no filename", link=link,
                    line=line)
            continue
        if filename in reported:
            continue
        spot = locate_mesh(filename, urdf.path, dirs, roots)
        if spot.path is not None and spot.kind is None:
            if spot.outside:
                reported.add(filename)
                ctx.add("warning", "mesh-outside", f"{kind} mesh {filename!r} resolves to "
                        f"{spot.real}, outside the URDF's folder and the package folders given: "
                        "loading its geometry needs --package-dir with the folder holding it, "
                        "or --allow-outside-meshes", link=link, line=line)
            continue
        reported.add(filename)
        if spot.kind is not None:
            ctx.add("error", "missing-mesh", f"{kind} mesh {filename!r} is {spot.kind}, not a "
                    "regular file", link=link, line=line)
            continue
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


@rule("yourdfpy-rejects", "pinocchio-rejects", "pinocchio-differs", needs="parsers")
def parsers(ctx: LintContext) -> None:
    """What yourdfpy and Pinocchio make of the file: an error if either rejects it.

    Also an error when the model Pinocchio builds differs from what lint read
    (:mod:`urdfdyn.model.fidelity`). yourdfpy itself is asked only when
    :func:`~urdfdyn.model.urdf_lite.yourdfpy_reads` cannot vouch for the file (it reads what
    yourdfpy reads, with the same conversions): importing yourdfpy costs half a second.
    """
    if not yourdfpy_reads(ctx.urdf):
        try:
            ctx.urdf.to_yourdfpy()
        except Exception as exc:  # yourdfpy raises many kinds; each is a finding
            ctx.add("error", "yourdfpy-rejects", str(exc))
    if pinocchio_depth_problem(tree_depth(ctx.urdf)):
        return   # its C++ parser would overflow the stack; size_limits said so
    from .._util.capture import capture_stderr
    with capture_stderr() as said:   # urdfdom prints its own errors on fd 2: fold them in
        try:
            import pinocchio as pin
            coupled = ctx.mimic == "coupled"   # the model load() builds
            if ctx.floating:
                model = pin.buildModelFromXML(ctx.urdf.text, pin.JointModelFreeFlyer(),
                                              mimic=coupled)
            else:
                model = pin.buildModelFromXML(ctx.urdf.text, mimic=coupled)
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
                              joints=[r.info for r in ctx.joints], mimic=ctx.mimic)
    found = find_difference(model, ctx.urdf, reading, said.one_line())
    if found is not None:
        ctx.add("error", "pinocchio-differs", found.message, link=found.link, joint=found.joint,
                line=found.line)
