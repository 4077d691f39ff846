r"""Reading a user's formulas: the LaTeX layouts students write, 1-based indices, exits, c_i.

Each LaTeX layout in LAYOUTS and each notation in NOTATIONS writes the same 2-DOF formulas as
CANONICAL (one ``align`` line per entry); every one must be read into exactly the canonical
entries (compared symbolically: ``expand(a - b) == 0``, no tolerance). A new layout a user reports
goes into the table. Indices are 1-based: 0 and past n are refused naming the file, line and the
valid range. A formula file that calls ``sys.exit()`` is an error naming the file and line, as for
``--engine``; Ctrl-C (KeyboardInterrupt) still interrupts.
"""

from __future__ import annotations

import pathlib

import pytest
import sympy

from urdfdyn.check.formula_check import check_formula_set, resolve_arm
from urdfdyn.check.formula_input import from_python_file
from urdfdyn.check.latex_input import from_latex_text
from urdfdyn.cli.main import main
from urdfdyn.errors import InvalidFormula

ROOT = pathlib.Path(__file__).resolve().parents[1]
URDF = str(ROOT / "urdf" / "planar_2dof.urdf")

RHS = {
    "M_{11}": r"I_1 + I_2 + m_1 l_{c1}^2 + m_2 (l_1^2 + l_{c2}^2 + 2 l_1 l_{c2} \cos\theta_2)",
    "M_{12}": r"I_2 + m_2 (l_{c2}^2 + l_1 l_{c2} \cos\theta_2)",
    "M_{21}": r"I_2 + m_2 (l_{c2}^2 + l_1 l_{c2} \cos\theta_2)",
    "M_{22}": r"I_2 + m_2 l_{c2}^2",
    "G_1": r"(m_1 l_{c1} + m_2 l_1) g \cos\theta_1 + m_2 l_{c2} g \cos(\theta_1 + \theta_2)",
    "G_2": r"m_2 l_{c2} g \cos(\theta_1 + \theta_2)",
    r"(C\dot q)_1": r"-m_2 l_1 l_{c2} \sin\theta_2 (2 \dot\theta_1 \dot\theta_2 + \dot\theta_2^2)",
    r"(C\dot q)_2": r"m_2 l_1 l_{c2} \sin\theta_2 \dot\theta_1^2",
}


def _align(rhs: dict[str, str], begin: str = r"\begin{align}", end: str = r"\end{align}",
           eq: str = "&=") -> str:
    return begin + "\n" + " \\\\\n".join(f"  {k} {eq} {v}" for k, v in rhs.items()) + "\n" + end


CANONICAL = _align(RHS)
R = RHS


def _one_line_each(rhs: dict[str, str]) -> str:
    keys = list(rhs)
    return (f"$$ {keys[0]} = {rhs[keys[0]]}, \\quad {keys[1]} = {rhs[keys[1]]},\n"
            f"   \\qquad {keys[2]} = {rhs[keys[2]]} \\; , {keys[3]} = {rhs[keys[3]]}. $$\n"
            f"$$ {keys[4]} = {rhs[keys[4]]} \\quad\\text{{and}}\\quad "
            f"{keys[5]} = {rhs[keys[5]]}$$\n"
            f"\\[ {keys[6]} = {rhs[keys[6]]} ,\\; {keys[7]} = {rhs[keys[7]]} \\]")


def _matrices(transpose: str) -> str:
    return (r"\[ M(q) = \begin{bmatrix} " + f"{R['M_{11}']} & {R['M_{12}']} \\\\ "
            f"{R['M_{21}']} & {R['M_{22}']}" + r" \end{bmatrix}, \]"
            "\n" r"\[ G(q) = \begin{bmatrix} " + f"{R['G_1']} & {R['G_2']}"
            + r" \end{bmatrix}" + transpose + r" \]" "\n"
            r"\[ C(q, \dot q)\dot q = \left[\begin{matrix} "
            + R[r"(C\dot q)_1"] + r" \\ " + R[r"(C\dot q)_2"] + r"\end{matrix}\right] \]")


