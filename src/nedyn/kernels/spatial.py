"""Spatial-vector steps in world coordinates about the world origin (numba helpers: tuples in, tuples out).

A motion (twist) is ``(a, l)``: angular part a, linear part l = the velocity of the body point
at the world origin.  A force (wrench) is ``(n, f)``: moment about the world origin (N m), force
(N).  A rigid body's inertia about the origin is ``(m, h, I_O)``: mass (kg), h = m c with c the
world centre of mass (kg m), and the inertia about the origin in world axes (kg m^2).  Summing
such inertias needs no transforms, which is why the mass matrix (:mod:`nedyn.kernels.crba`), the
Coriolis matrix and the derivatives (:mod:`nedyn.kernels.passes`) all work in these coordinates,
as Pinocchio does.

The one 6x6 the derivatives need, Pinocchio's ``doYcrb`` (Carpentier and Mansard, RSS 2018),

    D(v) x = v x* (Y x) - Y (v x x) + x x* (Y v),

has a zero right-hand column of blocks (it does not read x's linear part) and a left column
(Sym - [L x] ; -2 [P x]) with Sym symmetric and (L, P) = Y v the momentum; so a body (and a
subtree, by summing) needs 12 numbers, not 36:

    D x = (Sym xa + xa x L ; 2 xa x P),   Sym = X + X^T,  X = [w x] I_O - h vo^T + (vo . h) 1.

Symmetric 3x3 matrices are tuples ``(xx, xy, xz, yy, yz, zz)``.
"""

from numba import njit

from nedyn.kernels.common import HELPER
from nedyn.kernels.vec3 import mm, mv, vadd, vcross, vdot, vscale, vsub


@njit(**HELPER)
def world_axis(u, prismatic, rw, pw):
    """A joint's motion axis S = (sa ; sl) about the world origin, world axes (pose rw, pw)."""
    uw = mv(rw, u)
    if prismatic:
        return (0.0, 0.0, 0.0), uw
    return uw, vcross(pw, uw)     # revolute about the line through pw: (u ; pw x u)


@njit(**HELPER)
def inertia_times(m, h, io, xa, xl):
    """I x for a rigid-body inertia (m, h, I_O) and a motion (xa ; xl): (I_O xa + h x xl ; m xl - h x xa)."""
    return vadd(mv(io, xa), vcross(h, xl)), vsub(vscale(m, xl), vcross(h, xa))


@njit(**HELPER)
def world_inertia(m, c, inertia, rw, pw):
    """(m, h, I_O): a body's inertia about the world origin in world axes, at pose (rw, pw);
    ``c``, ``inertia``: centre of mass and inertia about it, body frame.
    I_O = R I_c R^T + m (|c_w|^2 1 - c_w c_w^T), its six distinct entries computed once."""
    cw = vadd(mv(rw, c), pw)
    a = mm(rw, inertia)
    cc = vdot(cw, cw)
    xx = vdot(a[0], rw[0]) + m * (cc - cw[0] * cw[0])
    yy = vdot(a[1], rw[1]) + m * (cc - cw[1] * cw[1])
    zz = vdot(a[2], rw[2]) + m * (cc - cw[2] * cw[2])
    xy = vdot(a[0], rw[1]) - m * cw[0] * cw[1]
    xz = vdot(a[0], rw[2]) - m * cw[0] * cw[2]
    yz = vdot(a[1], rw[2]) - m * cw[1] * cw[2]
    return m, vscale(m, cw), ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))


@njit(**HELPER)
def motion_cross(va, vl, xa, xl):
    """v x x for motions v = (va ; vl), x = (xa ; xl): (va x xa ; va x xl + vl x xa)."""
    return vcross(va, xa), vadd(vcross(va, xl), vcross(vl, xa))


@njit(**HELPER)
def force_cross(va, vl, fn, ff):
    """v x* f for a motion v = (va ; vl) and a force f = (fn ; ff): (va x fn + vl x ff ; va x ff)."""
    return vadd(vcross(va, fn), vcross(vl, ff)), vcross(va, ff)


@njit(**HELPER)
def dot6(a, b, c, d):
    """(a ; b) . (c ; d): a force on a motion (W per unit rate)."""
    return vdot(a, c) + vdot(b, d)


@njit(**HELPER)
def variation_sym(h, io, va, vl):
    """Sym of D(v) for the inertia (., h, I_O) and the motion v = (va ; vl): X + X^T,
    X = [va x] I_O - h vl^T + (vl . h) 1."""
    c0 = vcross(va, (io[0][0], io[1][0], io[2][0]))     # [va x] times each column of I_O
    c1 = vcross(va, (io[0][1], io[1][1], io[2][1]))
    c2 = vcross(va, (io[0][2], io[1][2], io[2][2]))
    d = vdot(vl, h)
    x00, x01, x02 = c0[0] - h[0] * vl[0] + d, c1[0] - h[0] * vl[1], c2[0] - h[0] * vl[2]
    x10, x11, x12 = c0[1] - h[1] * vl[0], c1[1] - h[1] * vl[1] + d, c2[1] - h[1] * vl[2]
    x20, x21, x22 = c0[2] - h[2] * vl[0], c1[2] - h[2] * vl[1], c2[2] - h[2] * vl[2] + d
    return (2.0 * x00, x01 + x10, x02 + x20, 2.0 * x11, x12 + x21, 2.0 * x22)


@njit(**HELPER)
def sym_times(s, x):
    """S x for a symmetric S = (xx, xy, xz, yy, yz, zz)."""
    return (s[0] * x[0] + s[1] * x[1] + s[2] * x[2], s[1] * x[0] + s[3] * x[1] + s[4] * x[2],
            s[2] * x[0] + s[4] * x[1] + s[5] * x[2])


@njit(**HELPER)
def variation_times(sym, mom_n, mom_f, xa):
    """D x (a force) from Sym, the momentum (mom_n ; mom_f) and x's angular part ``xa``."""
    return vadd(sym_times(sym, xa), vcross(xa, mom_n)), vscale(2.0, vcross(xa, mom_f))


@njit(**HELPER)
def variation_row(sym, mom_n, mom_f, sa, sl):
    """r with S . (D x) = r . xa for the joint axis S = (sa ; sl): Sym sa + L x sa + 2 P x sl."""
    return vadd(vadd(sym_times(sym, sa), vcross(mom_n, sa)), vscale(2.0, vcross(mom_f, sl)))


@njit(**HELPER)
def world_wrench_drift(en, ef, ep, w):
    """What d/dq_j of -E (world-fixed external wrenches, summed over a subtree) adds beyond a rigid rotation.

    A wrench fixed in world axes with its moment about the (moving) body origin p_k is, about the
    world origin, E_k = (n_k + p_k x f_k ; f_k).  With (N, Fs, P) = (sum n_k, sum f_k, sum f_k p_k^T)
    over the subtree and a joint turning it at unit rate about w (its axis' angular part),
    d(-E)/dq_j = -(S x* E) + X with X = (w x N + tr(P) w - P w ; w x Fs); this returns X.
    (A wrench fixed in the body, f_ext in local axes, turns with it: its X is 0.)"""
    tr = ep[0][0] + ep[1][1] + ep[2][2]
    return vadd(vcross(w, en), vsub(vscale(tr, w), mv(ep, w))), vcross(w, ef)
