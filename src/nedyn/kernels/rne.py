"""Recursive Newton-Euler inverse dynamics over the compiled model (numba kernels).

This is the lecture's algorithm for any kinematic tree.  Every vector of body ``i`` is in
body ``i``'s own frame, which sits at joint ``i``.  With ``R`` the rotation parent <- child
and ``p`` the child's origin in parent coordinates:

Forward pass (base to tips), velocities and accelerations:
    w_i   = R^T w_p   + u qd                      (revolute)
    wd_i  = R^T wd_p  + w_i x u qd + u qdd        (revolute)
    a_i   = R^T (a_p + wd_p x p + w_p x (w_p x p))  [+ 2 w_i x u qd + u qdd, prismatic]
    a_ci  = a_i + wd_i x c + w_i x (w_i x c)       (centre of mass)
The base "accelerates" upward at -g, so gravity enters every body without a separate term.

Backward pass (tips to base), the lecture's per-link balances solved for the joint wrench:
    f_i = m a_ci                     + sum over children R_j f_j           (- external force)
    n_i = I_c wd_i + w_i x I_c w_i + c x m a_ci
                                     + sum over children (R_j n_j + p_j x R_j f_j)  (- external moment)
    tau_i = u . n_i (revolute) or u . f_i (prismatic), plus friction and armature.
(f_i, n_i) is f_{i-1,i}, n_{i-1,i}: the wrench the parent exerts on body i through joint i,
about the origin of joint i's frame, in joint i's frame.

Scratch rows: index 0 is the base, body ``i`` is row ``i + 1``.
"""

import math

import numpy as np
from numba import njit, prange

from ..model import ROT, POS, AXIS, MASS, COM, INERTIA, VISCOUS, COULOMB, ARMATURE  # noqa: F401 (layout)
from .vec3 import add, add_cross, add_mat_t_vec, add_matvec, axpy, cross, dot, matmul, matvec, scaled

_R0, _P0, _U, _M, _C, _I = ROT.start, POS.start, AXIS.start, MASS, COM.start, INERTIA.start

OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT = 0, 1, 2, 3, 4

_jit = dict(cache=True, nogil=True)


@njit(**_jit)
def workspace(n):
    """Scratch arrays for one sample: rotations, positions, and the per-body 3-vectors."""
    rot = np.zeros((n + 1, 3, 3))      # parent <- child rotation at q (row 0 unused)
    rot_w = np.zeros((n + 1, 3, 3))    # world <- body rotation
    # p, p_w, w, wd, v, a, f, n, tmp; the passes use tmp rows 0-4 whatever n, hence at least 5 rows
    vecs = np.zeros((9, max(n + 1, 5), 3))
    return rot, rot_w, vecs


@njit(**_jit)
def _nonfinite(x):
    for v in x.flat:
        if not math.isfinite(v):
            return True
    return False


@njit(**_jit)
def joint_transform(floats, jtype, i, qi, rot, p):
    """rot = R0 Rj(q): parent <- child rotation; p = child's origin in parent coordinates."""
    row = floats[i]
    ux, uy, uz = row[_U], row[_U + 1], row[_U + 2]
    if jtype == 0:
        c, s = math.cos(qi), math.sin(qi)
        t = 1.0 - c
        rj = ((t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy),
              (t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux),
              (t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c))
        for r in range(3):
            for k in range(3):
                rot[r, k] = (row[_R0 + 3 * r] * rj[0][k] + row[_R0 + 3 * r + 1] * rj[1][k]
                             + row[_R0 + 3 * r + 2] * rj[2][k])
            p[r] = row[_P0 + r]
    else:
        for r in range(3):
            for k in range(3):
                rot[r, k] = row[_R0 + 3 * r + k]
            p[r] = row[_P0 + r] + (row[_R0 + 3 * r] * ux + row[_R0 + 3 * r + 1] * uy + row[_R0 + 3 * r + 2] * uz) * qi


