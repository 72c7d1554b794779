"""Mass matrix by the composite rigid body algorithm, and forward dynamics through it (numba kernels).

Composite rigid body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 6),
in world coordinates as Pinocchio runs it: every body's spatial inertia about the world
origin, ``(m, h = m c, I_O)`` in world axes, is summed into its parent's, tips first, so
that body i's composite is the whole subtree it carries -- a plain sum, since all of them
are about the same point in the same axes.  With S_i joint i's axis as a spatial motion
(revolute through p: ``(u ; p x u)``, prismatic: ``(0 ; u)``), the subtree's momentum for a
unit rate of joint i is ``F_i = I^C_i S_i`` and column i of M holds its projections on the
axes of joint i and its ancestors:

    M[j, i] = M[i, j] = S_j . F_i,    F_i = (I_O sa + h x sl ; m sl - h x sa).

Forward dynamics solves M(q) qdd = tau - b(q, qd) with b from the Newton-Euler pass at
qdd = 0 (gravity, velocity terms, friction and external wrenches included, exactly as
:func:`nedyn.inverse_dynamics` adds them) and the armature on M's diagonal.  M is
factored as L^T L along the parent array (Featherstone's LTL, which keeps a tree's
sparsity); a pivot that is not clearly positive means a singular mass matrix.
"""

import math

import numpy as np
from numba import njit, prange


from .lean import Lean
from ..model import ARMATURE
from .status import BAD_RESULT, SINGULAR
from .rne import (OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT, BAD_SHAPE, _U, _M, _C, _jit, _inl, _nonfinite,
                  backward_pass, chunks, forward_pass, inertia_of, joint_motion, unpack, workspace)
from .vec3 import load, load_mat, mm, mt, mv, store, store_mat, vadd, vcross, vdot, vscale, vsub

BAD_TAU = BAD_QDD      # tau takes qdd's place in the argument list of the forward kernels

# A pivot below this fraction of the largest diagonal entry of M is taken as zero.
PIVOT_RTOL = 1e-12


@njit(**_jit)
def first_failure(status, where):
    """(status, sample) of the first chunk of a batch that failed, or (OK, 0)."""
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0


@njit(**_jit)
def composite_workspace(n):
    """Scratch for one sample, one allocation: composites (n+1, 13) = (m, h, I_O), axes S (n+1, 6),
    zeros (n,), M (n, n)."""
    buf = np.zeros(19 * (n + 1) + n + n * n)
    comp = buf[:13 * (n + 1)].reshape((n + 1, 13))
    axes = buf[13 * (n + 1):19 * (n + 1)].reshape((n + 1, 6))
    zero = buf[19 * (n + 1):19 * (n + 1) + n]
    mass = buf[19 * (n + 1) + n:].reshape((n, n))
    return comp, axes, zero, mass


@njit(**_inl)
def load_inertia(comp, k):
    """Row k of a composite array as (m, h, I_O) tuples."""
    return comp[k, 0], (comp[k, 1], comp[k, 2], comp[k, 3]), \
        ((comp[k, 4], comp[k, 5], comp[k, 6]), (comp[k, 7], comp[k, 8], comp[k, 9]),
         (comp[k, 10], comp[k, 11], comp[k, 12]))


@njit(**_inl)
def world_inertia(floats, i, rw, pw, comp, k):
    """comp[k] = (m, m c_w, I_O): body i's inertia about the world origin, world axes (pose rw, pw)."""
    m = floats[i, _M]
    cw = vadd(mv(rw, (floats[i, _C], floats[i, _C + 1], floats[i, _C + 2])), pw)
    io = mm(mm(rw, inertia_of(floats, i)), mt(rw))
    cc = vdot(cw, cw)
    comp[k, 0] = m
    for r in range(3):
        comp[k, 1 + r] = m * cw[r]
        for c in range(3):
            comp[k, 4 + 3 * r + c] = io[r][c] - m * cw[r] * cw[c] + (m * cc if r == c else 0.0)


@njit(**_inl)
def world_axis(ints, floats, i, rw, pw):
    """Joint i's motion axis S = (sa ; sl) about the world origin, world axes."""
    uw = mv(rw, (floats[i, _U], floats[i, _U + 1], floats[i, _U + 2]))
    if ints[i, 1] == 0:     # revolute about the line through pw: (u ; pw x u)
        return uw, vcross(pw, uw)
    return (0.0, 0.0, 0.0), uw


