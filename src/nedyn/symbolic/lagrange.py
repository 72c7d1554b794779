"""Lagrange-Euler: the equations of motion from each body's kinetic and potential energy.

    T_i = 1/2 m_i |v_ci|^2 + 1/2 w_i . I_ci w_i        V_i = -m_i g . p_ci
    tau_i = d/dt (dT/d qd_i) - dT/d q_i + dV/d q_i,   d/dt = sum_j (qd_j d/dq_j + qdd_j d/dqd_j)

The body velocities come from the velocity half of the Newton-Euler forward pass (the
same kinematics, no accelerations, no forces); from there on nothing is shared with
Newton-Euler: the constraint forces never appear, as the lecture's comparison says.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from nedyn.symbolic import algebra
from nedyn.symbolic.forms import display_form, normal_form
from nedyn.symbolic.newton_euler import add, cross, dot, forward, matvec


def energies(bodies, gravity, joints):
    """Per body: kinetic energy T_i (J) and potential energy V_i (J, zero at the base origin)."""
    kin = forward(bodies, joints)
    kinetic, potential = [], []
    for i, b in enumerate(bodies):
        w = kin.w[i]
        vc = add(kin.v[i], cross(w, b.com))
        kinetic.append(b.mass * dot(vc, vc) / 2 + dot(w, matvec(b.inertia, w)) / 2)
        pc = add(kin.pos_w[i], matvec(kin.rot_w[i], b.com))
        potential.append(-b.mass * dot(gravity, pc))
    return kinetic, potential


@dataclass(frozen=True)
class LagrangeSteps:
    """:attr:`EquationsOfMotion.lagrange_steps`: the lecture's Lagrange-Euler derivation, term by term.

    ``kinetic``, ``potential``: T_i and V_i of each body (J); ``T``, ``V`` their sums; per joint i
    ``momentum[i]`` = dL/d(qd_i), ``rate[i]`` = d/dt dL/d(qd_i), ``force[i]`` = dL/d(q_i), so that
    tau_i = rate[i] - force[i] (rigid body; L = T - V).  Normal forms when the derivation is simplified.
    """

    kinetic: list[sp.Expr]
    potential: list[sp.Expr]
    T: sp.Expr
    V: sp.Expr
    momentum: list[sp.Expr]
    rate: list[sp.Expr]
    force: list[sp.Expr]

    @property
    def torques(self) -> list[sp.Expr]:
        return [r - f for r, f in zip(self.rate, self.force, strict=True)]

    def rows(self, show, names):
        """[(left side, right side)] in the lecture's order: T_i, V_i, T, V, then per joint the three derivatives.

        ``show``: expression -> text; ``names``: {"T_i", "V_i", "T", "V", "p", "dp", "f"} -> a format with {i}."""
        out = [(names["T_i"].format(i=i + 1), show(t)) for i, t in enumerate(self.kinetic)]
        out += [(names["V_i"].format(i=i + 1), show(v)) for i, v in enumerate(self.potential)]
        out += [(names["T"], show(self.T)), (names["V"], show(self.V))]
        for i in range(len(self.momentum)):
            out += [(names[key].format(i=i + 1), show(value[i]))
                    for key, value in (("p", self.momentum), ("dp", self.rate), ("f", self.force))]
        return out

    def text(self):
        names = {"T_i": "T{i}", "V_i": "V{i}", "T": "T", "V": "V", "p": "∂L/∂θ̇{i}", "dp": "d/dt ∂L/∂θ̇{i}",
                 "f": "∂L/∂θ{i}"}
        shown = self.rows(lambda e: algebra.brief(display_form(e)), names)
        lines = ["Lagrange-Euler, L = T - V (base frame; τi = d/dt ∂L/∂θ̇i - ∂L/∂θi, no constraint forces):"]
        return "\n".join(lines + [f"  {lhs} = {rhs}" for lhs, rhs in shown])


def steps(bodies, gravity, joints, simplify=True):
    """:class:`LagrangeSteps` from the bodies' energies; ``simplify``: normal forms (else as derived)."""
    kinetic, potential = energies(bodies, gravity, joints)
    tidy = (lambda e: normal_form(e, joints)) if simplify else (lambda e: e)
    T, V = tidy(sp.Add(*kinetic)), tidy(sp.Add(*potential))
    momentum, rate, force = [], [], []
    for i in range(joints.n):
        p = sp.diff(T, joints.qd[i])            # V does not depend on the rates
        momentum.append(p)
        rate.append(tidy(sp.Add(*[sp.diff(p, joints.q[j]) * joints.qd[j] + sp.diff(p, joints.qd[j]) * joints.qdd[j]
                                  for j in range(joints.n)])))
        force.append(tidy(sp.diff(T, joints.q[i]) - sp.diff(V, joints.q[i])))
    return LagrangeSteps([tidy(t) for t in kinetic], [tidy(v) for v in potential], T, V, momentum, rate, force)


def torques(bodies, gravity, joints, simplify=True):
    """Rigid-body joint torques from the Lagrangian; ``simplify``: energies brought to normal form first."""
    return steps(bodies, gravity, joints, simplify).torques
