"""The one way user text becomes a SymPy expression: an ``ast`` whitelist, evaluated by hand.

Text from a user (``nedyn check --expr``, :meth:`EquationsOfMotion.check`, parameter values,
symbolic DH files) is parsed with Python's own parser into a syntax tree and walked here; a
node that is not on the list below is refused before anything is evaluated, so no text can
reach ``eval``, attribute access, calls of arbitrary functions or imports.  Allowed:

* numbers (integers and decimals, made exact: ``0.5`` is 1/2), never booleans, strings or complex;
* the names the caller passes (the model's symbols and the joint names) and ``pi``;
* ``+ - * /``, unary ``+ -``, and powers (``**`` or ``^``) whose exponent is a rational number
  with numerator and denominator of at most ``MAX_EXPONENT``;
* the functions in ``FUNCTIONS``, each with one argument.

Sizes are capped so that every call returns within a second, and so that no later step can run
away with what it returns: the text's length, the number of syntax nodes, the digits of a literal
and of any exact number the evaluation builds, the magnitude of a function's value at a number
(``exp(exp(exp(exp(1))))`` is 10^1656520, and the next ``exp`` would have mpmath work for hours
when the result is printed), how deeply functions nest, and -- :func:`check_size` -- the size of
the expression multiplied out, as ``normal_form`` expands it: its number of terms and its total
degree (the exponents combined: ``((x + 1)**64)**64`` has degree 4096, though each literal is 64).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Mapping
from typing import Any

import sympy as sp

MAX_LENGTH = 5000          # characters of text
MAX_NODES = 2000           # syntax-tree nodes
MAX_EXPONENT = 64          # |numerator| and denominator of an exponent
MAX_DIGITS = 400           # digits of a literal, or of an exact number built from literals
MAX_NESTING = 4            # functions called inside functions' arguments: sin(cos(sqrt(abs(x))))
MAX_TERMS = 500            # terms of the expression multiplied out (a hand-derived term has tens)
MAX_DEGREE = 64            # its total degree: the exponents combined, multiple angles counted
MAX_COMMON = 50            # its terms over a common denominator (cancelling a fraction costs most)

FUNCTIONS = {
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
    "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "sqrt": sp.sqrt, "exp": sp.exp, "log": sp.log,
    "abs": sp.Abs, "Abs": sp.Abs, "sign": sp.sign,
}
CONSTANTS = {"pi": sp.pi}
_INFINITE = (sp.zoo, sp.nan, sp.oo, -sp.oo)

_BINARY = {ast.Add: sp.Add, ast.Sub: lambda a, b: a - b, ast.Mult: sp.Mul, ast.Div: lambda a, b: a / b}


class ExpressionError(ValueError):
    """Text that is not an allowed expression; the message says what was refused."""


def parse_expression(text: str, symbols: Mapping[str, Any], what: str = "expr") -> sp.Expr:
    """Parse ``text`` into a SymPy expression over ``symbols`` without evaluating any code.

    Parameters
    ----------
    text : str
        E.g. ``"m1*lc1**2 + I1 + m2*(l1^2 + lc2**2 + 2*l1*lc2*cos(theta2))"``.
    symbols : dict
        Name -> SymPy object for every name the text may use (``pi`` and the functions in
        :data:`FUNCTIONS` are always known unless a name here shadows them).
    what : str
        The argument's name, for error messages.

    Returns
    -------
    sympy.Expr
        Exact: decimals become rationals.

    Raises
    ------
    ExpressionError
        A ValueError naming the refused construct, the unknown name, or the size limit exceeded.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"{what}: expected a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"{what}: longer than {MAX_LENGTH} characters")
    text = text.strip().replace("^", "**")      # the caret as a power, with the power's precedence
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        raise ExpressionError(f"{what}: cannot parse {_short(text)} ({type(exc).__name__}: "
                              f"{getattr(exc, 'msg', exc)})") from None
    count = sum(1 for _ in ast.walk(tree))
    if count > MAX_NODES:
        raise ExpressionError(f"{what}: more than {MAX_NODES} terms and operators")
    known = dict(CONSTANTS)
    known.update(FUNCTIONS)
    known.update(symbols)
    try:
        result = _Builder(known, what, text).build(tree.body)
    except RecursionError:
        raise ExpressionError(f"{what}: nested too deeply") from None
    if result.has(*_INFINITE):
        raise ExpressionError(f"{what}: {_short(text)} is not finite")
    check_size(result, f"{what}: {_short(text)}")
    return result


def _short(text, limit=60):
    return repr(text if len(text) <= limit else text[:limit] + "...")


