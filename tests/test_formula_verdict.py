"""The formula check's verdict when the URDF's numbers hide a slip, and its special cases.

Issue 13 review findings 1, 6, 7, 8, 11: a wrong formula that agrees at the URDF's parameter
values only by a coincidence of them (m = 1, equal links, r = l/2) FAILs and names it; an identity
the term tables miss PASSes and says so differently; absolute-angle M, g, C·dq get one note and a
FAIL; a rate term in V is no harmless constant; an undefined entry (0/0, NaN) is named as such.
Numeric tolerances are the module's REL_TOL (1e-9 of a quantity's magnitude, see
urdfdyn.check.formula_numeric): right formulas agree to ~1e-15, each slip here changes an entry
by a whole parameter term at random parameter values (>= 1e-3 of it).
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
import sympy

import urdfdyn as ud
from support.formulas import relative_from_absolute, to_latex
from urdfdyn.check.formula_check import check_formula_set, resolve_arm
from urdfdyn.check.latex_input import from_latex_text
from urdfdyn.cli.main import main
from urdfdyn.model.link import Link
from urdfdyn.symbolic import planar

ROOT = pathlib.Path(__file__).resolve().parents[1]
URDF = {2: str(ROOT / "urdf" / "planar_2dof.urdf"), 3: str(ROOT / "urdf" / "planar_3dof.urdf")}
SAMPLES = 40   # states of the numeric rows: any wrong term shows on almost every state


def _arm(rng: np.random.Generator, n: int) -> ud.PlanarArm:
    """A random arm with no coincidences of its own (values drawn from continuous ranges)."""
    links = [Link(mass=float(rng.uniform(0.6, 2.5)), length=float(rng.uniform(0.3, 1.2)),
                  inertia=float(rng.uniform(0.01, 0.2)), com_ratio=float(rng.uniform(0.2, 0.8)))
             for _ in range(n)]
    return ud.PlanarArm("random", links)


def _latex(n: int, arm, **quantities):
    formulas = from_latex_text(to_latex(n, **quantities), n, source="report.tex")
    planar_arm, robot, where = resolve_arm(arm)
    return check_formula_set(formulas, planar_arm, robot, where, samples=SAMPLES)


# ------------------------------------------------------------- coincidences of the URDF (1)
def _mass_one(rng, s, n):
    """Link 1's mass is 1 and the user forgot m1 everywhere."""
    arm = _arm(rng, n)
    arm = arm.with_links([Link(mass=1.0, length=arm.links[0].length,
                               inertia=arm.links[0].inertia,
                               com_ratio=arm.links[0].com_ratio), *arm.links[1:]])
    return arm, {"M": s.M.subs(s.m[0], 1), "g": s.g.subs(s.m[0], 1)}, "m1 = 1"


def _equal_masses(rng, s, n):
    """The last two links weigh the same and the user wrote m_{n-1} for m_n in g."""
    arm = _arm(rng, n)
    a, b = arm.links[n - 2], arm.links[n - 1]
    arm = arm.with_links([*arm.links[:n - 1], Link(mass=a.mass, length=b.length,
                                                   inertia=b.inertia, com_ratio=b.com_ratio)])
    return arm, {"g": s.g.subs(s.m[n - 1], s.m[n - 2])}, f"m{n - 1} = m{n} = {a.mass:g}"


def _equal_lengths(rng, s, n):
    """Links 1 and 2 are as long and the user wrote l2 for l1 in M."""
    arm = _arm(rng, n)
    a, b = arm.links[0], arm.links[1]
    arm = arm.with_links([a, Link(mass=b.mass, length=a.length, inertia=b.inertia,
                                  com_ratio=b.com_ratio), *arm.links[2:]])
    M = s.M.copy()
    M[0, 0] = M[0, 0].subs(s.l[0], s.l[1])
    return arm, {"M": M}, f"l1 = l2 = {a.length:g}"


