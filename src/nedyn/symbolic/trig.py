"""Sums of angles both ways: expanded into functions of single angles (for the normal form), and
products of sines and cosines turned into functions of angle sums (for the display form).

Both are written here rather than left to SymPy's ``expand_trig`` and ``TR8`` because their cost must
follow the size of the result: ``expand_trig`` splits ``sin(a + b + ...)`` by recursing on sine and
cosine of the rest separately (4^k calls for k angles) and ``sinh(k*x)`` into k nested sums
(2^k), while ``TR8`` rewrites an expanded polynomial node by node (37 of the 44 s of
``nedyn eom --steps`` for a three-link arm).  Here

* ``cos(k1 u1 + k2 u2 + ...)`` is the real part of ``prod (cos u + i sin u)**k``, each power by the
  binomial theorem: ``prod(|k| + 1)`` terms, the count ``nedyn.expressions.check_size`` bounds;
* a product of sines and cosines is turned into sums one factor at a time on a table of
  (cos or sin, integer combination of the angles): no SymPy object is built until the end.
"""

from __future__ import annotations

import functools
import math
from collections import defaultdict
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import sympy as sp

from nedyn.expressions import ANGLE_FUNCTIONS

_HYPERBOLIC = (sp.sinh, sp.cosh, sp.tanh)


def expand_angles(expr: sp.Expr) -> sp.Expr:
    """``expr`` with sums and integer multiples of angles inside sin, cos, tan (and sinh, cosh, tanh) expanded
    into polynomials in the functions of single angles, tan as sin/cos: ``cos(a + 2*b)`` ->
    ``cos(a)*(cos(b)**2 - sin(b)**2) - 2*sin(a)*sin(b)*cos(b)`` (left unexpanded; its expansion has the
    number of terms :func:`nedyn.expressions.check_size` counts).  Non-integer multiples (``sin(a/2)``)
    are angles of their own, as for SymPy."""
    return expr.replace(lambda e: isinstance(e, ANGLE_FUNCTIONS), _expanded)


def _expanded(e):
    c, s = _cos_sin(e.args[0], isinstance(e, _HYPERBOLIC))
    if isinstance(e, (sp.cos, sp.cosh)):
        return c
    if isinstance(e, (sp.sin, sp.sinh)):
        return s
    return s / c


def _cos_sin(argument, hyperbolic):
    """(cos, sin) of a sum of angles (cosh, sinh when ``hyperbolic``), one angle added at a time."""
    cos, sin, sign = (sp.cosh, sp.sinh, 1) if hyperbolic else (sp.cos, sp.sin, -1)
    c, s = sp.S.One, sp.S.Zero
    for part in sp.Add.make_args(argument):
        k, angle = part.as_coeff_Mul(rational=True)
        if k.is_Integer and not angle.is_number:
            ck, sk = _multiple(cos(angle), sin(angle), int(k), sign)
        else:
            ck, sk = cos(part), sin(part)
        # cos(a + b) = cos a cos b - sin a sin b (cosh: +), sin(a + b) = sin a cos b + cos a sin b
        c, s = c * ck + sign * s * sk, s * ck + c * sk
    return c, s