class _Builder:
    """Walks the syntax tree bottom-up, building SymPy objects from allowed nodes only."""

    def __init__(self, known, what, text):
        self.known, self.what, self.text = known, what, text
        self.depth = 0      # functions open around the node being built

    def fail(self, node, why):
        where = f" at column {node.col_offset + 1}" if hasattr(node, "col_offset") else ""
        raise ExpressionError(f"{self.what}: {why}{where} in {_short(self.text)}")

    def build(self, node):
        if isinstance(node, ast.Constant):
            return self.number(node)
        if isinstance(node, ast.Name):
            value = self.known.get(node.id)
            if value is None:
                self.fail(node, f"unknown symbol {node.id!r}")
            if value is FUNCTIONS.get(node.id):
                self.fail(node, f"{node.id!r} is a function; call it, e.g. {node.id}(theta1)")
            return value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
            operand = self.build(node.operand)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            return self.power(node)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = self.build(node.left), self.build(node.right)
            if isinstance(node.op, ast.Div) and right == 0:
                self.fail(node, "division by zero")
            return self.checked(node, _BINARY[type(node.op)](left, right))
        if isinstance(node, ast.Call):
            return self.call(node)
        if isinstance(node, (ast.BinOp, ast.UnaryOp)):
            self.fail(node, f"operator {type(node.op).__name__} is not allowed (+ - * / ** only)")
        self.fail(node, f"{type(node).__name__} is not allowed (numbers, names, + - * / ** and functions only)")

    def number(self, node):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(node, f"{value!r} is not a number")
        literal = ast.get_source_segment(self.text, node) or repr(value)
        if len(literal) > MAX_DIGITS:
            self.fail(node, f"a number with more than {MAX_DIGITS} digits")
        if isinstance(value, int):
            return sp.Integer(value)
        if not math.isfinite(value):
            self.fail(node, f"{literal} is not a finite number")
        return sp.Rational(literal.replace("_", ""))

    def power(self, node):
        base, exponent = self.build(node.left), self.build(node.right)
        if not exponent.is_Rational:
            self.fail(node, f"exponent {exponent} is not a rational number")
        if abs(exponent.p) > MAX_EXPONENT or exponent.q > MAX_EXPONENT:
            self.fail(node, f"exponent {exponent} is too large (at most {MAX_EXPONENT})")
        if base.is_Rational and base != 0:
            digits = max(_digits(base.p), _digits(base.q)) * abs(exponent.p) / exponent.q
            if digits > MAX_DIGITS:
                self.fail(node, f"the number would have more than {MAX_DIGITS} digits")
        if base == 0 and exponent < 0:
            self.fail(node, "division by zero")
        return self.checked(node, base ** exponent)

    def call(self, node):
        name = node.func.id if isinstance(node.func, ast.Name) else None
        function = FUNCTIONS.get(name)
        if function is None or self.known.get(name) is not function:
            self.fail(node, f"calls are allowed only of {', '.join(sorted(FUNCTIONS))}"
                      + (f", not {name!r}" if name else ""))
        if node.keywords or len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
            self.fail(node, f"{name}() takes exactly one argument")
        self.depth += 1
        if self.depth > MAX_NESTING:
            self.fail(node, f"functions nested more than {MAX_NESTING} deep")
        argument = self.build(node.args[0])
        self.depth -= 1
        value = self.checked(node, function(argument))
        if value.is_number and not value.is_Rational and not value.has(*_INFINITE) and _too_large(value):
            self.fail(node, f"{name}() of this number is larger than 1e{MAX_DIGITS}")
        return value

    def checked(self, node, value):
        if value.is_Rational and max(_digits(value.p), _digits(value.q)) > MAX_DIGITS:
            self.fail(node, f"the number would have more than {MAX_DIGITS} digits")
        return value


def _too_large(number):
    """Whether a number's magnitude exceeds 10**MAX_DIGITS (evaluated to 15 digits: its parts are bounded, so fast)."""
    value = sp.Abs(number.evalf(15))
    return bool(value.is_Number and value > sp.Float(10) ** MAX_DIGITS)


def _digits(integer):
    """Decimal digits of an integer, from its bit length (no conversion to a string)."""
    return int(abs(int(integer)).bit_length() * 0.30103) + 1