@njit(**_inl)
def inertia_times(m, h, io, xa, xl):
    """I x for a rigid-body inertia (m, h, I_O) and a motion (xa ; xl): (I_O xa + h x xl ; m xl - h x xa)."""
    return vadd(mv(io, xa), vcross(h, xl)), vsub(vscale(m, xl), vcross(h, xa))


@njit(**_inl)
def crba_pass(ints, floats, rot_w, p_w, comp, axes, mass):
    """The composite rigid body algorithm over world poses (rows i + 1 of ``rot_w``, ``p_w``): fills ``mass`` (n, n).

    The armature is added on the diagonal.  ``comp`` and ``axes`` are scratch (n+1, 13) and (n+1, 6)."""
    n = ints.shape[0]
    for i in range(n):
        k = i + 1
        rw, pw = load_mat(rot_w, k), load(p_w, k)
        world_inertia(floats, i, rw, pw, comp, k)
        sa, sl = world_axis(ints, floats, i, rw, pw)
        for r in range(3):
            axes[k, r], axes[k, 3 + r] = sa[r], sl[r]
        for j in range(n):
            mass[i, j] = 0.0
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        m, h, io = load_inertia(comp, k)
        sa, sl = (axes[k, 0], axes[k, 1], axes[k, 2]), (axes[k, 3], axes[k, 4], axes[k, 5])
        fa, fl = inertia_times(m, h, io, sa, sl)      # the subtree's momentum for a unit rate of joint i
        mass[i, i] = vdot(sa, fa) + vdot(sl, fl) + floats[i, ARMATURE]
        j = ints[i, 0]
        while j >= 0:
            value = vdot((axes[j + 1, 0], axes[j + 1, 1], axes[j + 1, 2]), fa) \
                + vdot((axes[j + 1, 3], axes[j + 1, 4], axes[j + 1, 5]), fl)
            mass[i, j] = value
            mass[j, i] = value
            j = ints[j, 0]
        if kp > 0:
            for r in range(13):
                comp[kp, r] += comp[k, r]


@njit(**_inl)
def ltl_factor(ints, mass):
    """In place M = L^T L along the parent array (L lower triangular, nonzero only towards ancestors).

    Returns OK or SINGULAR."""
    n = ints.shape[0]
    scale = 0.0
    for k in range(n):
        scale = max(scale, abs(mass[k, k]))
    for k in range(n - 1, -1, -1):
        if not mass[k, k] > PIVOT_RTOL * scale:
            return SINGULAR
        d = math.sqrt(mass[k, k])
        mass[k, k] = d
        i = ints[k, 0]
        while i >= 0:
            mass[k, i] /= d
            i = ints[i, 0]
        i = ints[k, 0]
        while i >= 0:
            j = i
            while j >= 0:
                mass[i, j] -= mass[k, i] * mass[k, j]
                j = ints[j, 0]
            i = ints[i, 0]
    return OK


@njit(**_inl)
def ltl_solve(ints, factor, x):
    """In place x <- M^-1 x from the factor of :func:`ltl_factor`."""
    n = ints.shape[0]
    for i in range(n - 1, -1, -1):       # L^T y = b
        x[i] /= factor[i, i]
        j = ints[i, 0]
        while j >= 0:
            x[j] -= factor[i, j] * x[i]
            j = ints[j, 0]
    for i in range(n):                   # L x = y
        j = ints[i, 0]
        while j >= 0:
            x[i] -= factor[i, j] * x[j]
            j = ints[j, 0]
        x[i] /= factor[i, i]


@njit(**_jit)
def crba_workspace(n):
    """Scratch of the mass matrix alone, one allocation: world rotations (n+1, 3, 3) and origins (n+1, 3),
    composites (n+1, 13), axes (n+1, 6)."""
    buf = np.zeros(31 * (n + 1))
    m = n + 1
    return (buf[:9 * m].reshape((m, 3, 3)), buf[9 * m:12 * m].reshape((m, 3)), buf[12 * m:25 * m].reshape((m, 13)),
            buf[25 * m:].reshape((m, 6)))


