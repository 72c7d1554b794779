"""The world-frame recursion behind the derivatives of the dynamics (numba passes over the tree).

Everything here is in world axes about the world origin (the conventions of :mod:`nedyn.kernels.spatial`), as
Pinocchio's ``computeRNEADerivatives`` runs it (Carpentier and Mansard, RSS 2018), and with
the 6x6 variations reduced to 12 numbers (see :mod:`nedyn.kernels.spatial`).  For joint i with axis S_i
(revolute through p: (u ; p x u), prismatic: (0 ; u)) and parent l:

forward (``kinematics_pass``, then ``acceleration_pass``):
    v_i  = v_l + S_i qd_i                     Sd_i = v_i x S_i  (= v_l x S_i = dv_k/dq_i - S_i x v_k)
    a_i  = a_l + S_i qdd_i + Sd_i qd_i        (a_0 = (0 ; -g): gravity for free)
    X_i  = a_l x S_i + v_l x Sd_i             (= da_k/dq_i - S_i x a_k - v_k x Sd_i, any k below i)
    F_i  = Y_i a_i + v_i x* (Y_i v_i) - E_i   (E_i: the environment's wrench on body i)
composites over each subtree (``composite_pass``): Y^C, the variation D^C (Sym^C, momentum^C),
F^C, and for world-fixed external wrenches (N, Fs, P)^C.  Then, F^C_i being the wrench joint i
transmits (its subtree's F summed, about the world origin), for a joint j that carries subtree i
(j = i or an ancestor of i):

    dF^C_i/dq_j   = S_j x* F^C_i + D^C_i Sd_j + Y^C_i X_j (+ drift of world-fixed f_ext)
    dF^C_i/dqd_j  = D^C_i S_j + 2 Y^C_i Sd_j
    dF^C_i/dqdd_j = Y^C_i S_j
(a turn of joint j moves the whole subtree rigidly, S_j x* F^C_i, and shifts every body's velocity
and acceleration by the same Sd_j and X_j beyond that); for j a descendant of i, dF^C_i/dx_j =
dF^C_j/dx_j (only j's subtree moves); other pairs are zero.  tau_i = S_i . F^C_i, and
dS_i/dq_j = S_j x S_i cancels the rotation term in S_i . dF^C_i.

Scratch: one (n + 1, 3 WS_ROWS) array, its rows named below: ``ws[k, 3 row:3 row + 3]`` is the 3-vector
``row`` of slot k (slot 0 the base, body i slot i + 1), a slot's numbers side by side.  The body block
(rows B0 ..) and the composite block (rows C0 .., the same layout) are apart, so forward dynamics can
composite twice.
"""

import math

import numpy as np
from numba import njit

from nedyn.kernels.common import (
    HELPER,
    INLINE,
    PRISMATIC,
    body_inertial,
    gravity_of,
    joint_geometry,
    n_bodies,
    offsets,
    parent_of,
)
from nedyn.kernels.rne import joint_transform
from nedyn.kernels.spatial import force_cross, inertia_times, motion_cross, variation_sym, world_axis, world_inertia
from nedyn.kernels.vec3 import mm, mv, vadd, vcross, vscale, vsub

# The workspace's rows (nedyn.kernels.common.offsets).  Per-body kinematics: world rotation (3 rows), origin,
# axis S (angular, linear), velocity v, Sd = v x S, acceleration a, X.
RW, PW, SA, SL, VA, VL, DA, DL, AA, AL, XA, XL, KINEMATICS_ROWS = offsets(3, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1)
# A block of body terms, at B0 (each body's own) and at C0 (summed over its subtree): mass (in column 0), h,
# I_O (3 rows), momentum (L ; P), Sym (2 rows), force (n ; f), then the world-fixed external wrench terms
# N, Fs, P (3 rows).
MASS, H, IO, MOM_N, MOM_F, SYM, FN, FF, EN, EF, EP, ALL_ROWS = offsets(1, 1, 3, 1, 1, 2, 1, 1, 1, 1, 3)
INERTIAL_ROWS, FORCE_ROWS = FN, EN      # composite the rows before the forces, or before the external terms
# The whole workspace: kinematics, the two blocks, then joint i's own columns: Y^C S (2 rows), dF^C/dq_i,
# dF^C/dqd_i (2 rows each), r, e (S_i . D^C x = r . xa; S_i . drift(w) = e . w).
_, B0, C0, YS, QF, VF, RR, ER, WS_ROWS = offsets(KINEMATICS_ROWS, ALL_ROWS, ALL_ROWS, 2, 2, 2, 1, 1)


