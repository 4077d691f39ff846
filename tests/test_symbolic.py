"""The symbolic reference (urdfdyn.symbolic): planar(n) against Pinocchio, its structure, and its
Python, LaTeX and text forms.

Tolerances: the lambdified entries are float64 sums of at most a few hundred products, so they
agree with CRBA/RNEA to a few ulps of the quantity's size; 1e-12 relative to that size leaves a
factor ~100 of margin and still catches any wrong term (a wrong coefficient changes an entry by
O(1) of its size).
"""

from __future__ import annotations

import pathlib
import re

import numpy as np
import pytest
import sympy
from tests.support.strategies import reference_for

import urdfdyn as ud
from urdfdyn.errors import InvalidInput
from urdfdyn.symbolic import numeric, planar, to_latex, to_python, to_text
from urdfdyn.symbolic.latex import entries, latex_symbol_names

REL = 1e-12   # float evaluation of exact formulas vs CRBA/RNEA (see the module docstring)


def random_arm(rng: np.random.Generator, n: int) -> ud.PlanarArm:
    """Masses 0.2–3 kg, lengths 0.1–1.5 m, inertias (0.02–0.5)·m·L², com ratios in [0, 1]."""
    links = []
    for _ in range(n):
        m, length = rng.uniform(0.2, 3.0), rng.uniform(0.1, 1.5)
        inertia = rng.uniform(0.02, 0.5) * m * length ** 2
        links.append(ud.Link(mass=m, length=length, inertia=inertia,
                             com_ratio=rng.uniform(0.0, 1.0)))
    return ud.PlanarArm("random_arm", links, gravity=rng.uniform(0.5, 12.0))


def lambdified(sym):
    """Single-state float functions of (q, dq, ddq, parameters) for M, C, g, T, V and tau."""
    args = sym.q + sym.dq + sym.ddq + sym.parameters()
    exprs = {**sym.matrices(), "tau": sym.tau()}
    return {k: sympy.lambdify(args, v, "numpy") for k, v in exprs.items()}


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_planar_equals_pinocchio_on_the_emitted_urdf(n):
    rng = np.random.default_rng(1300 + n)
    sym = planar(n)
    f = lambdified(sym)
    for _ in range(2):   # two random arms per size, four random states each
        arm = random_arm(rng, n)
        ref = reference_for(arm)
        values = sym.values(arm)
        parameters = [values[p] for p in sym.parameters()]
        size_m = sum(link.mass for link in arm.links) * sum(link.length for link in arm.links) ** 2
        size_g = arm.gravity * sum(link.mass for link in arm.links) * sum(
            link.length for link in arm.links)
        for _ in range(4):
            q, dq, ddq = rng.uniform(-np.pi, np.pi, (3, n)) * [[1], [0.7], [2]]
            args = (*q, *dq, *ddq, *parameters)
            M = np.array(f["M"](*args), float)
            C = np.array(f["C"](*args), float)
            scale_c = size_m * max(1.0, float(np.max(np.abs(dq)))) ** 2
            assert np.max(np.abs(M - ref.mass_matrix(q))) <= REL * size_m
            assert np.max(np.abs(C - ref.coriolis_matrix(q, dq))) <= REL * scale_c
            assert np.max(np.abs(np.ravel(f["g"](*args)) - ref.gravity_vector(q))) <= REL * size_g
            tau = np.ravel(f["tau"](*args))
            assert np.max(np.abs(tau - ref.inverse_dynamics(q, dq, ddq))) <= REL * (
                scale_c + size_g + size_m * float(np.max(np.abs(ddq))))
            assert abs(f["T"](*args) - ref.kinetic_energy(q, dq)) <= REL * scale_c
            assert abs(f["V"](*args) - ref.potential_energy(q)) <= REL * size_g


def test_entries_are_closed_forms_in_relative_angles():
    sym = planar(3)
    q1, q2, q3 = sym.q
    atoms = sym.M.atoms(sympy.cos)
    assert atoms == {sympy.cos(q2), sympy.cos(q3), sympy.cos(q2 + q3)}   # angle differences only
    assert not sym.M.atoms(sympy.sin) and q1 not in sym.M.free_symbols
    assert sympy.cos(q1 + q2 + q3) in sym.g.atoms(sympy.cos)
    assert sym.M.is_symmetric()
    # the 2-link textbook entry, in these symbols
    two = planar(2)
    m1, l1, r1, inertia1 = two.m[0], two.l[0], two.r[0], two.I[0]
    m2, r2, inertia2 = two.m[1], two.r[1], two.I[1]
    textbook = (inertia1 + inertia2 + m1 * r1 ** 2
                + m2 * (l1 ** 2 + r2 ** 2 + 2 * l1 * r2 * sympy.cos(two.q[1])))
    assert sympy.expand(two.M[0, 0] - textbook) == 0


