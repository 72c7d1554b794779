"""Coriolis matrix and the energies of the arm (numba kernels).

Coriolis matrix.  With J_k the Jacobian of body k's spatial velocity v_k = J_k qd and I_k
its spatial inertia, both in world coordinates about the world origin,

    C = sum_k J_k^T (I_k Jd_k + (v_k x*) I_k J_k)

gives C qd = the velocity terms of the Newton-Euler bias, and M' - 2C is skew-symmetric
because d/dt I_k = (v_k x*) I_k - I_k (v_k x).  Column j of J_k is joint j's axis S_j for
every ancestor j of k (and Jd_k's is S_j' = v_j x S_j), so the sum over k collapses into
composites over subtrees, I^C_i = sum I_k and Q^C_i = sum (v_k x*) I_k, built tips first:

    C[j, i] = S_j . (I^C_i S_i' + Q^C_i S_i)        j an ancestor of i, or j = i
    C[i, j] = (I^C_i S_i) . S_j' + (Q^C_i^T S_i) . S_j   j a strict ancestor of i

(Featherstone's spatial algebra; the same factorisation as Echeandia and Wensing, 2021.)
Spatial vectors here are (angular; linear).  A rigid body's inertia about the world origin
is kept as (m, h = m c, I_O) in world axes, so that summing composites needs no transforms.
"""

import numpy as np
from numba import njit, prange

from ..model import ARMATURE
from .rne import OK, BAD_Q, BAD_QD, _U, _M, _C, _I, _nonfinite, chunks, forward_pass, workspace
from .vec3 import add_cross, add_matvec, cross, dot, matvec

_jit = dict(cache=True, nogil=True)


@njit(**_jit)
def coriolis_workspace(n):
    """Per-body world-frame scratch: S, S', v (n+1, 6) each; composite inertia (n+1, 13); Q^C (n+1, 6, 6);
    3-vector and 6-vector rows."""
    return np.zeros((3, n + 1, 6)), np.zeros((n + 1, 13)), np.zeros((n + 1, 6, 6)), np.zeros((8, 3)), np.zeros((5, 6))


@njit(**_jit)
def inertia_times(comp, x, out):
    """out = I x for a rigid-body inertia comp = (m, h, I_O): (I_O xa + h x xl ; m xl - h x xa)."""
    h = comp[1:4]
    inertia = comp[4:13].reshape((3, 3))
    matvec(inertia, x[0:3], out[0:3])
    add_cross(h, x[3:6], out[0:3])
    for r in range(3):
        out[3 + r] = comp[0] * x[3 + r]
    add_cross(x[0:3], h, out[3:6])


@njit(**_jit)
def world_inertia(floats, i, rot_w, p_w, comp, tmp):
    """comp = (m, m c_w, I_O) of body i about the world origin, world axes."""
    row = floats[i]
    m = row[_M]
    c_w = tmp[0]
    matvec(rot_w, row[_C:_C + 3], c_w)
    for r in range(3):
        c_w[r] += p_w[r]
    cc = dot(c_w, c_w)
    comp[0] = m
    for r in range(3):
        comp[1 + r] = m * c_w[r]
    for r in range(3):
        for k in range(3):      # tmp[1] = row r of R I_c
            tmp[1, k] = rot_w[r, 0] * row[_I + k] + rot_w[r, 1] * row[_I + 3 + k] + rot_w[r, 2] * row[_I + 6 + k]
        for k in range(3):
            v = tmp[1, 0] * rot_w[k, 0] + tmp[1, 1] * rot_w[k, 1] + tmp[1, 2] * rot_w[k, 2] - m * c_w[r] * c_w[k]
            comp[4 + 3 * r + k] = v + (m * cc if r == k else 0.0)