@njit(**HELPER)
def workspace(model):
    """Scratch for one sample (made once per call or chunk), base slot filled: world pose the identity,
    at rest, accelerating up at -g."""
    ws = np.zeros((n_bodies(model) + 1, 3 * WS_ROWS))
    g = gravity_of(model)
    for r in range(3):
        ws[0, 3 * (RW + r) + r] = 1.0
        ws[0, 3 * AL + r] = -g[r]
    return ws


# Accessors that index ``ws`` directly, without array views (each view counts a reference).
@njit(**HELPER)
def get(ws, row, k):
    """The 3-vector ``row`` of slot k."""
    c = 3 * row
    return (ws[k, c], ws[k, c + 1], ws[k, c + 2])


@njit(**HELPER)
def put(ws, row, k, v):
    c = 3 * row
    ws[k, c] = v[0]
    ws[k, c + 1] = v[1]
    ws[k, c + 2] = v[2]


@njit(**HELPER)
def get_mat(ws, row, k):
    """The 3x3 matrix in rows row..row+2 of slot k (one matrix row per ws row)."""
    return get(ws, row, k), get(ws, row + 1, k), get(ws, row + 2, k)


@njit(**HELPER)
def put_mat(ws, row, k, m):
    put(ws, row, k, m[0])
    put(ws, row + 1, k, m[1])
    put(ws, row + 2, k, m[2])


@njit(**HELPER)
def load6(ws, row, k):
    return get(ws, row, k), get(ws, row + 1, k)


@njit(**HELPER)
def store6(ws, row, k, a, b):
    put(ws, row, k, a)
    put(ws, row + 1, k, b)


@njit(**HELPER)
def load_sym(ws, row, k):
    c = 3 * row
    return (ws[k, c], ws[k, c + 1], ws[k, c + 2], ws[k, c + 3], ws[k, c + 4], ws[k, c + 5])


@njit(**HELPER)
def load_inertial(ws, block, k):
    """(m, h, I_O, (L, P), Sym) of slot k of a block (B0: the body's own, C0: its subtree's)."""
    return (ws[k, 3 * (block + MASS)], get(ws, block + H, k), get_mat(ws, block + IO, k),
            load6(ws, block + MOM_N, k), load_sym(ws, block + SYM, k))


@njit(**INLINE)
def kinematics_pass(model, q, qd, ws):
    """Poses, axes, velocities, Sd, and each body's inertia, momentum and variation into ``ws``."""
    for i in range(n_bodies(model)):
        k, kp = i + 1, parent_of(model, i) + 1
        r0, p0, u, kind = joint_geometry(model, i)
        r, pk = joint_transform(r0, p0, u, kind, q[i], math.cos(q[i]), math.sin(q[i]))
        rwp = get_mat(ws, RW, kp)
        rw, pw = mm(rwp, r), vadd(get(ws, PW, kp), mv(rwp, pk))
        sa, sl = world_axis(u, kind == PRISMATIC, rw, pw)
        va, vl = load6(ws, VA, kp)
        va, vl = vadd(va, vscale(qd[i], sa)), vadd(vl, vscale(qd[i], sl))
        da, dl = motion_cross(va, vl, sa, sl)
        m, c, inertia = body_inertial(model, i)
        m, h, io = world_inertia(m, c, inertia, rw, pw)
        mom_n, mom_f = inertia_times(m, h, io, va, vl)
        sym = variation_sym(h, io, va, vl)
        put_mat(ws, RW, k, rw)
        put(ws, PW, k, pw)
        store6(ws, SA, k, sa, sl)
        store6(ws, VA, k, va, vl)
        store6(ws, DA, k, da, dl)
        ws[k, 3 * (B0 + MASS)] = m
        put(ws, B0 + H, k, h)
        put_mat(ws, B0 + IO, k, io)
        store6(ws, B0 + MOM_N, k, mom_n, mom_f)
        put(ws, B0 + SYM, k, (sym[0], sym[1], sym[2]))
        put(ws, B0 + SYM + 1, k, (sym[3], sym[4], sym[5]))


