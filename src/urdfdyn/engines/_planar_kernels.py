r"""Jitted (numba) single-state kernels of the planar engines: their formulas for one state.

For one state of a 6-link arm, numpy's per-call overhead (about a microsecond per operation on
tiny arrays) is most of the time of the readable implementations in
:mod:`~urdfdyn.engines.newton_euler` and :mod:`~urdfdyn.engines.lagrangian`; these kernels are
those formulas written as scalar loops and compiled by numba (``cache=True``: compiled once per
machine, then loaded from numba's cache). They are the *fast* path only: the numpy engines stay
the reference, and ``tests/test_single_state.py`` checks every kernel against them on random arms.

This module imports numba at its top; the engines import it lazily, at their first single-state
call (:func:`urdfdyn.engines._planar_jit.kernels`).

Arguments: ``links`` is the arm's (4, n) array of masses m [kg], lengths L [m], joint-to-COM
distances r [m] and COM inertias I [kg·m²]; ``g`` gravity along −z [m/s²]; ``q`` [rad], ``dq``
[rad/s], ``ddq`` [rad/s²], ``tau`` [N·m] one state of shape (n,) each. A vector of another length
raises ``ValueError`` (the engines then take their general path, which names the problem).
Angles are absolute, φ_i = Σ_{k≤i} q_k; u_i = (cos φ_i, sin φ_i) in the x–z plane.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from .base import MASSLESS_RATIO

__all__ = ["ne_rnea", "ne_gravity", "ne_mass", "ne_forward", "lag_gravity", "lag_inverse",
           "lag_mass", "lag_forward"]

# error_model="numpy": a division by zero gives inf or NaN (caught by _solve), never an exception
_jit: Any = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _check(links: Any, a: Any) -> int:
    """n, after checking that ``a`` has n entries (``ValueError`` otherwise)."""
    n = links.shape[1]
    if a.shape[0] != n:
        raise ValueError("state of the wrong length")
    return n


@_jit
def _directions(q: Any) -> tuple[Any, Any]:
    """(cos φ_i, sin φ_i) of the absolute link angles, (n,) each."""
    n = q.shape[0]
    ux, uz = np.empty(n), np.empty(n)
    phi = 0.0
    for i in range(n):
        phi += q[i]
        ux[i], uz[i] = math.cos(phi), math.sin(phi)
    return ux, uz


# ---------------------------------------------------------------------- Newton–Euler
@_jit
def ne_rnea(links: Any, g: float, q: Any, dq: Any, ddq: Any) -> Any:
    """τ = RNEA(q, dq, ddq) [N·m], (n,): outward accelerations, inward forces and moments.

    The recursion of :meth:`NewtonEulerDynamics._rnea_one`: spin_i = (iα_i − ω_i²) u_i, COM
    acceleration a_i + spin_i r_i, next joint a_i + spin_i L_i from a_0 = +g ẑ; inward
    f_i = m_i a_ci + f_{i+1}, τ_i = Σ_{k≥i} I_k α_k + u_k × (r_k m_k a_ck + L_k f_{k+1}).
    """
    n = _check(links, q)
    _check(links, dq)
    _check(links, ddq)
    m, L, r, I = links[0], links[1], links[2], links[3]
    ux, uz = _directions(q)
    alpha, Fx, Fz = np.empty(n), np.empty(n), np.empty(n)
    omega = acc = 0.0
    ax, az = 0.0, g
    for i in range(n):
        omega += dq[i]
        acc += ddq[i]
        w2 = omega * omega
        sx = -w2 * ux[i] - acc * uz[i]           # spin = (−ω² + iα) u
        sz = -w2 * uz[i] + acc * ux[i]
        alpha[i] = acc
        Fx[i] = m[i] * (ax + sx * r[i])
        Fz[i] = m[i] * (az + sz * r[i])
        ax += sx * L[i]
        az += sz * L[i]
    tau = np.empty(n)
    fx = fz = moment = 0.0
    for i in range(n - 1, -1, -1):
        xx = r[i] * Fx[i] + L[i] * fx
        xz = r[i] * Fz[i] + L[i] * fz
        moment += I[i] * alpha[i] + (ux[i] * xz - uz[i] * xx)
        fx += Fx[i]
        fz += Fz[i]
        tau[i] = moment
    return tau


@_jit
def ne_gravity(links: Any, g: float, q: Any) -> Any:
    """g(q) = RNEA(q, 0, 0) [N·m], (n,)."""
    zero = np.zeros(q.shape[0])
    return ne_rnea(links, g, q, zero, zero)


@_jit
def ne_mass(links: Any, q: Any) -> Any:
    """M(q) [kg·m²], (n, n), by composite bodies (:meth:`NewtonEulerDynamics._mass_one`).

    For j ≤ i, ``M[i, j] = D_i + (p_i − p_j)·H_i`` with ``H_i = Σ_{k≥i} m_k (c_k − p_i)`` and
    ``D_i = Σ_{k≥i} I_k + m_k |c_k − p_i|²``, carried inward by the shift d = L_i u_i.
    """
    n = _check(links, q)
    m, L, r, I = links[0], links[1], links[2], links[3]
    ux, uz = _directions(q)
    px, pz = np.empty(n), np.empty(n)
    jx = jz = 0.0
    for i in range(n):
        px[i], pz[i] = jx, jz
        jx += L[i] * ux[i]
        jz += L[i] * uz[i]
    M = np.empty((n, n))
    Hx = Hz = K = m_out = I_out = 0.0            # the composite of links > i about joint i + 1
    for i in range(n - 1, -1, -1):
        dx, dz = L[i] * ux[i], L[i] * uz[i]
        K += 2.0 * (dx * Hx + dz * Hz) + m_out * L[i] * L[i]
        Hx += m_out * dx
        Hz += m_out * dz                          # now about joint i
        K += m[i] * r[i] * r[i]
        Hx += m[i] * r[i] * ux[i]
        Hz += m[i] * r[i] * uz[i]
        m_out += m[i]
        I_out += I[i]
        D = I_out + K
        M[i, i] = D
        for j in range(i):
            M[i, j] = M[j, i] = D + (px[i] - px[j]) * Hx + (pz[i] - pz[j]) * Hz
    return M


@_jit
def ne_forward(links: Any, g: float, q: Any, dq: Any, tau: Any) -> tuple[Any, bool]:
    """(ddq = M⁻¹ (τ − RNEA(q, dq, 0)) [rad/s²], ok): see :func:`_solve` for ``ok``."""
    _check(links, tau)
    rhs = tau - ne_rnea(links, g, q, dq, np.zeros(q.shape[0]))
    return _solve(ne_mass(links, q), rhs)


# ---------------------------------------------------------------------- Lagrangian
@_jit
def _points(links: Any, q: Any) -> tuple[Any, Any, Any, Any, Any, Any]:
    """Directions u, joints p and COMs c [m]: (ux, uz, px, pz, cx, cz), (n,) each."""
    n = q.shape[0]
    L, r = links[1], links[2]
    ux, uz = _directions(q)
    px, pz, cx, cz = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    jx = jz = 0.0
    for i in range(n):
        px[i], pz[i] = jx, jz
        cx[i], cz[i] = jx + r[i] * ux[i], jz + r[i] * uz[i]
        jx += L[i] * ux[i]
        jz += L[i] * uz[i]
    return ux, uz, px, pz, cx, cz


@_jit
def _suffix(values: Any) -> Any:
    """Σ_{i≥s} values_i for every s, (n,)."""
    out = np.empty(values.shape[0])
    total = 0.0
    for i in range(values.shape[0] - 1, -1, -1):
        total += values[i]
        out[i] = total
    return out


@_jit
def lag_mass(links: Any, q: Any) -> Any:
    """M = Σ_i m_i J_iᵀ J_i + I_i Jωᵀ Jω [kg·m²], (n, n).

    With ``J_i[:, j] = i (c_i − p_j)`` for j ≤ i: ``M[j, k] = Σ_{i≥max(j,k)} m_i (c_i − p_j)·
    (c_i − p_k) + Σ_{i≥max(j,k)} I_i``.
    """
    n = _check(links, q)
    m = links[0]
    _, _, px, pz, cx, cz = _points(links, q)
    I_rot = _suffix(links[3])
    M = np.empty((n, n))
    for j in range(n):
        for k in range(j + 1):
            s = 0.0
            for i in range(j, n):
                s += m[i] * ((cx[i] - px[j]) * (cx[i] - px[k]) + (cz[i] - pz[j]) * (cz[i] - pz[k]))
            M[j, k] = M[k, j] = s + I_rot[j]
    return M


@_jit
def lag_gravity(links: Any, g: float, q: Any) -> Any:
    """g(q) = ∂V/∂q = Σ_{i≥j} m_i g (c_i − p_j)_x [N·m], (n,)."""
    n = _check(links, q)
    m = links[0]
    _, _, px, _, cx, _ = _points(links, q)
    out = np.empty(n)
    for j in range(n):
        s = 0.0
        for i in range(j, n):
            s += m[i] * g * (cx[i] - px[j])
        out[j] = s
    return out


@_jit
def lag_inverse(links: Any, g: float, q: Any, dq: Any, ddq: Any) -> Any:
    """τ = Σ J_iᵀ m_i (J_i ddq + J̇_i dq + g ẑ) + I_i Jωᵀ Jω ddq [N·m], (n,).

    ``J̇_i dq = −Σ_{k<i} ω_k² L_k u_k − ω_i² r_i u_i`` (the COM's centripetal acceleration).
    """
    n = _check(links, q)
    _check(links, dq)
    _check(links, ddq)
    m, L, r = links[0], links[1], links[2]
    ux, uz, px, pz, cx, cz = _points(links, q)
    I_rot = _suffix(links[3])
    ax, az = np.empty(n), np.empty(n)     # a_i = J_i ddq + J̇_i dq + g ẑ, the COM's acceleration
    omega = cx_ = cz_ = 0.0               # cx_, cz_: −Σ_{k<i} ω_k² L_k u_k
    for i in range(n):
        omega += dq[i]
        w2 = omega * omega
        sx = sz = 0.0
        for k in range(i + 1):            # J_i ddq: Σ_k ddq_k i (c_i − p_k)
            sx -= ddq[k] * (cz[i] - pz[k])
            sz += ddq[k] * (cx[i] - px[k])
        ax[i] = sx + cx_ - w2 * r[i] * ux[i]
        az[i] = sz + cz_ - w2 * r[i] * uz[i] + g
        cx_ -= w2 * L[i] * ux[i]
        cz_ -= w2 * L[i] * uz[i]
    tau = np.empty(n)
    for j in range(n):
        s = 0.0
        for i in range(j, n):             # J_i[:, j] · m_i a_i
            s += m[i] * (-(cz[i] - pz[j]) * ax[i] + (cx[i] - px[j]) * az[i])
        for k in range(n):                # Σ_k I_rot[max(j, k)] ddq_k
            s += I_rot[max(j, k)] * ddq[k]
        tau[j] = s
    return tau


@_jit
def lag_forward(links: Any, g: float, q: Any, dq: Any, tau: Any) -> tuple[Any, bool]:
    """(ddq = M⁻¹ (τ − C dq − g) [rad/s²], ok): see :func:`_solve` for ``ok``."""
    _check(links, tau)
    rhs = tau - lag_inverse(links, g, q, dq, np.zeros(q.shape[0]))
    return _solve(lag_mass(links, q), rhs)


# ---------------------------------------------------------------------- the solve
@_jit
def _solve(M: Any, b: Any) -> tuple[Any, bool]:
    """(x, ok): M x = b by Cholesky; ``ok`` is False where the engines' policy must decide.

    Not ok when a diagonal entry of M is at most ``MASSLESS_RATIO`` of the largest (what
    :meth:`Engine.check_mass` refuses), when a pivot is not positive, or when x is not finite:
    the engine then runs its reference path, which raises the singular-M error or returns what
    it returns for that state (e.g. NaN for a non-finite input).
    """
    n = b.shape[0]
    x = np.empty(n)
    if n == 0:
        return x, True
    dmin, dmax = M[0, 0], M[0, 0]
    for i in range(n):
        dmin, dmax = min(dmin, M[i, i]), max(dmax, M[i, i])
    if not dmin > MASSLESS_RATIO * dmax:
        return x, False
    C = np.zeros((n, n))
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= C[j, k] * C[j, k]
        if not s > 0.0:
            return x, False
        d = math.sqrt(s)
        C[j, j] = d
        for i in range(j + 1, n):
            t = M[i, j]
            for k in range(j):
                t -= C[i, k] * C[j, k]
            C[i, j] = t / d
    for i in range(n):                    # C y = b
        t = b[i]
        for k in range(i):
            t -= C[i, k] * x[k]
        x[i] = t / C[i, i]
    for i in range(n - 1, -1, -1):        # Cᵀ x = y
        t = x[i]
        for k in range(i + 1, n):
            t -= C[k, i] * x[k]
        x[i] = t / C[i, i]
    for i in range(n):
        if not math.isfinite(x[i]):
            return x, False
    return x, True
