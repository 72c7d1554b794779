"""The lecture's form of Newton-Euler: per-link balances with the reaction forces as unknowns,
and their elimination from the tip to the base.

For link i (joint i at point O_{i-1}, parent link p, children j), in base coordinates
(NPTEL lecture 39, after Asada ch. 7):

    force:   f_{p,i} - sum_j f_{i,j} + m_i g - m_i vdot_ci = 0
    moment:  n_{p,i} - sum_j n_{i,j} - r_{i-1,ci} x f_{p,i} + sum_j r_{j-1,ci} x f_{i,j}
             - I_i wdot_i - w_i x I_i w_i = 0                      (about the centre of mass)

r_{a,b} points from a to b.  Solving the force balance for f_{p,i} and putting it in the
moment balance eliminates the forces; the joint torque is the moment's component along the
joint axis, tau_i = z_{i-1} . n_{p,i} (a prismatic joint takes the force's component).
"""

from __future__ import annotations

import functools
import operator
from dataclasses import dataclass, field

import sympy as sp

from nedyn.symbolic import algebra, forms
from nedyn.symbolic.newton_euler import add, com_acceleration, cross, dot, forward, matmul, matvec, scale
from nedyn.symbolic.polynomials import Plain, arithmetic
from nedyn.symbolic.printing import clip_latex, grouped


@dataclass(frozen=True)
class LinkBalance:
    """One link's balances: ``force`` and ``moment`` are 3x1 matrices (base axes) equal to zero,
    in the joint symbols and the unknown reaction symbols ``reactions`` (f_{p,i}, n_{p,i}, children's)."""

    link: int
    force: sp.Matrix
    moment: sp.Matrix
    force_text: str
    moment_text: str
    force_latex: str
    moment_latex: str
    reactions: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Elimination:
    """One step from the tip: the reaction force and moment at joint ``link`` (base axes) and tau."""

    link: int
    text: str
    latex: str
    force: sp.Matrix
    moment: sp.Matrix
    tau: sp.Expr
    planar: bool
    tau_text: str = ""
    tau_latex: str = ""


@dataclass(frozen=True)
class LinkEquations:
    """:attr:`EquationsOfMotion.link_equations`: the balances (one per link, iterable), the
    kinematics substituted into them, and the eliminations from the tip to the base."""

    balances: list
    eliminations: list
    kinematics: list

    def __iter__(self):
        return iter(self.balances)

    def __len__(self):
        return len(self.balances)

    def __getitem__(self, i):
        return self.balances[i]

    def text(self):
        lines = ["Newton-Euler balance of each link (base frame; r_{a,b} points from a to b):"]
        for b in self.balances:
            lines += [f"  link {b.link}:  {b.force_text}", f"           {b.moment_text}"]
        lines.append("Kinematics substituted (base frame):")
        for k in self.kinematics:
            for key, value in k.items():
                if key != "link":
                    lines.append(f"  {key}{k['link']} = {_vec_text(value)}")
        lines.append("Eliminating the reaction forces, from the tip to the base:")
        if self.eliminations and self.eliminations[0].planar:
            lines.append("  (a planar arm: every reaction moment is n_{i-1,i} = (0, 0, τi), as the lecture writes)")
        for e in self.eliminations:
            lines.append(f"  link {e.link}:  {e.text}")
            lines.append(f"           τ{e.link} = {e.tau_text}")
        return "\n".join(lines)


def _vec_text(v):
    return "[" + ", ".join(algebra.brief(x) for x in v) + "]"


def _labels(robot):
    parent = [b.parent + 1 for b in robot.bodies]           # 0: the base
    children = [[j + 1 for j, b in enumerate(robot.bodies) if b.parent == i] for i in range(robot.n)]
    return parent, children


def _subtree(children, i):
    out = [i]
    for j in children[i - 1]:
        out += _subtree(children, j)
    return out


def _reaction(kind, a, b):
    return sp.Matrix([sp.Symbol(f"{kind}_{{{a},{b}}}{axis}", real=True) for axis in "xyz"])