def _multiple(c, s, k, sign):
    """(cos(k u), sin(k u)) from c = cos u, s = sin u: the parts of (c + i s)**k (hyperbolic: (c + s)**k)."""
    n = abs(k)
    terms = [math.comb(n, j) * sign ** (j // 2) * c ** (n - j) * s ** j for j in range(n + 1)]
    even, odd = sp.Add(*terms[0::2]), sp.Add(*terms[1::2])
    return even, (odd if k > 0 else -odd)


# --- products to sums ----------------------------------------------------------------------------------

def products_to_sums(terms: list[tuple[tuple[int, ...], Any]], gens: list[sp.Expr],
                     total: Callable[[list[tuple[Fraction, Any]]], sp.Expr] | None = None) -> dict[sp.Expr, sp.Expr]:
    """{cos or sin of an angle sum, or 1: coefficient} of ``sum(coeff * prod(gens**monom))``, ``terms`` as
    ``Poly.terms()`` gives them over ``gens`` (sines and cosines): every product of sines and cosines
    turned into a sum of sines and cosines of sums of their angles (SymPy's ``TR8``, done on a table).

    ``total`` adds [(fraction, coefficient)] into one SymPy coefficient: by default SymPy arithmetic on
    SymPy coefficients; :class:`nedyn.symbolic.polynomials.Ring` passes ring elements and its own."""
    angles = sorted({g.args[0] for g in gens}, key=sp.default_sort_key)
    factors = [(isinstance(g, sp.sin), angles.index(g.args[0])) for g in gens]
    parts = defaultdict(list)
    for monom, coeff in terms:
        for (kind, vector), share in _fourier(tuple(monom), tuple(factors), len(angles)):
            parts[(kind, vector)].append((share, coeff))
    out: defaultdict[Any, list[Any]] = defaultdict(list)
    for (kind, vector), pieces in parts.items():
        if kind == "1":
            key, sign = sp.S.One, 1
        else:
            angle = sp.Add(*[k * a for k, a in zip(vector, angles, strict=True)])
            sign, key = (sp.sin(angle) if kind == "sin" else sp.cos(angle)).as_coeff_Mul()
        out[key] += [(int(sign) * share, coeff) for share, coeff in pieces]
    collected = {key: (total or _total)(pieces) for key, pieces in out.items()}
    return {key: c for key, c in collected.items() if c != 0}


def _total(pieces):
    """sum(fraction * coefficient) of SymPy coefficients: like terms combine as they are added."""
    return sp.Add(*[sp.Rational(share.numerator, share.denominator) * coeff for share, coeff in pieces])


@functools.lru_cache(maxsize=4096)
def _fourier(monom, factors, count):
    """((kind, angle vector), fraction) of one product prod(gens**monom): kind "cos", "sin" or "1" (cached: the
    same products come back in every entry)."""
    table = {("cos", (0,) * count): Fraction(1)}          # the empty product: cos(0) = 1
    for (is_sin, index), power in zip(factors, monom, strict=True):
        for _ in range(power):
            table = _times(table, is_sin, index)
    return tuple((("1", ()) if not any(vector) else (kind, vector), value)
                 for (kind, vector), value in table.items() if value != 0)


def _times(table, is_sin, index):
    """The table times sin or cos of angle ``index``: cos A cos B = (cos(A - B) + cos(A + B))/2, etc."""
    out = defaultdict(Fraction)
    half = Fraction(1, 2)
    for (kind, vector), value in table.items():
        plus = vector[:index] + (vector[index] + 1,) + vector[index + 1:]
        minus = vector[:index] + (vector[index] - 1,) + vector[index + 1:]
        if kind == "cos" and not is_sin:
            pieces = (("cos", minus, 1), ("cos", plus, 1))
        elif kind == "sin" and is_sin:
            pieces = (("cos", minus, 1), ("cos", plus, -1))
        elif kind == "sin":
            pieces = (("sin", plus, 1), ("sin", minus, 1))
        else:
            pieces = (("sin", plus, 1), ("sin", minus, -1))
        for new_kind, new_vector, sign in pieces:
            canonical, flip = _canonical(new_kind, new_vector)
            if canonical is not None:
                out[canonical] += half * sign * flip * value
    return out


def _canonical(kind, vector):
    """((kind, vector) with the first nonzero entry positive, sign), or (None, 0) for sin(0) = 0."""
    first = next((k for k in vector if k), 0)
    if first == 0:
        return (None, 0) if kind == "sin" else (("cos", vector), 1)
    if first > 0:
        return (kind, vector), 1
    return (kind, tuple(-k for k in vector)), (-1 if kind == "sin" else 1)