@njit(**_jit)
def coriolis_sample(ints, floats, q, qd, ws, cws, cor):
    """C(q, qd) (n, n) into ``cor`` for one state."""
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    n = ints.shape[0]
    vec6, icomp, qcomp, tmp, six = cws
    s_, sd, vel = vec6[0], vec6[1], vec6[2]
    zero = tmp[7]
    zero[:] = 0.0
    forward_pass(ints, floats, zero, q, qd, qd, ws)     # only poses and velocities are used
    rot_w, vecs = ws[1], ws[2]
    p_w, w, v = vecs[1], vecs[2], vecs[4]
    y, col, f, g, h = six[0], six[1], six[2], six[3], six[4]
    for i in range(n):
        k = i + 1
        # spatial velocity about the world origin: (w_w ; v_w + p_w x w_w)
        matvec(rot_w[k], w[k], vel[k, 0:3])
        matvec(rot_w[k], v[k], vel[k, 3:6])
        add_cross(p_w[k], vel[k, 0:3], vel[k, 3:6])
        uw = tmp[2]
        matvec(rot_w[k], floats[i, _U:_U + 3], uw)
        if ints[i, 1] == 0:     # revolute about the axis through p_w: (u ; p_w x u)
            s_[k, 0:3] = uw
            cross(p_w[k], uw, s_[k, 3:6])
        else:
            s_[k, 0:3] = 0.0
            s_[k, 3:6] = uw
        # S' = v x S (motion cross product)
        cross(vel[k, 0:3], s_[k, 0:3], sd[k, 0:3])
        cross(vel[k, 0:3], s_[k, 3:6], sd[k, 3:6])
        add_cross(vel[k, 3:6], s_[k, 0:3], sd[k, 3:6])
        world_inertia(floats, i, rot_w[k], p_w[k], icomp[k], tmp)
        # Q = (v x*) I, column by column: (v x*) f = (w x fa + vo x fl ; w x fl)
        for c in range(6):
            col[:] = 0.0
            col[c] = 1.0
            inertia_times(icomp[k], col, y)
            cross(vel[k, 0:3], y[0:3], tmp[3])
            add_cross(vel[k, 3:6], y[3:6], tmp[3])
            cross(vel[k, 0:3], y[3:6], tmp[4])
            for r in range(3):
                qcomp[k, r, c] = tmp[3, r]
                qcomp[k, 3 + r, c] = tmp[4, r]
        for j in range(n):
            cor[i, j] = 0.0
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        inertia_times(icomp[k], sd[k], f)
        inertia_times(icomp[k], s_[k], g)
        for r in range(6):
            acc_f, acc_h = 0.0, 0.0
            for c in range(6):
                acc_f += qcomp[k, r, c] * s_[k, c]
                acc_h += qcomp[k, c, r] * s_[k, c]
            f[r] += acc_f
            h[r] = acc_h
        cor[i, i] = _dot6(s_[k], f)
        j = ints[i, 0]
        while j >= 0:
            cor[j, i] = _dot6(s_[j + 1], f)
            cor[i, j] = _dot6(g, sd[j + 1]) + _dot6(h, s_[j + 1])
            j = ints[j, 0]
        if kp > 0:
            for r in range(13):
                icomp[kp, r] += icomp[k, r]
            for r in range(6):
                for c in range(6):
                    qcomp[kp, r, c] += qcomp[k, r, c]
    return OK


@njit(**_jit)
def _dot6(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]


@njit(**_jit)
def coriolis(ints, floats, q, qd, cor):
    """Single-sample Coriolis matrix; returns a status code."""
    n = ints.shape[0]
    return coriolis_sample(ints, floats, q, qd, workspace(n), coriolis_workspace(n), cor)


@njit(parallel=True, **_jit)
def coriolis_batch(ints, floats, q, qd, cor):
    """Batched Coriolis matrices (N, n, n).  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        ws, cws = workspace(ints.shape[0]), coriolis_workspace(ints.shape[0])
        for s in range(bounds[c], bounds[c + 1]):
            st = coriolis_sample(ints, floats, q[s], qd[s], ws, cws, cor[s])
            if st != OK:
                status[c], where[c] = st, s
                break
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0


@njit(**_jit)
def energy_sample(ints, floats, gravity, q, qd, ws, out):
    """out = (kinetic, potential) energy (J) of one state; armature counts as rotor kinetic energy."""
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    rot_w, vecs = ws[1], ws[2]
    tmp = vecs[8]
    for r in range(3):
        tmp[0, r] = 0.0
    # tmp[0] is the (zero) base acceleration: forward_pass reads it before using tmp as its own scratch
    forward_pass(ints, floats, tmp[0], q, qd, qd, ws)
    p_w, w, v = vecs[1], vecs[2], vecs[4]
    kinetic, potential = 0.0, 0.0
    for i in range(ints.shape[0]):
        k = i + 1
        row = floats[i]
        c = row[_C:_C + 3]
        # centre-of-mass velocity v + w x c; rotational part w . I_c w
        cross(w[k], c, tmp[1])
        for r in range(3):
            tmp[1, r] += v[k, r]
        matvec(row[_I:_I + 9].reshape((3, 3)), w[k], tmp[2])
        kinetic += 0.5 * (row[_M] * dot(tmp[1], tmp[1]) + dot(w[k], tmp[2])) + 0.5 * row[ARMATURE] * qd[i] * qd[i]
        # centre of mass in world coordinates: p_w + R_w c
        for r in range(3):
            tmp[3, r] = p_w[k, r]
        add_matvec(rot_w[k], c, tmp[3])
        potential -= row[_M] * dot(gravity, tmp[3])
    out[0] = kinetic
    out[1] = potential
    return OK


@njit(**_jit)
def energy(ints, floats, gravity, q, qd, out):
    """Single-sample energies (kinetic, potential) into ``out`` (2,)."""
    return energy_sample(ints, floats, gravity, q, qd, workspace(ints.shape[0]), out)


@njit(parallel=True, **_jit)
def energy_batch(ints, floats, gravity, q, qd, out):
    """Energies of rows of q, qd into out (N, 2).  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        ws = workspace(ints.shape[0])
        for s in range(bounds[c], bounds[c + 1]):
            st = energy_sample(ints, floats, gravity, q[s], qd[s], ws, out[s])
            if st != OK:
                status[c], where[c] = st, s
                break
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0
