"""Fixed-step integrators for :math:`M(q)\\ddot q + C(q,\\dot q)\\dot q + g(q) = \\tau`.

A small family in the style of scipy's ``integrate/_ivp``: :class:`Integrator` has a public
:meth:`~Integrator.step` over a private step rule; explicit Runge–Kutta schemes carry their Butcher
tableau as class data (``A``, ``B``, ``C``) and share one rule.

=======================  =====  ==========================================================
name                     order  scheme
=======================  =====  ==========================================================
``explicit_euler``       1      q' = q + h dq, dq' = dq + h ddq(q, dq)  (RK tableau of size 1)
``semi_implicit_euler``  1      dq' = dq + h ddq(q, dq), q' = q + h dq'  (the article's; default)
``rk4``                  4      classical Runge–Kutta on x = (q, dq)
``implicit_midpoint``    2      implicit midpoint on the canonical state (q, p = M(q) dq)
=======================  =====  ==========================================================

Semi-implicit (symplectic) Euler is symplectic only when M is constant; for a multi-link arm M
depends on q and, applied to (q, dq), it is *not* symplectic: its energy drifts secularly.
``implicit_midpoint`` is applied to Hamilton's equations in the canonical variables
``(q, p)``, ``dq = M(q)⁻¹ p``, ``dp/dt = τ − g(q) + C(q, dq)ᵀ dq`` (which follows from
``Ṁ = C + Cᵀ``), where the implicit midpoint rule is symplectic and time-reversible: its energy
error stays bounded (no secular drift). Its implicit equation is solved by fixed-point iteration
to ``tol`` (default 1e-12, relative per component: ``|Δ| ≤ tol·(1 + |x|)``), at most ``max_iter``
iterations; failure raises :class:`~urdfdyn.errors.SimulationDiverged`.

A *plant* is what the integrators call: ``plant.ddq(q, dq) -> (n,)`` (forward dynamics with the
held torque and passive joint torques), and for the implicit scheme ``plant.mass(q) -> (n, n)``
and ``plant.momentum_rate(q, dq) -> (n,)`` (dp/dt). :mod:`urdfdyn.sim.simulator` builds it.
"""

from __future__ import annotations

import abc
from typing import ClassVar

import numpy as np

from ..errors import InvalidInput, SimulationDiverged

__all__ = ["Integrator", "ExplicitRungeKutta", "ExplicitEuler", "SemiImplicitEuler", "RK4",
           "ImplicitMidpoint", "INTEGRATORS", "get_integrator"]


class Integrator(abc.ABC):
    """One fixed step of size ``h`` [s] from ``(q, dq)`` (shape (n,) each).

    Subclasses set ``name``, ``order`` and implement ``_step``.
    """

    name: ClassVar[str] = ""
    order: ClassVar[int] = 0
    implicit: ClassVar[bool] = False

    def step(self, plant, q, dq, h, q_out, dq_out) -> np.ndarray:
        """Advance one step, writing the new state into ``q_out``, ``dq_out`` (shape (n,)).

        Args:
            plant: see the module docstring.
            q, dq: state at the start of the step [rad], [rad/s], shape (n,).
            h: step size [s], > 0.
            q_out, dq_out: arrays to receive the new state (may not alias ``q``/``dq``).

        Returns:
            ddq at the start state [rad/s²], shape (n,) (recorded with the sample).
        """
        return self._step(plant, q, dq, h, q_out, dq_out)

    @abc.abstractmethod
    def _step(self, plant, q, dq, h, q_out, dq_out):
        """The step rule of the scheme (see :meth:`step`); each subclass supplies its own."""

    def describe(self) -> str:
        """A one-line description for metadata."""
        return self.name

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class ExplicitRungeKutta(Integrator):
    r"""Explicit Runge–Kutta on ``x = (q, dq)`` with Butcher tableau ``A`` (s×s, strictly lower),
    weights ``B`` (s,) and nodes ``C`` (s,); invariants: ``A.sum(1) == C``, ``B.sum() == 1``.

    For the second-order system ``q̈ = a(q, q̇)`` the stages are linear in
    ``S = [q, dq, a_1, …, a_s]``: stage i evaluates ``a`` at

    .. math:: q_i = q + h c_i \dot q + h^2 (A^2)_{i\cdot}\, a, \qquad
              \dot q_i = \dot q + h A_{i\cdot}\, a,

    and the step ends at ``q' = q + h q̇ + h² (BᵀA)·a``, ``q̇' = q̇ + h Bᵀa``. This is exactly the
    tableau applied to (q, dq); :meth:`matrices` gives those coefficients for a step ``h``, so each
    stage is one small matrix product (the simulator's lean loop uses the same matrices).
    """

    A: ClassVar[np.ndarray]
    B: ClassVar[np.ndarray]
    C: ClassVar[np.ndarray]

    def matrices(self, h: float):
        """Coefficients for step ``h`` [s]: ``(stages, final)``; ``stages[i]`` has shape
        (2, 2 + i) and maps ``S[:2 + i]`` to ``(q_i, dq_i)``; ``final`` (2, 2 + s) maps ``S`` to
        the new state."""
        cache = getattr(self, "_cache", None)
        if cache is not None and cache[0] == h:
            return cache[1]
        A, B, C = self.A, self.B, self.C
        s = len(B)
        A2, BA = A @ A, B @ A
        stages = []
        for i in range(s):
            M = np.zeros((2, 2 + i))
            M[0, 0], M[0, 1], M[1, 1] = 1.0, h * C[i], 1.0
            M[0, 2:] = h * h * A2[i, :i]
            M[1, 2:] = h * A[i, :i]
            stages.append(M)
        final = np.zeros((2, 2 + s))
        final[0, 0], final[0, 1], final[1, 1] = 1.0, h, 1.0
        final[0, 2:] = h * h * BA
        final[1, 2:] = h * B
        self._cache = (h, (stages, final))
        return stages, final

    def _step(self, plant, q, dq, h, q_out, dq_out):
        stages, final = self.matrices(h)
        s = len(stages)
        S = np.empty((2 + s, q.shape[0]))
        S[0], S[1] = q, dq
        S[2] = plant.ddq(q, dq)
        for i in range(1, s):
            y = stages[i] @ S[:2 + i]
            S[2 + i] = plant.ddq(y[0], y[1])
        y = final @ S
        q_out[:] = y[0]
        dq_out[:] = y[1]
        return S[2].copy()