@njit(**_inl)
def mass_matrix_sample(ints, floats, q, cws, mass):
    if _nonfinite(q):
        return BAD_Q
    rot_w, p_w, comp, axes = cws
    store_mat(rot_w, 0, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    store(p_w, 0, (0.0, 0.0, 0.0))
    for i in range(ints.shape[0]):       # world poses only: R_w = R_w,parent R ; p_w = p_w,parent + R_w,parent p
        k, kp = i + 1, ints[i, 0] + 1
        r, pk = joint_motion(floats, ints[i, 1], i, q[i])
        rwp = load_mat(rot_w, kp)
        store_mat(rot_w, k, mm(rwp, r))
        store(p_w, k, vadd(load(p_w, kp), mv(rwp, pk)))
    crba_pass(ints, floats, rot_w, p_w, comp, axes, mass)
    return OK


@njit(**_jit)
def crba(packed, q, mass):
    """Single-sample mass matrix (n, n) into ``mass``; returns a status code (BAD_SHAPE for wrong lengths).

    Lean entry: the model comes packed (see :mod:`nedyn.kernels.lean`)."""
    ints, floats, _ = unpack(packed)
    n = ints.shape[0]
    if q.shape[0] != n or mass.shape[0] != n or mass.shape[1] != n:
        return BAD_SHAPE
    return mass_matrix_sample(ints, floats, q, crba_workspace(n), mass)


@njit(**_jit)
def crba_range(ints, floats, q, mass, start, stop):
    cws = crba_workspace(ints.shape[0])
    for s in range(start, stop):
        status = mass_matrix_sample(ints, floats, q[s], cws, mass[s])
        if status != OK:
            return status, s
    return OK, 0


@njit(parallel=True, **_jit)
def crba_batch(ints, floats, q, mass):
    """Batched mass matrices: q (N, n) -> mass (N, n, n).  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        status[c], where[c] = crba_range(ints, floats, q, mass, bounds[c], bounds[c + 1])
    return first_failure(status, where)


@njit(**_inl)
def forward_sample(ints, floats, gravity, q, qd, tau, fext, fext_world, ws, cws, qdd):
    """qdd = (M + armature)^-1 (tau - b(q, qd, f_ext)) for one state.

    Returns BAD_RESULT when an acceleration is not finite (the inputs are checked through the
    outputs, as in :func:`nedyn.kernels.rne.rne_sample`), SINGULAR for a singular mass matrix."""
    n = ints.shape[0]
    comp, axes, zero, mass = cws
    base_acc = (-gravity[0], -gravity[1], -gravity[2])
    forward_pass(ints, floats, base_acc, q, qd, zero, ws, True, False)   # world poses for the mass matrix too
    backward_pass(ints, floats, q, qd, zero, fext, fext_world, ws, qdd)    # qdd <- b(q, qd, f_ext)
    for i in range(n):
        qdd[i] = tau[i] - qdd[i]
    crba_pass(ints, floats, ws[1], ws[2][1], comp, axes, mass)
    status = ltl_factor(ints, mass)
    if status != OK:
        return status
    ltl_solve(ints, mass, qdd)
    for i in range(n):
        if not math.isfinite(qdd[i]):
            return BAD_RESULT
    return OK


@njit(**_jit)
def forward_lean(packed, q, qd, tau, qdd):
    """The common single call (no external wrench), model packed (see :mod:`nedyn.kernels.lean`);
    BAD_SHAPE for wrong lengths."""
    ints, floats, gravity = unpack(packed)
    n = ints.shape[0]
    if q.shape[0] != n or qd.shape[0] != n or tau.shape[0] != n or qdd.shape[0] != n:
        return BAD_SHAPE
    ws = workspace(n)
    return forward_sample(ints, floats, gravity, q, qd, tau, ws[2][0, :0, :], 0, ws, composite_workspace(n), qdd)


@njit(**_jit)
def forward_range(ints, floats, gravity, q, qd, tau, fext, opts, qdd, start, stop):
    """Samples start..stop-1 in one thread (also the single call with f_ext).  ``opts`` bit 0: f_ext in world axes."""
    ws, cws = workspace(ints.shape[0]), composite_workspace(ints.shape[0])
    no_rows = ws[2][0, :0, :]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        status = forward_sample(ints, floats, gravity, q[s], qd[s], tau[s], fe, opts & 1, ws, cws, qdd[s])
        if status != OK:
            return status, s
    return OK, 0


@njit(parallel=True, **_jit)
def forward_batch(ints, floats, gravity, q, qd, tau, fext, opts, qdd):
    """Batched forward dynamics over rows of q, qd, tau, qdd (fext may have 0 rows).  Returns (status, sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        status[c], where[c] = forward_range(ints, floats, gravity, q, qd, tau, fext, opts, qdd, bounds[c],
                                            bounds[c + 1])
    return first_failure(status, where)


# Lean single-sample entry points: one signature each, type-checked by the dispatcher.
CRBA = Lean(crba, (1, 2))
FORWARD = Lean(forward_lean, (1, 1, 1, 1))