@pytest.mark.parametrize("n", [1, 3])
def test_structure_holds_exactly(n):
    """Ṁ = C + Cᵀ (Christoffel), g = ∂V/∂q, T = ½ dqᵀ M dq: exact identities, expanded to 0."""
    sym = planar(n)
    dq = sympy.Matrix(sym.dq)
    mdot = sum((sym.M.diff(qk) * dqk for qk, dqk in zip(sym.q, sym.dq, strict=True)),
               sympy.zeros(n, n))
    assert sympy.expand(mdot - sym.C - sym.C.T) == sympy.zeros(n, n)
    assert sympy.expand(sympy.Matrix([sympy.diff(sym.V, qi) for qi in sym.q]) - sym.g) == (
        sympy.zeros(n, 1))
    assert sympy.expand(sym.T - (dq.T * sym.M * dq)[0] / 2) == 0


def test_symbols_rebuild_by_name_and_parameters_are_ordered():
    sym = planar(2)
    assert sym.m[0] == sympy.Symbol("m1", real=True, positive=True)
    assert sym.q[1] == sympy.Symbol("q2", real=True) and sym.dq[0].name == "dq1"
    assert [s.name for s in sym.parameters()] == ["m1", "l1", "r1", "I1",
                                                  "m2", "l2", "r2", "I2", "g"]
    arm = ud.PlanarArm.preset("planar_2dof")
    values = sym.values(arm)
    assert values[sym.r[1]] == pytest.approx(arm.links[1].com_ratio * arm.links[1].length,
                                             rel=1e-15)   # r = com_ratio·l, one rounding
    assert values[sym.gravity] == arm.gravity
    with pytest.raises(InvalidInput, match="3 links"):
        sym.values(ud.PlanarArm.preset("planar_3dof"))


@pytest.mark.parametrize("bad", [0, -2, True, 2.0, "3"])
def test_planar_refuses_a_bad_size(bad):
    with pytest.raises(InvalidInput, match=">= 1"):
        planar(bad)


@pytest.mark.parametrize("n", [1, 2, 4])
def test_generated_engine_passes_the_crosscheck(n):
    arm = random_arm(np.random.default_rng(1310 + n), n)
    report = ud.crosscheck(numeric(planar(n), arm), reference_for(arm), samples=64, seed=n)
    assert report.passed, report.to_text()


def test_generated_engine_without_values_takes_the_arm_or_keywords():
    arm = ud.PlanarArm.preset("planar_3dof")
    namespace: dict = {}
    exec(to_python(planar(3), class_name="MyArm"), namespace)   # symbolic: no defaults
    cls = namespace["MyArm"]
    report = ud.crosscheck(cls(arm), reference_for(arm), samples=32, seed=3)
    assert report.passed, report.to_text()
    keywords = cls(**{str(k): v for k, v in planar(3).values(arm).items()})
    q = np.random.default_rng(3).uniform(-3, 3, (2, 5, 3))   # a (2, 5) batch of states
    assert keywords.mass_matrix(q).shape == (2, 5, 3, 3)
    assert keywords.potential_energy(q).shape == (2, 5)
    np.testing.assert_array_equal(keywords.mass_matrix(q), cls(arm).mass_matrix(q))
    dq, ddq = np.ones(3), np.zeros((5, 3))   # one velocity for a batch of angles broadcasts
    assert keywords.inverse_dynamics(q[0], dq, ddq).shape == (5, 3)
    assert keywords.kinetic_energy(q[0, 0], dq).shape == ()
    with pytest.raises(TypeError, match="missing parameters m1"):
        cls()
    with pytest.raises(TypeError, match="unknown parameters"):
        cls(arm, mass=1.0)
    with pytest.raises(ValueError, match="2 links"):
        cls(ud.PlanarArm.preset("planar_2dof"))


