"""The equations of motion of a robot in closed form, read off one derivation of the torques.

    tau = H(theta) thetaddot + h(theta) [thetadot_j^2] + c(theta) [thetadot_j thetadot_k] + gamma(theta) + friction

``M`` (H), ``centripetal`` (h), ``coriolis`` (c) and ``gravity`` (gamma) are the
coefficients of the derived ``tau``, taken by differentiating it: nothing is derived twice.
"""

from __future__ import annotations

import functools
import itertools
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import sympy as sp

from nedyn.symbolic import algebra
from nedyn.symbolic.forms import display_form, normal_form, to_normal_trig
from nedyn.symbolic.printing import eom_latex, eom_markdown, eom_text

if TYPE_CHECKING:
    from collections.abc import Callable

    import numpy as np
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot
    from nedyn.symbolic.algebra import BodyParams, Joints
    from nedyn.symbolic.balances import LinkEquations
    from nedyn.symbolic.lagrange import LagrangeSteps

TERMS = ("tau", "M", "centripetal", "coriolis", "gravity", "C")
_METHOD_NAMES = {"newton-euler": "Newton-Euler", "lagrange": "Lagrange-Euler"}
SHOWN_NODES = 1500      # a difference or derived term larger than this is printed as its size
_TERM_RE = re.compile(r"^\s*([A-Za-z_]\w*)\s*\[\s*(-?\d+)\s*(?:,\s*(-?\d+)\s*)?\]\s*$")
# The lecture's names, 1-based: H11 (or the slide's I11), h12 / h122, c11 / h112, γ1 / gamma1 / G1, τ1 / tau1;
# H_{12} and H1,2 (needed from 10 joints on) too.
_LABEL_RE = re.compile(r"^\s*(H|I|h|c|γ|gamma|G|τ|tau)_?\{?\s*(\d+(?:\s*,\s*\d+)*)\s*\}?\s*$")
_LABEL_KINDS = {"H": "M", "I": "M", "h": "h", "c": "coriolis", "γ": "gravity", "gamma": "gravity", "G": "gravity",
                "τ": "tau", "tau": "tau"}
TERM_HELP = ("H11..Hnn (inertia), h12 or h122 (centripetal: coefficient of thetadot2^2 in tau1), c11 or h112 "
             "(Coriolis: coefficient of thetadot1*thetadot2 in tau1), G1 or gamma1 (gravity), tau1 - 1-based, "
             "as printed; or M[0,0], centripetal[0,1], coriolis[0,0], gravity[1], tau[0], C[1,0] - 0-based")


@dataclass(frozen=True, eq=False)
class TermCheck:
    """The result of :meth:`EquationsOfMotion.check`: ``ok``, and ``difference`` = derived - given.

    Attributes
    ----------
    term : str  the term as asked for (``"H11"``, ``"M[0,0]"``)
    ok : bool  True when the given expression equals the derived one
    derived, given, difference : sympy.Expr  the derived term, the given one, derived - given
    """

    term: str
    ok: bool
    derived: sp.Expr
    given: sp.Expr
    difference: sp.Expr

    def __bool__(self) -> bool:
        return bool(self.ok)

    def __repr__(self) -> str:
        return f"TermCheck(term={self.term!r}, ok={self.ok}, difference={self.difference})"

    def __str__(self) -> str:
        def show(expr: sp.Expr, name: str) -> str:
            return algebra.text(expr) if algebra.is_small(expr, SHOWN_NODES) else \
                f"(more than {SHOWN_NODES} terms and factors; see .{name})"

        if self.ok:
            return f"{self.term}: match ({show(self.derived, 'derived')})"
        return (f"{self.term}: differs\n  derived:    {show(self.derived, 'derived')}\n"
                f"  given:      {algebra.text(self.given)}\n  difference: {show(self.difference, 'difference')}"
                "   (derived - given)")


def _term(name: str, doc: str) -> functools.cached_property[sp.Matrix]:
    """A cached read-only attribute: the display form of one term."""
    def get(self: EquationsOfMotion) -> sp.Matrix:
        return self._shown(name)

    get.__name__, get.__doc__ = name, doc
    return functools.cached_property(get)