@njit(**HELPER)
def external_terms(ws, k, fe, ne, fext_world):
    """E_k about the world origin for the environment's wrench (fe, ne) on body k (moment about its origin;
    world axes when ``fext_world``, else body axes); world-fixed ones also leave (N, Fs, P) in the block."""
    pw = get(ws, PW, k)
    if not fext_world:
        rw = get_mat(ws, RW, k)
        fe, ne = mv(rw, fe), mv(rw, ne)
    else:
        put(ws, B0 + EN, k, ne)
        put(ws, B0 + EF, k, fe)
        for r in range(3):
            put(ws, B0 + EP + r, k, vscale(fe[r], pw))
    return vadd(ne, vcross(pw, fe)), fe


@njit(**INLINE)
def acceleration_pass(model, qd, qdd, fext, fext_world, ws):
    """Accelerations a, the terms X, and each body's force F = Y a + v x* (Y v) - E into ``ws``
    (``fext`` (n, 6) rows of force, moment; or 0 rows)."""
    for i in range(n_bodies(model)):
        k, kp = i + 1, parent_of(model, i) + 1
        sa, sl = load6(ws, SA, k)
        da, dl = load6(ws, DA, k)
        pa, pl = load6(ws, AA, kp)
        aa = vadd(pa, vadd(vscale(qdd[i], sa), vscale(qd[i], da)))
        al = vadd(pl, vadd(vscale(qdd[i], sl), vscale(qd[i], dl)))
        xa, xl = motion_cross(pa, pl, sa, sl)
        ya, yl = motion_cross(get(ws, VA, kp), get(ws, VL, kp), da, dl)
        store6(ws, AA, k, aa, al)
        store6(ws, XA, k, vadd(xa, ya), vadd(xl, yl))
        m, h, io, mom, _ = load_inertial(ws, B0, k)
        fn, ff = inertia_times(m, h, io, aa, al)
        gn, gf = force_cross(get(ws, VA, k), get(ws, VL, k), mom[0], mom[1])
        fn, ff = vadd(fn, gn), vadd(ff, gf)
        if fext.shape[0] > 0:
            en, ef = external_terms(ws, k, (fext[i, 0], fext[i, 1], fext[i, 2]), (fext[i, 3], fext[i, 4], fext[i, 5]),
                                    fext_world)
            fn, ff = vsub(fn, en), vsub(ff, ef)
        store6(ws, B0 + FN, k, fn, ff)


@njit(**INLINE)
def composite_pass(model, ws, first, stop):
    """Rows first..stop-1 of the composite block (C0 ..) = those of the body block summed over each subtree
    (0 to INERTIAL_ROWS, FORCE_ROWS or ALL_ROWS; FN to FF + 1 for the forces alone)."""
    n = n_bodies(model)
    start, end, shift = 3 * (B0 + first), 3 * (B0 + stop), 3 * (C0 - B0)
    for k in range(1, n + 1):
        for c in range(start, end):
            ws[k, c + shift] = ws[k, c]
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, parent_of(model, i) + 1
        if kp > 0:
            for c in range(start + shift, end + shift):
                ws[kp, c] += ws[k, c]
