"""Joint columns of the derivatives from the composites of :mod:`nedyn.kernels.passes` (numba).

For joint i (axis S_i, composites of its subtree Y^C, D^C, F^C) the recursion needs five vectors,
kept in ``ws`` for the joint-load derivatives as well:

    YS = Y^C S_i,   QF = dF^C_i/dq_i,   VF = dF^C_i/dqd_i = D^C S_i + 2 Y^C Sd_i,
    r  with S_i . (D^C x) = r . xa,     e with S_i . drift(w) = e . w (world-fixed f_ext only).

Then, j a strict ancestor of i (the other pairs of a tree are zero):

    M[j, i] = M[i, j] = S_j . YS
    dtau/dq [j, i] = S_j . QF           dtau/dq [i, j] = YS . X_j + r . Sd_j,a (+ e . S_j,a)
    dtau/dqd[j, i] = S_j . VF           dtau/dqd[i, j] = 2 YS . Sd_j + r . S_j,a

and on the diagonal the same with j = i.  Friction: viscous on dtau/dqd's diagonal; Coulomb
friction c sign(qd) contributes 0 (its derivative everywhere but at qd = 0, where it is taken
as 0 too).  Armature on M's diagonal.
"""

import numpy as np
from numba import njit

from nedyn.kernels.common import HELPER, joint_friction, n_bodies, parent_of
from nedyn.kernels.passes import (
    C0,
    DA,
    EF,
    EN,
    EP,
    ER,
    FF,
    FN,
    QF,
    RR,
    SA,
    VF,
    XA,
    YS,
    get,
    get_mat,
    load6,
    load_inertial,
    put,
    store6,
)
from nedyn.kernels.spatial import (
    dot6,
    force_cross,
    inertia_times,
    variation_row,
    variation_times,
    world_wrench_drift,
)
from nedyn.kernels.vec3 import mtv, vadd, vcross, vdot, vscale, vsub


@njit(**HELPER)
def load_drift(ws, k):
    """(N, Fs, P) of subtree k's world-fixed external wrenches."""
    return get(ws, C0 + EN, k), get(ws, C0 + EF, k), get_mat(ws, C0 + EP, k)


@njit(**HELPER)
def subtree_force_rate(m, h, io, mom, sym, xa, xl, da, drift, ja, with_drift):
    """dF^C/dq_j of subtree k for a joint j that carries it (axis (ja ; .), X_j = (xa ; xl), Sd_j,a = da),
    without the rotation term S_j x* F^C."""
    on, of = variation_times(sym, mom[0], mom[1], da)
    yn, yf = inertia_times(m, h, io, xa, xl)
    fn, ff = vadd(on, yn), vadd(of, yf)
    if with_drift:
        dn, df = world_wrench_drift(drift[0], drift[1], drift[2], ja)
        fn, ff = vadd(fn, dn), vadd(ff, df)
    return fn, ff


@njit(**HELPER)
def joint_vectors(ws, k, with_q, with_v, with_drift):
    """YS, r, VF of joint k - 1 into ``ws`` ``with_v``; QF, e ``with_q``.  YS and r do not depend on qdd:
    a call with_q alone (forward dynamics' second) reads them from an earlier call with_v."""
    m, h, io, mom, sym = load_inertial(ws, C0, k)
    sa, sl = load6(ws, SA, k)
    da, dl = load6(ws, DA, k)
    if with_v:
        yn, yf = inertia_times(m, h, io, sa, sl)
        store6(ws, YS, k, yn, yf)
        put(ws, RR, k, variation_row(sym, mom[0], mom[1], sa, sl))
        vn, vf = variation_times(sym, mom[0], mom[1], sa)
        wn, wf = inertia_times(m, h, io, da, dl)
        store6(ws, VF, k, vadd(vn, vscale(2.0, wn)), vadd(vf, vscale(2.0, wf)))
    if with_q:
        drift = load_drift(ws, k)
        xa, xl = load6(ws, XA, k)
        qn, qf = subtree_force_rate(m, h, io, mom, sym, xa, xl, da, drift, sa, with_drift)
        rn, rf = force_cross(sa, sl, get(ws, C0 + FN, k), get(ws, C0 + FF, k))
        store6(ws, QF, k, vadd(qn, rn), vadd(qf, rf))
        if with_drift:
            en, ef, ep = drift
            tr = ep[0][0] + ep[1][1] + ep[2][2]
            put(ws, ER, k, vadd(vadd(vcross(en, sa), vsub(vscale(tr, sa), mtv(ep, sa))), vcross(ef, sl)))


@njit(**HELPER)
def velocity_pair(ysn, ysf, vfn, vff, rr, ja, jl, da, dl):
    """(dtau_j/dqd_i, dtau_i/dqd_j) for joint i (YS, VF, r) and a strict ancestor j (axis (ja ; jl), Sd_j):
    (S_j . VF, 2 YS . Sd_j + r . S_j,a).  Without friction they are twice the Christoffel C[j, i], C[i, j]."""
    return dot6(ja, jl, vfn, vff), 2.0 * dot6(ysn, ysf, da, dl) + vdot(rr, ja)


@njit(**HELPER)
def tau_columns(model, qd, qdd, ws, tau, dq, dv, mass, with_q, with_v, with_drift):
    """tau (n,) always; dtau/dq ``with_q``; dtau/dqd and M ``with_v`` (n, n each), from the composites.

    dtau/dqd and M do not depend on qdd, dtau/dq does: forward dynamics takes them in two calls."""
    n = n_bodies(model)
    for i in range(n):
        for j in range(n):
            if with_v:
                dv[i, j] = mass[i, j] = 0.0
            if with_q:
                dq[i, j] = 0.0
    for i in range(n):
        k = i + 1
        joint_vectors(ws, k, with_q, with_v, with_drift)
        viscous, coulomb, armature = joint_friction(model, i)
        sa, sl = load6(ws, SA, k)
        ysn, ysf = load6(ws, YS, k)
        vfn, vff = load6(ws, VF, k)
        qfn, qff = load6(ws, QF, k)
        rr, er = get(ws, RR, k), get(ws, ER, k)
        tau[i] = dot6(sa, sl, get(ws, C0 + FN, k), get(ws, C0 + FF, k)) \
            + viscous * qd[i] + coulomb * np.sign(qd[i]) + armature * qdd[i]
        if with_v:
            mass[i, i] = dot6(sa, sl, ysn, ysf) + armature
            dv[i, i] = dot6(sa, sl, vfn, vff) + viscous
        if with_q:
            dq[i, i] = dot6(sa, sl, qfn, qff)
        j = parent_of(model, i)
        while j >= 0:
            ja, jl = load6(ws, SA, j + 1)
            da, dl = load6(ws, DA, j + 1)
            if with_v:
                mass[i, j] = mass[j, i] = dot6(ja, jl, ysn, ysf)
                dv[j, i], dv[i, j] = velocity_pair(ysn, ysf, vfn, vff, rr, ja, jl, da, dl)
            if with_q:
                xa, xl = load6(ws, XA, j + 1)
                dq[j, i] = dot6(ja, jl, qfn, qff)
                dq[i, j] = dot6(ysn, ysf, xa, xl) + vdot(rr, da) + (vdot(er, ja) if with_drift else 0.0)
            j = parent_of(model, j)