def _ratio_slip(rng, s, n):
    """com_ratio 1/2 and the user wrote l1/2 for r1 in M_{11} only (r1 elsewhere)."""
    arm = _arm(rng, n)
    a = arm.links[0]
    arm = arm.with_links([Link(mass=a.mass, length=a.length, inertia=a.inertia,
                               com_ratio=0.5), *arm.links[1:]])
    M = s.M.copy()
    M[0, 0] = M[0, 0].subs(s.r[0], s.l[0] / 2) + s.m[0] * s.l[0] ** 2 / 4 \
        - s.m[0] * s.r[0] * s.l[0] / 2          # the same at r1 = l1/2, wrong elsewhere
    return arm, {"M": M, "g": s.g}, "r1 = 1/2·l1"


COINCIDENCES = {"mass 1": _mass_one, "equal masses": _equal_masses,
                "equal lengths": _equal_lengths, "r = l/2": _ratio_slip}


@pytest.mark.parametrize("how", ["sympy", "latex"])
@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("case", list(COINCIDENCES))
def test_a_slip_hidden_by_the_urdfs_values_fails_and_names_the_coincidence(case, n, how):
    rng = np.random.default_rng(13 + n)
    s = planar(n)
    arm, given, relation = COINCIDENCES[case](rng, s, n)
    if how == "sympy":
        report = ud.check_formula(**given, arm=arm, samples=SAMPLES)
    else:
        report = _latex(n, arm, **given)
    general = report.generality
    assert general is not None and general.kind == "coincidence", report.to_text()
    assert not report.passed
    failed = [row for row in report.rows if row.required and not row.passed]
    assert failed and all(row.wrong for row in failed)
    text = report.to_text()
    assert "only because" in text and "so they are wrong" in text
    if how == "sympy":      # the user's names are urdfdyn's
        assert relation in general.text, general.text
    assert report.to_dict()["generality"]["kind"] == "coincidence"


@pytest.mark.parametrize("seed", range(6))
def test_any_single_parameter_swap_on_a_uniform_arm_fails(seed):
    """A new member of the class: on a uniform arm, any link's symbol written for another's."""
    rng = np.random.default_rng(seed)
    n = 3
    s = planar(n)
    arm = ud.PlanarArm.uniform(n, mass=float(rng.uniform(0.5, 2)), length=0.4)
    stem = [s.m, s.l, s.r, s.I][int(rng.integers(4))]
    i, j = rng.choice(n, 2, replace=False)
    M = s.M.xreplace({stem[i]: stem[j], stem[j]: stem[i]})
    g = s.g.xreplace({stem[i]: stem[j], stem[j]: stem[i]})
    if M == s.M and g == s.g:
        pytest.skip("this swap leaves M and g unchanged (a symmetric draw)")
    report = ud.check_formula(M=M, g=g, arm=arm, samples=SAMPLES)
    assert not report.passed, report.to_text()
    assert report.generality is not None and report.generality.kind == "coincidence"


def test_the_reviewers_forgotten_m1_in_latex_fails_on_the_command_line(tmp_path, capsys):
    tex = tmp_path / "forgot_m1.tex"
    tex.write_text(r"$$M_{11} = l_{c1}^2 + m_2(l_1^2+l_{c2}^2+2l_1l_{c2}\cos\theta_2)+I_1+I_2$$"
                   "\n" r"$$G_1 = (l_{c1}+m_2l_1)g\cos\theta_1"
                   r"+m_2 l_{c2} g\cos(\theta_1+\theta_2)$$",
                   encoding="utf-8")
    assert main(["check", URDF[2], "--latex", str(tex), "--samples", "20"]) == 1
    out = capsys.readouterr().out
    assert out.startswith("FAIL") and "only because m1 = 1 in this URDF" in out
    assert "equivalent" not in out


# ------------------------------------------------------------ identities, numbers (8)
def test_an_identity_the_terms_miss_passes_and_says_so_differently():
    s = planar(2)
    q1, q2 = s.q
    g = s.g.copy()
    g[1] = s.m[1] * s.r[1] * s.gravity * sympy.cos(q1) * sympy.cos(q2) * \
        (1 - sympy.tan(q1) * sympy.tan(q2))
    report = ud.check_formula(g=g, arm=URDF[2], samples=SAMPLES)
    assert report.passed and report.findings, report.to_text()
    assert report.generality is not None and report.generality.kind == "identity"
    text = report.to_text()
    assert "equivalent (an identity the term-by-term comparison does not see)" in text
    assert "only because" not in text


