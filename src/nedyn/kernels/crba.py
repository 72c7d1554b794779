"""Mass matrix by the composite rigid body algorithm, and forward dynamics through it (numba kernels).

Composite rigid body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 6):
every body's inertia is summed into its parent's, tips first, so that body i's
composite ``(m, h = m c, I_O)`` (mass, first moment and rotational inertia about
joint i's origin, joint i's frame) is the whole subtree it carries.  The force that
subtree needs for a unit motion of joint i,

    revolute  (axis u):  f = u x h,   n = I_O u
    prismatic (axis u):  f = m u,     n = h x u,

is carried back up the chain; its projection on each ancestor's axis is one entry of
column i of M.  Moving a composite from the child's frame into the parent's (R, p the
child's pose in the parent) is the parallel-axis theorem with ``hh = R h``:

    m' = m,  h' = hh + m p,
    I' = R I_O R^T + m (p.p 1 - p p^T) + 2 (p.hh) 1 - p hh^T - hh p^T.

Forward dynamics solves M(q) qdd = tau - b(q, qd) with b from the Newton-Euler pass at
qdd = 0 (gravity, velocity terms, friction and external wrenches included, exactly as
:func:`nedyn.inverse_dynamics` adds them) and the armature on M's diagonal.  M is
factored as L^T L along the parent array (Featherstone's LTL, which keeps a tree's
sparsity); a pivot that is not clearly positive means a singular mass matrix.
"""

import math

import numpy as np
from numba import njit, prange

from ..model import ARMATURE
from .rne import (OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT, BAD_SHAPE, _U, _M, _C, _I, _jit, _inl, _nonfinite,
                  backward_pass, chunks, forward_pass, joint_motion, workspace)
from .vec3 import load, load_mat, mm, mt, mv, vadd, vcross, vdot, vscale

SINGULAR = 6           # status: the mass matrix is not positive definite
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
    """Scratch for one sample, one allocation: composite inertias (n+1, 13) = (m, h, I_O), zeros (n,), M (n, n)."""
    buf = np.zeros(13 * (n + 1) + n + n * n)
    comp = buf[:13 * (n + 1)].reshape((n + 1, 13))
    zero = buf[13 * (n + 1):13 * (n + 1) + n]
    mass = buf[13 * (n + 1) + n:].reshape((n, n))
    return comp, zero, mass


@njit(**_inl)
def load_inertia(comp, k):
    """Row k of a composite array as (m, h, I_O) tuples."""
    return comp[k, 0], (comp[k, 1], comp[k, 2], comp[k, 3]), \
        ((comp[k, 4], comp[k, 5], comp[k, 6]), (comp[k, 7], comp[k, 8], comp[k, 9]),
         (comp[k, 10], comp[k, 11], comp[k, 12]))


@njit(**_inl)
def body_inertia(floats, i, comp, k):
    """comp[k] = (m, m c, I_O): body i's own inertia about its frame origin (parallel axes from the centre of mass)."""
    m = floats[i, _M]
    c = (floats[i, _C], floats[i, _C + 1], floats[i, _C + 2])
    cc = vdot(c, c)
    comp[k, 0] = m
    for r in range(3):
        comp[k, 1 + r] = m * c[r]
        for s in range(3):
            comp[k, 4 + 3 * r + s] = floats[i, _I + 3 * r + s] - m * c[r] * c[s] + (m * cc if r == s else 0.0)


@njit(**_inl)
def add_transformed_inertia(m, h, io, r, p, comp, kp):
    """comp[kp] += the composite (m, h, io) moved from a child's frame into its parent's (r, p: child pose)."""
    hh = mv(r, h)
    rir = mm(mm(r, io), mt(r))
    pp, ph = vdot(p, p), vdot(p, hh)
    comp[kp, 0] += m
    for a in range(3):
        comp[kp, 1 + a] += hh[a] + m * p[a]
        for b in range(3):
            comp[kp, 4 + 3 * a + b] += rir[a][b] - m * p[a] * p[b] - p[a] * hh[b] - hh[a] * p[b] \
                + (m * pp + 2.0 * ph if a == b else 0.0)