def _balance_text(i, p, kids, planar_spin_free, latex):
    """The lecture's two balance equations of link i as text or LaTeX."""
    if latex:
        f, n, r, m = (lambda a, b: f"f_{{{a},{b}}}"), (lambda a, b: f"n_{{{a},{b}}}"), \
            (lambda a, b: f"r_{{{a},{b}}}"), (lambda k: f"m_{{{k}}}")
        vdot, wdot, w, inertia, x, g = (lambda k: f"\\dot{{v}}_{{c{k}}}"), (lambda k: f"\\dot{{\\omega}}_{{{k}}}"), \
            (lambda k: f"\\omega_{{{k}}}"), (lambda k: f"I_{{{k}}}"), r" \times ", "g"
    else:
        f, n, r, m = (lambda a, b: f"f_{{{a},{b}}}"), (lambda a, b: f"n_{{{a},{b}}}"), \
            (lambda a, b: f"r_{{{a},{b}}}"), (lambda k: f"m{k}")
        vdot, wdot, w, inertia, x, g = (lambda k: f"v̇_c{k}"), (lambda k: f"ω̇{k}"), (lambda k: f"ω{k}"), \
            (lambda k: f"I{k}"), " × ", "g"
    force = f"{f(p, i)}" + "".join(f" - {f(i, j)}" for j in kids) + f" + {m(i)} {g} - {m(i)} {vdot(i)} = 0"
    moment = (f"{n(p, i)}" + "".join(f" - {n(i, j)}" for j in kids)
              + "".join(f" + {r(j - 1, f'c{i}')}{x}{f(i, j)}" for j in kids)
              + f" - {r(i - 1, f'c{i}')}{x}{f(p, i)} - {inertia(i)} {wdot(i)}"
              + ("" if planar_spin_free else f" - {w(i)}{x}{inertia(i)} {w(i)}") + " = 0")
    return force.replace(" - 0", "").replace(" + 0", ""), moment


def _eliminated_text(i, p, kids, children, planar, spin_free, latex):
    """Link i's moment balance with every force replaced (the lecture's second slide)."""
    if latex:
        r, vdot, x, m = (lambda a, b: f"r_{{{a},{b}}}"), (lambda k: f"\\dot{{v}}_{{c{k}}}"), r" \times ", \
            (lambda k: f"m_{{{k}}}")
        wdot, w, inertia = (lambda k: f"\\dot{{\\omega}}_{{{k}}}"), (lambda k: f"\\omega_{{{k}}}"), \
            (lambda k: f"I_{{{k}}}")
        moment = (lambda a, b: f"\\tau_{{{b}}}") if planar else (lambda a, b: f"n_{{{a},{b}}}")
    else:
        r, vdot, x, m = (lambda a, b: f"r_{{{a},{b}}}"), (lambda k: f"v̇_c{k}"), " × ", (lambda k: f"m{k}")
        wdot, w, inertia = (lambda k: f"ω̇{k}"), (lambda k: f"ω{k}"), (lambda k: f"I{k}")
        moment = (lambda a, b: f"τ{b}") if planar else (lambda a, b: f"n_{{{a},{b}}}")
    parts = [moment(p, i)] + [f"- {moment(i, j)}" for j in kids]
    parts += [f"- {r(i - 1, f'c{i}')}{x}{m(i)} {vdot(i)}", f"+ {r(i - 1, f'c{i}')}{x}{m(i)} g"]
    for j in kids:
        for k in _subtree(children, j):
            parts += [f"- {r(i - 1, j - 1)}{x}{m(k)} {vdot(k)}", f"+ {r(i - 1, j - 1)}{x}{m(k)} g"]
    parts.append(f"- {inertia(i)} {wdot(i)}")
    if not spin_free:
        parts.append(f"- {w(i)}{x}{inertia(i)} {w(i)}")
    return " ".join(parts) + " = 0"


def link_equations(bodies, gravity, joints, robot, simplified=True):
    """Build :class:`LinkEquations` for a robot (see the module docstring)."""
    parent, children = _labels(robot)
    world = _world_kinematics(bodies, joints)
    reactions = [_reaction(kind, parent[i], i + 1) for i in range(len(bodies)) for kind in "fn"]
    ops = arithmetic([list(d.values()) for d in world] + [gravity, [b.mass for b in bodies]], joints,
                     tuple(x for r in reactions for x in r)) if simplified else Plain(joints)
    shown = ops.shown if simplified else (lambda e: e)
    values = [{key: ops.convert(v) for key, v in d.items()} for d in world], ops.convert(gravity), \
        ops.convert([b.mass for b in bodies])
    # planar: every joint axis along base z and every reaction moment along it (the lecture's n = (0, 0, tau))
    planar = simplified and all(ops.is_zero(d["u"][:2]) for d in values[0])
    elims = _eliminations(bodies, joints, values, parent, children, planar, simplified, ops, shown)
    balances = [_balance(i, values, parent, children, simplified, ops, shown) for i in range(len(bodies))]

    def tidy(e):        # kinematics of a large robot: simplify the entries that are small
        return shown(e) if simplified or not algebra.is_small(e, 200) else forms.display_form(
            forms.normal_form(e, joints))

    kinematics = [{"link": i + 1, "ω": [tidy(x) for x in d["w"]], "c": [tidy(x) for x in d["c"]],
                   "v_c": [tidy(x) for x in d["vc"]], "v̇_c": [tidy(x) for x in d["ac"]]}
                  for i, d in enumerate(values[0])]
    return LinkEquations(balances, elims[::-1], kinematics)


