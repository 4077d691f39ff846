"""Loading a URDF into Pinocchio: :func:`load` and :class:`Robot`.

A :class:`Robot` holds the Pinocchio model, its visual and collision geometry, the joint names and
the conversion between joint angles (nv numbers, what urdfdyn's public API takes) and Pinocchio's
configuration vector (nq numbers: a continuous joint is stored as (cos θ, sin θ)).
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InvalidInput, InvalidUrdf
from .mimic import MimicJoint, check_mimic_choice
from .robot_recipe import reduce_robot
from .urdf_text import UrdfText, read_urdf

__all__ = ["Robot", "load", "from_text"]


@dataclass(eq=False)
class Robot:
    """A robot loaded into Pinocchio.

    Attributes:
        name: robot name from the URDF.
        model: ``pinocchio.Model``.
        visual_model: ``pinocchio.GeometryModel`` of the ``<visual>`` elements (``None`` when
            loaded with ``geometry=False``).
        collision_model: ``pinocchio.GeometryModel`` of the ``<collision>`` elements (or ``None``).
        urdf: the screened URDF (text, parsed tree, path).
        source: what was loaded (a path, or a name for example-robot-data robots).
        joint_names: names of the movable joints, in Pinocchio order (one per joint, not per dof;
            coupled mimic joints are not among them).
        dof_names: one name per velocity (nv): the joint name for a 1-DOF joint, ``name.vx`` ...
            ``name.wz`` for a free flyer (Pinocchio's local linear then angular velocity),
            ``name.0``, ``name.1``, ... for other multi-DOF joints.
        nq, nv: sizes of Pinocchio's configuration and velocity vectors.
        package_dirs: the extra package folders given to :func:`load`.
        floating_base: whether the model has a free-flyer root joint (named ``root_joint``).
        mimic: how the URDF's mimic joints were read: ``"coupled"`` (Pinocchio's mimic model:
            each follows its master and has no configuration or velocity of its own, so it is
            in neither ``joint_names`` nor ``dof_names``) or ``"independent"`` (free joints).
            See :mod:`urdfdyn.model.mimic`.
        parser_messages: what urdfdom, assimp or coal printed on stderr while the model and its
            geometry were built (one message a line; empty when they said nothing). The model
            passed the fidelity check, so these are warnings (e.g. an unreadable ``<visual>``).
    """

    name: str
    model: Any
    visual_model: Any
    collision_model: Any
    urdf: UrdfText
    source: str
    package_dirs: tuple[str, ...] = ()
    floating_base: bool = False
    parser_messages: tuple[str, ...] = ()
    mimic: str = "coupled"
    joint_names: tuple[str, ...] = field(init=False)
    dof_names: tuple[str, ...] = field(init=False)
    nq: int = field(init=False)
    nv: int = field(init=False)

    def __post_init__(self):
        import pinocchio as pin

        model = self.model
        # a coupled mimic joint (nq = nv = 0) has no angle of its own: it follows its master
        self.joint_names = tuple(model.names[i] for i in range(1, model.njoints)
                                 if model.joints[i].nv > 0)
        dofs = [""] * model.nv
        for i, joint in enumerate(model.joints[1:], start=1):
            name = model.names[i]
            if joint.nv == 0:
                continue
            if joint.nv == 1:
                labels = [name]
            elif joint.shortname() == "JointModelFreeFlyer":
                labels = [f"{name}.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")]
            else:
                labels = [f"{name}.{k}" for k in range(joint.nv)]
            dofs[joint.idx_v:joint.idx_v + joint.nv] = labels
        self.dof_names = tuple(dofs)
        self.nq, self.nv = model.nq, model.nv
        copy_q, copy_v, cs_q, cs_v, other = [], [], [], [], []
        for joint in model.joints[1:]:
            if joint.nv == 0:
                continue   # a coupled mimic joint: Pinocchio computes it from its master
            if joint.nq == joint.nv:
                if joint.nq == 1:
                    copy_q.append(joint.idx_q)
                    copy_v.append(joint.idx_v)
                else:
                    other.append(joint)
            elif joint.nq == 2 and joint.nv == 1:
                cs_q.append(joint.idx_q)
                cs_v.append(joint.idx_v)
            else:
                other.append(joint)
        self._copy = (np.array(copy_q, int), np.array(copy_v, int))
        self._cs = (np.array(cs_q, int), np.array(cs_v, int))
        self._general = bool(other)  # free-flyer, spherical, planar... go through pin.integrate
        self._neutral = pin.neutral(model)

    @property
    def velocity_units(self) -> tuple[str, ...]:
        """Per velocity coordinate, the unit of the joint's position; shape (nv,).

        ``"m"`` (prismatic axes, the translations of free-flyer and planar joints) or ``"rad"``.
        """
        units = []
        for joint in self.model.joints[1:]:
            kind = joint.shortname()   # a coupled mimic joint (nv = 0) adds nothing
            if kind == "JointModelFreeFlyer":
                units += ["m"] * 3 + ["rad"] * 3
            elif kind == "JointModelPlanar":
                units += ["m", "m", "rad"]
            elif kind.startswith("JointModelP"):   # PX, PY, PZ, PrismaticUnaligned
                units += ["m"] * joint.nv
            else:
                units += ["rad"] * joint.nv
        return tuple(units)

    @property
    def mimic_joints(self) -> tuple[MimicJoint, ...]:
        """The coupled mimic joints (empty with ``mimic="independent"`` or none in the URDF)."""
        from .mimic import mimic_joints
        return mimic_joints(self.model)

    @property
    def sha256(self) -> str:
        """SHA-256 of the URDF text (for trajectory metadata)."""
        return hashlib.sha256(self.urdf.text.encode("utf-8")).hexdigest()

    @property
    def is_fixed_base(self) -> bool:
        """True when every joint has one configuration coordinate per velocity or is (cos, sin)."""
        return not self._general

    def q_from_angles(self, angles) -> np.ndarray:
        """Joint angles (nv numbers) -> Pinocchio configuration (nq numbers).

        Args:
            angles: [rad or m], shape (..., nv).

        Returns:
            Pinocchio ``q``, shape (..., nq). Continuous joints become (cos θ, sin θ); other joint
            kinds (e.g. a free flyer) are mapped by ``pinocchio.integrate`` from the neutral pose.
        """
        angles = np.asarray(angles, dtype=float)
        if angles.shape[-1:] != (self.nv,):
            raise InvalidInput(f"joint angles must have shape (..., {self.nv}) for {self.name}, "
                               f"got {angles.shape}")
        if self._general:
            import pinocchio as pin
            flat = angles.reshape(-1, self.nv)
            out = np.array([pin.integrate(self.model, self._neutral, a) for a in flat])
            return out.reshape(angles.shape[:-1] + (self.nq,))
        q = np.empty(angles.shape[:-1] + (self.nq,))
        iq, iv = self._copy
        q[..., iq] = angles[..., iv]
        iq, iv = self._cs
        theta = angles[..., iv]
        q[..., iq] = np.cos(theta)
        q[..., iq + 1] = np.sin(theta)
        return q

    def configuration(self, q) -> np.ndarray:
        """Joint angles (..., nv) or Pinocchio's configuration (..., nq) -> configuration (..., nq).

        See :func:`urdfdyn.model.configuration.as_configuration` (unit quaternions and
        (cos, sin) pairs are checked, never normalised).
        """
        from .configuration import as_configuration
        return as_configuration(self, q)

    def angles_from_q(self, q) -> np.ndarray:
        """Pinocchio configuration (nq) -> joint angles (nv); continuous angles in (−π, π]."""
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.nq,):
            raise InvalidInput(f"Pinocchio q must have shape (..., {self.nq}), got {q.shape}")
        if self._general:
            import pinocchio as pin
            flat = q.reshape(-1, self.nq)
            out = np.array([pin.difference(self.model, self._neutral, x) for x in flat])
            return out.reshape(q.shape[:-1] + (self.nv,))
        angles = np.empty(q.shape[:-1] + (self.nv,))
        iq, iv = self._copy
        angles[..., iv] = q[..., iq]
        iq, iv = self._cs
        angles[..., iv] = np.arctan2(q[..., iq + 1], q[..., iq])
        return angles

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, source={self.source!r})"

    def _repr_html_(self) -> str:  # Jupyter: summary and the robot at q = 0 (viz.notebook)
        from ..viz.notebook import robot_html
        return robot_html(self)

    def __reduce__(self) -> Any:  # pickled as its URDF text and load options (robot_recipe)
        return reduce_robot(self, _build)


def _build(urdf: UrdfText, source: str, package_dirs=(), *, floating: bool = False,
           geometry: bool = True, allow_outside_meshes: bool = False,
           mimic: str = "coupled") -> Robot:
    import pinocchio as pin

    from .._util.capture import capture_stderr
    from .fidelity import check_fidelity
    from .limits import check_model_size
    from .meshes import check_meshes, package_dirs_for, pinned_mesh_text

    check_model_size(urdf, floating=floating)  # too deep or too many DOF: refused before Pinocchio
    report = _check_structure(urdf, mimic)   # coupled: a mimic Pinocchio cannot couple too
    coupled = mimic == "coupled"
    error: Exception | None = None
    with capture_stderr() as said:
        try:
            if floating:
                model = pin.buildModelFromXML(urdf.text, pin.JointModelFreeFlyer(), mimic=coupled)
            else:
                model = pin.buildModelFromXML(urdf.text, mimic=coupled)
        except Exception as exc:  # Pinocchio raises ValueError/RuntimeError; urdfdom's says why
            error = exc
    if error is not None:
        detail = said.one_line()
        raise InvalidUrdf(f"Pinocchio cannot build a model: {_one_line(error)}"
                          + (f" [urdfdom: {detail}]" if detail else ""), path=urdf.path) from None
    messages = list(said.messages)
    check_fidelity(model, urdf, report, said.one_line())
    _check_finite(model, urdf)
    dirs = package_dirs_for(urdf.path, package_dirs)
    geometry_models = [None, None]
    if geometry:
        # a missing, special or outside mesh: InvalidUrdf naming file, link, line; Pinocchio then
        # reads exactly the files checked (their resolved paths pinned into the text it gets)
        found = check_meshes(urdf, package_dirs, allow_outside=allow_outside_meshes)
        text = pinned_mesh_text(urdf, found)
        for i, kind in enumerate((pin.GeometryType.VISUAL, pin.GeometryType.COLLISION)):
            with capture_stderr() as said:
                try:
                    geometry_models[i] = pin.buildGeomFromUrdfString(model, text, kind,
                                                                     package_dirs=dirs)
                    error = None
                except Exception as exc:
                    error = exc
            if error is not None:
                detail = said.one_line()
                raise InvalidUrdf(f"cannot load {kind.name.lower()} geometry: "
                                  f"{_one_line(error)}"
                                  + (f" [assimp/coal: {detail}]" if detail else ""),
                                  path=urdf.path) from None
            messages += [m for m in said.messages if m not in messages]
    return Robot(name=model.name, model=model, visual_model=geometry_models[0],
                 collision_model=geometry_models[1], urdf=urdf, source=source,
                 package_dirs=tuple(os.path.abspath(os.fspath(d)) for d in package_dirs or ()),
                 floating_base=floating, parser_messages=tuple(messages), mimic=mimic)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


STRUCTURAL_CODES = ("bad-number", "non-finite", "missing-element", "missing-name",
                    "duplicate-link", "duplicate-joint", "dangling-joint", "multiple-parents",
                    "multiple-roots", "no-root", "unreachable-link", "bad-joint-type",
                    "missing-limit")
"""Lint errors that make :func:`load` fail: files that parsers reject or silently repair (urdfdom
drops an ``<inertial>`` whose numbers it cannot read and makes the link massless, printing only
to stderr). Physical problems (inconsistent inertias, massless links) load; `inspect` reports
them."""


def _check_structure(urdf: UrdfText, mimic: str = "independent") -> Any:
    """Lint ``urdf``; raise on a structural error, else return the report (what was read).

    With ``mimic="coupled"`` a ``bad-mimic`` error (a mimic of a missing, fixed, continuous or
    mimic joint, or of a joint after it in the tree) is structural too: Pinocchio cannot build it.
    """
    from ..lint.inspect import lint_urdf

    report = lint_urdf(urdf, parsers=False, meshes=False, mimic=mimic)
    codes = STRUCTURAL_CODES + (("bad-mimic",) if mimic == "coupled" else ())
    bad = [f for f in report.errors if f.code in codes]
    if bad:
        first = bad[0]
        where = ", ".join(f"{kind} {name}" for kind, name in (("link", first.link),
                                                               ("joint", first.joint)) if name)
        more = f" (and {len(bad) - 1} more; run `urdfdyn inspect`)" if len(bad) > 1 else ""
        raise InvalidUrdf(f"{first.code}: {where + ': ' if where else ''}{first.message}{more}",
                          path=urdf.path, line=first.line, link=first.link, joint=first.joint)
    return report


def _check_finite(model, urdf: UrdfText) -> None:
    """Refuse NaN/inf in the model (a safety net: lint refuses the spellings urdfdom reads)."""
    for i in range(1, model.njoints):
        inertia, placement = model.inertias[i], model.jointPlacements[i]
        values = np.concatenate([[inertia.mass], inertia.lever, inertia.inertia.ravel(),
                                 placement.translation, placement.rotation.ravel()])
        if not np.all(np.isfinite(values)):
            name = model.names[i]
            raise InvalidUrdf(f"joint {name!r} or a link it moves has a non-finite number (NaN "
                              "or inf) in its origin or inertia",
                              path=urdf.path, line=urdf.line_of("joint", name), joint=name)
    frames_ok = all(np.all(np.isfinite(f.placement.homogeneous)) for f in model.frames)
    if not frames_ok:
        bad = next(f.name for f in model.frames if not np.all(np.isfinite(f.placement.homogeneous)))
        raise InvalidUrdf(f"frame {bad!r} has a non-finite origin (NaN or inf)", path=urdf.path)


def from_text(text: str | bytes, *, package_dirs=None, floating_base: bool = False,
              geometry: bool = True, allow_outside_meshes: bool = False,
              mimic: str = "coupled", xacro: bool = False, xacro_args=None) -> Robot:
    """Load a robot from URDF text, screened like a file.

    Meshes are found through ``package_dirs``, relative mesh paths against the current folder
    (and must lie inside one of them unless ``allow_outside_meshes``). With ``xacro=True`` the
    text is xacro, expanded first (:func:`urdfdyn.model.xacro.expand_xacro`; its relative
    includes are relative to the current folder, ``$(find pkg)`` is looked up in
    ``package_dirs``) with the arguments ``xacro_args``. ``mimic`` as in :func:`load`.

    Raises:
        InvalidUrdf: unsafe or malformed text, a failed xacro expansion, a missing mesh, or a
            model Pinocchio rejects.
    """
    from .urdf_text import parse_urdf_text
    from .xacro import read_xacro, wants_xacro
    if wants_xacro("<string>", xacro, xacro_args):
        urdf, _ = read_xacro(None, xacro_args, package_dirs=package_dirs, text=text)
    else:
        urdf = parse_urdf_text(text)
    return _build(urdf, "<string>", package_dirs, floating=floating_base,
                  geometry=geometry, allow_outside_meshes=allow_outside_meshes,
                  mimic=check_mimic_choice(mimic))


def load(source, *, package_dirs=None, floating_base: bool | None = None,
         geometry: bool = True, allow_outside_meshes: bool = False, mimic: str = "coupled",
         xacro: bool | None = None, xacro_args=None) -> Robot:
    """Load a robot: a URDF file path, an example-robot-data name, or a :class:`Robot`.

    Every robot goes through the same safe path: the URDF is screened and parsed strictly
    (:func:`urdfdyn.read_urdf`), every mesh is resolved, then Pinocchio builds the model. For a
    name, the URDF file, its package folder and whether it has a floating base come from
    example-robot-data's loader classes (``urdfdyn robots`` lists the names).

    Args:
        source: path of a URDF file, a robot name such as ``"ur5"``, or a Robot (returned as is).
        package_dirs: extra folders containing the packages of ``package://`` meshes (the URDF's
            parent folders are always searched).
        floating_base: give the robot a free-flyer root joint; ``None`` means "as the robot data
            says" for names and no for files.
        geometry: also build the visual and collision geometry (loads every mesh file); with
            ``False`` ``visual_model`` and ``collision_model`` are ``None`` (dynamics only, fast).
        allow_outside_meshes: accept mesh files outside the URDF's folder and the package folders
            (after symlinks are resolved); by default such a mesh is an error, so a URDF cannot
            make urdfdyn read (and inline into an HTML page) any file of the machine.
        mimic: ``"coupled"`` (each mimic joint follows its master, Pinocchio's mimic model: nv
            counts the independent joints only) or ``"independent"`` (each mimic joint moves
            freely); see :mod:`urdfdyn.model.mimic`.
        xacro: read ``source`` as a xacro file (``None``: when its name ends in ``.xacro``).
        xacro_args: xacro arguments, ``{"prefix": "left_"}`` or ``["prefix:=left_"]``.

    Raises:
        InvalidUrdf: missing, unsafe or malformed file (with its line), an unknown robot name
            (with the valid names), a missing or outside mesh (naming it), a mimic joint
            Pinocchio cannot couple (with ``mimic="coupled"``), or a model Pinocchio rejects.
        InvalidInput: ``mimic`` is not ``"coupled"`` or ``"independent"``.
    """
    if isinstance(source, Robot):
        return source
    check_mimic_choice(mimic)
    from .robot_names import is_robot_name, read_entry_urdf, robot_entry
    from .xacro import read_xacro, wants_xacro

    if wants_xacro(source, xacro, xacro_args):   # expanded, then read like a URDF file
        urdf, expansion = read_xacro(source, xacro_args, package_dirs=package_dirs)
        robot = _build(urdf, os.fspath(source), package_dirs, floating=bool(floating_base),
                       geometry=geometry, allow_outside_meshes=allow_outside_meshes, mimic=mimic)
        robot.parser_messages = expansion.messages + robot.parser_messages
        return robot
    if is_robot_name(source):
        entry = robot_entry(source)
        dirs = list(package_dirs or []) + list(entry.package_dirs)
        floating = entry.floating if floating_base is None else bool(floating_base)
        # robot_entry raises when the robot has no URDF; a variant cut from another robot's
        # URDF (talos_legs) is that file without the subtrees it drops, its lines kept
        return _build(read_entry_urdf(entry), source, dirs, floating=floating,
                      geometry=geometry, allow_outside_meshes=allow_outside_meshes, mimic=mimic)
    return _build(read_urdf(source), os.fspath(source), package_dirs,
                  floating=bool(floating_base), geometry=geometry,
                  allow_outside_meshes=allow_outside_meshes, mimic=mimic)
