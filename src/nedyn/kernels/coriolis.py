"""Coriolis matrix and the energies of the arm (numba kernels).

Coriolis matrix.  With J_k the Jacobian of body k's spatial velocity v_k = J_k qd and I_k
its spatial inertia, both in world coordinates about the world origin,

    C = sum_k J_k^T (I_k Jd_k + (v_k x*) I_k J_k)

gives C qd = the velocity terms of the Newton-Euler bias, and M' - 2C is skew-symmetric
because d/dt I_k = (v_k x*) I_k - I_k (v_k x).  Column j of J_k is joint j's axis S_j for
every ancestor j of k (and Jd_k's is S_j' = v_j x S_j), so the sum over k collapses into
composites over subtrees, I^C_i = sum I_k and Q^C_i = sum (v_k x*) I_k, built tips first:

    C[j, i] = S_j . (I^C_i S_i' + Q^C_i S_i)            j an ancestor of i, or j = i
    C[i, j] = (I^C_i S_i) . S_j' + (Q^C_i^T S_i) . S_j   j a strict ancestor of i

(Featherstone's spatial algebra; the same factorisation as Echeandia and Wensing, 2021.)
Spatial vectors are (angular; linear).  A rigid body's inertia about the world origin is
kept as (m, h = m c, I_O) in world axes, so summing composites needs no transforms, and
with v = (w; vo) the 6x6 (v x*) I is kept as four 3x3 blocks:

    Q11 = [w x] I_O - [vo x][h x]    Q12 = [w x][h x] + m [vo x]
    Q21 = -[w x][h x]                Q22 = m [w x]          ([a x][b x] = b a^T - (a.b) 1)
"""

import numpy as np
from numba import njit, prange


from .lean import Lean
from ..model import ARMATURE
from .crba import first_failure, inertia_times, load_inertia, world_axis, world_inertia
from .rne import OK, BAD_Q, BAD_QD, BAD_SHAPE, _M, _C, _jit, _inl, _nonfinite, chunks, forward_pass, inertia_of, unpack, \
    workspace
from .vec3 import load, load_mat, mm, mtv, mv, vadd, vcross, vdot


@njit(**_jit)
def coriolis_workspace(n):
    """Per-body world-frame scratch, one allocation: S and S' (n+1, 12), composite inertia (n+1, 13), Q^C (n+1, 36)."""
    buf = np.zeros((n + 1) * (12 + 13 + 36))
    motion = buf[:12 * (n + 1)].reshape((n + 1, 12))
    icomp = buf[12 * (n + 1):25 * (n + 1)].reshape((n + 1, 13))
    qcomp = buf[25 * (n + 1):].reshape((n + 1, 36))
    return motion, icomp, qcomp


@njit(**_inl)
def _skew(a):
    return ((0.0, -a[2], a[1]), (a[2], 0.0, -a[0]), (-a[1], a[0], 0.0))


@njit(**_inl)
def _cross_cross(a, b):
    """[a x][b x] = b a^T - (a.b) 1."""
    d = vdot(a, b)
    return ((b[0] * a[0] - d, b[0] * a[1], b[0] * a[2]),
            (b[1] * a[0], b[1] * a[1] - d, b[1] * a[2]),
            (b[2] * a[0], b[2] * a[1], b[2] * a[2] - d))


@njit(**_inl)
def _store_block(arr, k, offset, m):
    for r in range(3):
        for c in range(3):
            arr[k, offset + 3 * r + c] = m[r][c]


@njit(**_inl)
def _load_block(arr, k, offset):
    o = offset
    return ((arr[k, o], arr[k, o + 1], arr[k, o + 2]), (arr[k, o + 3], arr[k, o + 4], arr[k, o + 5]),
            (arr[k, o + 6], arr[k, o + 7], arr[k, o + 8]))


@njit(**_inl)
def _load6(arr, k, offset):
    return (arr[k, offset], arr[k, offset + 1], arr[k, offset + 2]), \
        (arr[k, offset + 3], arr[k, offset + 4], arr[k, offset + 5])