def test_the_urdfs_number_written_for_a_symbol_holds_for_this_arm_only():
    s = planar(2)
    arm = ud.PlanarArm.from_urdf(URDF[2])
    report = ud.check_formula(g=s.g.subs(s.l[0], arm.links[0].length), arm=URDF[2],
                              samples=SAMPLES)
    assert report.passed and report.generality is not None
    assert report.generality.kind == "arm"
    assert "never write l1" in report.to_text() and "not in general" in report.to_text()


# ----------------------------------------------------------------- absolute angles (6)
@pytest.mark.parametrize("how", ["sympy", "latex"])
@pytest.mark.parametrize("n", [2, 3])
def test_absolute_angle_M_g_and_C_get_one_note_and_fail(n, how):
    s = planar(n)
    given = relative_from_absolute(n, M=s.M, g=s.g, C=s.C)
    report = ud.check_formula(**given, arm=URDF[n], samples=SAMPLES) if how == "sympy" \
        else _latex(n, URDF[n], **given)
    assert not report.passed
    assert report.convention and "right in absolute angles" in report.convention
    assert "M_rel = Sᵀ·M_abs·S" in report.convention
    assert report.findings == []
    text = report.to_text()
    assert text.count("right in absolute angles") == 1
    assert text.index("angles:") < text.index("quantity  ")      # at the top
    assert "missing term" not in text and "extra term" not in text
    wrong = {row.quantity for row in report.rows if row.required and not row.passed}
    assert wrong == {"M", "g", "C·dq"}


def test_absolute_angle_cdq_and_a_real_slip_is_no_convention():
    s = planar(3)
    given = relative_from_absolute(3, Cdq=s.C * sympy.Matrix(s.dq))
    assert ud.check_formula(**given, arm=URDF[3], samples=SAMPLES).convention
    g = relative_from_absolute(3, g=s.g)["g"]
    g[0] += s.m[0] * s.gravity * s.r[0] * sympy.cos(s.q[0])      # a slip on top
    slipped = ud.check_formula(g=g, arm=URDF[3], samples=SAMPLES)
    assert slipped.convention is None and slipped.findings


# ------------------------------------------------------------------- V's constant (7)
def test_a_rate_term_in_V_is_not_a_harmless_constant():
    s = planar(2)
    report = ud.check_formula(V=s.V + s.I[0] * s.dq[0] ** 2 / 2, arm=URDF[2], samples=SAMPLES)
    assert not report.passed
    assert not [f for f in report.findings if f.kind == "constant"], report.to_text()
    assert "V: extra term 1/2·I1·dq1^2" in report.to_text()
    harmless = ud.check_formula(V=s.V + 3 * s.m[0] * s.gravity, arm=URDF[2], samples=SAMPLES)
    assert harmless.passed and [f.kind for f in harmless.findings] == ["constant"]


# ------------------------------------------------------- undefined entries, notes (11)
def test_an_undefined_entry_is_named_in_latex_and_in_python():
    report = ud.check_formula(latex="$$M_{22} = \\frac{0}{0}$$", arm=URDF[2], samples=SAMPLES)
    row = next(r for r in report.rows if r.quantity == "M")
    assert not report.passed and row.wrong == ["M_{22} (M[1,1])"]
    assert [f.kind for f in report.findings] == ["undefined"]
    assert "missing term" not in report.to_text()
    s = planar(2)
    M = s.M.copy()
    M[0, 0] = float("nan")
    python = ud.check_formula(M=M, arm=URDF[2], samples=SAMPLES)
    row = next(r for r in python.rows if r.quantity == "M")
    assert row.wrong == ["M_{11} (M[0,0])"] and not python.passed
    assert python.findings[0].label == "M_{11} (M[0,0])"
    assert python.findings[0].kind == "undefined"


def test_the_com_note_names_only_the_distances_the_compared_entries_have():
    text = (r"$$M_{12} = I_2 + m_2 (\frac{L_2^2}{4} + \frac{L_1 L_2}{2} \cos\theta_2)$$" "\n"
            r"$$M_{22} = I_2 + m_2 \frac{L_2^2}{4}$$")
    report = ud.check_formula(latex=text, arm=URDF[2], samples=SAMPLES)
    assert report.passed, report.to_text()
    note = next(note for note in report.notes if "COM distance" in note)
    assert "r2" in note and "r1" not in note, note


