"""Newton–Euler forward dynamics for planar chains: the O(n) articulated-body path and the solve.

:class:`ArticulatedForward` is the forward-dynamics half of
:class:`~urdfdyn.engines.newton_euler.NewtonEulerDynamics`: batched articulated-body forward
dynamics (:mod:`urdfdyn.engines._planar_aba`) with the singular-M policy read from the diagonal of
M the recursion carries, and the Cholesky solve it equals (the O(n³) reference of the tests).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._planar import blocks
from ._planar_aba import aba, aba_one, chunk_states, state_blocks
from .base import MASSLESS_RATIO, FloatArray, _massless
from .batching import solve_spd

__all__ = ["ArticulatedForward"]


class ArticulatedForward:
    """Forward dynamics of a planar Newton–Euler engine (``chain``, ``_links``, ``_mass``, ...)."""

    _row_threads: Any = None   # the compiled batch's threads (RowThreads), made on first use

    def _forward_aba(self: Any, Q: FloatArray, V: FloatArray, T: FloatArray) -> FloatArray:
        """Batched articulated-body forward dynamics of (B, n) states, in chunks; the policy.

        With the engine's ``threads`` set (and numba importable), the batch runs the compiled
        kernel of :mod:`~urdfdyn.engines._planar_batch_kernels` on that many threads; otherwise
        the numpy recursion. The diagonal of M the recursion carries gives the singular-M check
        (:meth:`_check_diagonal`); a non-finite q̈ for finite inputs goes to
        :meth:`~urdfdyn.engines.base.Engine.check_solution`.
        """
        B, n = Q.shape
        if B == 1:
            try:
                ddq, diagonal = aba_one(self._links, self.chain.g, Q[0], V[0], T[0])
            except (ValueError, ZeroDivisionError):   # non-finite q (math.cos(inf)): numpy
                pass
            else:
                self._check_diagonal(Q, np.array([diagonal]))
                return self.check_solution(ddq[None], Q, V, T)
        threads = getattr(self, "threads", None)
        if threads is not None and B > 1 and (jit := self._batch_kernels()) is not None:
            out, diag = np.empty((B, n)), np.empty((B, n))
            rows = (np.ascontiguousarray(x) for x in (Q, V, T))
            if self._row_threads is None:
                self._row_threads = jit.RowThreads()
            self._row_threads.run(jit.aba_rows, threads, (self._jit_links, self.chain.g),
                                  (*rows, out, diag))
            self._check_diagonal(Q, diag)
            return self.check_solution(out, Q, V, T)
        out = np.empty((B, n))
        for s in state_blocks(B, chunk_states(n)):
            diag = np.empty((s.stop - s.start, n))
            with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
                aba(self.chain, Q[s], V[s], T[s], out[s], diag)
            self._check_diagonal(Q[s], diag)
            self.check_solution(out[s], Q[s], V[s], T[s])
        return out

    def _check_diagonal(self: Any, Q: FloatArray, diag: FloatArray) -> None:
        """:meth:`~urdfdyn.engines.base.Engine.check_mass` from diag M (B, n) alone.

        When a joint moves no mass, M of the few states that decide it (the one with the largest
        diagonal entry, and for each such joint the one where its entry is smallest) names the
        same joints as M of all B states would.
        """
        if not diag.size or diag.min() > MASSLESS_RATIO * diag.max():   # the usual case
            return
        absd = np.abs(diag)
        bad = _massless(absd)
        if not bad.any():
            return
        finite = np.where(np.isfinite(absd), absd, np.nan)
        rows = {int(np.nanargmax(finite.max(axis=1)))}
        rows |= {int(np.nanargmin(finite[:, j])) for j in np.flatnonzero(bad.any(axis=0))}
        M = self._mass(Q[sorted(rows)])
        self.check_mass(M)
        raise self.singular_error(M)

    def _forward_by_solve(self: Any, Q: FloatArray, V: FloatArray, T: FloatArray) -> FloatArray:
        """Ddq = M⁻¹ (τ − RNEA(q, dq, 0)) by a Cholesky solve, (B, n): the O(n³) reference."""
        out = np.empty_like(T)
        for s in blocks(len(Q), self.n_dof):
            rhs = T[s] - self._rnea(Q[s], V[s], np.zeros_like(V[s]))
            M = self._mass(Q[s])
            self.check_mass(M)
            try:
                out[s] = solve_spd(M, rhs)
            except np.linalg.LinAlgError:
                raise self.singular_error(M) from None
        return out