LAYOUTS = {
    "equation+aligned": _align(RHS, r"\begin{equation}\begin{aligned}",
                               r"\end{aligned}\end{equation}"),
    "equation*+split": _align(RHS, r"\begin{equation*}\label{eq:dyn}\begin{split}",
                              r"\end{split}\end{equation*}"),
    "equation+gathered": _align(RHS, r"\begin{equation}\begin{gathered}",
                                r"\end{gathered}\end{equation}", eq="="),
    "eqnarray &=&": _align(RHS, r"\begin{eqnarray}", r"\end{eqnarray}", eq="&=&"),
    "$$ with \\\\ and no &": _align(RHS, "$$", "$$", eq="="),
    ", \\quad on one line": _one_line_each(RHS),
    "matrices, G^T": _matrices("^T"),
    "matrices, G^\\top": _matrices(r"^\top"),
    "matrices, G^{\\mathsf T}": _matrices(r"^{\mathsf T}"),
    "matrices, G^{T}": _matrices(r"^{T}"),
    "the equation of motion first": _align(
        {r"M(q)\ddot q + C(q, \dot q)\dot q + G(q)": r"\tau", **RHS}),
    "lowercase g(q) in the equation of motion": _align(
        {r"M(\theta)\ddot\theta + C(\theta, \dot\theta)\dot\theta + g(\theta)": r"\tau", **RHS}),
    "tau = … equation of motion": r"\[ \tau = M(q)\ddot{q} + C(q,\dot q)\dot q + G(q) \]"
                                  + "\n" + CANONICAL,
    "comments, labels, nonumber": CANONICAL.replace(
        r"\begin{align}", "% the mass matrix, by hand\n\\begin{align}\\label{eq:M}").replace(
        r"\\" + "\n  G_1", r"\nonumber \\ % gravity: M_{11} = wrong, in a comment" + "\n  G_1"),
    "a line broken after +": CANONICAL.replace(
        r"g \cos\theta_1 + m_2", "g \\cos\\theta_1 + \\\\\n  &\\qquad m_2"),
    "spaces in a subscript": _align({k.replace("M_{11}", "M_{1 1}").replace("M_{22}", "M_{ 2 2 }"):
                                     v for k, v in RHS.items()}),
    "a line broken before +": CANONICAL.replace(
        r"g \cos\theta_1 + m_2", "g \\cos\\theta_1 \\\\\n  &\\quad + m_2"),
}

NOTATIONS = {
    "superscript before subscript": [("l_{c1}^2", "l^2_{c1}"), ("l_{c2}^2", "l^{2}_{c2}"),
                                     ("l_1^2", "l^2_1"), (r"\dot\theta_1^2", r"\dot{\theta}^2_1"),
                                     (r"\dot\theta_2^2", r"\dot\theta^2_2")],
    "\\left( \\right)": [("(", r"\left("), (")", r"\right)")],
    "\\, spacing and \\cdot": [("m_2 l_{c2} g", r"m_2\, l_{c2} \cdot g"),
                               ("2 l_1", r"2\,l_1\,")],
    "\\mathrm{c} in the subscript": [("l_{c2}", r"l_{\mathrm{c}2}"), ("l_{c1}", r"\ell_{c,1}")],
    "braces and \\dot{}": [(r"\cos\theta_2", r"\cos{\theta_2}"), (r"\dot\theta", r"\dot{\theta}")],
}


def _read(text: str, n: int | None = 2):
    formulas = from_latex_text(text, n, source="report.tex")
    entries = {(name, ix): e for name, q in formulas.quantities.items()
               for ix, e in q.entries.items()}
    return entries, formulas.notes


def _same_entries(text: str) -> list[str]:
    entries, notes = _read(text)
    reference, _ = _read(CANONICAL)
    assert set(entries) == set(reference), sorted(set(entries) ^ set(reference))
    for key, expr in reference.items():
        assert sympy.expand(entries[key] - expr) == 0, (key, entries[key], expr)
    return notes


