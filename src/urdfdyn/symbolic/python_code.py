"""Plain numpy code of a :class:`~urdfdyn.symbolic.model.SymbolicModel`: :func:`to_python`.

The generated module defines one class that implements urdfdyn's engine protocol
(``mass_matrix``, ``coriolis_matrix``, ``gravity_vector``, ``inverse_dynamics``,
``forward_dynamics``, ``kinetic_energy``, ``potential_energy``), each taking a single state
``(n,)`` or a batch ``(..., n)``; it needs numpy only. Its parameters are baked in from an arm, or
given to the constructor (``Planar3Dynamics(arm)`` or ``Planar3Dynamics(m1=..., ...)``), so
``urdfdyn check URDF --engine FILE.py:CLASS`` runs it on the arm of a planar URDF.
"""

from __future__ import annotations

import keyword
from typing import TYPE_CHECKING, Any

import sympy
from sympy.printing.numpy import NumPyPrinter

from ..errors import InvalidInput
from .model import SymbolicModel

if TYPE_CHECKING:
    from ..model.arm import PlanarArm

__all__ = ["to_python", "numeric"]

def to_python(sym: SymbolicModel, arm: "PlanarArm | None" = None, *,
              class_name: str | None = None) -> str:
    """Python source of an engine class evaluating ``sym`` with numpy.

    Args:
        sym: the symbolic model.
        arm: a PlanarArm whose parameter values become the class's defaults (``None``: the
            constructor needs an arm or every parameter).
        class_name: the class name, a Python identifier (default ``Planar{n}Dynamics``).

    Returns:
        the module's source text (ends with a newline).

    Raises:
        InvalidInput: ``class_name`` is not an identifier, or the arm has another size.
    """
    name = class_name or f"Planar{sym.n}Dynamics"
    if not name.isidentifier() or keyword.iskeyword(name):
        raise InvalidInput(f"class name {name!r} is not a Python identifier")
    defaults = {} if arm is None else {str(k): v for k, v in sym.values(arm).items()}
    names = tuple(str(p) for p in sym.parameters())
    n = sym.n
    lines = [_HEADER.format(n=n, name=name, source=_source(arm)),
             f"class {name}:",
             f'    """M(q), C(q, dq), g(q), T and V of the planar {n}-link chain (SI units)."""',
             "",
             f"    n_dof = {n}",
             f"    PARAMETER_NAMES = {_names(names)}",
             f"    DEFAULTS = {_mapping(defaults)}",
             _CONSTRUCTOR.format(n=n),
             _method("mass_matrix", "q", "inertia matrix M [kg m^2], shape (..., n, n)",
                     sym, _matrix_entries(sym.M), (n, n)),
             _method("coriolis_matrix", "q, dq",
                     "Christoffel Coriolis matrix C [kg m^2/s], shape (..., n, n)",
                     sym, _matrix_entries(sym.C), (n, n)),
             _method("gravity_vector", "q", "generalized gravity g = dV/dq [N m], shape (..., n)",
                     sym, [((i,), sym.g[i]) for i in range(n)], (n,)),
             _method("kinetic_energy", "q, dq", "kinetic energy T [J], shape (...)",
                     sym, [((), sym.T)], ()),
             _method("potential_energy", "q", "potential energy V [J], shape (...)",
                     sym, [((), sym.V)], ()),
             _DYNAMICS]
    return "\n".join(lines)


def numeric(sym: SymbolicModel, arm: "PlanarArm") -> Any:
    """An engine object evaluating ``sym`` with the values of ``arm`` (from :func:`to_python`).

    Args:
        sym: the symbolic model.
        arm: a PlanarArm with ``sym.n`` links.
    """
    namespace: dict[str, Any] = {"__name__": "urdfdyn_symbolic_numeric"}
    exec(compile(to_python(sym, arm), "<urdfdyn.symbolic>", "exec"), namespace)  # noqa: S102
    return namespace[f"Planar{sym.n}Dynamics"]()


def _source(arm: "PlanarArm | None") -> str:
    if arm is None:
        return "no parameter values (give an arm or every parameter to the constructor)"
    return f"the parameter values of the arm {arm.name!r} are the defaults"


def _names(names: tuple[str, ...]) -> str:
    """``(...)`` with one link's four parameter names per line (then ``g``)."""
    rows = [" ".join(f"{k!r}," for k in names[i:i + 4]) for i in range(0, len(names), 4)]
    return "(\n" + "".join(f"        {row}\n" for row in rows) + "    )"


def _mapping(values: dict[str, float]) -> str:
    """``{...}`` with one link's four parameters per line (then ``g``)."""
    if not values:
        return "{}"
    items = [f"{k!r}: {float(v)!r}," for k, v in values.items()]
    rows = [" ".join(items[i:i + 4]) for i in range(0, len(items), 4)]
    return "{\n" + "".join(f"        {row}\n" for row in rows) + "    }"


def _matrix_entries(matrix: sympy.Matrix) -> list[tuple[tuple[int, ...], sympy.Expr]]:
    return [((i, j), matrix[i, j]) for i in range(matrix.rows) for j in range(matrix.cols)]


