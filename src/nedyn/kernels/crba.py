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
from .rne import (OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT, _U, _M, _C, _I, _nonfinite, backward_pass, chunks,
                  forward_pass, joint_transform, workspace)
from .vec3 import add_cross, cross, dot, matvec, scaled

SINGULAR = 5           # status: the mass matrix is not positive definite
BAD_TAU = BAD_QDD      # tau takes qdd's place in the argument list of the forward kernels

_jit = dict(cache=True, nogil=True)

# A pivot below this fraction of the largest diagonal entry of M is taken as zero.
PIVOT_RTOL = 1e-12


@njit(**_jit)
def composite_workspace(n):
    """Scratch for one sample: composite inertias (n+1, 13) = (m, h (3), I_O (3x3)), 3-vector rows, zeros (n,)."""
    return np.zeros((n + 1, 13)), np.zeros((6, 3)), np.zeros(n)


@njit(**_jit)
def body_inertia(floats, i, out):
    """out = (m, m c, I_O): body i's own inertia about its frame origin (parallel axes from the centre of mass)."""
    row = floats[i]
    m = row[_M]
    out[0] = m
    cc = 0.0
    for r in range(3):
        out[1 + r] = m * row[_C + r]
        cc += row[_C + r] * row[_C + r]
    for r in range(3):
        for k in range(3):
            out[4 + 3 * r + k] = row[_I + 3 * r + k] - m * row[_C + r] * row[_C + k] + (m * cc if r == k else 0.0)


@njit(**_jit)
def add_transformed_inertia(child, rot, p, parent, tmp):
    """parent += child moved from the child's frame into the parent's (rot, p: child pose in the parent)."""
    m = child[0]
    hh = tmp[0]
    matvec(rot, child[1:4], hh)
    ph = dot(p, hh)
    pp = dot(p, p)
    parent[0] += m
    for r in range(3):
        parent[1 + r] += hh[r] + m * p[r]
    for r in range(3):
        # row r of R I_O: tmp[1]
        for k in range(3):
            tmp[1, k] = rot[r, 0] * child[4 + k] + rot[r, 1] * child[7 + k] + rot[r, 2] * child[10 + k]
        for k in range(3):
            v = tmp[1, 0] * rot[k, 0] + tmp[1, 1] * rot[k, 1] + tmp[1, 2] * rot[k, 2]
            v -= m * p[r] * p[k] + p[r] * hh[k] + hh[r] * p[k]
            if r == k:
                v += m * pp + 2.0 * ph
            parent[4 + 3 * r + k] += v


@njit(**_jit)
def unit_motion_force(comp, jtype, u, f, nm):
    """Force (f, nm) about the frame origin that composite ``comp`` needs for a unit rate of a joint with axis u."""
    if jtype == 0:
        cross(u, comp[1:4], f)
        inertia = comp[4:13].reshape((3, 3))
        matvec(inertia, u, nm)
    else:
        scaled(comp[0], u, f)
        cross(comp[1:4], u, nm)


@njit(**_jit)
def crba_pass(ints, floats, rot, p, comp, tmp, mass):
    """Backward pass of the composite rigid body algorithm: fills ``mass`` (n, n), armature on the diagonal.

    ``rot``, ``p``: per-body parent <- child rotation and child origin (rows i + 1, as in the RNE workspace).
    """
    n = ints.shape[0]
    for i in range(n):
        body_inertia(floats, i, comp[i + 1])
        for j in range(n):
            mass[i, j] = 0.0
    f, nm = tmp[2], tmp[3]
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        unit_motion_force(comp[k], ints[i, 1], floats[i, _U:_U + 3], f, nm)
        mass[i, i] = dot(floats[i, _U:_U + 3], nm if ints[i, 1] == 0 else f) + floats[i, ARMATURE]
        # carry the force up the chain: f' = R f ; n' = R n + p x f'
        j, kk = ints[i, 0], k
        while j >= 0:
            matvec(rot[kk], f, tmp[4])
            matvec(rot[kk], nm, tmp[5])
            add_cross(p[kk], tmp[4], tmp[5])
            scaled(1.0, tmp[4], f)
            scaled(1.0, tmp[5], nm)
            value = dot(floats[j, _U:_U + 3], nm if ints[j, 1] == 0 else f)
            mass[i, j] = value
            mass[j, i] = value
            kk = j + 1
            j = ints[j, 0]
        if kp > 0:
            add_transformed_inertia(comp[k], rot[k], p[k], comp[kp], tmp)