@njit(**_inl)
def crba_pass(ints, floats, rot, p, comp, mass):
    """Backward pass of the composite rigid body algorithm: fills ``mass`` (n, n), armature on the diagonal.

    ``rot``, ``p``: per-body parent <- child rotation and child origin (rows i + 1, as in the RNE workspace).
    """
    n = ints.shape[0]
    for i in range(n):
        body_inertia(floats, i, comp, i + 1)
        for j in range(n):
            mass[i, j] = 0.0
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        m, h, io = load_inertia(comp, k)
        u = (floats[i, _U], floats[i, _U + 1], floats[i, _U + 2])
        if ints[i, 1] == 0:      # the subtree's force for a unit rate of joint i, about its origin
            f, nm = vcross(u, h), mv(io, u)
            mass[i, i] = vdot(u, nm) + floats[i, ARMATURE]
        else:
            f, nm = vscale(m, u), vcross(h, u)
            mass[i, i] = vdot(u, f) + floats[i, ARMATURE]
        # carry it up the chain: f' = R f ; n' = R n + p x f' ; project on each ancestor's axis
        j, kk = ints[i, 0], k
        while j >= 0:
            r = load_mat(rot, kk)
            f = mv(r, f)
            nm = vadd(mv(r, nm), vcross(load(p, kk), f))
            uj = (floats[j, _U], floats[j, _U + 1], floats[j, _U + 2])
            value = vdot(uj, nm) if ints[j, 1] == 0 else vdot(uj, f)
            mass[i, j] = value
            mass[j, i] = value
            kk = j + 1
            j = ints[j, 0]
        if kp > 0:
            add_transformed_inertia(m, h, io, load_mat(rot, k), load(p, k), comp, kp)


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
    """Scratch of the mass matrix alone, one allocation: rotations (n+1, 3, 3), origins (n+1, 3), composites (n+1, 13)."""
    buf = np.zeros(25 * (n + 1))
    return buf[:9 * (n + 1)].reshape((n + 1, 3, 3)), buf[9 * (n + 1):12 * (n + 1)].reshape((n + 1, 3)), \
        buf[12 * (n + 1):].reshape((n + 1, 13))


@njit(**_inl)
def mass_matrix_sample(ints, floats, q, cws, mass):
    if _nonfinite(q):
        return BAD_Q
    rot, p, comp = cws
    for i in range(ints.shape[0]):
        r, pk = joint_motion(floats, ints[i, 1], i, q[i])
        for a in range(3):
            p[i + 1, a] = pk[a]
            for b in range(3):
                rot[i + 1, a, b] = r[a][b]
    crba_pass(ints, floats, rot, p, comp, mass)
    return OK


@njit(**_jit)
def crba(ints, floats, q, mass):
    """Single-sample mass matrix (n, n) into ``mass``; returns a status code (BAD_SHAPE for wrong lengths)."""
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
    """qdd = (M + armature)^-1 (tau - b(q, qd, f_ext)) for one state."""
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    if _nonfinite(tau):
        return BAD_TAU
    if _nonfinite(fext):
        return BAD_FEXT
    n = ints.shape[0]
    comp, zero, mass = cws
    base_acc = (-gravity[0], -gravity[1], -gravity[2])
    forward_pass(ints, floats, base_acc, q, qd, zero, ws, fext_world)
    backward_pass(ints, floats, q, qd, zero, fext, fext_world, ws, qdd)    # qdd <- b(q, qd, f_ext)
    for i in range(n):
        qdd[i] = tau[i] - qdd[i]
    crba_pass(ints, floats, ws[0], ws[2][0], comp, mass)
    status = ltl_factor(ints, mass)
    if status != OK:
        return status
    ltl_solve(ints, mass, qdd)
    return OK


@njit(**_jit)
def forward_lean(ints, floats, gravity, q, qd, tau, qdd):
    """The common single call (no external wrench), with fewer arguments to pass; BAD_SHAPE for wrong lengths."""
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
