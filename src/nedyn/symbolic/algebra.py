"""Shared pieces of the symbolic path: exact numbers, joint symbols, the model's parameters
as SymPy objects, the identity test at random points, and printing.  The normal form and the
display form of an expression are in :mod:`.forms`.

Numbers from the model are made exact: values within 1e-12 of an integer become that
integer (so a DH twist of pi/2 gives exact zeros and ones), others the exact rational of
their decimal form to 15 significant digits (0.4318 -> 2159/5000).  The derivation is then exact for
numeric robots too, and Newton-Euler equals Lagrange-Euler without a tolerance.
"""

from __future__ import annotations

import math
import random
import re
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.printing.str import StrPrinter

from nedyn.errors import ModelError
from nedyn.symbolic.forms import display_form

# Beyond this many joints the symbolic path refuses (a message beats minutes of silent work).
MAX_JOINTS = 12
# Up to this many joints the derivation expands and simplifies every entry ("auto").
SIMPLIFY_UP_TO = 3
# simplify=True is refused beyond this many joints (the expansion grows exponentially).
EXPAND_AT_MOST = 5


def exact_number(x, what="value"):
    """An exact SymPy number for a model value: integers snapped, others their decimal rational."""
    x = float(x)
    if not math.isfinite(x):
        raise ModelError(f"{what}: must be finite for the symbolic derivation, got {x}")
    r = round(x)
    if abs(x - r) <= 1e-12 * max(1.0, abs(x)):
        return sp.Integer(int(r))
    # 15 significant digits: the digits beyond are rounding noise of the builders' float arithmetic
    return sp.Rational(format(x, ".15g"))


def exact(value, what="value"):
    """``value`` (number or SymPy expression) with every float made exact."""
    if isinstance(value, sp.Basic):
        floats = value.atoms(sp.Float)
        return value.xreplace({f: exact_number(f, what) for f in floats}) if floats else value
    return exact_number(value, what)


def exact_vector(values, what):
    return [exact(v, what) for v in np.asarray(values, dtype=object).ravel()]


def exact_matrix(values, what):
    arr = np.asarray(values, dtype=object)
    return [[exact(arr[r, k], what) for k in range(3)] for r in range(3)]


def as_float(expr):
    """Non-integer rationals as floats (for printing numeric robots and for generated code)."""
    rationals = [r for r in expr.atoms(sp.Rational) if not r.is_Integer]
    return expr.xreplace({r: sp.Float(r, 15) for r in rationals}) if rationals else expr


@dataclass(frozen=True)
class Joints:
    """The joint symbols: positions ``q`` (printed theta_i), rates ``qd`` and accelerations ``qdd``."""

    q: tuple
    qd: tuple
    qdd: tuple
    revolute: tuple

    @classmethod
    def make(cls, revolute):
        n = len(revolute)
        q = tuple(sp.Symbol(f"theta{i + 1}", real=True) for i in range(n))
        qd = tuple(sp.Symbol(f"thetadot{i + 1}", real=True) for i in range(n))
        qdd = tuple(sp.Symbol(f"thetaddot{i + 1}", real=True) for i in range(n))
        return cls(q, qd, qdd, tuple(revolute))

    @property
    def n(self):
        return len(self.q)

    def cos(self, i):
        return sp.cos(self.q[i])

    def sin(self, i):
        return sp.sin(self.q[i])

    @property
    def sines(self):
        return [sp.sin(q) for q, r in zip(self.q, self.revolute, strict=True) if r]

    def aliases(self):
        """Names a user may type for the joint symbols: theta1, q1, θ1; thetadot1, qd1, ...; 1-based."""
        out = {}
        for i in range(self.n):
            k = i + 1
            for name in (f"theta{k}", f"q{k}", f"θ{k}", f"theta_{k}", f"q_{k}"):
                out[name] = self.q[i]
            for name in (f"thetadot{k}", f"theta_dot{k}", f"dtheta{k}", f"qd{k}", f"qdot{k}", f"dq{k}", f"qd_{k}"):
                out[name] = self.qd[i]
            for name in (f"thetaddot{k}", f"theta_ddot{k}", f"ddtheta{k}", f"qdd{k}", f"qddot{k}", f"ddq{k}",
                         f"qdd_{k}"):
                out[name] = self.qdd[i]
        return out


@dataclass(frozen=True)
class BodyParams:
    """One body's parameters as exact SymPy objects (3-vectors and 3x3 as nested lists)."""

    parent: int
    revolute: bool
    rotation: list
    translation: list
    axis: list
    mass: sp.Expr
    com: list
    inertia: list
    viscous: sp.Expr
    coulomb: sp.Expr
    armature: sp.Expr