@njit(**_jit)
def forward_pass(ints, floats, base_acc, q, qd, qdd, ws):
    """Poses, angular velocity/acceleration and origin velocity/acceleration of every body."""
    rot, rot_w, vecs = ws
    p, p_w, w, wd, v, a, tmp = vecs[0], vecs[1], vecs[2], vecs[3], vecs[4], vecs[5], vecs[8]
    for r in range(3):
        rot_w[0, r, :] = 0.0
        rot_w[0, r, r] = 1.0
        p_w[0, r] = w[0, r] = wd[0, r] = v[0, r] = 0.0
        a[0, r] = base_acc[r]
    for i in range(ints.shape[0]):
        k, kp, jtype = i + 1, ints[i, 0] + 1, ints[i, 1]
        u = floats[i, _U:_U + 3]
        joint_transform(floats, jtype, i, q[i], rot[k], p[k])
        # world pose: R_w = R_w,parent R ; p_w = p_w,parent + R_w,parent p
        matmul(rot_w[kp], rot[k], rot_w[k])
        scaled(1.0, p_w[kp], p_w[k])
        add_matvec(rot_w[kp], p[k], p_w[k])
        # a_i = R^T (a_p + wd_p x p + w_p x (w_p x p)); v_i = R^T (v_p + w_p x p)
        cross(w[kp], p[k], tmp[0])
        add(v[kp], tmp[0], tmp[1])
        scaled(1.0, a[kp], tmp[2])
        add_cross(wd[kp], p[k], tmp[2])
        add_cross(w[kp], tmp[0], tmp[2])
        for vec in (w, wd, v, a):
            scaled(0.0, vec[k], vec[k])
        add_mat_t_vec(rot[k], w[kp], w[k])
        add_mat_t_vec(rot[k], wd[kp], wd[k])
        add_mat_t_vec(rot[k], tmp[1], v[k])
        add_mat_t_vec(rot[k], tmp[2], a[k])
        scaled(qd[i], u, tmp[3])
        if jtype == 0:      # revolute: w += u qd; wd += w x u qd + u qdd
            axpy(1.0, tmp[3], w[k])
            add_cross(w[k], tmp[3], wd[k])
            axpy(qdd[i], u, wd[k])
        else:               # prismatic: v += u qd; a += 2 w x u qd + u qdd
            axpy(1.0, tmp[3], v[k])
            cross(w[k], tmp[3], tmp[4])
            axpy(2.0, tmp[4], a[k])
            axpy(qdd[i], u, a[k])


@njit(**_jit)
def com_acceleration(floats, i, w, wd, a, out, tmp):
    """out = a + wd x c + w x (w x c): acceleration of body i's centre of mass, body frame."""
    c = floats[i, _C:_C + 3]
    cross(w, c, tmp)
    scaled(1.0, a, out)
    add_cross(wd, c, out)
    add_cross(w, tmp, out)


@njit(**_jit)
def backward_pass(ints, floats, q, qd, qdd, fext, fext_world, ws, tau):
    """Joint wrenches f_i, n_i (about joint i's origin, joint i's frame) and joint torques tau."""
    rot, rot_w, vecs = ws
    p, w, wd, a, f, nm, tmp = vecs[0], vecs[2], vecs[3], vecs[5], vecs[6], vecs[7], vecs[8]
    n = ints.shape[0]
    for i in range(n):
        k = i + 1
        row = floats[i]
        inertia = row[_I:_I + 9].reshape((3, 3))
        # f = m a_c ; n = I_c wd + w x I_c w + c x f
        com_acceleration(floats, i, w[k], wd[k], a[k], tmp[0], tmp[1])
        scaled(row[_M], tmp[0], f[k])
        matvec(inertia, w[k], tmp[1])
        matvec(inertia, wd[k], nm[k])
        add_cross(w[k], tmp[1], nm[k])
        add_cross(row[_C:_C + 3], f[k], nm[k])
        if fext.shape[0] > 0:   # the environment's wrench on the body is not the parent's
            if fext_world:
                scaled(0.0, tmp[2], tmp[2])
                scaled(0.0, tmp[3], tmp[3])
                add_mat_t_vec(rot_w[k], fext[i, 0:3], tmp[2])
                add_mat_t_vec(rot_w[k], fext[i, 3:6], tmp[3])
            else:
                scaled(1.0, fext[i, 0:3], tmp[2])
                scaled(1.0, fext[i, 3:6], tmp[3])
            axpy(-1.0, tmp[2], f[k])
            axpy(-1.0, tmp[3], nm[k])
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        row = floats[i]
        u = row[_U:_U + 3]
        tau[i] = dot(u, nm[k]) if ints[i, 1] == 0 else dot(u, f[k])
        tau[i] += row[VISCOUS] * qd[i] + row[COULOMB] * np.sign(qd[i]) + row[ARMATURE] * qdd[i]
        if kp > 0:
            # the parent carries this body: f_p += R f ; n_p += R n + p x (R f)
            matvec(rot[k], f[k], tmp[0])
            axpy(1.0, tmp[0], f[kp])
            add_matvec(rot[k], nm[k], nm[kp])
            add_cross(p[k], tmp[0], nm[kp])