@dataclass(frozen=True, eq=False, init=False, repr=False)
class EquationsOfMotion:
    """Closed-form equations of motion from :func:`nedyn.symbolic.derive` (immutable; terms built on first use).

    Attributes
    ----------
    q, qd, qdd : sympy.Matrix (n, 1)
        Joint symbols ``theta1..``, ``thetadot1..``, ``thetaddot1..`` (rad or m, per second, per second^2).
    tau : sympy.Matrix (n, 1)
        Joint torques (N m) or forces (N), friction and armature included.
    M : sympy.Matrix (n, n)
        Generalized inertia matrix (armature on the diagonal).
    centripetal : sympy.Matrix (n, n)
        ``[i, j]``: coefficient of ``thetadot_j**2`` in ``tau_i``.
    coriolis : sympy.Matrix (n, n(n-1)/2)
        ``[i, m]``: coefficient of ``thetadot_j*thetadot_k`` in ``tau_i``, pairs (j<k) ordered (0,1),(0,2),..,(1,2),..
    gravity : sympy.Matrix (n, 1)
        ``tau`` at rest.
    friction : sympy.Matrix (n, 1)
        viscous * thetadot + coulomb * sign(thetadot).
    C : sympy.Matrix (n, n)
        Coriolis matrix from Christoffel symbols of ``M``: M' - 2C is skew-symmetric.
    method : str
    simplified : bool
        True when every entry is in the expanded, simplified form (small robots); False: the
        recursion's nested expressions (large robots), fit for :meth:`code` and :meth:`to_function`.
    pairs : tuple of (j, k)
        The joint pairs j < k of the ``coriolis`` columns, in order.
    robot : Robot
    """

    robot: Robot
    method: str
    simplified: bool
    q: sp.Matrix
    qd: sp.Matrix
    qdd: sp.Matrix
    pairs: tuple[tuple[int, int], ...]
    friction: sp.Matrix
    if TYPE_CHECKING:       # set once in __init__, not dataclass fields: declared for the type checker only
        joints: Joints
        _bodies: list[BodyParams]
        _rigid: list[sp.Expr]
        _link_equations: Callable[[], LinkEquations | LagrangeSteps] | None
        _steps: LinkEquations | LagrangeSteps

    def __init__(self, robot: Robot, method: str, joints: Joints, bodies: list[BodyParams], tau_rigid: list[sp.Expr],
                 simplified: bool, link_equations: Callable[[], LinkEquations | LagrangeSteps] | None = None) -> None:
        set_ = functools.partial(object.__setattr__, self)      # frozen: set once, here
        set_("robot", robot), set_("method", method), set_("simplified", simplified)
        set_("joints", joints), set_("_bodies", bodies)
        for name, symbols in (("q", joints.q), ("qd", joints.qd), ("qdd", joints.qdd)):
            set_(name, sp.Matrix(symbols))
        set_("pairs", tuple(itertools.combinations(range(joints.n), 2)))
        rigid = [t + b.armature * qdd for t, b, qdd in zip(tau_rigid, bodies, joints.qdd, strict=True)]
        set_("_rigid", [normal_form(t, joints) for t in rigid] if simplified else rigid)
        set_("friction", sp.Matrix([b.viscous * qd + b.coulomb * sp.sign(qd)
                                    for b, qd in zip(bodies, joints.qd, strict=True)]))
        set_("_link_equations", link_equations)

    # --- the decomposition (normal forms when simplified) -----------------------------------
    @functools.cached_property
    def exact(self) -> _LazyTerms:
        """Every term by name (``"tau"``, ``"M"``, ``"gravity"``, ...) as exact SymPy matrices (normal forms for a
        simplified derivation), each built on first use; ``joints`` holds the joint symbols they are in."""
        return _LazyTerms(self)

    def _build(self, name):
        j, n, tau = self.joints, self.joints.n, self._rigid
        if name == "tau":
            return sp.Matrix([t + f for t, f in zip(tau, self.friction, strict=True)])
        if name == "gravity":
            return sp.Matrix([t.xreplace({x: 0 for x in j.qd + j.qdd}) for t in tau])
        if name == "M":     # tau is linear in qdd: differentiate the smaller tau at qd = 0
            at_rest = [t.xreplace({x: 0 for x in j.qd}) for t in tau]
            return sp.Matrix(n, n, lambda i, k: sp.diff(at_rest[i], j.qdd[k]))
        if name in ("centripetal", "coriolis"):     # quadratic in qd: from tau at qdd = 0, first derivatives once
            rates = self.exact["_rates"]
            if name == "centripetal":
                return sp.Matrix(n, n, lambda i, k: sp.diff(rates[i][k], j.qd[k]) / 2)
            return sp.Matrix(n, len(self.pairs), lambda i, m: sp.diff(rates[i][self.pairs[m][0]],
                                                                      j.qd[self.pairs[m][1]]))
        if name == "_rates":
            still = [t.xreplace({x: 0 for x in j.qdd}) for t in tau]
            return [[sp.diff(t, qd) for qd in j.qd] for t in still]
        M = self.exact["M"]        # C: Christoffel symbols of the first kind of M
        christoffel = [[[(sp.diff(M[a, b], j.q[c]) + sp.diff(M[a, c], j.q[b]) - sp.diff(M[b, c], j.q[a])) / 2
                         for c in range(n)] for b in range(n)] for a in range(n)]
        C = sp.Matrix(n, n, lambda a, b: sp.Add(*[christoffel[a][b][c] * j.qd[c] for c in range(n)]))
        return C.applyfunc(lambda e: normal_form(e, j)) if self.simplified else C

    def _shown(self, name):
        matrix = self.exact[name]
        return matrix.applyfunc(display_form) if self.simplified else matrix

    tau = _term("tau", "Joint torques / forces (n, 1), friction and armature included.")
    M = _term("M", "Generalized inertia matrix (n, n).")
    centripetal = _term("centripetal", "Coefficients of thetadot_j**2 in tau_i (n, n).")
    coriolis = _term("coriolis", "Coefficients of thetadot_j*thetadot_k (j<k) in tau_i (n, n(n-1)/2).")
    gravity = _term("gravity", "Gravity torques (n, 1): tau at rest.")
    C = _term("C", "Coriolis matrix from the Christoffel symbols of M (n, n).")

    @property
    def n(self) -> int:
        return self.joints.n

    @property
    def parameters(self) -> tuple[sp.Symbol, ...]:
        """The model's free symbols (masses, lengths, ... of a symbolic robot), sorted by name."""
        return algebra.model_symbols(self.robot)

    @property
    def link_equations(self) -> LinkEquations:
        """Per link the force and moment balances and the eliminations (Newton-Euler only, :mod:`.balances`)."""
        return self._built_steps("newton-euler", "link_equations", "lagrange_steps")

    @property
    def lagrange_steps(self) -> LagrangeSteps:
        """T_i, V_i, T, V and per joint dL/d(qd_i), d/dt dL/d(qd_i), dL/d(q_i) (Lagrange only, :mod:`.lagrange`)."""
        return self._built_steps("lagrange", "lagrange_steps", "link_equations")

    def _built_steps(self, method, name, other):
        if self.method != method or self._link_equations is None:
            raise AttributeError(f"{name}: only a {_METHOD_NAMES[method]} derivation has them (this one is "
                                 f"{self.method}; see .{other})")
        if "_steps" not in self.__dict__:       # built once, on first use (seconds for three joints)
            object.__setattr__(self, "_steps", self._link_equations())
        return self._steps

    def __repr__(self) -> str:
        return (f"EquationsOfMotion(robot={self.robot.name!r}, n={self.n}, method={self.method!r}, "
                f"simplified={self.simplified})")

    # --- comparisons --------------------------------------------------------------------
    def equals(self, other: EquationsOfMotion) -> bool:
        """True when both derivations give the same torques for every state and parameter value.

        Simplified derivations are compared exactly, entry by entry, in normal form.  Large
        (unsimplified) ones are compared by exact rational evaluation at random points of
        the joint circles (cos, sin from Pythagorean triples) with random rational rates and
        parameters: an exact polynomial identity test with a vanishing chance of a false True.
        """
        if not isinstance(other, EquationsOfMotion):
            raise ValueError(f"other: expected EquationsOfMotion, got {type(other).__name__}")
        if other.n != self.n or other.joints.revolute != self.joints.revolute:
            return False
        a, b = self.exact["tau"], other.exact["tau"]
        if self.simplified and other.simplified:
            return all(sp.expand(x - y) == 0 for x, y in zip(a, b, strict=True))
        return algebra.equal_at_random_points(list(a - b), self.joints, set(self.parameters) | set(other.parameters))

    def check(self, term: str, expr: str | sp.Expr) -> TermCheck:
        """Compare a hand-derived term with the derived one.

        Parameters
        ----------
        term : str
            The lecture's names as printed, counted from 1: ``"H11"`` (or the slide's ``"I11"``),
            ``"h12"`` or ``"h122"`` (the coefficient of thetadot2**2 in tau1), ``"c11"`` or ``"h112"``
            (of thetadot1*thetadot2 in tau1), ``"G1"`` or ``"gamma1"``, ``"tau1"``; or
            ``"M[0,0]"``, ``"centripetal[0,1]"``, ``"coriolis[0,0]"``, ``"gravity[1]"``, ``"tau[0]"``,
            ``"C[1,0]"`` with indices from zero, as numpy.
        expr : str or sympy.Expr
            The model's symbol names (``m1 l1 lc1 I1 g``...) and joints as ``theta1``/``q1``,
            ``thetadot1``/``qd1``, ``thetaddot1``/``qdd1`` (1-based, as the lecture), ``^`` or ``**``.

        Returns
        -------
        TermCheck
            ``.ok`` and ``.difference`` (derived - given, simplified).
        """
        from nedyn.expressions import check_size

        name, index = self._parse_term(term)
        given = self._parse_expr(expr)
        check_size(given)           # what expanding it costs is bounded, also for a SymPy expression given
        derived = self.exact[name][index]
        difference = normal_form(derived - to_normal_trig(given), self.joints)
        shown = display_form if self.simplified else (lambda e: e)
        # a large difference (a wrong guess multiplied out) is kept as it is: collecting it costs more than comparing
        if algebra.is_small(difference, SHOWN_NODES):
            difference = display_form(difference)
        return TermCheck(term, difference == 0, shown(derived), given, difference)

    def _parse_label(self, label, kind, digits):
        """(name, (i, k)) of a 1-based lecture name such as H12, h122, c11, G1 (see TERM_HELP)."""
        n, text = self.n, f"term {label.strip()!r}"
        parts = [int(d) for d in digits.split(",")] if "," in digits else [int(d) for d in digits]
        if "," not in digits and n > 9 and len(parts) > 1:
            raise ValueError(f"{text}: with {n} joints separate the indices by commas, e.g. H10,11")
        if any(not 1 <= p <= n for p in parts):
            raise ValueError(f"{text}: index out of range for {n} joints (the names count from 1)")
        want = {"M": (2,), "h": (2, 3), "coriolis": (2,), "gravity": (1,), "tau": (1,)}[kind]
        if len(parts) not in want:
            raise ValueError(f"{text}: expected {' or '.join(map(str, want))} indices; {TERM_HELP}")
        i = parts[0] - 1
        if kind == "M":
            return "M", (i, parts[1] - 1)
        if kind in ("gravity", "tau"):
            return kind, (i, 0)
        if kind == "coriolis":
            if parts[1] > len(self.pairs):
                raise ValueError(f"{text}: there are {len(self.pairs)} Coriolis columns (pairs j < k)")
            return "coriolis", (i, parts[1] - 1)
        if len(parts) == 2 or parts[1] == parts[2]:
            return "centripetal", (i, parts[-1] - 1)
        j, k = parts[1] - 1, parts[2] - 1
        if j > k:
            raise ValueError(f"{text}: the coefficient of θ̇{j + 1}θ̇{k + 1} is named with the smaller index first: "
                             f"h{i + 1}{k + 1}{j + 1}")
        return "coriolis", (i, self.pairs.index((j, k)))

    def _parse_term(self, term):
        label = _LABEL_RE.match(str(term))
        if label:
            return self._parse_label(str(term), _LABEL_KINDS[label.group(1)], re.sub(r"\s", "", label.group(2)))
        match = _TERM_RE.match(str(term))
        if not match:
            raise ValueError(f"term: expected a name such as H11, h122, c11, G1 or NAME[i,j] with NAME one of "
                             f"{', '.join(TERMS)}, got {term!r}")
        name, i, k = match.group(1), int(match.group(2)), match.group(3)
        aliases = {"H": "M", "inertia": "M", "h": "centripetal", "c": "coriolis", "gamma": "gravity", "g": "gravity"}
        name = aliases.get(name, name)
        if name not in TERMS:
            raise ValueError(f"term: unknown term {match.group(1)!r} (known: {', '.join(TERMS)})")
        shape = self.exact[name].shape
        index = (i, 0) if k is None else (i, int(k))
        if k is None and shape[1] != 1:
            raise ValueError(f"term: {name} is {shape[0]}x{shape[1]}; give two indices, e.g. {name}[{i},0]")
        if not (0 <= index[0] < shape[0] and 0 <= index[1] < shape[1]):
            raise ValueError(f"term: index {term.strip()} out of range for {name} of shape {shape[0]}x{shape[1]}"
                             " (indices start at 0)")
        return name, index

    def _parse_expr(self, expr):
        if isinstance(expr, sp.Basic):
            return algebra.exact(expr)
        from nedyn.expressions import parse_expression

        known = {s.name: s for s in self.parameters}
        known.update(self.joints.aliases())
        try:
            return parse_expression(expr, known)
        except ValueError as exc:
            if "unknown symbol" not in str(exc):
                raise
            names = ", ".join(s.name for s in self.parameters) or "none"
            raise ValueError(f"{exc} (model symbols: {names}; joints: theta1 or q1, thetadot1 or qd1, "
                             "thetaddot1 or qdd1)") from None

    # --- output -------------------------------------------------------------------------------
    def entries(self, full: bool = False) -> list[tuple[str, str, tuple[int, int], sp.Expr]]:
        """(term name, label, (i, k), expression) for every term in textbook order (H, h, c, gamma);
        the inertia matrix's upper triangle only unless ``full``."""
        out = []
        n = self.n
        for name, sym, (rows, cols) in (("M", "H", (n, n)), ("centripetal", "h", (n, n)),
                                         ("coriolis", "c", (n, len(self.pairs))), ("gravity", "γ", (n, 1))):
            matrix = getattr(self, name)
            for i in range(rows):
                for k in range(cols):
                    if name == "M" and k < i and not full:
                        continue        # symmetric
                    label = f"{sym}{i + 1}" if cols == 1 and name == "gravity" else f"{sym}{i + 1}{k + 1}"
                    out.append((name, label, (i, k), matrix[i, k]))
        return out

    def text(self, steps: bool = False) -> str:
        """Plain-text textbook layout; ``steps``: the per-link balances and eliminations first (Newton-Euler)."""
        return eom_text(self, steps)

    def latex(self, steps: bool = False, standalone: bool = False) -> str:
        """LaTeX: the matrix form, each torque by its terms, then every term; ``steps`` as :meth:`text`.

        An ``aligned`` block to paste into a document, or with ``standalone`` a complete document
        (``article``, ``amsmath``) that ``pdflatex`` compiles as it is.
        """
        return eom_latex(self, steps, standalone)

    def markdown(self, steps: bool = False) -> str:
        """Markdown, each equation in a fenced ``math`` block (rendered by GitHub and GitLab)."""
        return eom_markdown(self, steps)

    def _repr_latex_(self):
        return "$$" + self.latex() + "$$"

    def to_function(self, **parameter_values: float | str
                    ) -> Callable[[ArrayLike, ArrayLike, ArrayLike], NDArray[np.float64]]:
        """A compiled numeric function ``tau = f(q, qd, qdd)``, batched like ``inverse_dynamics``."""
        from nedyn.symbolic.codegen import to_function

        return to_function(self, parameter_values)

    def code(self, language: str = "python", name: str = "tau", **parameter_values: float | str) -> str:
        """Standalone source of the torque function in ``"python"`` or ``"c"`` (after CSE)."""
        from nedyn.symbolic.codegen import code

        return code(self, language, name, parameter_values)


class _LazyTerms(dict):
    def __init__(self, eom):
        super().__init__()
        self._eom = eom

    def __missing__(self, name):
        value = self[name] = self._eom._build(name)
        return value

