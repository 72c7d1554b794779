"""Lagrange-Euler: the equations of motion from each body's kinetic and potential energy.

    T_i = 1/2 m_i |v_ci|^2 + 1/2 w_i . I_ci w_i        V_i = -m_i g . p_ci
    tau_i = d/dt (dT/d qd_i) - dT/d q_i + dV/d q_i,   d/dt = sum_j (qd_j d/dq_j + qdd_j d/dqd_j)

The body velocities come from the velocity half of the Newton-Euler forward pass (the
same kinematics, no accelerations, no forces); from there on nothing is shared with
Newton-Euler: the constraint forces never appear, as the lecture's comparison says.
"""

from __future__ import annotations

import sympy as sp

from nedyn.symbolic.forms import normal_form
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


def torques(bodies, gravity, joints, simplify=True):
    """Rigid-body joint torques from the Lagrangian; ``simplify``: energies brought to normal form first."""
    kinetic, potential = energies(bodies, gravity, joints)
    T, V = sp.Add(*kinetic), sp.Add(*potential)
    if simplify:
        T, V = normal_form(T, joints), normal_form(V, joints)
    tau = []
    for i in range(joints.n):
        p = sp.diff(T, joints.qd[i])
        dp_dt = sp.Add(*[sp.diff(p, joints.q[j]) * joints.qd[j] + sp.diff(p, joints.qd[j]) * joints.qdd[j]
                         for j in range(joints.n)])
        tau.append(dp_dt - sp.diff(T, joints.q[i]) + sp.diff(V, joints.q[i]))
    return tau