def test_a_broken_generated_engine_fails_the_crosscheck():
    """The check above can fail: one wrong factor in M[0, 0] is caught on the M row."""
    arm = ud.PlanarArm.preset("planar_2dof")
    source = to_python(planar(2), arm)
    broken = source.replace("out[..., 0, 0] = ", "out[..., 0, 0] = 1.01*", 1)
    assert broken != source
    namespace: dict = {}
    exec(broken, namespace)
    report = ud.crosscheck(namespace["Planar2Dynamics"](), reference_for(arm), samples=16)
    assert not report.passed and "M " in report.to_text()


def test_to_python_refuses_a_bad_class_name():
    with pytest.raises(InvalidInput, match="identifier"):
        to_python(planar(1), class_name="not a name")


def test_latex_lists_every_entry_with_the_notation():
    sym = planar(3)
    tex = to_latex(sym, ud.PlanarArm.preset("planar_3dof"))
    names = [f"M_{{{i}{j}}} &=" for i in range(1, 4) for j in range(1, 4)]
    names += [f"C_{{{i}{j}}} &=" for i in range(1, 4) for j in range(1, 4)]
    names += [f"g_{{{i}}} &=" for i in range(1, 4)] + ["T &=", "V &="]
    for name in names:
        assert name in tex, name
    assert r"\begin{align*}" in tex and r"\end{align*}" in tex
    # the README's notation table: the same symbols and units
    for row in ("joint-space inertia matrix, symmetric positive definite",
                r"only $C\dot{q}$ is unique", r"$m_{1}$ & $1.2\ \mathrm{kg}$"):
        assert row in tex, row


@pytest.mark.parametrize("n", [2, 3])
def test_latex_parses_back_to_the_same_entries(n):
    pytest.importorskip("lark")
    from sympy.parsing.latex import parse_latex

    sym = planar(n)
    tex = to_latex(sym)
    by_name = {name: symbol for symbol, name in latex_symbol_names(sym).items()}
    rows = dict(re.findall(r"^(\S+) &= (.*?)(?: \\\\)?$", tex, flags=re.M))
    for matrix, index, expr in entries(sym):
        if n > 2 and (matrix == "T" or index[:1] != (0,)):   # the first rows: parsing is slow
            continue
        key = matrix + ("" if not index else "_{" + "".join(str(i + 1) for i in index) + "}")
        text = rows[key]
        # sympy's parser has no \dot: rates go through a placeholder symbol w_{i}
        text = re.sub(r"\\dot\{q\}_\{(\d+)\}", r"w_{\1}", text)
        parsed = parse_latex(text, backend="lark")
        assert isinstance(parsed, sympy.Expr), (key, text)   # not an ambiguous parse tree
        names = {**{k: v for k, v in by_name.items()},
                 **{f"w_{{{i + 1}}}": dq for i, dq in enumerate(sym.dq)}}
        back = parsed.subs({s: names[s.name] for s in parsed.free_symbols})
        assert sympy.expand(back - expr) == 0, (key, text)


def test_text_lists_every_entry_in_python_syntax():
    sym = planar(2)
    text = to_text(sym, ud.PlanarArm.preset("planar_2dof"))
    assert "M[1,2] = " in text and "C[2,1] = " in text and "g[2] = " in text
    line = next(x for x in text.splitlines() if x.startswith("M[1,1] = "))
    local = {s.name: s for s in (*sym.q, *sym.parameters())}
    assert sympy.expand(sympy.sympify(line.split(" = ", 1)[1], locals=local) - sym.M[0, 0]) == 0
    assert "kg·m²" in text and "0.03" in text   # the notation table and the arm's I1


def test_notation_matches_the_readme():
    """The symbols both tables define mean the same and have the same units."""
    from urdfdyn.symbolic.notation import NOTATION

    readme = (pathlib.Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme.split("## Notation and conventions", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[0].startswith("`"):
            rows[cells[0].split("`")[1]] = (cells[1].replace("`", ""), cells[2])
    ours = {text: (meaning, unit) for text, _, meaning, _, unit in NOTATION}
    for symbol in ("M(q)", "C(q, dq)", "g(q)", "tau"):
        meaning, unit = rows[symbol]
        assert ours[symbol][0].startswith(meaning), symbol
        assert unit.startswith(ours[symbol][1]), symbol   # the README adds the shapes
    links = rows["m_i"]   # one README row for the four link parameters
    for kind in ("m_i", "l_i", "r_i", "I_i"):
        assert ours[kind][1] in links[1], kind
