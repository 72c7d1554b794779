"""The per-link equations' arithmetic: polynomials over the rationals in one ring, or SymPy expressions as they are.

The balances and eliminations of :mod:`.balances` add and multiply vectors whose entries, multiplied
out, have hundreds of terms.  SymPy expressions are trees: each product is built unexpanded and
``sympy.expand`` walks it again at every step (3 of the 4 s of a three-link arm's ``--steps``).  As
elements of one ring (:mod:`.rings`) the same sums and products take milliseconds, and the display
form is read off the ring element's terms.  The expanded SymPy expression of a ring element is the
one ``sympy.expand`` gives, so what is shown does not depend on the arithmetic used.

:func:`arithmetic` gives a :class:`Ring` when every value is a polynomial in its sines, cosines and
symbols, else :class:`Plain` (a parameter in a denominator: a payload merged into a symbolic body).
Both have the same methods: ``convert`` (SymPy values, nested lists, into the arithmetic),
``normal`` (the normal form, as SymPy), ``is_zero`` and ``shown`` (the display form, as SymPy).
"""

from __future__ import annotations

from typing import Any

import sympy as sp

from nedyn.symbolic import algebra, forms, rings


class Plain:
    """SymPy expressions as they are (the arithmetic of :mod:`.balances` before the ring)."""

    def __init__(self, joints: algebra.Joints) -> None:
        self.joints = joints

    def convert(self, value: Any) -> Any:
        return value

    def normal(self, value: Any) -> sp.Expr:
        return forms.normal_form(value, self.joints)

    def is_zero(self, values: Any) -> bool:
        return all(self.normal(x) == 0 for x in values)

    def shown(self, value: Any) -> sp.Expr:
        return forms.display_form(value)


class Ring(Plain):
    """Polynomials over the rationals in ``gens`` (each revolute joint's sine first, then everything else)."""

    def __init__(self, joints: algebra.Joints, gens: list[sp.Expr]) -> None:
        super().__init__(joints)
        self.ring, self.basis = rings.make(gens, list(joints.sines))

    def _one(self, x):
        return self.ring.from_expr(sp.sympify(x))

    def convert(self, value: Any) -> Any:
        """Nested lists of SymPy values as ring elements; ValueError when one is not a polynomial in the gens."""
        return [self.convert(v) for v in value] if isinstance(value, list) else self._one(value)

    def normal(self, value: Any) -> sp.Expr:
        return (value.rem(self.basis) if self.basis else value).as_expr()

    def shown(self, value: Any) -> sp.Expr:
        """The display form, read off the ring element's terms: the coefficient of each product of sines and
        cosines is the polynomial of the other generators' exponents (no SymPy expression to expand or split)."""
        gens = self.ring.symbols
        trig = sorted((k for k, g in enumerate(gens) if isinstance(g, (sp.sin, sp.cos))),
                      key=lambda k: sp.default_sort_key(gens[k]))
        if not trig:
            return sp.factor_terms(value.as_expr())
        groups: dict[tuple[int, ...], dict[tuple[int, ...], Any]] = {}
        for exps, coeff in value.terms():
            rest = list(exps)
            for k in trig:
                rest[k] = 0
            groups.setdefault(tuple(exps[k] for k in trig), {})[tuple(rest)] = coeff
        terms = [(monom, self.ring.from_dict(d)) for monom, d in groups.items()]
        return forms.display_terms(terms, [gens[k] for k in trig], self._total, lambda c: c.as_expr())

    def _total(self, pieces):
        domain = self.ring.domain
        return sum((c * domain(f.numerator, f.denominator) for f, c in pieces), self.ring.zero).as_expr()


def arithmetic(values: list[Any], joints: algebra.Joints, extra: tuple[sp.Symbol, ...] = ()) -> Plain:
    """A :class:`Ring` over every sine, cosine and symbol in ``values`` (nested lists) and ``extra``, when each
    value is a polynomial in them; else :class:`Plain`."""
    flat = list(_flat(values))
    gens = set(extra).union(*(x.atoms(sp.Symbol, sp.sin, sp.cos) for x in flat))
    ring = Ring(joints, sorted(gens, key=sp.default_sort_key))
    try:
        for x in flat:
            ring.convert(x)
    except ValueError:          # not a polynomial in those generators: a parameter in a denominator
        return Plain(joints)
    return ring


def _flat(value):
    if isinstance(value, list):
        for v in value:
            yield from _flat(v)
    else:
        yield sp.sympify(value)