def body_params(robot):
    """Exact parameters of every body and the gravity vector; ModelError for robots the path cannot take."""
    if robot.n > MAX_JOINTS:
        raise ModelError(f"robot '{robot.name}': {robot.n} joints; the symbolic derivation is limited to "
                         f"{MAX_JOINTS} (expressions grow too large to be useful)")
    out = []
    for b in robot.bodies:
        who = f"body '{b.name}'"
        axis = exact_vector(b.axis, f"{who}: axis")
        if all(isinstance(a, sp.Number) for a in axis):
            # numeric axes were normalised in float; make the exact one a unit vector again
            norm2 = sum(a * a for a in axis)
            if norm2 != 1:
                axis = [exact_number(float(a) / math.sqrt(float(norm2))) for a in axis]
        out.append(BodyParams(
            parent=b.parent, revolute=b.joint_type == "revolute",
            rotation=exact_matrix(b.rotation, f"{who}: rotation"),
            translation=exact_vector(b.translation, f"{who}: translation"), axis=axis,
            mass=exact(b.mass, f"{who}: mass"), com=exact_vector(b.com, f"{who}: com"),
            inertia=exact_matrix(b.inertia, f"{who}: inertia"), viscous=exact(b.viscous), coulomb=exact(b.coulomb),
            armature=exact(b.armature)))
    return out, exact_vector(robot.gravity, f"robot '{robot.name}': gravity")


def model_symbols(robot):
    """Every free symbol in a robot's description (bodies, gravity, frames), sorted by name."""
    import dataclasses

    found = set()
    values = [robot.gravity] + [f.transform for f in robot.frames]
    values += [getattr(b, f.name) for b in robot.bodies for f in dataclasses.fields(b)
               if f.name not in ("name", "joint", "parent", "joint_type")]
    for value in values:
        for v in np.asarray(value, dtype=object).ravel():
            if isinstance(v, sp.Basic):
                found |= v.free_symbols
    return tuple(sorted(found, key=lambda s: s.name))


def _circle_point(rng):
    t = sp.Rational(rng.randint(-97, 97), rng.randint(1, 89))
    return (1 - t ** 2) / (1 + t ** 2), 2 * t / (1 + t ** 2)


def equal_at_random_points(differences, joints, parameters, trials=3):
    """Whether every expression of ``differences`` is zero, by exact rational evaluation at random points.

    Revolute joints at points of their circle (cos, sin from Pythagorean triples), rates and parameters
    random rationals: an exact polynomial identity test with a vanishing chance of a false True (see
    ``EquationsOfMotion.equals``)."""
    rng = random.Random(20240613)
    replacements, reduced = sp.cse(differences, optimizations=None)
    for _ in range(trials):
        values = {}
        for i in range(joints.n):
            if joints.revolute[i]:
                c, s = _circle_point(rng)
                values[sp.cos(joints.q[i])], values[sp.sin(joints.q[i])] = c, s
            else:
                values[joints.q[i]] = sp.Rational(rng.randint(-50, 50), rng.randint(1, 20))
            values[joints.qd[i]] = sp.Rational(rng.randint(-50, 50), rng.randint(1, 20))
            values[joints.qdd[i]] = sp.Rational(rng.randint(-50, 50), rng.randint(1, 20))
        for p in parameters:
            values[p] = sp.Rational(rng.randint(1, 60), rng.randint(1, 20))
        for symbol, rhs in replacements:
            values[symbol] = rhs.xreplace(values)
        if any(e.xreplace(values) != 0 for e in reduced):
            return False
    return True


# --- printing ------------------------------------------------------------------------------------

_GREEK = {"theta": "θ"}


class TextPrinter(StrPrinter):
    """SymPy's str form with θ1, θ̇1, θ̈1 for the joint symbols and decimals for rationals."""

    def _print_Symbol(self, expr):
        name = expr.name
        for prefix, mark in (("thetaddot", "\u0308"), ("thetadot", "\u0307"), ("theta", "")):
            if name.startswith(prefix) and name[len(prefix):].isdigit():
                return "θ" + mark + name[len(prefix):]
        return name

    def _print_Float(self, expr):
        return format(float(expr), ".15g")


def _is_decimal(r):
    q = int(r.q)
    for p in (2, 5):
        while q % p == 0:
            q //= p
    return q == 1 and int(r.q) > 2


