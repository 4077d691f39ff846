"""The one object a cross-check's rows and diagnoses share: :class:`CheckContext`.

:func:`~urdfdyn.check.crosscheck.crosscheck` builds it once (the sampled states, the reference's
values, the tolerances, the joint names) and fills ``found`` and ``rows`` as it compares; the
diagnosis (:mod:`~urdfdyn.check.diagnosis`) and the structural rows
(:mod:`~urdfdyn.check.structure`) read it instead of taking the pieces one by one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ..engines.base import Engine
    from ..engines.user import UserEngine
    from .report import Row

__all__ = ["CheckContext"]

FloatArray = NDArray[np.float64]


@dataclass(eq=False)
class CheckContext:
    """What one cross-check compares.

    Attributes:
        engine: the user's engine, wrapped (:class:`~urdfdyn.engines.user.UserEngine`).
        reference: the reference engine (normally Pinocchio).
        q, dq, ddq: the sampled states [rad, rad/s, rad/s²], shape (B, n) each.
        tol: relative tolerance per row name.
        names: the joint names, in reference order (n,).
        ref: the reference's values per row name (``"M"``, ``"g"``, ``"C·dq"``, ``"tau"``, ...).
        kappa: κ(M) of the reference's M per state, shape (B,) (rows through a solve with M
            are split by it: :func:`~urdfdyn.check.rows.solve_rows`).
        q_configuration: for a floating-base reference, the states' Pinocchio configurations
            (B, nq) (``worst_state["q_configuration"]``), else ``None``.
        found: the engine's values per row name, filled as rows are compared.
        rows: the report's rows, in order.
        causes: the exceptions behind failed calls of the user's code (for ``--debug``).
    """

    engine: UserEngine
    reference: Engine
    q: FloatArray
    dq: FloatArray
    ddq: FloatArray
    tol: dict[str, float]
    names: tuple[str, ...]
    ref: dict[str, FloatArray]
    kappa: FloatArray
    q_configuration: FloatArray | None = None
    found: dict[str, FloatArray] = field(default_factory=dict)
    rows: list[Row] = field(default_factory=list)
    causes: list[BaseException] = field(default_factory=list)

    @property
    def zero(self) -> FloatArray:
        """Zeros of the states' shape (B, n), for probes with dq = 0 or ddq = 0."""
        return np.zeros_like(self.q)

    @property
    def states(self) -> dict[str, FloatArray]:
        """The states by name, for a row's ``worst_state``."""
        states = {"q": self.q, "dq": self.dq, "ddq": self.ddq}
        if self.q_configuration is not None:
            states["q_configuration"] = self.q_configuration
        return states

    def failed(self, quantity: str) -> Row | None:
        """The failed row named ``quantity``, or ``None`` when it passed or is absent."""
        return next((r for r in self.rows if r.quantity == quantity and not r.passed), None)
