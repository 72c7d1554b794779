"""Derivatives of the joint loads f_{i-1,i}, n_{i-1,i} with respect to q, qd, qdd (numba entry points).

The recursion of :mod:`nedyn.kernels.passes` carries the subtree wrench F^C_i = (n_O ; f) of every joint about
the world origin (world axes), and its derivatives (see there):

    j carries i (j = i or an ancestor):   dF^C_i/dq_j = S_j x* F^C_i + D^C_i Sd_j + Y^C_i X_j (+ drift),
                                          dF^C_i/dqd_j = D^C_i S_j + 2 Y^C_i Sd_j,  dF^C_i/dqdd_j = Y^C_i S_j
    i carries j (a strict descendant):    dF^C_i/dx_j = dF^C_j/dx_j (joint j's own columns)
    otherwise 0.

The joint load is f_i = f and n_i = n_O - p_i x f, the moment about joint i's origin p_i; with
dp_i/dq_j = S_j,l + S_j,a x p_i when j carries i (0 otherwise):

    dn_i = dn_O - dp_i x f_i - p_i x df_i                      (world axes)
    local axes (joint i's frame R_i, dR_i/dq_j = [S_j,a x] R_i when j carries i):
    d(R_i^T f_i) = R_i^T (df_i - S_j,a x f_i),  likewise for n_i.

Outputs: ``dloads`` (3, n, 6, n): (d/dq, d/dqd, d/dqdd) of joint i's (force, moment) component c
with respect to variable j at [v, i, c, j]; ``loads`` (n, 6); ``tau`` (n,) and ``dtau`` (3, n, n) as
:mod:`nedyn.kernels.derivatives`.
"""

import numpy as np
from numba import njit

from nedyn.kernels.columns import load_drift, subtree_force_rate, tau_columns
from nedyn.kernels.common import BAD_SHAPE, HELPER, INLINE, JIT, NO, NONFINITE, OK, YES, n_bodies, parent_of
from nedyn.kernels.passes import (
    ALL_ROWS,
    C0,
    DA,
    FF,
    FN,
    FORCE_ROWS,
    MASS,
    PW,
    QF,
    RW,
    SA,
    VF,
    XA,
    YS,
    acceleration_pass,
    composite_pass,
    get,
    get_mat,
    kinematics_pass,
    load6,
    load_inertial,
    workspace,
)
from nedyn.kernels.rne import finite
from nedyn.kernels.spatial import force_cross, inertia_times, variation_times
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.vec3 import mtv, vadd, vcross, vscale, vsub

# The variable differentiated by: plain int64s, not literals (see nedyn.kernels.common.offsets).
BY_Q, BY_QD, BY_QDD = np.int64(0), np.int64(1), np.int64(2)


@njit(**HELPER)
def put_rate(dloads, v, i, j, dfn, dff, load_n, load_f, pw, rw, sa, sl, moving, local):
    """dloads[v, i, :, j] from the rate (dfn ; dff) of F^C_i about the world origin; ``moving``: the variable
    turns or shifts joint i's frame (a q of a joint that carries it) along (sa ; sl)."""
    dn = vsub(dfn, vcross(pw, dff))
    if moving:
        dn = vsub(dn, vcross(vadd(sl, vcross(sa, pw)), load_f))
    if local:
        if moving:
            dff, dn = vsub(dff, vcross(sa, load_f)), vsub(dn, vcross(sa, load_n))
        dff, dn = mtv(rw, dff), mtv(rw, dn)
    for c in range(3):
        dloads[v, i, c, j] = dff[c]
        dloads[v, i, 3 + c, j] = dn[c]