@njit(**_jit)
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
        mass[k, k] = math.sqrt(mass[k, k])
        i = ints[k, 0]
        while i >= 0:
            mass[k, i] /= mass[k, k]
            i = ints[i, 0]
        i = ints[k, 0]
        while i >= 0:
            j = i
            while j >= 0:
                mass[i, j] -= mass[k, i] * mass[k, j]
                j = ints[j, 0]
            i = ints[i, 0]
    return OK


@njit(**_jit)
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
def mass_matrix_sample(ints, floats, q, ws, cws, mass):
    if _nonfinite(q):
        return BAD_Q
    rot, p = ws[0], ws[2][0]
    for i in range(ints.shape[0]):
        joint_transform(floats, ints[i, 1], i, q[i], rot[i + 1], p[i + 1])
    crba_pass(ints, floats, rot, p, cws[0], cws[1], mass)
    return OK


@njit(**_jit)
def crba(ints, floats, q, mass):
    """Single-sample mass matrix (n, n) into ``mass``; returns a status code."""
    n = ints.shape[0]
    return mass_matrix_sample(ints, floats, q, workspace(n), composite_workspace(n), mass)


@njit(parallel=True, **_jit)
def crba_batch(ints, floats, q, mass):
    """Batched mass matrices: q (N, n) -> mass (N, n, n).  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        ws, cws = workspace(ints.shape[0]), composite_workspace(ints.shape[0])
        for s in range(bounds[c], bounds[c + 1]):
            st = mass_matrix_sample(ints, floats, q[s], ws, cws, mass[s])
            if st != OK:
                status[c], where[c] = st, s
                break
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0


@njit(**_jit)
def forward_sample(ints, floats, gravity, q, qd, tau, fext, fext_world, ws, cws, mass, qdd):
    """qdd = (M + armature)^-1 (tau - b(q, qd, f_ext)) for one state; ``mass`` is scratch (n, n)."""
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    if _nonfinite(tau):
        return BAD_TAU
    if _nonfinite(fext):
        return BAD_FEXT
    n = ints.shape[0]
    zero = cws[2]
    forward_pass(ints, floats, -gravity, q, qd, zero, ws)
    backward_pass(ints, floats, q, qd, zero, fext, fext_world, ws, qdd)    # qdd <- b(q, qd, f_ext)
    for i in range(n):
        qdd[i] = tau[i] - qdd[i]
    crba_pass(ints, floats, ws[0], ws[2][0], cws[0], cws[1], mass)
    status = ltl_factor(ints, mass)
    if status != OK:
        return status
    ltl_solve(ints, mass, qdd)
    return OK


@njit(**_jit)
def forward(ints, floats, gravity, q, qd, tau, fext, opts, qdd):
    """Single-sample forward dynamics.  ``opts`` bit 0: external wrenches in world axes."""
    n = ints.shape[0]
    return forward_sample(ints, floats, gravity, q, qd, tau, fext, opts & 1, workspace(n), composite_workspace(n),
                          np.empty((n, n)), qdd)


@njit(parallel=True, **_jit)
def forward_batch(ints, floats, gravity, q, qd, tau, fext, opts, qdd):
    """Batched forward dynamics over rows of q, qd, tau, qdd (fext may have 0 rows).  Returns (status, sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    no_fext = np.zeros((0, 6))
    n = ints.shape[0]
    for c in prange(bounds.shape[0] - 1):
        ws, cws, mass = workspace(n), composite_workspace(n), np.empty((n, n))
        for s in range(bounds[c], bounds[c + 1]):
            fe = fext[s] if fext.shape[0] > 0 else no_fext
            st = forward_sample(ints, floats, gravity, q[s], qd[s], tau[s], fe, opts & 1, ws, cws, mass, qdd[s])
            if st != OK:
                status[c], where[c] = st, s
                break
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0