class ExplicitEuler(ExplicitRungeKutta):
    """Forward Euler: q' = q + h dq, dq' = dq + h ddq(q, dq). Order 1; energy grows."""

    name = "explicit_euler"
    order = 1
    A = np.zeros((1, 1))
    B = np.array([1.0])
    C = np.array([0.0])


class RK4(ExplicitRungeKutta):
    """Classical 4-stage Runge–Kutta. Order 4."""

    name = "rk4"
    order = 4
    A = np.array([[0.0, 0.0, 0.0, 0.0],
                  [0.5, 0.0, 0.0, 0.0],
                  [0.0, 0.5, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])
    B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0
    C = np.array([0.0, 0.5, 0.5, 1.0])


class SemiImplicitEuler(Integrator):
    """Symplectic (semi-implicit) Euler on (q, dq): dq' = dq + h ddq(q, dq), q' = q + h dq'.

    The article's scheme. Order 1. Symplectic only for constant M; for a multi-link arm its energy
    drifts secularly (see the module docstring).
    """

    name = "semi_implicit_euler"
    order = 1

    def _step(self, plant, q, dq, h, q_out, dq_out):
        a = plant.ddq(q, dq)
        np.multiply(a, h, out=dq_out)
        dq_out += dq
        np.multiply(dq_out, h, out=q_out)
        q_out += q
        return a


class ImplicitMidpoint(Integrator):
    """Implicit midpoint rule on the canonical state (q, p = M(q) dq). Order 2, symplectic.

    Args:
        tol: relative tolerance of the fixed-point solve, per component ``|Δ| ≤ tol (1 + |x|)``.
        max_iter: iterations before :class:`SimulationDiverged` is raised.

    Attributes:
        max_iterations_used: the largest iteration count any step needed so far.
    """

    name = "implicit_midpoint"
    order = 2
    implicit = True

    def __init__(self, tol: float = 1e-12, max_iter: int = 100):
        if not tol > 0 or int(max_iter) < 1:
            raise InvalidInput(f"implicit_midpoint needs tol > 0 and max_iter >= 1, "
                               f"got tol={tol}, max_iter={max_iter}")
        self.tol = float(tol)
        self.max_iter = int(max_iter)
        self.max_iterations_used = 0

    def describe(self) -> str:
        return f"{self.name} (fixed-point solve to {self.tol:g} relative)"

    def _step(self, plant, q, dq, h, q_out, dq_out):
        a0 = plant.ddq(q, dq)
        p0 = plant.mass(q) @ dq
        q1 = q + h * dq + h * h * a0          # predictor: a semi-implicit Euler step
        v1 = dq + h * a0
        p1 = plant.mass(q1) @ v1
        for it in range(1, self.max_iter + 1):
            qm = 0.5 * (q + q1)
            pm = 0.5 * (p0 + p1)
            vm = np.linalg.solve(plant.mass(qm), pm)
            q_new = q + h * vm
            p_new = p0 + h * plant.momentum_rate(qm, vm)
            dq_err = np.max(np.abs(q_new - q1) / (1.0 + np.abs(q_new)))
            dp_err = np.max(np.abs(p_new - p1) / (1.0 + np.abs(p_new)))
            q1, p1 = q_new, p_new
            if dq_err <= self.tol and dp_err <= self.tol:
                break
            if not (np.isfinite(dq_err) and np.isfinite(dp_err)):
                it = self.max_iter + 1
                break
        else:
            it = self.max_iter + 1
        if it > self.max_iter:
            raise SimulationDiverged(
                f"implicit_midpoint: the implicit equation did not converge to {self.tol:g} in "
                f"{self.max_iter} iterations (reduce dt)", step=-1, time=float("nan"))
        self.max_iterations_used = max(self.max_iterations_used, it)
        q_out[:] = q1
        dq_out[:] = np.linalg.solve(plant.mass(q1), p1)
        return a0


INTEGRATORS = {cls.name: cls for cls in (ExplicitEuler, SemiImplicitEuler, RK4, ImplicitMidpoint)}
"""Integrator classes by name (the CLI spells them with hyphens: ``semi-implicit-euler``)."""


def get_integrator(spec) -> Integrator:
    """An :class:`Integrator` from a name (underscores or hyphens), a class, or an instance.

    Raises:
        InvalidInput: unknown name; the message lists the valid ones.
    """
    if isinstance(spec, Integrator):
        return spec
    if isinstance(spec, type) and issubclass(spec, Integrator):
        return spec()
    key = str(spec).strip().lower().replace("-", "_")
    if key not in INTEGRATORS:
        raise InvalidInput(f"unknown integrator {spec!r}; choose one of: "
                           f"{', '.join(n.replace('_', '-') for n in INTEGRATORS)}")
    return INTEGRATORS[key]()