@njit(**INLINE)
def load_rates(model, ws, dloads, loads, local, with_drift):
    """dloads and loads from the composites and the joints' own columns (``tau_columns`` has run)."""
    n = n_bodies(model)
    flat = dloads.reshape(dloads.size)
    for c in range(flat.size):
        flat[c] = 0.0
    for i in range(n):
        k = i + 1
        m, h, io, mom, sym = load_inertial(ws, C0, k)
        fn, ff = get(ws, C0 + FN, k), get(ws, C0 + FF, k)
        pw, rw = get(ws, PW, k), get_mat(ws, RW, k)
        drift = load_drift(ws, k)
        nm = vsub(fn, vcross(pw, ff))             # moment about joint i's origin, world axes
        lf, ln = (mtv(rw, ff), mtv(rw, nm)) if local else (ff, nm)
        for c in range(3):
            loads[i, c], loads[i, 3 + c] = lf[c], ln[c]
        j = i
        while j >= 0:                             # joints that carry subtree i (i itself first)
            kj = j + 1
            sa, sl = load6(ws, SA, kj)
            da, dl = load6(ws, DA, kj)
            xa, xl = load6(ws, XA, kj)
            qn, qf = subtree_force_rate(m, h, io, mom, sym, xa, xl, da, drift, sa, with_drift)
            rn, rf = force_cross(sa, sl, fn, ff)
            put_rate(dloads, BY_Q, i, j, vadd(qn, rn), vadd(qf, rf), nm, ff, pw, rw, sa, sl, YES, local)
            vn, vf = variation_times(sym, mom[0], mom[1], sa)
            wn, wf = inertia_times(m, h, io, da, dl)
            put_rate(dloads, BY_QD, i, j, vadd(vn, vscale(2.0, wn)), vadd(vf, vscale(2.0, wf)), nm, ff, pw, rw, sa, sl,
                     NO, local)
            an, af = inertia_times(m, h, io, sa, sl)
            put_rate(dloads, BY_QDD, i, j, an, af, nm, ff, pw, rw, sa, sl, NO, local)
            j = parent_of(model, j)
        j = parent_of(model, i)
        while j >= 0:                             # joint j carries joint i: its load moves with i's variables
            kj = j + 1
            pj, rj = get(ws, PW, kj), get_mat(ws, RW, kj)
            fjn, fjf = get(ws, C0 + FN, kj), get(ws, C0 + FF, kj)
            njm = vsub(fjn, vcross(pj, fjf))
            sa, sl = load6(ws, SA, k)
            for v, row in ((BY_Q, QF), (BY_QD, VF), (BY_QDD, YS)):
                dn_, df_ = load6(ws, row, k)
                put_rate(dloads, v, j, i, dn_, df_, njm, fjf, pj, rj, sa, sl, NO, local)
            j = parent_of(model, j)


@njit(**INLINE)
def loads_derivatives_sample(model, q, qd, qdd, fext, fext_world, ws, tau, dtau, loads, dloads, local):
    """Everything of one state (``fext`` (n, 6) or 0 rows); NONFINITE for a non-finite result."""
    drift = fext_world and fext.shape[0] > 0
    kinematics_pass(model, q, qd, ws)
    acceleration_pass(model, qd, qdd, fext, fext_world, ws)
    composite_pass(model, ws, MASS, ALL_ROWS if drift else FORCE_ROWS)
    tau_columns(model, qd, qdd, ws, tau, dtau[0], dtau[1], dtau[2], YES, YES, drift)
    load_rates(model, ws, dloads, loads, local, drift)
    return OK if finite(tau) and finite(dloads.reshape(dloads.size)) \
        and finite(dtau.reshape(dtau.size)) else NONFINITE


@njit(**JIT)
def loads_derivatives_single(model, q, qd, qdd, tau, dtau, loads, dloads, local):
    """One state, no external wrench; BAD_SHAPE for wrong lengths."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or tau.shape[0] != n \
            or dtau.shape[0] != 3 or dtau.shape[1] != n \
            or loads.shape[0] != n or dloads.shape[1] != n or dloads.shape[3] != n:
        return BAD_SHAPE
    ws = workspace(model)
    return loads_derivatives_sample(model, q, qd, qdd, ws[:0], NO, ws, tau, dtau, loads, dloads, local)


@njit(**JIT)
def loads_derivatives_block(model, q, qd, qdd, fext, tau, dtau, loads, dloads, local, fext_world, start, stop):
    """Samples start..stop-1 (``fext`` (N, n, 6) or 0 rows); returns (status, first bad sample)."""
    ws = workspace(model)
    no_rows = ws[:0]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        if loads_derivatives_sample(model, q[s], qd[s], qdd[s], fe, fext_world, ws, tau[s], dtau[s], loads[s],
                                    dloads[s], local) != OK:
            return NONFINITE, s
    return OK, 0


# The spec of the entry points (nedyn.kernels.spec): tau, (dtau/dq, dtau/dqd, M), the loads and their derivatives.
LOAD_DERIVATIVES = KernelSpec(loads_derivatives_single, loads_derivatives_block, ("q", "qd", "qdd"),
                              (("n",), (3, "n", "n"), ("n", 6), (3, "n", 6, "n")), (("local", "boolean"),),
                              "joint load derivatives overflowed", wrenches=True)
