"""Equations that typeset: every LaTeX line parses in matplotlib's mathtext (no TeX needed), the symbols are
subscripted as the lecture writes them, torques are grouped by qdd, qd^2, qd qd and gravity, a standalone
document, Markdown in fenced math blocks; and `check` speaks the names it prints."""

import re

import pytest
import sympy as sp

import nedyn
from nedyn.cli import main
from nedyn.symbolic import derive

mathtext = pytest.importorskip("matplotlib.mathtext")


def _robots():
    arm = nedyn.planar_2r(symbolic=True)
    l1, l2, l3, m1, m2, m3 = sp.symbols("l1 l2 l3 m1 m2 m3", positive=True)
    three = nedyn.from_dh([nedyn.DHLink(a=a, mass=m, com=(-a / 2, 0, 0)) for a, m in ((l1, m1), (l2, m2), (l3, m3))],
                          gravity=(0, -9.81, 0), name="planar_3r")
    slider = nedyn.from_dh([nedyn.DHLink(alpha=sp.pi / 2, mass=m1, com=(0, 0, 0)),
                            nedyn.DHLink(kind="prismatic", mass=m2)], name="rp_arm")
    return {"2r-ne": derive(arm), "2r-le": derive(arm, method="lagrange"), "3r": derive(three), "rp": derive(slider)}


@pytest.fixture(scope="module")
def derivations():
    return _robots()


def equation_lines(latex):
    """The rows of every aligned / align* block, without the alignment marks and row ends."""
    rows = []
    for block in re.findall(r"\\begin\{(?:aligned|align\*)\}\n(.*?)\n\\end\{(?:aligned|align\*)\}", latex, re.S):
        rows += [r.strip().removesuffix("\\\\").replace("&", "") for r in block.split(" \\\\\n")]
    return rows


def render(rows):
    parser = mathtext.MathTextParser("path")
    for row in rows:
        try:
            parser.parse(f"${row}$")
        except ValueError as exc:
            raise AssertionError(f"mathtext cannot typeset {row[:200]!r}: {str(exc).splitlines()[-1]}") from None


@pytest.mark.parametrize("name", ["2r-ne", "2r-le", "3r", "rp"])
def test_every_latex_line_typesets(derivations, name):
    eom = derivations[name]
    steps = eom.method == "newton-euler" and eom.n <= 2      # 3R steps: 40 s of TR8 simplification
    latex = eom.latex(steps=steps)
    rows = equation_lines(latex)
    assert len(rows) > 3 * eom.n
    render(rows)
    # the standalone document is for TeX (bmatrix, long rows broken): tests/symbolic/test_latex_document.py
    blocks = re.findall(r"```math\n(.*?)\n```", eom.markdown(steps=steps), re.S)
    assert len(blocks) == len(rows)
    render(blocks)


def test_render_fails_on_a_bad_line():
    with pytest.raises(AssertionError, match="cannot typeset"):
        render([r"\begin{bmatrix} a \end{bmatrix}"])


def test_symbols_are_subscripted(derivations):
    latex = derivations["2r-ne"].latex(steps=True)
    for good in ("l_{c2}", "l_{c1}", "I_{1}", "m_{2}", r"\dot{\theta}_{1}", r"\ddot{\theta}_{2}", r"\theta_{1}"):
        assert good in latex
    for bad in ("lc_{2}", "lc2", "thetadot", "I1 "):
        assert bad not in latex


def test_torques_grouped_as_the_lecture_writes_them(derivations):
    text = derivations["2r-ne"].text(steps=True)
    # lecture: tau2 = H21 qdd1 + H22 qdd2 + h qd1^2 + gamma2, h = m2 l1 lc2 sin(theta2)
    assert ("τ2 = (I2 + l1*lc2*m2*cos(θ2) + lc2**2*m2)*θ̈1 + (I2 + lc2**2*m2)*θ̈2 + l1*lc2*m2*sin(θ2)*θ̇1**2 "
            "+ g*lc2*m2*cos(θ1 + θ2)") in text
    assert "- l1*lc2*m2*sin(θ2)*θ̇2**2 - 2*l1*lc2*m2*sin(θ2)*θ̇1*θ̇2 + g*lc2*m2*cos(θ1 + θ2)" in text
    assert "τ1 = H11*θ̈1 + H12*θ̈2 + h12*θ̇2**2 + c11*θ̇1*θ̇2 + γ1" in text
    assert "τ2 = H21*θ̈1 + H22*θ̈2 + h21*θ̇1**2 + γ2" in text
    latex = derivations["2r-ne"].latex()
    assert r"\tau_{1} &= H_{11} \ddot{\theta}_{1} + H_{12} \ddot{\theta}_{2} + h_{12} \dot{\theta}_{2}^{2}" in latex


def test_grouping_loses_nothing(derivations):
    from nedyn.symbolic.algebra import rate_terms
    from nedyn.symbolic.forms import normal_form, to_normal_trig

    for eom in derivations.values():
        j = eom.joints
        factor = {"qdd": lambda i, j=j: j.qdd[i[0]], "qd2": lambda i, j=j: j.qd[i[0]] ** 2,
                  "qdqd": lambda i, j=j: j.qd[i[0]] * j.qd[i[1]], "rest": lambda i: 1}
        for tau in eom._rigid:
            back = sum(c * factor[kind](idx) for kind, idx, c in rate_terms(tau, j))
            assert normal_form(to_normal_trig(back) - tau, j) == 0