def _method(method: str, args: str, what: str, sym: SymbolicModel,
            entries: list[tuple[tuple[int, ...], sympy.Expr]], tail: tuple[int, ...]) -> str:
    """One protocol method: unpack the used symbols, common subexpressions, fill ``out``."""
    printer = NumPyPrinter({"fully_qualified_modules": False})
    exprs = [sympy.sympify(e) for _, e in entries]
    if tail:   # matrices and vectors share subexpressions; an energy reads best as written
        replacements, reduced = sympy.cse(exprs, symbols=sympy.numbered_symbols("x"))
    else:
        replacements, reduced = [], exprs
    used: set[sympy.Basic] = set()
    for e in exprs:
        used |= e.free_symbols
    body = [f"    def {method}(self, {args}):", f'        """The {what}."""']
    arrays = [a.strip() for a in args.split(",")]
    if len(arrays) == 1:
        body.append(f"        {arrays[0]} = np.asarray({arrays[0]}, dtype=float)")
    else:
        body.append(f"        {', '.join(arrays)} = np.broadcast_arrays("
                    + ", ".join(f"np.asarray({a}, dtype=float)" for a in arrays) + ")")
    params = [str(p) for p in sym.parameters() if p in used]
    if params:
        body.append("        p = self.parameters")
    for start in range(0, len(params), 4):
        chunk = params[start:start + 4]
        body.append(f"        {', '.join(chunk)} = " + ", ".join(f"p[{k!r}]" for k in chunk))
    for array, symbols in (("q", sym.q), ("dq", sym.dq)):
        for i, s in enumerate(symbols):
            if s in used:
                body.append(f"        {s} = {array}[..., {i}]")
    for var, expr in replacements:
        body.append(f"        {var} = {printer.doprint(expr)}")
    body.append(f"        out = np.zeros(q.shape[:-1] + {tail!r})")
    for (index, _), expr in zip(entries, reduced, strict=True):
        if expr != 0:
            where = ", ".join(["..."] + [str(i) for i in index])
            body.append(f"        out[{where}] = {printer.doprint(expr)}")
    body.append("        return out")
    return "\n".join(body) + "\n"


_HEADER = '''"""M(q), C(q, dq), g(q), T, V of a planar {n}-link chain (generated by urdfdyn derive).

urdfdyn's planar convention: the x-z plane, every joint axis (0, -1, 0), q = 0 along +x, positive
q raises the link, gravity -z; q2 is link 2's angle relative to link 1. Parameters per link i:
m_i mass [kg], l_i length [m], r_i = com_ratio_i * l_i joint-to-COM distance [m], I_i inertia
about the COM about the joint axis [kg m^2]; g gravity [m/s^2].
This file: {source}.

Every method takes a single state (n,) or a batch (..., n). Check it against Pinocchio with
``urdfdyn check URDF --engine THIS_FILE.py:{name}``.
"""

import numpy as np
from numpy import cos, sin

'''

_CONSTRUCTOR = '''
    def __init__(self, arm=None, **parameters):
        """Parameters from DEFAULTS, then from ``arm`` (a PlanarArm), then as keywords."""
        values = dict(self.DEFAULTS)
        if arm is not None:
            values.update(self.parameters_of(arm))
        unknown = sorted(set(parameters) - set(self.PARAMETER_NAMES))
        if unknown:
            raise TypeError(f"unknown parameters {{unknown}}; the parameters are "
                            f"{{', '.join(self.PARAMETER_NAMES)}}")
        values.update(parameters)
        missing = [k for k in self.PARAMETER_NAMES if k not in values]
        if missing:
            raise TypeError(f"missing parameters {{', '.join(missing)}}: give an arm or them "
                            "as keywords")
        self.parameters = {{k: float(values[k]) for k in self.PARAMETER_NAMES}}

    @classmethod
    def parameters_of(cls, arm):
        """The parameters of an arm with ``.links`` (mass, length, inertia, com_ratio)."""
        links = list(arm.links)
        if len(links) != cls.n_dof:
            raise ValueError(f"the arm has {{len(links)}} links; this engine is for {n}")
        out = {{}}
        for i, link in enumerate(links, start=1):
            out[f"m{{i}}"] = float(link.mass)
            out[f"l{{i}}"] = float(link.length)
            out[f"r{{i}}"] = float(getattr(link, "com_ratio", 0.5)) * float(link.length)
            out[f"I{{i}}"] = float(link.inertia)
        out["g"] = float(getattr(arm, "gravity", 9.81))
        return out
'''

_DYNAMICS = '''    def inverse_dynamics(self, q, dq, ddq):
        """Joint torques tau = M ddq + C dq + g [N m], shape (..., n)."""
        q, dq, ddq = np.broadcast_arrays(np.asarray(q, dtype=float), np.asarray(dq, dtype=float),
                                         np.asarray(ddq, dtype=float))
        return (np.einsum("...ij,...j->...i", self.mass_matrix(q), ddq)
                + np.einsum("...ij,...j->...i", self.coriolis_matrix(q, dq), dq)
                + self.gravity_vector(q))

    def forward_dynamics(self, q, dq, tau):
        """Joint accelerations ddq = M^-1 (tau - C dq - g) [rad/s^2], shape (..., n)."""
        q, dq, tau = np.broadcast_arrays(np.asarray(q, dtype=float), np.asarray(dq, dtype=float),
                                         np.asarray(tau, dtype=float))
        rhs = (tau - np.einsum("...ij,...j->...i", self.coriolis_matrix(q, dq), dq)
               - self.gravity_vector(q))
        return np.linalg.solve(self.mass_matrix(q), rhs[..., None])[..., 0]
'''