def test_the_canonical_form_is_right():
    formulas = from_latex_text(CANONICAL, 2, source="report.tex")
    arm, robot, where = resolve_arm(URDF)
    report = check_formula_set(formulas, arm, robot, where, samples=20)
    assert report.passed and report.findings == [], report.to_text()


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_each_layout_reads_as_the_canonical_form(layout):
    notes = _same_entries(LAYOUTS[layout])
    motion = [n for n in notes if "equation of motion" in n]
    if "equation of motion" in layout:
        assert len(motion) == 1 and "skipped" in motion[0], notes
        assert not any("gravity constant" in n for n in notes), notes
    else:
        assert motion == [], notes


@pytest.mark.parametrize("notation", sorted(NOTATIONS))
def test_each_notation_reads_as_the_canonical_form(notation):
    rhs = dict(RHS)
    for old, new in NOTATIONS[notation]:
        rhs = {k: v.replace(old, new) for k, v in rhs.items()}
    assert rhs != RHS
    _same_entries(_align(rhs))


def test_a_left_hand_side_inside_a_sum_is_not_an_entry():
    entries, notes = _read(r"$$ M_{11} = m_1 + G_1 = 3 $$ and $$ V = m_1 g + T = 0 $$")
    # ``G_1 =`` and ``T =`` follow a term, not a line start: the chains keep their last form
    assert set(entries) == {("M", (0, 0)), ("V", (0, 0))}
    assert entries[("M", (0, 0))] == 3


# ---------------------------------------------------------------------------- 1-based indices
@pytest.mark.parametrize("body, line, written, valid", [
    ("$$M_{11} = m_1$$\n$$M_{00} = I_2$$", 2, "M_{00}", "rows and columns 1..2"),
    ("$$M_{0,1} = I_2$$", 1, "M_{0,1}", "rows and columns 1..2"),
    ("\n$$G_0 = m_1 g$$", 2, "G_0", "1..2"),
    ("$$(C\\dot q)_{0} = 0$$", 1, "(C\\dot q)_{0}", "1..2"),
    ("$$M_{30} = 0$$", 1, "M_{30}", "rows and columns 1..2"),
    ("$$M_{13} = 0$$", 1, "M_{13} (M[0,2])", "1-based: rows and columns 1..2"),
    ("$$G_3 = 0$$", 1, "g_{3} (g[2])", "1-based: 1..2"),
    ("$$(C\\dot q)_3 = 0$$", 1, "(C·dq)_{3} ((C·dq)[2])", "1-based: 1..2"),
])
def test_an_index_outside_1_to_n_is_refused(body, line, written, valid):
    with pytest.raises(InvalidFormula) as info:
        from_latex_text(body, 2, source="report.tex")
    message = str(info.value)
    assert message.startswith(f"report.tex:{line}: "), message
    assert written in message and valid in message, message
    assert "[-1" not in message and "\n" not in message


def test_index_0_is_refused_when_n_comes_from_the_formulas():
    with pytest.raises(InvalidFormula, match="entries are 1-based"):
        from_latex_text("$$M_{00} = I_1$$", None, source="report.tex")


@pytest.mark.parametrize("rhs, symbol", [("m_0 g", "m_0"), ("m_3 g", "m_3"), ("l_{c0}", "l_{c0}")])
def test_a_symbol_index_outside_1_to_n_says_so(rhs, symbol):
    with pytest.raises(InvalidFormula) as info:
        from_latex_text(f"$$G_1 = {rhs}$$", 2, source="report.tex")
    message = str(info.value)
    assert message.startswith("report.tex:1: g_{1} (g[0]): unknown symbol(s) "), message
    assert symbol in message and "indices are 1-based: 1..2" in message, message