def _decimals(expr):
    """Decimal rationals (from a numeric robot: 2159/5000) as floats, which read better."""
    if not isinstance(expr, sp.Basic):
        expr = sp.sympify(expr, strict=True)     # numbers only: strict refuses text
    rationals = [r for r in expr.atoms(sp.Rational) if r.q != 1 and _is_decimal(r)]
    return expr.xreplace({r: sp.Float(format(float(r), ".15g"), 15) for r in rationals}) if rationals else expr


def text(expr):
    """Plain-text form of an expression (unicode joint names, decimals for a numeric robot)."""
    return TextPrinter({"order": None}).doprint(_decimals(expr))


def is_small(expr, nodes=3000):
    """True when ``expr`` has at most ``nodes`` nodes (stops counting there: cheap on huge trees)."""
    for k, _ in enumerate(sp.preorder_traversal(expr)):
        if k >= nodes:
            return False
    return True


def brief(expr, show=None, nodes=3000):
    """``show(expr)`` (default :func:`text`), or a note when the expression is too large to read."""
    if not is_small(expr, nodes):
        return f"(more than {nodes} terms and factors; see .tau, .code())"
    return (show or text)(expr)


_GREEK_NAMES = {"alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda",
                "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega"}
_INDEXED = re.compile(r"^([A-Za-z]+?)_?(\d+)$")


def latex_symbol(name):
    """LaTeX of a model or joint symbol's name, subscripted as textbooks write it, or None to leave it to SymPy.

    ``thetadot1`` -> ``\\dot{\\theta}_{1}``, ``thetaddot2`` -> ``\\ddot{\\theta}_{2}``, ``lc2`` -> ``l_{c2}``,
    ``I1`` -> ``I_{1}``, ``Izz3`` -> ``I_{zz3}``, ``alpha2`` -> ``\\alpha_{2}``: a name ending in digits
    is its first letter (or Greek letter) with the rest as the subscript.
    """
    for prefix, accent in (("thetaddot", "\\ddot"), ("thetadot", "\\dot"), ("theta", "")):
        rest = name[len(prefix):]
        if name.startswith(prefix) and rest.isdigit():
            return f"{accent}{{\\theta}}_{{{rest}}}" if accent else f"\\theta_{{{rest}}}"
    match = _INDEXED.match(name)
    if not match:
        return None
    letters, digits = match.groups()
    if letters.lower() in _GREEK_NAMES:
        return f"\\{letters}_{{{digits}}}"
    return f"{letters[0]}_{{{letters[1:]}{digits}}}"


def latex(expr):
    """LaTeX form: SymPy's, with the symbols subscripted by :func:`latex_symbol` (l_{c2}, \\dot{\\theta}_{1})."""
    expr = _decimals(expr)
    names = {s: latex_symbol(s.name) for s in getattr(expr, "free_symbols", ())}
    return sp.latex(expr, full_prec=False, symbol_names={s: v for s, v in names.items() if v})


def rate_terms(expr, joints):
    """``expr`` (a rigid-body torque) as the lecture groups it: [(kind, joints, coefficient)] with kind
    ``"qdd"`` (coefficient of thetaddot_j), ``"qd2"`` (of thetadot_j^2), ``"qdqd"`` (of thetadot_j
    thetadot_k, j < k) and ``"rest"`` (what is left: gravity), in that order; zero terms omitted."""
    n = joints.n
    poly = sp.Poly(sp.expand(expr), *(joints.qdd + joints.qd))
    out = []
    for monom, coeff in poly.terms():
        acc, rate = monom[:n], monom[n:]
        ones = [j for j in range(n) if rate[j] == 1]
        if sum(acc) == 1 and not any(rate):
            out.append(((0, acc.index(1)), "qdd", (acc.index(1),), coeff))
        elif not any(acc) and sum(rate) == 2 and max(rate) == 2:
            out.append(((1, rate.index(2)), "qd2", (rate.index(2),), coeff))
        elif not any(acc) and len(ones) == 2 and sum(rate) == 2:
            out.append(((2, *ones), "qdqd", tuple(ones), coeff))
        elif not any(monom):
            out.append(((3,), "rest", (), coeff))
        else:                       # not met by rigid bodies; kept whole rather than lost
            product = sp.Mul(*[g ** k for g, k in zip(poly.gens, monom, strict=True)])
            out.append(((4, monom), "other", monom, coeff * product))
    return [(kind, idx, display_form(c)) for _, kind, idx, c in sorted(out, key=lambda x: x[0])]
