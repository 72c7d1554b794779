"""What a parsed expression may cost later: expansion size, combined exponents, nested functions of numbers.

Every expression the safe parser accepts must be checkable in well under a second; the rest is refused at
once, naming the bound.  The machinery that makes the check fast (angle sums expanded by the binomial
theorem, products turned into sums on a table, normal forms in a polynomial ring) is compared here with
SymPy's own ``expand_trig``, ``TR8`` and ``expand`` and with numbers at random points.
"""

import random
import subprocess
import sys

import pytest
import sympy as sp
from sympy.simplify.fu import TR8

import nedyn
from nedyn.cli import main
from nedyn.expressions import MAX_COMMON, MAX_DEGREE, MAX_TERMS, ExpressionError, check_size, parse_expression
from nedyn.symbolic import derive, rings, trig
from nedyn.symbolic.forms import display_form, normal_form, to_normal_trig

NAMES = "m1 m2 l1 l2 lc1 lc2 I1 I2 g theta1 theta2".split()
SYMBOLS = {n: sp.Symbol(n, real=True) for n in NAMES}
SUM9 = "(m1+m2+l1+l2+lc1+lc2+I1+I2+g)"


@pytest.fixture(scope="module")
def eom():
    return derive(nedyn.planar_2r(symbolic=True))


@pytest.mark.parametrize("text, message", [
    (f"{SUM9}**64", f"multiplied out it has 11969016345 terms (at most {MAX_TERMS})"),            # issue 16, item 3
    ("exp(exp(exp(exp(exp(exp(1))))))", "functions nested more than 4 deep"),                      # item 4
    ("exp(exp(exp(exp(1))))", "exp() of this number is larger than 1e400"),                        # 10^1656520
    ("(((theta2+1)**64)**64)**64", f"degree 262144 (the exponents combined; at most {MAX_DEGREE})"),  # item 7
    ("theta2**64*theta2", "degree 65"),
    ("sin(1000000*theta1)", "degree 1000000"),                    # sin(k x): a polynomial of degree k
    ("cos(32*theta1 + 32*theta2)", "1089 terms"),                 # 33 * 33
    ("sinh(65*theta1)", "degree 65"),
    ("tan(theta1 + theta2 + theta1*theta2)**2", f"over a common denominator it has 288 terms (at most {MAX_COMMON})"),
    ("1/(m1+l1) + 1/(m2+l2) + 1/(I1+g) + 1/(lc1+lc2) + 1/I1", "over a common denominator it has 80 terms"),
])
def test_what_no_check_could_afford_is_refused_naming_the_bound(text, message):
    with pytest.raises(ExpressionError, match=r"^expr: .*" + message.replace("(", r"\(").replace(")", r"\)")):
        parse_expression(text, SYMBOLS)


def test_the_counts_are_upper_bounds_of_what_expand_makes():
    x = [SYMBOLS[n] for n in NAMES]
    for expr in [(x[0] + x[1] + x[2]) ** 5, (x[0] + x[1]) ** 3 * (x[2] + x[3] + 1), sp.sin(3 * x[9] + x[10]) ** 2,
                 sp.cos(x[9] - 2 * x[10]) * (x[0] + x[1])]:
        terms, degree = check_size(expr)
        expanded = sp.expand(trig.expand_angles(expr))
        assert len(sp.Add.make_args(expanded)) <= terms
        assert sp.Poly(expanded.subs({sp.sin(t): sp.Symbol(f"s{t}") for t in x[9:]}
                                     | {sp.cos(t): sp.Symbol(f"c{t}") for t in x[9:]})).total_degree() <= degree


def test_a_sympy_expression_given_to_check_is_bounded_too(eom):
    m1, l1 = sp.symbols("m1 l1", positive=True)
    with pytest.raises(ExpressionError, match="terms"):
        eom.check("H11", sp.Add(*sp.symbols("a0:9")) ** 64)
    assert not eom.check("H11", (m1 + l1) ** 64).ok


@pytest.mark.parametrize("text", ["(m1 + l1)**64", "sin(theta2)**64", "(m1+m2+l1+l2+lc1)**8", "sinh(60*theta1)",
                                  "sin(theta1+theta2+m1+m2+l1+l2+lc1+lc2)", "exp(m1+m2)*(m1+m2+l1+l2+lc1)**8",
                                  "(m1+m2+l1+l2)**2/(m1+m2)**2", "tan(theta1)**20", "pi**64*(m1+l1)**64"])
