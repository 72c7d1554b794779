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


from .lean import Lean
from .status import OK, BAD_Q, BAD_QD, BAD_QDD, BAD_FEXT, BAD_SHAPE, BAD_RESULT  # noqa: F401 (re-exported)
from ..model import ROT, POS, AXIS, MASS, COM, INERTIA, VISCOUS, COULOMB, ARMATURE, N_FLOAT_COLS  # noqa: F401
from .vec3 import load, load_mat, mm, mtv, mv, store, store_mat, vadd, vcross, vdot, vscale, vsub

_R0, _P0, _U, _M, _C, _I = ROT.start, POS.start, AXIS.start, MASS, COM.start, INERTIA.start


# Fast-math without the no-NaN/no-Inf assumptions, which would let LLVM delete the finiteness checks.
FASTMATH = {"contract", "reassoc", "nsz", "arcp", "afn"}
_jit = dict(cache=True, nogil=True, fastmath=FASTMATH)
# The per-body helpers and the passes are inlined into every entry point: a call boundary that
# passes arrays costs reference-count traffic comparable to the arithmetic of a whole body.
_inl = dict(_jit, inline="always")


@njit(**_jit)
def workspace(n):
    """Scratch arrays for one sample, carved from one allocation (it is made once per call or chunk).

    Returns (rot, rot_w, vecs): parent <- child rotations (n+1, 3, 3), world <- body rotations
    (n+1, 3, 3), and the rows p, p_w, w, wd, v, a, f, n (8, n+1, 3); row 0 is the base.
    """
    m = n + 1
    buf = np.zeros(42 * m)
    return buf[:9 * m].reshape((m, 3, 3)), buf[9 * m:18 * m].reshape((m, 3, 3)), buf[18 * m:].reshape((8, m, 3))


@njit(**_inl)
def _nonfinite(x):
    for v in x.flat:
        if not math.isfinite(v):
            return True
    return False


@njit(**_inl)
def _turned_row(row, a, b, c, s):
    """A row of R0 Rj for a rotation about coordinate axis e: entries a, b turn by (c, s), the third stays."""
    new_a, new_b = c * row[a] + s * row[b], c * row[b] - s * row[a]
    return (new_a if a == 0 else (new_b if b == 0 else row[0]),
            new_a if a == 1 else (new_b if b == 1 else row[1]),
            new_a if a == 2 else (new_b if b == 2 else row[2]))


@njit(**_inl)
def joint_motion(floats, jtype, i, qi):
    """(R, p) of joint i at qi: R = R0 Rj(q) rotates child to parent axes; p = child's origin in the parent."""
    return joint_motion_cs(floats, jtype, i, qi, math.cos(qi), math.sin(qi))


@njit(**_inl)
def joint_motion_cs(floats, jtype, i, qi, c, s):
    """:func:`joint_motion` given c = cos(qi), s = sin(qi) (computed apart where they are batched)."""
    r0 = ((floats[i, _R0], floats[i, _R0 + 1], floats[i, _R0 + 2]),
          (floats[i, _R0 + 3], floats[i, _R0 + 4], floats[i, _R0 + 5]),
          (floats[i, _R0 + 6], floats[i, _R0 + 7], floats[i, _R0 + 8]))
    p0 = (floats[i, _P0], floats[i, _P0 + 1], floats[i, _P0 + 2])
    ux, uy, uz = floats[i, _U], floats[i, _U + 1], floats[i, _U + 2]
    if jtype != 0:         # prismatic: slide along u
        return r0, vadd(p0, vscale(qi, mv(r0, (ux, uy, uz))))
    # about +x, +y or +z (most joints): two columns of R0 turn in their plane, the third stays
    a = b = -1
    if ux == 1.0 and uy == 0.0 and uz == 0.0:
        a, b = 1, 2
    elif ux == 0.0 and uy == 1.0 and uz == 0.0:
        a, b = 2, 0
    elif ux == 0.0 and uy == 0.0 and uz == 1.0:
        a, b = 0, 1
    if a >= 0:
        return (_turned_row(r0[0], a, b, c, s), _turned_row(r0[1], a, b, c, s), _turned_row(r0[2], a, b, c, s)), p0
    t = 1.0 - c            # Rodrigues' rotation about a general unit axis u by q
    rj = ((t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy),
          (t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux),
          (t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c))
    return mm(r0, rj), p0


@njit(**_inl)
def axis_of(floats, i):
    return (floats[i, _U], floats[i, _U + 1], floats[i, _U + 2])