def test_the_kinematics_of_every_link_in_the_steps(derivations):
    latex = derivations["2r-ne"].latex(steps=True)
    for link in (1, 2):
        for name in (rf"\omega_{{{link}}} &=", rf"c_{{{link}}} &=", rf"v_{{c{link}}} &=", rf"\dot{{v}}_{{c{link}}} &="):
            assert name in latex
    # the lecture's c2 = (l1 c1 + lc2 c12, l1 s1 + lc2 s12)
    assert (r"c_{2} &= \left[l_{1} \cos{\left(\theta_{1} \right)} + l_{c2} \cos{\left(\theta_{1} + \theta_{2} \right)}"
            in latex)
    md = derivations["2r-ne"].markdown(steps=True)
    assert "### Kinematics substituted (base frame)" in md and "$" not in md.replace("```math", "")


def test_standalone_document(capsys):
    assert main(["eom", "--format", "latex", "--standalone", "--steps"]) == 0
    doc = capsys.readouterr().out
    assert doc.startswith("\\documentclass") and doc.rstrip().endswith("\\end{document}")
    assert "\\usepackage{amsmath}" in doc and "\\begin{document}" in doc
    assert doc.count("\\begin{align*}") == doc.count("\\end{align*}") >= 4
    assert main(["eom", "--standalone"]) == 2
    assert "--format latex" in capsys.readouterr().err


@pytest.mark.parametrize("term, same", [("H11", "M[0,0]"), ("I12", "M[0,1]"), ("H21", "M[1,0]"), ("H_{22}", "M[1,1]"),
                                        ("h12", "centripetal[0,1]"), ("h122", "centripetal[0,1]"),
                                        ("h211", "centripetal[1,0]"), ("c11", "coriolis[0,0]"),
                                        ("h112", "coriolis[0,0]"), ("G1", "gravity[0]"), ("gamma2", "gravity[1]"),
                                        ("γ2", "gravity[1]"), ("tau1", "tau[0]")])
def test_check_accepts_the_printed_names(derivations, term, same):
    eom = derivations["2r-ne"]
    assert eom._parse_term(term) == eom._parse_term(same)


def test_check_names_of_the_lecture():
    eom = derive(nedyn.planar_2r(symbolic=True))
    assert eom.check("h122", "-m2*l1*lc2*sin(theta2)").ok
    assert eom.check("h211", "m2*l1*lc2*sin(theta2)").ok
    assert eom.check("c11", "-2*m2*l1*lc2*sin(theta2)").ok and eom.check("h212", "0").ok
    assert eom.check("G2", "m2*g*lc2*cos(theta1 + theta2)").ok
    assert not eom.check("H11", "m1*lc1**2 + I1 + m2*(l1**2 + l2**2 + 2*l1*l2*cos(theta2)) + I2").ok


@pytest.mark.parametrize("term, message", [("H31", "out of range for 2 joints"), ("h121", "smaller index first: h112"),
                                           ("c12", "there are 1 Coriolis"), ("G12", "expected 1 indices"),
                                           ("X11", "expected a name such as H11")])
def test_bad_term_names(derivations, term, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        derivations["2r-ne"].check(term, "0")


@pytest.mark.parametrize("argv", [
    ["check", "--term", "c11", "--expr", "-2*m2*l1*lc2*sin(theta2)"],
    ["check", "--term", "c11", "--expr=-2*m2*l1*lc2*sin(theta2)"],
    ["check", "--term", "c11", "-2*m2*l1*lc2*sin(theta2)"],
    ["check", "-2*m2*l1*lc2*sin(theta2)", "--term", "h112"],
    ["check", "--term", "H22", "m2*lc2**2 + I2"],
])
def test_check_cli_expression_forms(capsys, argv):
    assert main(argv) == 0
    assert "match" in capsys.readouterr().out


def test_check_cli_errors_and_help(capsys):
    assert main(["check", "--term", "H11", "1", "--expr", "2"]) == 2
    assert "give the expression once" in capsys.readouterr().err
    assert main(["check", "--term", "H11"]) == 2
    assert main(["check", "--term", "Q11", "1"]) == 2
    err = capsys.readouterr().err
    assert "Q11" in err and err.count("\n") == 2
    with pytest.raises(SystemExit):
        main(["check", "--help"])
    assert "example: nedyn check --term H11" in capsys.readouterr().out


def test_eom_of_the_2r_with_values(capsys):
    assert main(["eom", "--robot", "2r:g=9.81,l2=0.8"]) == 0
    out = capsys.readouterr().out
    assert "γ2 = G2 = 9.81*lc2*m2*cos(θ1 + θ2)" in out and "l2" not in out     # l2 given: no symbol left
    assert main(["check", "--robot", "2r:m2=1,lc2=0.4,I2=0.05", "--term", "H22", "0.21"]) == 0
    assert "match" in capsys.readouterr().out


def test_eom_and_check_with_a_payload(capsys):
    # a point mass m at the tip of link 2 adds m l2^2 to H22 and m g l2 cos(theta1 + theta2) to gamma2
    assert main(["check", "--payload", "m=3,frame=tool", "--term", "H22", "I2 + m2*lc2**2 + 3*l2**2"]) == 0
    assert main(["check", "--payload", "m=3,frame=tool", "--term", "G2", "g*(m2*lc2 + 3*l2)*cos(theta1 + theta2)"]) == 0
    assert main(["check", "--robot", "2r:l2=0.8", "--payload", "m=3,com=0.8,0,0", "--term", "H22",
                 "I2 + m2*lc2**2 + 1.92"]) == 0
    assert capsys.readouterr().out.count("match") == 3
    assert main(["eom", "--payload", "m=3,frame=nowhere"]) == 2
    assert "nowhere" in capsys.readouterr().err