def test_what_is_accepted_is_checked_and_printed(eom, text):
    result = eom.check("H11", text)
    assert not result.ok and str(result).startswith("H11: differs")
    assert normal_form(result.derived - to_normal_trig(result.given) - result.difference, eom.joints) == 0


def test_the_cli_refuses_the_hangs_of_issue_16_in_one_line(tmp_path, capsys):
    proc = subprocess.run([sys.executable, "-m", "nedyn", "check", "--term", "H11", "--expr", f"{SUM9}**64"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)      # ran for minutes
    assert proc.returncode == 2 and proc.stderr.startswith("nedyn: error: expr: ") and proc.stderr.count("\n") == 1
    for expr in ("exp(exp(exp(exp(exp(exp(1))))))", "(((theta2+1)**64)**64)**64"):
        assert main(["check", "--term", "H11", "--expr", expr]) == 2
        err = capsys.readouterr().err
        assert err.startswith("nedyn: error: expr: ") and err.count("\n") == 1, err


# --- the machinery against SymPy's own ---------------------------------------------------------------------------
def _random_trig_polynomial(rng, angles, symbols, terms=6, degree=4):
    out = 0
    for _ in range(terms):
        term = sp.Rational(rng.randint(-9, 9), rng.randint(1, 5)) * rng.choice(symbols)
        for _ in range(rng.randint(0, degree)):
            term *= rng.choice([sp.sin, sp.cos])(rng.choice(angles))
        out += term
    return out


def test_angle_sums_expand_as_sympy_expand_trig():
    a, b, c, u = sp.symbols("a b c u", real=True)
    for expr in [sp.sin(a + b + c), sp.cos(3 * a - 2 * b), sp.sin(4 * a + u / 2), sp.tan(a + b), sp.cosh(2 * a + b),
                 sp.sinh(3 * a), sp.tanh(a - b), sp.cos(a + 1), sp.sin(a * b + c)]:
        ours, theirs = trig.expand_angles(expr), sp.expand_trig(expr)
        for _ in range(3):
            point = {s: sp.Rational(random.randint(-30, 30), 7) for s in (a, b, c, u)}
            assert abs(sp.N((ours - theirs).subs(point), 30)) < 1e-25, expr


def test_products_become_the_sums_sympy_tr8_gives():
    rng = random.Random(7)
    angles, symbols = sp.symbols("t1 t2 t3", real=True), sp.symbols("m l", positive=True)
    for _ in range(20):
        expr = sp.expand(_random_trig_polynomial(rng, angles, symbols))
        gens = sorted(expr.atoms(sp.sin, sp.cos), key=sp.default_sort_key)
        if not gens:
            continue
        terms = sp.Poly(expr, *gens).terms()
        sums = trig.products_to_sums(terms, gens)
        assert sp.expand(sum(k * c for k, c in sums.items())) == sp.expand(TR8(expr))


def test_normal_forms_in_the_ring_are_sympys():
    rng = random.Random(11)
    joints = derive(nedyn.planar_2r(symbolic=True)).joints
    symbols = sp.symbols("m1 l1", positive=True) + joints.qd
    for _ in range(10):
        expr = _random_trig_polynomial(rng, list(joints.q), list(symbols), degree=5) * (1 + rng.choice(joints.sines))
        expanded = sp.expand(expr)          # the reduction sin^2 -> 1 - cos^2, written out here on SymPy's expansion
        reduced = expanded.subs({s ** k: s ** (k % 2) * (1 - sp.cos(s.args[0]) ** 2) ** (k // 2)
                                 for s in joints.sines for k in range(2, 7)})
        assert rings.normal_form(expr, list(joints.sines)) == sp.expand(reduced)


def test_the_display_form_reads_the_lecture_terms(eom):
    assert display_form(eom.exact["gravity"][1]) == sp.Symbol("g", positive=True) * sp.Symbol("lc2", positive=True) \
        * sp.Symbol("m2", positive=True) * sp.cos(eom.joints.q[0] + eom.joints.q[1])
