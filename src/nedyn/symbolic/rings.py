"""Polynomials over the rationals in one ring (``sympy.polys.rings``): the sums, products and normal forms of
long expressions in milliseconds.

A SymPy expression is a tree: ``sympy.expand`` of ``(a + b + c + d + e)**15`` builds its 3876 terms one
SymPy object at a time (6 s), and the per-link equations of a three-link arm expand products of
hundred-term sums again at every step.  A ring element is a dictionary from exponents to rationals,
where the same work takes milliseconds.  The normal form modulo sin^2 + cos^2 = 1 is then the
remainder of one division: with each sine before every other generator, the polynomials
sin_i^2 + cos_i^2 - 1 have the leading terms sin_i^2 and are a Groebner basis.

An expression is taken into a ring only when its leaves -- what is not a sum, a product, a
positive integer power or a rational -- are left alone by ``sympy.expand`` (symbols, pi, the sine
of a symbol, ``sqrt(m1)``), so that the ring's expanded form is ``sympy.expand``'s, term for term;
otherwise (a float, a symbol in a denominator, ``exp(a + b)``) the callers take SymPy's own path.
"""

from __future__ import annotations

from typing import Any

import sympy as sp


def make(gens: list[sp.Expr], sines: list[sp.Expr]) -> tuple[Any, list[Any]]:
    """(ring, basis): the ring over the rationals in ``gens`` with the sines of ``sines`` that occur first (their
    cosines added), and the polynomials sin^2 + cos^2 - 1 of those."""
    present = [s for s in sines if s in gens or sp.cos(s.args[0]) in gens]
    rest = set(gens) | {sp.cos(s.args[0]) for s in present}
    ordered = present + sorted(rest - set(present), key=sp.default_sort_key)
    ring, *_ = sp.ring(ordered or [sp.Dummy()], sp.QQ)
    element = ring.from_expr
    return ring, [element(s) ** 2 + element(sp.cos(s.args[0])) ** 2 - ring.one for s in present]


def leaves(expr: sp.Expr) -> tuple[set[sp.Expr], set[sp.Expr]] | None:
    """(leaves ``sympy.expand`` leaves as they are, leaves it changes) of ``expr``: the generators it is a
    polynomial in; None for a float or a symbol in a denominator."""
    kept: set[sp.Expr] = set()
    changed: set[sp.Expr] = set()
    stack = [expr]
    while stack:
        e = stack.pop()
        if e.is_Add or e.is_Mul:
            stack.extend(e.args)
        elif e.is_Pow and e.exp.is_Integer and e.exp > 0:
            stack.append(e.base)
        elif e.is_Rational:
            continue
        elif e.is_Float or (e.is_Pow and e.exp.is_negative and not e.base.is_number):
            return None
        elif e not in kept and e not in changed:
            (kept if e.is_Symbol or e.is_NumberSymbol or sp.expand(e) == e else changed).add(e)
    return kept, changed


def normal_form(expr: sp.Expr, sines: list[sp.Expr]) -> sp.Expr | None:
    """``expr`` multiplied out with every sin**2 of ``sines`` replaced by 1 - cos**2 (as ``sympy.expand`` would
    give it), computed in a ring; None when ``expr`` is not a polynomial in leaves that expanding leaves alone,
    once each leaf is expanded itself (``exp(a + b)`` -> ``exp(a)*exp(b)``, as ``sympy.expand`` does inside)."""
    found = leaves(expr)
    if found is not None and found[1]:
        expr = expr.xreplace({leaf: sp.expand(leaf) for leaf in found[1]})
        found = leaves(expr)
    if found is None or found[1]:
        return None
    ring, basis = make(sorted(found[0], key=sp.default_sort_key), sines)
    value = ring.from_expr(expr)
    return (value.rem(basis) if basis else value).as_expr()
