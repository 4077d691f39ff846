"""The derivative methods a user's engine may define, found and called: :func:`user_derivatives`.

A user's engine may define any of these (``n`` = number of joints; every matrix's entry
``[i, j]`` is the derivative of the i-th output with respect to the j-th input; one state
``(n,)`` at a time or batches ``(B, n)``, decided per method as for the protocol methods):

======================================  ==================================================
method                                  returns
======================================  ==================================================
``rnea_derivatives(q, dq, ddq)``        ``(∂τ/∂q, ∂τ/∂dq)`` or ``(∂τ/∂q, ∂τ/∂dq, ∂τ/∂ddq)``
``aba_derivatives(q, dq, tau)``         ``(∂ddq/∂q, ∂ddq/∂dq)`` or ``(…, ∂ddq/∂τ)``
``dtau_dq(q, dq, ddq)``                 ``∂τ/∂q`` (n, n)
``dtau_dv(q, dq, ddq)``                 ``∂τ/∂dq`` (n, n)  (v = dq, as in Pinocchio)
``dtau_da(q, dq, ddq)``                 ``∂τ/∂ddq`` = M (n, n)  (a = ddq)
``dddq_dq(q, dq, tau)``                 ``∂ddq/∂q`` (n, n), at τ fixed
``dddq_dv(q, dq, tau)``                 ``∂ddq/∂dq`` (n, n)
``dddq_dtau(q, dq, tau)``               ``∂ddq/∂τ`` = M⁻¹ (n, n)
``linearize(q, dq, tau)``               ``(A, B)``: (2n, 2n) and (2n, n), x = (q, dq), u = τ
======================================  ==================================================

A separate method wins over the same matrix from a combined one. urdfdyn's own engines with
derivatives (Pinocchio, the planar engines) follow the same names, so
``--engine newton-euler --derivatives`` checks them too.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..engines._user_calls import UserMethod, call_user
from ..engines.base import Engine, FloatArray
from ..errors import EngineError, InvalidInput, UrdfDynError

__all__ = ["QUANTITIES", "ACCEPTED_METHODS", "Quantity", "UserDerivatives", "user_derivatives"]


@dataclass(frozen=True)
class Quantity:
    """One derivative the check compares.

    Attributes:
        row: the report row's name (``"∂τ/∂q"``).
        family: ``"rnea"`` (arguments q, dq, ddq), ``"aba"`` (q, dq, tau) or ``"linearize"``.
        index: its place in the combined method's tuple.
        separate: the name of its own method (``None`` for A and B).
        unit: unit of its entries.
        output, variable: the symbols of the entry labels ``∂output[joint]/∂variable[joint]``.
    """

    row: str
    family: str
    index: int
    separate: str | None
    unit: str
    output: str
    variable: str


QUANTITIES = (
    Quantity("∂τ/∂q", "rnea", 0, "dtau_dq", "N·m/rad", "τ", "q"),
    Quantity("∂τ/∂dq", "rnea", 1, "dtau_dv", "N·m·s/rad", "τ", "dq"),
    Quantity("∂τ/∂ddq", "rnea", 2, "dtau_da", "kg·m²", "τ", "ddq"),
    Quantity("∂ddq/∂q", "aba", 0, "dddq_dq", "1/s²", "ddq", "q"),
    Quantity("∂ddq/∂dq", "aba", 1, "dddq_dv", "1/s", "ddq", "dq"),
    Quantity("∂ddq/∂τ", "aba", 2, "dddq_dtau", "1/(kg·m²)", "ddq", "τ"),
    Quantity("A", "linearize", 0, None, "", "ẋ", "x"),
    Quantity("B", "linearize", 1, None, "", "ẋ", "τ"),
)
"""The compared derivatives, in report order."""

COMBINED = {"rnea": "rnea_derivatives", "aba": "aba_derivatives", "linearize": "linearize"}

ACCEPTED_METHODS = ("rnea_derivatives", "aba_derivatives",
                    *(q.separate for q in QUANTITIES if q.separate), "linearize")
"""Every method name the check looks for."""


def _picker(fn: Callable[..., Any], method: str, index: int, smallest: int
            ) -> Callable[..., Any]:
    """``fn(*args)[index]``, with a clear error when ``fn`` does not return a tuple."""
    def pick(*args: Any) -> Any:
        out = fn(*args)
        if not isinstance(out, (tuple, list)) or len(out) < max(smallest, index + 1):
            got = (f"a {type(out).__name__} of {len(out)}" if isinstance(out, (tuple, list))
                   else type(out).__name__)
            raise EngineError(f"{method} returned {got}; it must return a tuple of "
                              f"{smallest} matrices or more (see urdfdyn.check."
                              "derivative_protocol)")
        return out[index]
    return pick


@dataclass
class UserDerivatives:
    """The derivative methods found on a user's engine, callable on (B, n) model-order arrays.

    Attributes:
        name: the engine's name, for the report.
        sources: per row name, the user's method it comes from (``"rnea_derivatives[1]"``).
    """

    name: str
    n: int
    methods: dict[str, UserMethod]
    sources: dict[str, str]
    perm: np.ndarray | None = None

    def provides(self, row: str) -> bool:
        """Whether the user's engine gives the row's matrix."""
        return row in self.methods

    def __call__(self, row: str, *arrays: FloatArray) -> FloatArray:
        """The user's matrix for the row at (B, n) states in the model's joint order."""
        if self.perm is not None:
            arrays = tuple(a[:, self.perm] for a in arrays)
        out = self.methods[row](*arrays)
        if self.perm is None:
            return out
        inv = np.argsort(self.perm)
        n = self.n
        rows = np.concatenate([inv, inv + n]) if out.shape[1] == 2 * n else inv
        cols = np.concatenate([inv, inv + n]) if out.shape[2] == 2 * n else inv
        return out[:, rows][:, :, cols]


def _shape(q: Quantity, n: int) -> tuple[int, int]:
    if q.row == "A":
        return (2 * n, 2 * n)
    return (2 * n, n) if q.row == "B" else (n, n)


def _tuple_length(fn: Callable[..., Any], args: Sequence[FloatArray] | None) -> int | None:
    """How many matrices a combined method returns for one state (``None``: unknown)."""
    if args is None:
        return None
    try:
        out = call_user(fn, "probe", *args)
    except UrdfDynError:   # the rows report the user's error where it matters
        return None
    return len(out) if isinstance(out, (tuple, list)) else None


def user_derivatives(obj: object, n: int, model_names: Sequence[str], *,
                     name: str | None = None, joint_names: Sequence[str] | None = None,
                     probe: Mapping[str, Sequence[FloatArray]] | None = None
                     ) -> UserDerivatives:
    """The derivative methods of ``obj`` (see the module docstring's table).

    Args:
        obj: the user's engine object (or a urdfdyn engine with derivatives).
        n: the model's number of joints.
        model_names: the model's joint names, in its order.
        name: the engine's name for the report (default: its ``name`` or class name).
        joint_names: the user's joint order by name, when it differs from the model's.
        probe: one state per family (``"rnea"``: (q, dq, ddq), ``"aba"``: (q, dq, tau), each
            (n,) in the model's order) on which a combined method is called once to learn
            whether it returns the optional third matrix.

    Raises:
        EngineError: ``obj`` defines none of :data:`ACCEPTED_METHODS` (the message lists them).
        InvalidInput: ``joint_names`` that are not a permutation of the model's.
    """
    perm = None
    if joint_names is not None:
        names = [str(x) for x in joint_names]
        if sorted(names) != sorted(model_names) or len(names) != n:
            raise InvalidInput(f"joint names {', '.join(names)} are not a permutation of the "
                               f"model's: {', '.join(model_names)}")
        perm = np.array([list(model_names).index(x) for x in names])
        if np.array_equal(perm, np.arange(n)):
            perm = None
    found: dict[str, UserMethod] = {}
    sources: dict[str, str] = {}
    label = name or getattr(obj, "name", None) or type(obj).__name__
    lengths: dict[str, int | None] = {}
    for q in QUANTITIES:
        fn = getattr(obj, q.separate, None) if q.separate else None
        source = q.separate
        if not callable(fn):
            method_name = COMBINED[q.family]
            combined = getattr(obj, method_name, None)
            if not callable(combined):
                continue
            if q.index == 2:   # optional: only when the method returns it
                if method_name not in lengths:
                    args = (probe or {}).get(q.family)
                    if args is not None and perm is not None:
                        args = [np.asarray(a)[perm] for a in args]
                    lengths[method_name] = _tuple_length(combined, args)
                if lengths[method_name] == 2:
                    continue
            fn = _picker(combined, method_name, q.index, 2)
            source = f"{method_name}[{q.index}]"
        method = UserMethod(fn, f"{source} ({q.row})", _shape(q, n))
        if isinstance(obj, Engine):   # the contract: every method takes batches
            method.batched = True
        found[q.row] = method
        sources[q.row] = str(source)
    if not found:
        raise EngineError(f"{label} defines no derivative method; define any of "
                          f"{', '.join(ACCEPTED_METHODS)} (see `urdfdyn check --help` and the "
                          "README's \"Derivatives and linearisation\")")
    return UserDerivatives(name=str(label), n=n, methods=found, sources=sources, perm=perm)