def test_several_coincidences_are_named_as_one_chain():
    """Masses 1 on a uniform arm, m1 and m2 forgotten: the fewest relations, merged."""
    s = planar(3)
    arm = ud.PlanarArm.uniform(3, mass=1.0, length=0.4)
    forgot = {s.m[0]: 1, s.m[1]: 1}
    report = ud.check_formula(M=s.M.subs(forgot), g=s.g.subs(forgot), arm=arm, samples=SAMPLES)
    assert not report.passed and report.generality is not None
    assert "only because m1 = m2 = 1 in this URDF" in report.generality.text, report.to_text()
    assert "M" in report.to_markdown() and "Parameters:" in report.to_markdown()


def test_the_reviewers_few_absolute_angle_entries_get_the_note():
    """Entries of M and g alone (not whole matrices): the reference is moved to absolute angles."""
    text = (r"$$M_{12} = m_2 l_1 l_{c2}\cos(\theta_2-\theta_1)$$" "\n"
            r"$$g_2 = m_2 l_{c2} g\cos\theta_2$$")
    report = ud.check_formula(latex=text, arm=URDF[2], samples=SAMPLES)
    assert not report.passed and report.findings == []
    assert report.convention and "right in absolute angles" in report.convention
    assert "missing term" not in report.to_text()


_G = {"G_1": r"m_1 r_1 g \cos\theta_1 + m_2 g (l_1 \cos\theta_1 + r_2 \cos(\theta_1+\theta_2))",
      "G_2": r"m_2 r_2 g \cos(\theta_1 + \theta_2)"}


@pytest.mark.parametrize(("lhs", "rhs"), [
    ("G_2", r"0.2\, g\cos(\theta_1+\theta_2)"),          # 0.2 = m2·r2 = 0.8·0.25, multiplied
    ("G_2", r"0.8 \cdot 0.25 \cdot g \cos(\theta_1 + \theta_2)"),
    ("G_1", r"(1.0\cdot 0.3 + 0.8\cdot 0.6)\cdot 9.81\cos\theta_1 "
            r"+ 0.8 \cdot 0.25 \cdot 9.81 \cos(\theta_1+\theta_2)")])
def test_products_of_the_urdfs_numbers_typed_in_hold_for_this_arm(lhs, rhs):
    """Second review: decimals that are products of the URDF's values (sympy multiplies them out
    before anything sees them) are this arm's numbers, not a slip: PASS, "not in general"."""
    arm = ud.PlanarArm.from_urdf(URDF[2])
    links = arm.links
    typed = (links[0].mass, links[0].length, links[0].com_ratio * links[0].length,
             links[1].mass, links[1].com_ratio * links[1].length, arm.gravity)
    assert np.allclose(typed, (1.0, 0.6, 0.3, 0.8, 0.25, 9.81), rtol=0, atol=1e-12)  # as typed
    other = "G_1" if lhs == "G_2" else "G_2"
    report = ud.check_formula(latex=f"$${lhs} = {rhs}$$\n$${other} = {_G[other]}$$",
                              arm=URDF[2], samples=SAMPLES)
    assert report.passed, report.to_text()
    assert "not in general" in report.to_text()
    slipped = rhs.replace(r"\cos(\theta_1", r"\cos(2\theta_1")   # the same numbers, one slip
    assert slipped != rhs
    assert not ud.check_formula(latex=f"$${lhs} = {slipped}$$\n$${other} = {_G[other]}$$",
                                arm=URDF[2], samples=SAMPLES).passed


def test_derives_own_latex_passes_with_no_equation_of_motion_note():
    """Second review: the notation table's q, \\dot q, \\ddot q line is no equation (no '=')."""
    from urdfdyn.symbolic import to_latex as derive_latex
    report = ud.check_formula(latex=derive_latex(planar(2)), arm=URDF[2], samples=SAMPLES)
    assert report.passed, report.to_text()
    assert "equation of motion" not in report.to_text()