def parse_number(value: Any, what: str) -> sp.Expr:
    """An exact SymPy number from a number or a numeric string (parsed as above, no names)."""
    if isinstance(value, bool):
        raise ExpressionError(f"{what}: expected a number, got {value!r}")
    if isinstance(value, sp.Basic):
        result = value
    elif isinstance(value, str):
        try:
            result = parse_expression(value, {}, what)
        except ExpressionError as exc:
            raise ExpressionError(f"{what}: expected a number, got {value!r} ({str(exc)[len(what) + 2:]})") from None
    elif isinstance(value, int):
        result = sp.Integer(value)
    else:
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ExpressionError(f"{what}: expected a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ExpressionError(f"{what}: expected a finite number, got {value!r}")
        result = sp.Float(number)
    if not getattr(result, "is_number", False) or result.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        raise ExpressionError(f"{what}: expected a number, got {value!r}")
    return result


# --- the size of an expression multiplied out ------------------------------------------------------
# Functions whose sums and integer multiples of angles are expanded before the normal form is taken
# (``nedyn.symbolic.algebra.to_normal_trig``): cos(a + 2*b) becomes a polynomial in cos(a), sin(a),
# cos(b), sin(b) -- prod(|k| + 1) terms over the angles k*u of the sum, of degree sum(|k|).
ANGLE_FUNCTIONS = (sp.sin, sp.cos, sp.tan, sp.sinh, sp.cosh, sp.tanh)
_CAP = 10 ** 30            # sizes saturate here: they are compared with the limits only


class _TooLarge(Exception):
    pass


def check_size(expr: sp.Expr, what: str = "expr") -> tuple[int, int]:
    """Refuse an expression whose multiplied-out form is larger than ``MAX_TERMS`` terms or degree ``MAX_DEGREE``.

    Parameters
    ----------
    expr : sympy.Expr
        Any expression (a parsed one, or a SymPy object given to ``EquationsOfMotion.check``).
    what : str
        Its name, for the message.

    Returns
    -------
    (terms, degree) : (int, int)
        Upper bounds on the number of terms ``sympy.expand`` produces, before like terms are
        collected (the work of expanding), and on the total degree in the symbols and the
        functions of single angles; sums and integer multiples of angles inside sin, cos, tan and
        their hyperbolic versions are counted expanded, as the normal form expands them.  With
        symbols in denominators (tan is sin/cos), the terms are those over the common denominator:
        times the terms of each distinct denominator multiplied out.

    Raises
    ------
    ExpressionError
        Naming ``what``, the bound exceeded and by how much.
    """
    sizer = _Sizer()
    try:
        terms, degree = sizer.size(expr)
        common = min(terms * math.prod(sizer.denominators.values()), _CAP)
        if sizer.denominators and common > MAX_COMMON:
            raise _TooLarge(f"over a common denominator it has {_count(common)} terms (at most {MAX_COMMON})")
    except _TooLarge as exc:
        raise ExpressionError(f"{what}: {exc}") from None
    return terms, degree


def _count(value):
    return f"more than {_CAP:.0e}" if value >= _CAP else str(value)


class _Sizer:
    """(terms, degree) of subexpressions multiplied out, each once; the distinct denominators met, with their terms."""

    def __init__(self):
        self.memo = {}
        self.denominators = {}

    def size(self, e):
        """(terms, degree) of ``e``; _TooLarge once any part exceeds MAX_TERMS or MAX_DEGREE."""
        if e in self.memo:
            return self.memo[e]
        if e.is_number:
            out = (1, 0)
        elif e.is_Symbol:
            out = (1, 1)
        elif e.is_Add or e.is_Mul:
            parts = [self.size(a) for a in e.args]
            if e.is_Add:
                out = (min(sum(t for t, _ in parts), _CAP), max(d for _, d in parts))
            else:
                out = (min(math.prod(t for t, _ in parts), _CAP), min(sum(d for _, d in parts), _CAP))
        elif e.is_Pow:
            out = self.power(e)
        elif isinstance(e, ANGLE_FUNCTIONS):
            out = self.angles(e)
        else:                       # another function, or an unknown object: one factor, its arguments bounded
            for a in e.args:
                self.size(a)
            out = (1, 1)
        if out[1] > MAX_DEGREE:
            raise _TooLarge(f"multiplied out it has degree {_count(out[1])} (the exponents combined; "
                            f"at most {MAX_DEGREE})")
        if out[0] > MAX_TERMS:
            raise _TooLarge(f"multiplied out it has {_count(out[0])} terms (at most {MAX_TERMS})")
        self.memo[e] = out
        return out

    def power(self, e):
        base, exponent = e.args
        terms, degree = self.size(base)
        if not exponent.is_Rational:
            self.size(exponent)
            return 1, 1
        k = -(-abs(exponent.p) // exponent.q)               # the integer power expanded (a denominator's too)
        small = min(k, terms - 1)                           # C(terms + k - 1, k): the monomials of degree k
        count = 1 if terms == 1 else math.comb(terms + k - 1, small) if small <= 200 else _CAP
        if exponent < 0 and not base.is_number:
            self.denominators[base] = max(self.denominators.get(base, 1), min(count, _CAP))
            return 1, min(degree * k, _CAP)
        return min(count, _CAP), min(degree * k, _CAP)

    def angles(self, e):
        """sin/cos/... of a sum of multiples k*u of angles: prod(|k| + 1) terms of degree sum(|k|); tan is sin/cos,
        its cosine a denominator."""
        (argument,) = e.args
        self.size(argument)
        terms, degree = 1, 0
        for part in sp.Add.make_args(argument):
            k, angle = part.as_coeff_Mul(rational=True)
            if angle.is_number:
                terms *= 2                                  # cos(c), sin(c): numbers
            elif k.is_Integer:
                terms, degree = min(terms * (abs(int(k)) + 1), _CAP), min(degree + abs(int(k)), _CAP)
            else:
                terms, degree = terms * 2, degree + 1       # cos(u/2), sin(u/2): functions of their own angle
        if isinstance(e, (sp.tan, sp.tanh)):
            self.denominators[("cos", argument)] = terms
        return terms, max(degree, 1)
