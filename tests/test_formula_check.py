"""Checking a user's formulas (issue 13, point 3): sympy objects, .py files and LaTeX.

Deliberately wrong formulas (a coefficient, a missing term, a wrong angle sum, a sign, a term in
the wrong entry) are diagnosed by name, in sympy and in LaTeX, for n = 2 and 3; an equivalent but
differently written formula passes; bad files give one clean error naming the file and line.
The numeric rows' tolerance is the module's REL_TOL (1e-9 of the quantity's magnitude, see
urdfdyn.check.formula_numeric): right formulas agree to ~1e-15, every mutation here changes an
entry by a whole parameter term (>= 1e-3 of it).
"""

from __future__ import annotations

import json
import pathlib
import re

import pytest
import sympy

import urdfdyn as ud
from support.formulas import to_latex
from urdfdyn.check.formula_check import check_formula_set, resolve_arm
from urdfdyn.check.formula_input import from_python_file
from urdfdyn.check.latex_input import from_latex_text
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidFormula
from urdfdyn.symbolic import planar

ROOT = pathlib.Path(__file__).resolve().parents[1]
URDF = {2: str(ROOT / "urdf" / "planar_2dof.urdf"), 3: str(ROOT / "urdf" / "planar_3dof.urdf")}
SAMPLES = 50   # states of the numeric rows: any wrong term shows on almost every state


def _check(n: int, how: str, **quantities):
    """Check ``quantities`` (sympy, in urdfdyn's symbols) given as objects or as LaTeX."""
    if how == "sympy":
        return ud.check_formula(**quantities, arm=URDF[n], samples=SAMPLES)
    formulas = from_latex_text(to_latex(n, **quantities), n, source="report.tex")
    arm, robot, where = resolve_arm(URDF[n])
    return check_formula_set(formulas, arm, robot, where, samples=SAMPLES)


def _coefficient(s):
    M = s.M.copy()
    M[0, 1] += s.m[1] * s.l[0] * s.r[1] * sympy.cos(s.q[1])
    return {"M": M}, ("M", "coefficient", "M_{12} (M[0,1])", ["is 2", "the reference has 1"])


def _missing(s):
    M = s.M.copy()
    M[1, 1] -= s.I[1]
    return {"M": M}, ("M", "missing", "M_{22} (M[1,1])", ["missing term"])


def _angle(s):
    g = s.g.copy()
    g[1] = g[1].subs(sympy.cos(s.q[0] + s.q[1]), sympy.cos(s.q[1]))
    return {"g": g}, ("g", "angle", "g_{2} (g[1])", ["where the reference has cos("])


def _sign(s):
    g = s.g.copy()
    g[0] -= 2 * s.gravity * s.m[0] * s.r[0] * sympy.cos(s.q[0])
    return {"g": g}, ("g", "sign", "g_{1} (g[0])", ["wrong sign"])


def _wrong_entry(s):
    M = s.M.copy()
    M[0, 0] -= s.m[0] * s.r[0] ** 2
    M[1, 1] += s.m[0] * s.r[0] ** 2
    return {"M": M}, ("M", "wrong entry", "M_{22} (M[1,1])", ["M_{11} (M[0,0])"])


MISTAKES = {"coefficient": _coefficient, "missing": _missing, "angle": _angle, "sign": _sign,
            "wrong entry": _wrong_entry}


@pytest.mark.parametrize("how", ["sympy", "latex"])
@pytest.mark.parametrize("n", [2, 3])
def test_the_reference_itself_passes_term_by_term(n, how):
    s = planar(n)
    report = _check(n, how, M=s.M, C=s.C, g=s.g, T=s.T, V=s.V)
    assert report.passed, report.to_text()
    assert report.findings == []
    assert report.rows[-1].quantity == "Mdot-2C skew" and report.rows[-1].passed