@njit(**_inl)
def body_motion(floats, jtype, i, r, pk, qdi, qddi, wp, wdp, ap):
    """One forward step: (w_i, wd_i, a_i) of body i from its parent's (body frames).

    a_i = R^T (a_p + wd_p x p + w_p x (w_p x p)); then the joint adds
    revolute:  w += u qd,  wd += w x u qd + u qdd;   prismatic:  a += 2 w x u qd + u qdd."""
    u = axis_of(floats, i)
    ak = mtv(r, vadd(ap, vadd(vcross(wdp, pk), vcross(wp, vcross(wp, pk)))))
    wk, wdk = mtv(r, wp), mtv(r, wdp)
    u_qd = vscale(qdi, u)
    if jtype == 0:
        wk = vadd(wk, u_qd)
        wdk = vadd(wdk, vadd(vcross(wk, u_qd), vscale(qddi, u)))
    else:
        ak = vadd(ak, vadd(vscale(2.0, vcross(wk, u_qd)), vscale(qddi, u)))
    return wk, wdk, ak


@njit(**_inl)
def body_wrench(floats, i, wk, wdk, ak):
    """The wrench body i needs, about its origin: f = m a_c,  n = I_c wd + w x I_c w + c x f."""
    c = (floats[i, _C], floats[i, _C + 1], floats[i, _C + 2])
    inertia = inertia_of(floats, i)
    fk = vscale(floats[i, _M], com_acc(floats, i, wk, wdk, ak))
    return fk, vadd(mv(inertia, wdk), vadd(vcross(wk, mv(inertia, wk)), vcross(c, fk)))


@njit(**_inl)
def joint_torque(floats, jtype, i, fk, nk, qdi, qddi):
    """tau_i = u . n_i (revolute) or u . f_i (prismatic), plus friction and armature."""
    u = axis_of(floats, i)
    tau = vdot(u, nk) if jtype == 0 else vdot(u, fk)
    return tau + floats[i, VISCOUS] * qdi + floats[i, COULOMB] * np.sign(qdi) + floats[i, ARMATURE] * qddi


@njit(**_inl)
def parent_share(r, pk, fk, nk):
    """What body i's wrench adds to its parent's, in parent axes: (R f, R n + p x R f)."""
    f_parent = mv(r, fk)
    return f_parent, vadd(mv(r, nk), vcross(pk, f_parent))