def _world_kinematics(bodies, joints):
    """Per body, in base axes: ω, ω̇, the centre of mass's acceleration, velocity and position, the joint origin
    and axis, the inertia, and the spin terms I ω̇ + ω × I ω and ω × I ω."""
    kin = forward(bodies, joints, base_acc=[sp.S.Zero] * 3)
    world = []
    for i, b in enumerate(bodies):
        Rw = kin.rot_w[i]
        w, wd = matvec(Rw, kin.w[i]), matvec(Rw, kin.wd[i])
        inertia = matmul(matmul(Rw, b.inertia), [list(r) for r in zip(*Rw, strict=True)])
        world.append(dict(w=w, wd=wd, ac=matvec(Rw, com_acceleration(b, kin.w[i], kin.wd[i], kin.a[i])),
                          c=add(kin.pos_w[i], matvec(Rw, b.com)), o=kin.pos_w[i], u=matvec(Rw, b.axis),
                          inertia=inertia, spin=add(matvec(inertia, wd), cross(w, matvec(inertia, w))),
                          gyro=cross(w, matvec(inertia, w)), vc=matvec(Rw, add(kin.v[i], cross(kin.w[i], b.com)))))
    return world


def _plus(*vs):
    """The sum of vectors of SymPy expressions or of ring elements (``add`` builds SymPy sums only)."""
    return [functools.reduce(operator.add, xs) for xs in zip(*vs, strict=True)]


def _eliminations(bodies, joints, values, parent, children, planar, simplified, ops, shown):
    """The reaction force and moment at every joint eliminated tip to base, and the torque each gives."""
    n = len(bodies)
    world, gravity, masses = values
    elims, F, N = [None] * n, [None] * n, [None] * n
    for i in range(n - 1, -1, -1):
        d, b, k, p, kids = world[i], bodies[i], i + 1, parent[i], children[i]
        # the eliminated reaction force and moment at joint i (base axes, about O_{i-1})
        F[i] = _plus(scale(masses[i], _plus(d["ac"], scale(-1, gravity))), *[F[j - 1] for j in kids])
        r_ci = _plus(d["c"], scale(-1, d["o"]))
        N[i] = _plus(cross(r_ci, F[i]), d["spin"], *[N[j - 1] for j in kids],
                     *[scale(-1, cross(_plus(d["c"], scale(-1, world[j - 1]["o"])), F[j - 1])) for j in kids])
        tau = dot(d["u"], N[i] if b.revolute else F[i])
        spin_free = simplified and ops.is_zero(d["gyro"])
        text = _eliminated_text(k, p, kids, children, planar, spin_free, latex=False)
        ltx = _eliminated_text(k, p, kids, children, planar, spin_free, latex=True)
        if simplified:          # the torque as the lecture groups it: qdd, qd^2, qd qd, gravity
            tau = ops.normal(tau)
            tau_text, tau_latex, tau_shown = grouped(tau, joints), grouped(tau, joints, latex=True), \
                forms.display_expanded(tau)
        else:
            tau_text, tau_latex, tau_shown = algebra.brief(tau), clip_latex(tau), tau
        elims[i] = Elimination(k, text, ltx, sp.Matrix([shown(x) for x in F[i]]),
                               sp.Matrix([shown(x) for x in N[i]]), tau_shown, planar, tau_text, tau_latex)
    return elims


def _balance(i, values, parent, children, simplified, ops, shown):
    """The force and moment balance of link i + 1 with its reactions as unknowns (the lecture's per-link form)."""
    world, gravity, masses = values
    d, k, p, kids = world[i], i + 1, parent[i], children[i]
    symbols = {name: _reaction(name[0], a, b) for name, a, b in
               [(f"f_{{{p},{k}}}", p, k), (f"n_{{{p},{k}}}", p, k)]
               + [(f"{kind}_{{{k},{j}}}", k, j) for j in kids for kind in "fn"]}
    f_in, n_in = (ops.convert(list(symbols[f"{kind}_{{{p},{k}}}"])) for kind in "fn")
    f_out = [ops.convert(list(symbols[f"f_{{{k},{j}}}"])) for j in kids]
    n_out = [ops.convert(list(symbols[f"n_{{{k},{j}}}"])) for j in kids]
    m = masses[i]
    force = _plus(f_in, *[scale(-1, f) for f in f_out], scale(m, gravity), scale(-m, d["ac"]))
    r_ci = _plus(d["c"], scale(-1, d["o"]))
    moment = _plus(n_in, *[scale(-1, x) for x in n_out], scale(-1, cross(r_ci, f_in)), scale(-1, d["spin"]),
                   *[cross(_plus(d["c"], scale(-1, world[j - 1]["o"])), fj) for j, fj in zip(kids, f_out, strict=True)])
    spin_free = simplified and ops.is_zero(d["gyro"])
    ft, mt = _balance_text(k, p, kids, spin_free, latex=False)
    fl, ml = _balance_text(k, p, kids, spin_free, latex=True)
    return LinkBalance(k, sp.Matrix([shown(x) for x in force]), sp.Matrix([shown(x) for x in moment]),
                       ft, mt, fl, ml, symbols)