@pytest.mark.parametrize("how", ["sympy", "latex"])
@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("mistake", list(MISTAKES))
def test_a_deliberate_mistake_is_named(mistake, n, how):
    given, (quantity, kind, label, words) = MISTAKES[mistake](planar(n))
    report = _check(n, how, **given)
    assert not report.passed
    row = next(r for r in report.rows if r.quantity == quantity)
    assert not row.passed and label in row.wrong
    hits = [f for f in report.findings if f.kind == kind and f.label == label]
    assert hits, report.to_text()
    assert all(w in hits[0].text for w in words), hits[0].text
    assert f"{label}: {hits[0].text}" in report.to_text()


def test_a_whole_entry_off_by_a_sign_or_a_factor_is_one_finding():
    s = planar(3)
    g = s.g.copy()
    g[0], g[1] = -g[0], 2 * g[1]
    report = ud.check_formula(g=g, arm=URDF[3], samples=SAMPLES)
    assert [(f.label, f.kind) for f in report.findings] == [("g_{1} (g[0])", "sign"),
                                                            ("g_{2} (g[1])", "coefficient")]
    assert "the whole entry has the opposite sign" in report.findings[0].text
    assert "the whole entry is 2 × the reference" in report.findings[1].text


def test_the_diagnosis_speaks_the_users_symbols():
    s = planar(2)
    given, _ = _coefficient(s)
    report = ud.check_formula(**given, arm=URDF[2], samples=SAMPLES)
    assert ("M_{12} (M[0,1]): your coefficient of m2·l1·r2·cos(q2) is 2, the reference has 1"
            in report.to_text())
    latex = _check(2, "latex", **given)
    assert r"m_{2}·L_{1}·l_{c2}·cos(\theta_{2}) is 2" in latex.to_text()


def test_an_equivalent_form_passes_and_a_numeric_one_needs_the_numbers():
    s = planar(2)
    q1, q2 = s.q
    # cos(q1+q2) written out, floats for halves, a factored M[1,1]
    g = s.g.subs(sympy.cos(q1 + q2), sympy.cos(q1) * sympy.cos(q2) - sympy.sin(q1) * sympy.sin(q2))
    M = s.M.subs(sympy.cos(q2), 2 * sympy.cos(q2 / 2) ** 2 - 1)
    M[1, 1] = s.m[1] * (s.r[1] ** 2 + s.I[1] / s.m[1])
    report = ud.check_formula(M=M, g=0.5 * 2 * g, arm=URDF[2], samples=SAMPLES)
    assert report.passed and report.findings == [], report.to_text()
    # the URDF's number for l1 instead of the symbol: different term by term, equal numerically
    arm = ud.PlanarArm.from_urdf(URDF[2])
    numeric = ud.check_formula(g=s.g.subs(s.l[0], arm.links[0].length), arm=URDF[2],
                               samples=SAMPLES)
    assert numeric.passed and numeric.findings
    assert "never write l1" in numeric.to_text()      # and so holds for this arm only


def test_an_equivalent_latex_form_passes():
    text = r"""
    $$G_1 = (m_1 l_{c1} + m_2 L_1) g \cos\theta_1
            + m_2 l_{c2} g (\cos\theta_1 \cos\theta_2 - \sin\theta_1 \sin\theta_2)$$
    $$G_2 = m_2 g l_{c2} c_{12}$$
    """
    formulas = from_latex_text(text, 2, source="mine.tex")
    arm, robot, where = resolve_arm(URDF[2])
    report = check_formula_set(formulas, arm, robot, where, samples=SAMPLES)
    assert report.passed and report.findings == [], report.to_text()


def test_latex_through_the_api_as_a_file_or_as_text():
    article = ROOT / "examples" / "article_2dof.tex"
    assert ud.check_formula(latex=article, arm=URDF[2], samples=SAMPLES).passed
    report = ud.check_formula(latex=r"$G_2 = m_2 g r_2 \cos\theta_2$", arm=URDF[2],
                              samples=SAMPLES)
    assert report.source == "LaTeX text" and report.findings[0].kind == "angle"
    with pytest.raises(InvalidFormula, match="not both"):
        ud.check_formula(M=planar(2).M, latex=article, arm=URDF[2])