def test_a_python_symbol_index_outside_1_to_n_says_so(tmp_path):
    path = tmp_path / "zero.py"
    path.write_text("import sympy as sp\nm0, q0 = sp.symbols('m0 q0')\n"
                    "M = sp.Matrix([[m0, 0], [0, sp.cos(q0)]])\n", encoding="utf-8")
    with pytest.raises(InvalidFormula, match=r"unknown symbol\(s\) m0.*1-based: 1\.\.2"):
        from_python_file(path, n=2)


# ---------------------------------------------------------------------------- sys.exit()
@pytest.mark.parametrize("call, code", [("sys.exit(0)", "0"), ("sys.exit()", "None"),
                                        ("sys.exit('x')", "'x'"), ("raise SystemExit(3)", "3")])
def test_a_formula_file_that_exits_is_an_error_naming_it(tmp_path, capsys, call, code):
    path = tmp_path / "exits.py"
    path.write_text(f"import sys\nimport sympy as sp\n{call}\nM = sp.eye(2)\n", encoding="utf-8")
    with pytest.raises(InvalidFormula) as info:
        from_python_file(path, n=2)
    message = str(info.value)
    assert message.startswith(f"{path}:3: it called sys.exit({code}) (SystemExit)"), message
    assert main(["check", URDF, "--formula", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert str(path) in err and "sys.exit" in err and len(err.splitlines()) == 1, err


def test_ctrl_c_in_a_formula_file_still_interrupts(tmp_path):
    path = tmp_path / "interrupted.py"
    path.write_text("raise KeyboardInterrupt\n", encoding="utf-8")
    with pytest.raises(KeyboardInterrupt):
        from_python_file(path, n=2)


# ---------------------------------------------------------------------------- c_i shorthand
def test_the_c_i_shorthand_is_read_as_cos_and_says_so():
    entries, notes = _read("$$M_{11} = m_1 l_1^2$$\n$$M_{22} = m_2 c_2^2 + I_2$$")
    q2 = sympy.Symbol("q2", real=True)
    assert entries[("M", (1, 1))].has(sympy.cos(q2))
    shorthand = [n for n in notes if "c_2 read as cos(q2)" in n]
    assert len(shorthand) == 1 and shorthand[0].startswith("line 2: "), notes
    assert "COM distance is l_{ci} or r_i" in shorthand[0]
    _, plain = _read("$$M_{22} = m_2 l_{c2}^2 + I_2$$")
    assert not any("shorthand" in n for n in plain), plain


def test_a_file_without_math_delimiters_has_one_entry_per_line():
    text = "\n".join(f"{k} = {v}" for k, v in RHS.items())
    text += "\n" + r"M(q)\ddot q + C(q, \dot q)\dot q +" + "\n" + r"  G(q) = \tau"
    notes = _same_entries(text)
    assert [n for n in notes if "equation of motion" in n], notes


@pytest.mark.parametrize("body, written", [
    ("$$M_{11} = m_1$$\n$$M_{123} = m_1$$", "M_{123}"),
    ("$$M_{11} = m_1 \\\\ M_1 = m_1$$", "M_1"),
    ("\\begin{align} M_{11} &= m_1 \\\\\n C_{1;2} &= 0 \\end{align}", "C_{1;2}"),
])
def test_a_line_that_looks_like_an_entry_is_never_dropped(body, written):
    with pytest.raises(InvalidFormula) as info:
        from_latex_text(body, 2, source="report.tex")
    message = str(info.value)
    line = 1 + body[:body.index(written)].count("\n")
    assert message.startswith(f"report.tex:{line}: {written} = … is not an entry"), message


@pytest.mark.parametrize("body", ["$$G(q) = \\tau$$", "$$g(q) = \\tau$$",
                                  "$$C(q, \\dot q)\\dot q = \\tau - G$$"])
def test_a_piece_of_the_equation_of_motion_is_skipped_with_a_note(body):
    entries, notes = _read(body + "\n$$M_{11} = m_1$$")
    assert set(entries) == {("M", (0, 0))}
    assert len(notes) == 1 and notes[0].startswith("line 1: ") and "equation of motion" in notes[0]