@njit(**_inl)
def coriolis_sample(ints, floats, q, qd, ws, cws, cor):
    """C(q, qd) (n, n) into ``cor`` for one state."""
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    n = ints.shape[0]
    motion, icomp, qcomp = cws
    zero = (0.0, 0.0, 0.0)
    forward_pass(ints, floats, zero, q, qd, qd, ws)     # only poses and velocities are used
    rot_w, vecs = ws[1], ws[2]
    for i in range(n):
        k = i + 1
        rw, pw = load_mat(rot_w, k), load(vecs[1], k)
        # spatial velocity about the world origin: (w_w ; v_w + p_w x w_w)
        ww = mv(rw, load(vecs[2], k))
        vo = vadd(mv(rw, load(vecs[4], k)), vcross(pw, ww))
        sa, sl = world_axis(ints, floats, i, rw, pw)
        # S' = v x S (motion cross product)
        sda, sdl = vcross(ww, sa), vadd(vcross(ww, sl), vcross(vo, sa))
        for r in range(3):
            motion[k, r], motion[k, 3 + r], motion[k, 6 + r], motion[k, 9 + r] = sa[r], sl[r], sda[r], sdl[r]
        world_inertia(floats, i, rw, pw, icomp, k)        # the body's inertia about the world origin
        m, h, io = load_inertia(icomp, k)
        wh = _cross_cross(ww, h)
        vh = _cross_cross(vo, h)
        wio = mm(_skew(ww), io)
        svo, sww = _skew(vo), _skew(ww)
        for r in range(3):
            for c in range(3):
                qcomp[k, 3 * r + c] = wio[r][c] - vh[r][c]
                qcomp[k, 9 + 3 * r + c] = wh[r][c] + m * svo[r][c]
                qcomp[k, 18 + 3 * r + c] = -wh[r][c]
                qcomp[k, 27 + 3 * r + c] = m * sww[r][c]
        for j in range(n):
            cor[i, j] = 0.0
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        m, h, io = load_inertia(icomp, k)
        q11, q12 = _load_block(qcomp, k, 0), _load_block(qcomp, k, 9)
        q21, q22 = _load_block(qcomp, k, 18), _load_block(qcomp, k, 27)
        sa, sl = _load6(motion, k, 0)
        sda, sdl = _load6(motion, k, 6)
        fa, fl = inertia_times(m, h, io, sda, sdl)
        fa, fl = vadd(fa, vadd(mv(q11, sa), mv(q12, sl))), vadd(fl, vadd(mv(q21, sa), mv(q22, sl)))
        ga, gl = inertia_times(m, h, io, sa, sl)
        ha, hl = vadd(mtv(q11, sa), mtv(q21, sl)), vadd(mtv(q12, sa), mtv(q22, sl))
        cor[i, i] = vdot(sa, fa) + vdot(sl, fl)
        j = ints[i, 0]
        while j >= 0:
            ja, jl = _load6(motion, j + 1, 0)
            jda, jdl = _load6(motion, j + 1, 6)
            cor[j, i] = vdot(ja, fa) + vdot(jl, fl)
            cor[i, j] = vdot(ga, jda) + vdot(gl, jdl) + vdot(ha, ja) + vdot(hl, jl)
            j = ints[j, 0]
        if kp > 0:
            for r in range(13):
                icomp[kp, r] += icomp[k, r]
            for r in range(36):
                qcomp[kp, r] += qcomp[k, r]
    return OK


@njit(**_jit)
def coriolis(packed, q, qd, cor):
    """Single-sample Coriolis matrix; returns a status code (BAD_SHAPE for wrong lengths).

    Lean entry: the model comes packed (see :mod:`nedyn.kernels.lean`)."""
    ints, floats, _ = unpack(packed)
    n = ints.shape[0]
    if q.shape[0] != n or qd.shape[0] != n or cor.shape[0] != n or cor.shape[1] != n:
        return BAD_SHAPE
    return coriolis_sample(ints, floats, q, qd, workspace(n), coriolis_workspace(n), cor)


@njit(**_jit)
def coriolis_range(ints, floats, q, qd, cor, start, stop):
    ws, cws = workspace(ints.shape[0]), coriolis_workspace(ints.shape[0])
    for s in range(start, stop):
        status = coriolis_sample(ints, floats, q[s], qd[s], ws, cws, cor[s])
        if status != OK:
            return status, s
    return OK, 0


@njit(parallel=True, **_jit)
def coriolis_batch(ints, floats, q, qd, cor):
    """Batched Coriolis matrices (N, n, n).  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        status[c], where[c] = coriolis_range(ints, floats, q, qd, cor, bounds[c], bounds[c + 1])
    return first_failure(status, where)


@njit(**_inl)
def energy_sample(ints, floats, gravity, q, qd, ws, out):
    """out = (kinetic, potential) energy (J) of one state; armature counts as rotor kinetic energy."""
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    forward_pass(ints, floats, (0.0, 0.0, 0.0), q, qd, qd, ws)      # poses and velocities
    rot_w, vecs = ws[1], ws[2]
    g = (gravity[0], gravity[1], gravity[2])
    kinetic, potential = 0.0, 0.0
    for i in range(ints.shape[0]):
        k = i + 1
        c = (floats[i, _C], floats[i, _C + 1], floats[i, _C + 2])
        w = load(vecs[2], k)
        vc = vadd(load(vecs[4], k), vcross(w, c))       # centre-of-mass velocity v + w x c
        kinetic += 0.5 * (floats[i, _M] * vdot(vc, vc) + vdot(w, mv(inertia_of(floats, i), w))) \
            + 0.5 * floats[i, ARMATURE] * qd[i] * qd[i]
        # centre of mass in world coordinates: p_w + R_w c
        potential -= floats[i, _M] * vdot(g, vadd(load(vecs[1], k), mv(load_mat(rot_w, k), c)))
    out[0] = kinetic
    out[1] = potential
    return OK


@njit(**_jit)
def energy(packed, q, qd, out):
    """Single-sample energies (kinetic, potential) into ``out`` (2,); lean entry, model packed."""
    ints, floats, gravity = unpack(packed)
    n = ints.shape[0]
    if q.shape[0] != n or qd.shape[0] != n:
        return BAD_SHAPE
    return energy_sample(ints, floats, gravity, q, qd, workspace(n), out)


@njit(**_jit)
def energy_range(ints, floats, gravity, q, qd, out, start, stop):
    ws = workspace(ints.shape[0])
    for s in range(start, stop):
        status = energy_sample(ints, floats, gravity, q[s], qd[s], ws, out[s])
        if status != OK:
            return status, s
    return OK, 0


@njit(parallel=True, **_jit)
def energy_batch(ints, floats, gravity, q, qd, out):
    """Energies of rows of q, qd into out (N, 2).  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        status[c], where[c] = energy_range(ints, floats, gravity, q, qd, out, bounds[c], bounds[c + 1])
    return first_failure(status, where)


# Lean single-sample entry points: one signature each, type-checked by the dispatcher.
CORIOLIS = Lean(coriolis, (1, 1, 2))
ENERGY = Lean(energy, (1, 1, 1))