@njit(**_jit)
def check_inputs(q, qd, qdd, fext):
    if _nonfinite(q):
        return BAD_Q
    if _nonfinite(qd):
        return BAD_QD
    if _nonfinite(qdd):
        return BAD_QDD
    if _nonfinite(fext):
        return BAD_FEXT
    return OK


@njit(**_jit)
def rne_sample(ints, floats, gravity, q, qd, qdd, fext, fext_world, ws, tau, loads, loads_world):
    """One state: tau (n,) and, when ``loads`` has rows, the joint wrenches (n, 6) = (force, moment)."""
    status = check_inputs(q, qd, qdd, fext)
    if status != OK:
        return status
    forward_pass(ints, floats, -gravity, q, qd, qdd, ws)
    backward_pass(ints, floats, q, qd, qdd, fext, fext_world, ws, tau)
    if loads.shape[0] > 0:
        rot_w, f, nm = ws[1], ws[2][6], ws[2][7]
        for i in range(ints.shape[0]):
            if loads_world:
                matvec(rot_w[i + 1], f[i + 1], loads[i, 0:3])
                matvec(rot_w[i + 1], nm[i + 1], loads[i, 3:6])
            else:
                scaled(1.0, f[i + 1], loads[i, 0:3])
                scaled(1.0, nm[i + 1], loads[i, 3:6])
    return OK


@njit(**_jit)
def rne(ints, floats, gravity, q, qd, qdd, fext, opts, tau, loads):
    """Single-sample entry point.  ``opts``: bit 0 external wrenches in world axes, bit 1 loads in world axes."""
    ws = workspace(ints.shape[0])
    return rne_sample(ints, floats, gravity, q, qd, qdd, fext, opts & 1, ws, tau, loads, opts & 2)


@njit(**_jit)
def chunks(count):
    """Split ``count`` samples into contiguous chunks (scratch is allocated once per chunk).

    A fixed number of chunks (not one per thread: the thread count is not known when the
    kernel is cached) keeps every thread busy on any machine up to 64 threads."""
    parts = max(1, min(count, 256))
    bounds = np.empty(parts + 1, dtype=np.int64)
    for c in range(parts + 1):
        bounds[c] = (count * c) // parts
    return bounds


@njit(parallel=True, **_jit)
def rne_batch(ints, floats, gravity, q, qd, qdd, fext, opts, tau, loads):
    """Batched entry point over samples (rows of q, qd, qdd, tau; fext and loads may have 0 rows).

    Returns (status, first bad sample index)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    no_fext = np.zeros((0, 6))
    no_loads = np.zeros((0, 6))
    for c in prange(bounds.shape[0] - 1):
        ws = workspace(ints.shape[0])
        for s in range(bounds[c], bounds[c + 1]):
            fe = fext[s] if fext.shape[0] > 0 else no_fext
            ld = loads[s] if loads.shape[0] > 0 else no_loads
            st = rne_sample(ints, floats, gravity, q[s], qd[s], qdd[s], fe, opts & 1, ws, tau[s], ld, opts & 2)
            if st != OK:
                status[c], where[c] = st, s
                break
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0


@njit(parallel=True, **_jit)
def kinematics_batch(ints, floats, q, qd, qdd, out):
    """Per-body kinematics without gravity: out[s, i] = (R_w (9), p_w, w, wd, v, a, a_c), local frame vectors."""
    bounds = chunks(q.shape[0])
    zero = np.zeros(3)
    bad = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        ws = workspace(ints.shape[0])
        tmp = np.zeros(3)
        for s in range(bounds[c], bounds[c + 1]):
            if check_inputs(q[s], qd[s], qdd[s], zero[:0]) != OK:
                bad[c] = 1
                continue
            forward_pass(ints, floats, zero, q[s], qd[s], qdd[s], ws)
            rot_w, vecs = ws[1], ws[2]
            for i in range(ints.shape[0]):
                k = i + 1
                o = out[s, i]
                o[0:9] = rot_w[k].ravel()
                o[9:12] = vecs[1, k]
                o[12:15] = vecs[2, k]
                o[15:18] = vecs[3, k]
                o[18:21] = vecs[4, k]
                o[21:24] = vecs[5, k]
                com_acceleration(floats, i, vecs[2, k], vecs[3, k], vecs[5, k], o[24:27], tmp)
    return bad.sum()