def test_absolute_angles_are_recognised():
    s = planar(3)
    q1, q2, q3 = s.q
    # the user's angles measured from the horizontal: relative q2 is their θ2 − θ1, etc.
    relative = {q2: q2 - q1, q3: q3 - q2}
    report = ud.check_formula(g=s.g.xreplace(relative), arm=URDF[3], samples=SAMPLES)
    assert not report.passed
    assert "your angles are absolute" in (report.convention or ""), report.to_text()
    wrong, _ = _angle(s)
    plain = ud.check_formula(**wrong, arm=URDF[3], samples=SAMPLES)
    assert not any("absolute" in note for note in plain.notes)


def test_another_valid_C_passes_through_C_dq_but_is_not_skew():
    s = planar(2)
    dq1, dq2 = s.dq
    k = s.m[1] * s.l[0] * s.r[1] * sympy.sin(s.q[1])
    C = s.C + k * sympy.Matrix([[dq2, -dq1], [0, 0]])   # adds nothing to C·dq
    report = ud.check_formula(M=s.M, C=C, arm=URDF[2], samples=SAMPLES)
    assert report.passed, report.to_text()
    skew = next(r for r in report.rows if r.quantity == "Mdot-2C skew")
    assert not skew.passed and not skew.required
    assert "differs from the Christoffel C entry by entry" in report.to_text()
    assert ud.check_formula(Cdq=s.C * sympy.Matrix(s.dq), arm=URDF[2], samples=SAMPLES).passed


def test_energies_and_the_zero_of_V():
    s = planar(3)
    report = ud.check_formula(T=s.T, V=s.V + 5 * s.gravity, arm=URDF[3], samples=SAMPLES)
    assert report.passed, report.to_text()
    assert [f.kind for f in report.findings] == ["constant"]
    wrong = ud.check_formula(T=s.T + s.I[2] * s.dq[2] ** 2, arm=URDF[3], samples=SAMPLES)
    assert not wrong.passed
    assert "T: your coefficient of I3·dq3^2 is 3/2, the reference has 1/2" in wrong.to_text()


def test_without_an_arm_the_symbolic_reference_decides():
    s = planar(2)
    assert ud.check_formula(M=s.M).passed
    report = ud.check_formula(M=s.M + sympy.eye(2) * s.I[0])
    assert not report.passed and report.reference == "the symbolic reference"