@njit(**_inl)
def forward_pass(ints, floats, base_acc, q, qd, qdd, ws, world=True, velocity=True):
    """Poses, angular velocity/acceleration and origin velocity/acceleration of every body.

    Fills ``ws``: rot[k] (parent <- child), rot_w[k] (world <- body), and in ``vecs`` the rows
    p, p_w, w, wd, v, a (body-frame vectors except p (parent frame) and p_w (world)).
    ``world=False`` skips what inverse dynamics does not need: world poses and linear velocities;
    ``velocity=False`` skips the linear velocities alone.
    """
    rot, rot_w, vecs = ws
    p, p_w, w, wd, v, a = vecs[0], vecs[1], vecs[2], vecs[3], vecs[4], vecs[5]
    zero = (0.0, 0.0, 0.0)
    store_mat(rot_w, 0, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    for vec in (p_w, w, wd, v):
        store(vec, 0, zero)
    store(a, 0, (base_acc[0], base_acc[1], base_acc[2]))
    for i in range(ints.shape[0]):
        k, kp, jtype = i + 1, ints[i, 0] + 1, ints[i, 1]
        r, pk = joint_motion(floats, jtype, i, q[i])
        wk, wdk, ak = body_motion(floats, jtype, i, r, pk, qd[i], qdd[i], load(w, kp), load(wd, kp), load(a, kp))
        store_mat(rot, k, r)
        store(p, k, pk)
        if world:               # world pose
            rwp = load_mat(rot_w, kp)
            store_mat(rot_w, k, mm(rwp, r))
            store(p_w, k, vadd(load(p_w, kp), mv(rwp, pk)))
        if world and velocity:  # v_i = R^T (v_p + w_p x p) (+ u qd, prismatic)
            vk = mtv(r, vadd(load(v, kp), vcross(load(w, kp), pk)))
            store(v, k, vk if jtype == 0 else vadd(vk, vscale(qd[i], axis_of(floats, i))))
        store(w, k, wk)
        store(wd, k, wdk)
        store(a, k, ak)


@njit(**_inl)
def com_acc(floats, i, w, wd, a):
    """a + wd x c + w x (w x c): acceleration of body i's centre of mass (tuples, body frame)."""
    c = (floats[i, _C], floats[i, _C + 1], floats[i, _C + 2])
    return vadd(a, vadd(vcross(wd, c), vcross(w, vcross(w, c))))


@njit(**_inl)
def inertia_of(floats, i):
    """Body i's inertia about its centre of mass (tuple of rows, body frame)."""
    return ((floats[i, _I], floats[i, _I + 1], floats[i, _I + 2]),
            (floats[i, _I + 3], floats[i, _I + 4], floats[i, _I + 5]),
            (floats[i, _I + 6], floats[i, _I + 7], floats[i, _I + 8]))


@njit(**_inl)
def backward_pass(ints, floats, q, qd, qdd, fext, fext_world, ws, tau):
    """Joint wrenches f_i, n_i (about joint i's origin, joint i's frame, rows f and n of ``ws``) and tau."""
    rot, rot_w, vecs = ws
    p, w, wd, a, f, nm = vecs[0], vecs[2], vecs[3], vecs[5], vecs[6], vecs[7]
    n = ints.shape[0]
    for i in range(n):
        k = i + 1
        fk, nk = body_wrench(floats, i, load(w, k), load(wd, k), load(a, k))
        if fext.shape[0] > 0:   # the environment's wrench on the body is not the parent's
            fe, ne = (fext[i, 0], fext[i, 1], fext[i, 2]), (fext[i, 3], fext[i, 4], fext[i, 5])
            if fext_world:
                rw = load_mat(rot_w, k)
                fe, ne = mtv(rw, fe), mtv(rw, ne)
            fk, nk = vsub(fk, fe), vsub(nk, ne)
        store(f, k, fk)
        store(nm, k, nk)
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, ints[i, 0] + 1
        fk, nk = load(f, k), load(nm, k)
        tau[i] = joint_torque(floats, ints[i, 1], i, fk, nk, qd[i], qdd[i])
        if kp > 0:      # the parent carries this body
            f_add, n_add = parent_share(load_mat(rot, k), load(p, k), fk, nk)
            store(f, kp, vadd(load(f, kp), f_add))
            store(nm, kp, vadd(load(nm, kp), n_add))


@njit(**_inl)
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


@njit(**_inl)
def rne_sample(ints, floats, gravity, q, qd, qdd, fext, fext_world, ws, tau, loads, loads_world):
    """One state: tau (n,) and, when ``loads`` has rows, the joint wrenches (n, 6) = (force, moment).

    Returns BAD_RESULT when a torque is not finite.  IEEE arithmetic carries a NaN or an infinity
    in any input into some torque (even 0 * NaN is NaN), so checking the n outputs catches every
    non-finite input at a third of the cost of checking the inputs, and overflow as well; the
    caller then names the offending argument."""
    base_acc = (-gravity[0], -gravity[1], -gravity[2])   # the base accelerates up at -g: gravity for free
    forward_pass(ints, floats, base_acc, q, qd, qdd, ws, fext_world or loads_world)
    backward_pass(ints, floats, q, qd, qdd, fext, fext_world, ws, tau)
    for i in range(ints.shape[0]):
        if not math.isfinite(tau[i]):
            return BAD_RESULT
    if loads.shape[0] > 0:
        rot_w, f, nm = ws[1], ws[2][6], ws[2][7]
        for i in range(ints.shape[0]):
            fk, nk = load(f, i + 1), load(nm, i + 1)
            if loads_world:
                rw = load_mat(rot_w, i + 1)
                fk, nk = mv(rw, fk), mv(rw, nk)
            for r in range(3):
                loads[i, r] = fk[r]
                loads[i, 3 + r] = nk[r]
    return OK


@njit(**_jit)
def rne(ints, floats, gravity, q, qd, qdd, fext, opts, tau, loads):
    """Single-sample entry point.  ``opts``: bit 0 external wrenches in world axes, bit 1 loads in world axes."""
    ws = workspace(ints.shape[0])
    return rne_sample(ints, floats, gravity, q, qd, qdd, fext, opts & 1, ws, tau, loads, opts & 2)


@njit(**_inl)
def unpack(packed):
    """(ints, floats, gravity) from ``CompiledModel.packed``, for the lean single-call kernels.

    Those take the model as one array because numba's dispatch costs per argument."""
    n = packed.shape[0] - 1
    ints = np.empty((n, 2), dtype=np.int64)
    for i in range(n):
        ints[i, 0], ints[i, 1] = int(packed[i, N_FLOAT_COLS]), int(packed[i, N_FLOAT_COLS + 1])
    return ints, packed[:n, :N_FLOAT_COLS], packed[n, :3]


@njit(**_jit)
def rne_tau(packed, q, qd, qdd, tau):
    """Lean single-sample entry for the common call (no external wrench, torques only).

    Lengths are checked here (BAD_SHAPE sends the caller to the full path, which names the
    argument); the types by the dispatcher (see :mod:`nedyn.kernels.lean`)."""
    ints, floats, gravity = unpack(packed)
    n = ints.shape[0]
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or tau.shape[0] != n:
        return BAD_SHAPE
    ws = workspace(n)
    none = ws[2][0, :0, :]
    return rne_sample(ints, floats, gravity, q, qd, qdd, none, 0, ws, tau, none, 0)


@njit(**_inl)
def _rne_loads(packed, q, qd, qdd, tau, loads, loads_world):
    ints, floats, gravity = unpack(packed)
    n = ints.shape[0]
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or tau.shape[0] != n \
            or loads.shape[0] != n or loads.shape[1] != 6:
        return BAD_SHAPE
    ws = workspace(n)
    return rne_sample(ints, floats, gravity, q, qd, qdd, ws[2][0, :0, :], 0, ws, tau, loads, loads_world)


@njit(**_jit)
def rne_loads_world(packed, q, qd, qdd, tau, loads):
    """Lean single-sample torques and joint wrenches (n, 6) in world axes (no external wrench)."""
    return _rne_loads(packed, q, qd, qdd, tau, loads, 2)


@njit(**_jit)
def rne_loads_local(packed, q, qd, qdd, tau, loads):
    """Lean single-sample torques and joint wrenches (n, 6) in each joint's frame (no external wrench)."""
    return _rne_loads(packed, q, qd, qdd, tau, loads, 0)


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


@njit(**_jit)
def rne_range(ints, floats, gravity, q, qd, qdd, fext, opts, tau, loads, start, stop):
    """Samples start..stop-1 in one thread with one workspace; returns (status, first bad sample)."""
    ws = workspace(ints.shape[0])
    no_rows = ws[2][0, :0, :]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        ld = loads[s] if loads.shape[0] > 0 else no_rows
        status = rne_sample(ints, floats, gravity, q[s], qd[s], qdd[s], fe, opts & 1, ws, tau[s], ld, opts & 2)
        if status != OK:
            return status, s
    return OK, 0


@njit(parallel=True, **_jit)
def rne_batch(ints, floats, gravity, q, qd, qdd, fext, opts, tau, loads):
    """Batched entry point over samples (rows of q, qd, qdd, tau; fext and loads may have 0 rows).

    Returns (status, first bad sample index)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        status[c], where[c] = rne_range(ints, floats, gravity, q, qd, qdd, fext, opts, tau, loads,
                                        bounds[c], bounds[c + 1])
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0


@njit(**_jit)
def kinematics_range(ints, floats, q, qd, qdd, out, start, stop):
    """Samples start..stop-1 of :func:`kinematics_batch`; returns 1 if an input was not finite."""
    ws = workspace(ints.shape[0])
    rot_w, vecs = ws[1], ws[2]
    zero = (0.0, 0.0, 0.0)
    for s in range(start, stop):
        if check_inputs(q[s], qd[s], qdd[s], vecs[0, :0, :]) != OK:
            return 1
        forward_pass(ints, floats, zero, q[s], qd[s], qdd[s], ws)
        for i in range(ints.shape[0]):
            k = i + 1
            for r in range(3):
                for col in range(3):
                    out[s, i, 3 * r + col] = rot_w[k, r, col]
            acc_c = com_acc(floats, i, load(vecs[2], k), load(vecs[3], k), load(vecs[5], k))
            for r in range(3):
                out[s, i, 9 + r] = vecs[1, k, r]
                out[s, i, 12 + r] = vecs[2, k, r]
                out[s, i, 15 + r] = vecs[3, k, r]
                out[s, i, 18 + r] = vecs[4, k, r]
                out[s, i, 21 + r] = vecs[5, k, r]
                out[s, i, 24 + r] = acc_c[r]
    return 0


@njit(parallel=True, **_jit)
def kinematics_batch(ints, floats, q, qd, qdd, out):
    """Per-body kinematics without gravity: out[s, i] = (R_w (9), p_w, w, wd, v, a, a_c), local frame vectors.

    Returns the number of chunks that met a non-finite input."""
    bounds = chunks(q.shape[0])
    bad = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        bad[c] = kinematics_range(ints, floats, q, qd, qdd, out, bounds[c], bounds[c + 1])
    return bad.sum()


# Lean single-sample entry points: one signature each, type-checked by the dispatcher.
RNE_TAU = Lean(rne_tau, (1, 1, 1, 1))
LOADS_WORLD = Lean(rne_loads_world, (1, 1, 1, 1, 2))
LOADS_LOCAL = Lean(rne_loads_local, (1, 1, 1, 1, 2))
