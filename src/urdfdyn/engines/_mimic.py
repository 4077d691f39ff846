r"""The tree engine with coupled mimic joints: reduced coordinates through the URDF's coupling.

A ``<mimic joint="m" multiplier="k" offset="c">`` makes joint ``m`` follow its master:
``q_m = k·q_master + c`` (URDF defaults 1 and 0; see :mod:`urdfdyn.model.mimic`). With the
independent joints ``q`` (nv of them, the mimic joints left out) and the tree of every joint
(``q_full``, the tree engine with ``mimic="independent"``),

.. math::
    q_{full} = G q + o,\quad \dot q_{full} = G \dot q,\quad \ddot q_{full} = G \ddot q,\quad
    M = G^T M_{full} G,\quad C = G^T C_{full} G,\quad g = G^T g_{full},\quad
    \tau = G^T \tau_{full},

``G`` constant (``G[m, master] = k``, the identity elsewhere), ``o`` the offsets; energies are
those of the full state, forward dynamics solves ``M ddq = τ − Gᵀ h_full``. Everything is
urdfdyn's own code on yourdfpy's reading of the URDF (the coupling too), an independent check of
Pinocchio's coupled model (``buildModelFromXML(..., mimic=True)``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidUrdf
from .base import Engine, FloatArray, JointLimits, ModelIdentity
from .batching import as_states, restore
from .recipes import coupled_arguments, rebuilt_from

if TYPE_CHECKING:
    from ..model.robot import Robot

__all__ = ["CoupledTreeDynamics"]

_COUPLABLE = ("revolute", "prismatic")   # as Pinocchio 4.1 (urdfdyn.model.mimic.COUPLABLE)


class CoupledTreeDynamics(Engine):
    """A :class:`~urdfdyn.engines.tree.TreeDynamics` of every joint, seen through the coupling.

    Args:
        full: the tree engine with every mimic joint free (``mimic="independent"``).
        robot: the coupled robot, when ``full`` was built from the robot with its mimic joints
            freed (a floating base: its tree reads the base pose from a model of its own sizes).

    Attributes:
        full: that engine (``n_full`` joints).
        G: the velocity map ``dq_full = G dq``, shape (n_full, n).
        offset: ``q_full = G q + offset`` [rad or m], shape (n_full,).
        mimics: ``{mimic joint: (master, multiplier, offset)}``.
        n_dof, joint_names: the independent joints, in the full engine's order.

    Raises:
        InvalidUrdf: a mimic of a joint that is not a moving joint of the tree, of a mimic joint
            (a chain), or a mimic or master that is not revolute or prismatic (named, with its
            line when known).
    """

    name = "tree"

    def __init__(self, full: Any, robot: Robot | None = None):
        self.full = full
        self.robot = full.robot if robot is None else robot
        self.gravity = full.gravity
        self.where = full.where
        self.mimics = full.mimic_relations()
        kinds = {b.joint: b.kind for b in full.bodies}
        names = list(full.joint_names)
        for name, (master, _, _) in self.mimics.items():
            problem = None
            if master not in kinds:
                problem = f"mimics {master!r}, which is not a moving joint of the tree"
            elif master in self.mimics:
                problem = f"mimics {master!r}, itself a mimic joint (a chain)"
            elif kinds[name] not in _COUPLABLE or kinds[master] not in _COUPLABLE:
                problem = (f"is {kinds[name]} and mimics {master!r} ({kinds[master]}): only "
                           "revolute and prismatic joints are coupled")
            if problem:
                line = self.robot.urdf.line_of("joint", name) if self.robot is not None else None
                raise InvalidUrdf(f"joint {name!r} {problem}; use mimic='independent'",
                                  path=None if self.where == "<string>" else self.where,
                                  line=line, joint=name)
        self._keep = np.array([i for i, n in enumerate(names) if n not in self.mimics], int)
        self.joint_names = tuple(names[i] for i in self._keep)
        self.n_dof = len(self._keep)
        column = {n: k for k, n in enumerate(self.joint_names)}
        self.G = np.zeros((len(names), self.n_dof))
        self.offset = np.zeros(len(names))
        for i, n in enumerate(names):
            if n in self.mimics:
                master, factor, shift = self.mimics[n]
                self.G[i, column[master]], self.offset[i] = factor, shift
            else:
                self.G[i, column[n]] = 1.0

    # ------------------------------------------------------------------ the coupling
    def _full(self, q: ArrayLike, *rest: ArrayLike, names: tuple[str, ...] = ("q", "dq", "ddq")
              ) -> tuple[tuple[int, ...], list[FloatArray]]:
        """(batch shape, [q_full, G·x for every other array]), each (B, n_full)."""
        q = self._angles(q)
        shape, *flat = as_states(self.n_dof, q, *rest, names=names)
        out = [flat[0] @ self.G.T + self.offset] + [x @ self.G.T for x in flat[1:]]
        return shape, out

    def _angles(self, q: ArrayLike) -> ArrayLike:
        """Joint angles; a Pinocchio configuration of the robot too when the tree takes one."""
        robot = self.robot
        arr = np.asarray(q, dtype=float)
        if (robot is not None and getattr(type(self.full), "accepts_configuration", False)
                and robot.nq != self.n_dof and arr.ndim and arr.shape[-1] == robot.nq):
            return cast(FloatArray, robot.angles_from_q(arr))
        return arr

    def _reduce(self, full: FloatArray) -> FloatArray:
        return full @ self.G

    def _reduce2(self, full: FloatArray) -> FloatArray:
        return self.G.T @ full @ self.G

    # ------------------------------------------------------------------ the protocol
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M = Gᵀ M_full G [kg·m², kg·m, kg], shape (..., n, n)."""
        shape, (Q,) = self._full(q)
        return restore(shape, self._reduce2(self.full.mass_matrix(Q)))

    def coriolis_matrix(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C = Gᵀ C_full(q_full, G dq) G (the Christoffel C of the reduced system), (..., n, n)."""
        shape, (Q, V) = self._full(q, dq)
        return restore(shape, self._reduce2(self.full.coriolis_matrix(Q, V)))

    def gravity_vector(self, q: ArrayLike) -> FloatArray:
        """Gravity g = Gᵀ g_full [N·m or N], shape (..., n)."""
        shape, (Q,) = self._full(q)
        return restore(shape, self._reduce(self.full.gravity_vector(Q)))

    def inverse_dynamics(self, q: ArrayLike, dq: ArrayLike, ddq: ArrayLike) -> FloatArray:
        """τ = Gᵀ RNEA_full(q_full, G dq, G ddq) [N·m or N], shape (..., n)."""
        shape, (Q, V, A) = self._full(q, dq, ddq)
        return restore(shape, self._reduce(self.full.inverse_dynamics(Q, V, A)))

    def bias_forces(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """C·dq + g = Gᵀ RNEA_full(q_full, G dq, 0), shape (..., n)."""
        shape, (Q, V) = self._full(q, dq)
        return restore(shape, self._reduce(self.full.bias_forces(Q, V)))

    def forward_dynamics(self, q: ArrayLike, dq: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Ddq = M⁻¹ (τ − Gᵀ h_full) by a linear solve, shape (..., n).

        Raises:
            InvalidModel: a joint moves no mass (see :meth:`Engine.singular_error`).
        """
        q = self._angles(q)
        shape, Q, V, T = as_states(self.n_dof, q, dq, tau, names=("q", "dq", "tau"))
        Qf, Vf = Q @ self.G.T + self.offset, V @ self.G.T
        M = self._reduce2(self.full.mass_matrix(Qf))
        rhs = T - self._reduce(self.full.bias_forces(Qf, Vf))
        self.check_mass(M)
        try:
            return restore(shape, np.linalg.solve(M, rhs[..., None])[..., 0])
        except np.linalg.LinAlgError:
            raise self.singular_error(M) from None

    def kinetic_energy(self, q: ArrayLike, dq: ArrayLike) -> FloatArray:
        """Kinetic energy of the full state [J], shape (...)."""
        shape, (Q, V) = self._full(q, dq)
        return restore(shape, self.full.kinetic_energy(Q, V))

    def potential_energy(self, q: ArrayLike) -> FloatArray:
        """Potential energy of the full state [J] (the static base left out), shape (...)."""
        shape, (Q,) = self._full(q)
        return restore(shape, self.full.potential_energy(Q))

    def body_poses(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """World rotation (..., n_full, 3, 3) and origin (..., n_full, 3) [m] of every body.

        The mimic joints' bodies are included (in ``full.joint_names`` order).
        """
        shape, (Q,) = self._full(q)
        R, p = self.full.body_poses(Q)
        return restore(shape, R), restore(shape, p)

    @property
    def position_limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) of the independent joints [rad or m], ±inf where none."""
        return self.limits().position

    def limits(self) -> JointLimits:
        """The independent joints' ``<limit>`` and ``<dynamics>``.

        A mimic joint's are left out, as in Pinocchio's coupled model.
        """
        values = self.full.limits().as_dict()
        return JointLimits(**{key: np.asarray(value)[self._keep]
                              for key, value in values.items()})

    @property
    def identity(self) -> ModelIdentity:
        """The URDF's robot name, source, SHA-256, and the independent joints' units."""
        identity = self.full.identity
        units = tuple(identity.joint_units[i] for i in self._keep)
        return replace(identity, joint_units=units)

    def __repr__(self) -> str:
        return (f"CoupledTreeDynamics({self.where!r}, n_dof={self.n_dof}, "
                f"mimic joints: {', '.join(self.mimics)})")

    __reduce_ex__ = rebuilt_from(coupled_arguments)  # pickled as a recipe (engines.recipes)