def test_a_python_file_with_its_own_names_and_functions_of_time(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text(
        "import sympy as sp\n"
        "from sympy.physics.mechanics import dynamicsymbols\n"
        "th1, th2 = dynamicsymbols('th1 th2')\n"
        "m1, m2, L1, L2, a1, a2, J1, J2, g = sp.symbols('m1 m2 L1 L2 a1 a2 J1 J2 g')\n"
        "SYMBOLS = {'th1': 'q1', 'th2': 'q2', 'L1': 'l1', 'L2': 'l2', 'a1': 'r1', 'a2': 'r2',\n"
        "           'J1': 'I1', 'J2': 'I2'}\n"
        "G = sp.Matrix([(m1*a1 + m2*L1)*g*sp.cos(th1) + m2*a2*g*sp.cos(th1 + th2),\n"
        "               m2*a2*g*sp.cos(th2)])\n"
        "t = sp.Symbol('t')\n"
        "T = (J1 + m1*a1**2)*sp.diff(th1, t)**2/2\n", encoding="utf-8")
    arm, robot, where = resolve_arm(URDF[2])
    formulas = from_python_file(path, n=2)
    report = check_formula_set(formulas, arm, robot, where, samples=SAMPLES)
    assert not report.passed
    text = report.to_text()
    assert "g_{2} (g[1]): your term m2·a2·g·cos(th2) has cos(th2) where the reference has " \
           "cos(th1 + th2)" in text
    assert "T: missing term" in text          # link 2's kinetic energy is not there


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("body, line, words", [
    ("import sympy as sp\nM = sp.Matrix([[1, 2]]\n", 2, ["syntax error"]),
    ("import sympy as sp\nx = 1\nM = sp.Matrix([[undefined_name]])\n", 3, ["NameError"]),
    ("import sympy as sp\nx = sp.Symbol('x')\nM = sp.eye(2) * x\n", None,
     ["unknown symbol(s) x", "accepted: q1..q2, dq1..dq2", "SYMBOLS"]),
    ("import sympy as sp\nM = sp.eye(3)\n", None, ["wrong matrix size: M is 3×3, expected 2×2"]),
    ("x = 1\n", None, ["defines none of M, C, Cdq, g"]),
])
def test_a_bad_python_file_gives_one_clean_error(tmp_path, body, line, words):
    path = tmp_path / "bad.py"
    path.write_text(body, encoding="utf-8")
    with pytest.raises(InvalidFormula) as info:
        from_python_file(path, n=2)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: " if line else f"{path}: "), message
    assert info.value.line == line and info.value.path == str(path)
    assert all(w in message for w in words), message
    assert "\n" not in message


@pytest.mark.parametrize("body, line, words", [
    ("\\[\nM_{11} = m_1 \\omega_1^2\n\\]", 2, ["M_{11} (M[0,0]): unknown symbol(s) \\omega_1",
                                                "accepted:"]),
    ("$M_{11} = m_1$\n\n$G_2 = m_2 (g$", 3, ["g_{2} (g[1]): cannot parse"]),
    ("$M_{13} = m_1$", 1, ["wrong matrix size: M_{13} (M[0,2]) is outside the 2×2 M"]),
    ("$$M = \\begin{bmatrix} m_1 & 0 \\\\ 0 \\end{bmatrix}$$", 1, ["wrong matrix size"]),
    ("$$\\theta_3 = 1$$ and $V = m_3 g$", 1, ["V: unknown symbol(s) m_3"]),
    ("no formulas at all", None, ["no formula found"]),
    ("$$M_{11} = m_1$$\n$$C = 0$$", 2, ["C = … must be a \\begin{bmatrix}"]),
    ("$M_{11} = m_1$\n$M_{11} = m_2$", 2, ["M_{11} (M[0,0]) is given twice (lines 1 and 2)"]),
])
def test_a_bad_latex_file_gives_one_clean_error(body, line, words):
    with pytest.raises(InvalidFormula) as info:
        from_latex_text(body, 2, source="report.tex")
    message = str(info.value)
    assert message.startswith(f"report.tex:{line}: " if line else "report.tex: "), message
    assert all(w in message for w in words), message


def test_latex_notation_matrices_and_continued_lines():
    text = r"""
    % M_{11} = nonsense in a comment
    \begin{align*}
      M(q) &= \begin{bmatrix}
              I_1 + m_1 r_1^2 + J_2 + m_2 (\ell_1^2 + r_{c2}^2 + 2 \ell_1 r_{c2} c_2)
              & J_2 + m_2 (r_{c2}^2 + \ell_1 r_{c2} \cos q_2) \\
              J_2 + m_2 (r_{c2}^2 + \ell_1 r_{c2} \cos q_2) & J_2 + m_2 r_{c2}^2 \end{bmatrix} \\
      (C\dot q)_1 &= -m_2 \ell_1 r_{c2} s_2 (2 \dot q_1 \dot q_2 \\
                  &\quad + \dot q_2^2) \\
      (C\dot q)_2 &= m_2 \ell_1 r_{c2} \sin(q_2) \dot{q}_1^2
    \end{align*}
    """
    formulas = from_latex_text(text, 2, source="mine.tex")
    assert formulas.quantities["M"].lines[(1, 0)] == 7
    arm, robot, where = resolve_arm(URDF[2])
    report = check_formula_set(formulas, arm, robot, where, samples=SAMPLES)
    assert report.passed and report.findings == [], report.to_text()


def test_latex_left_hand_sides_brackets_and_units():
    text = r"""\[ M(\theta) = \begin{pmatrix} m_1 & m_2 \\ m_2 & m_1 \end{pmatrix} \]
    \[ G(\boldsymbol{q}) = \left[\begin{matrix} m_1 [L_1 + l_{c2}] \\ m_2 \end{matrix}\right] \]
    \[ C(q, \dot q)\dot q = \begin{bmatrix} 1 \\ \left\{ m_1 + m_2 \right\} g \end{bmatrix} \]
    \[ T(q, \dot q) = m_1 g \, l_{c1} \cos\theta_1 \text{ [J]} \]"""
    quantities = from_latex_text(text, 2).quantities
    assert {k: sorted(v.entries) for k, v in quantities.items()} == {
        "M": [(0, 0), (0, 1), (1, 0), (1, 1)], "g": [(0, 0), (1, 0)],
        "Cdq": [(0, 0), (1, 0)], "T": [(0, 0)]}
    s = planar(2)
    assert quantities["g"].entries[(0, 0)] == s.m[0] * (s.l[0] + s.r[1])
    assert quantities["Cdq"].entries[(1, 0)] == (s.m[0] + s.m[1]) * s.gravity
    assert quantities["T"].entries[(0, 0)] == s.m[0] * s.gravity * s.r[0] * sympy.cos(s.q[0])


def test_one_right_hand_side_for_two_entries_and_chains_of_equals():
    text = r"$$M_{12} = M_{21} = m_2 (r_2^2 + l_1 r_2 \cos q_2) + I_2$$" "\n" \
           r"$$M_{22} = m_2 r_2 r_2 + I_2 = m_2 r_2^2 + I_2$$"
    formulas = from_latex_text(text, 2, source="mine.tex")
    M = formulas.quantities["M"]
    assert set(M.entries) == {(0, 1), (1, 0), (1, 1)} and M.lines[(1, 1)] == 2
    arm, robot, where = resolve_arm(URDF[2])
    assert check_formula_set(formulas, arm, robot, where, samples=SAMPLES).passed


# ---------------------------------------------------------------------------- command line
def test_the_command_line_exit_codes_and_json(tmp_path, capsys):
    article = str(ROOT / "examples" / "article_2dof.tex")
    out = tmp_path / "report.json"
    assert main(["check", URDF[2], "--latex", article, "--samples", "20", "--json",
                 str(out)]) == 0
    assert capsys.readouterr().out.startswith("PASS: formulas in")
    assert json.loads(out.read_text(encoding="utf-8"))["passed"] is True
    wrong = tmp_path / "wrong.tex"
    wrong.write_text("$G_1 = m_1 g l_{c1} \\cos\\theta_1$", encoding="utf-8")
    assert main(["check", URDF[2], "--latex", str(wrong), "--samples", "20"]) == 1
    assert "g_{1} (g[0]): missing term" in capsys.readouterr().out
    bad = tmp_path / "bad.py"
    bad.write_text("M = (\n", encoding="utf-8")
    assert main(["check", URDF[2], "--formula", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert re.match(rf"urdfdyn check: error: {re.escape(str(bad))}:\d+: syntax error", err), err
    assert len(err.splitlines()) == 1
    assert main(["check", URDF[2], "--formula", str(bad), "--engine", "lagrangian"]) == 2


def test_the_readme_shows_each_report_as_printed(capsys):
    """Each ``urdfdyn check …`` block of the README's section is followed by its output
    (numbers at rounding level, ~1e-15, masked: they may differ in the last digit elsewhere)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Checking formulas", 1)[1].split("\n## ", 1)[0]
    pairs = re.findall(r"```(?:bash)?\n(urdfdyn check [^\n]+)\n```\n\n```(?:text)?\n(.*?)\n```",
                       section, re.S)
    assert len(pairs) == 3

    def masked(text: str) -> str:
        return re.sub(r"\d\.\d\de[-+]\d\d", "#", text)

    for command, shown in pairs:
        argv = command.split()[1:]
        argv = [str(ROOT / a) if (ROOT / a).is_file() else a for a in argv]
        code = main(argv)
        printed = capsys.readouterr().out.strip().replace(str(ROOT) + "/", "")
        assert code == (0 if shown.startswith("PASS") else 1)
        assert masked(printed) == masked(shown)
