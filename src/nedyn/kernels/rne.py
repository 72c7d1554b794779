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

The per-body steps (``joint_transform`` .. ``parent_share``) take and return tuples only and
are shared with the eight-lane batch kernel (:mod:`nedyn.kernels.rne_lanes`) and the mass
matrix and regressor kernels.  Entry points: ``*_single`` for one sample (1-D arrays; the
single-call fast path, :mod:`nedyn.kernels.lean`) and ``*_block`` for samples start..stop-1
of 2-D arrays (one chunk of the batch runner, :mod:`nedyn.kernels.runner`).

Scratch: one (WS_ROWS, n + 1, 3) array per sample or chunk, its rows named below; ``ws[row, k]`` is
the vector ``row`` of slot ``k``: slot 0 is the base, body ``i`` is slot ``i + 1``.  The base
slot is set once, when the workspace is made, and never written by the passes.
"""

import math

import numpy as np
from numba import njit

from nedyn.kernels.common import (
    BAD_SHAPE,
    HELPER,
    INLINE,
    JIT,
    NONFINITE,
    OK,
    PRISMATIC,
    REVOLUTE_X,
    REVOLUTE_Y,
    REVOLUTE_Z,
    body_inertial,
    gravity_of,
    joint_friction,
    joint_geometry,
    n_bodies,
    nonfinite,
    offsets,
    parent_of,
)
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.vec3 import load, load_mat, mm, mtv, mv, store, store_mat, vadd, vcross, vdot, vscale, vsub

# Rows of the scratch array (nedyn.kernels.common.offsets): origin in the parent's frame, origin in world,
# angular velocity and acceleration, origin velocity and acceleration (body axes), joint force and moment
# (body axes); then rotations as three rows each: parent <- body, world <- body.
P, P_W, W, WD, V, A, F, N, ROT, ROT_W, WS_ROWS = offsets(1, 1, 1, 1, 1, 1, 1, 1, 3, 3)


@njit(**HELPER)
def workspace(model):
    """Scratch for one sample (made once per call or chunk): (WS_ROWS, n + 1, 3), base slot filled:
    at rest, world pose the identity, and accelerating up at -g (gravity enters every body for free)."""
    ws = np.zeros((WS_ROWS, n_bodies(model) + 1, 3))
    g = gravity_of(model)
    for r in range(3):
        ws[ROT_W + r, 0, r] = 1.0
        ws[A, 0, r] = -g[r]
    return ws


# --- per-body steps: tuples in, tuples out -------------------------------------------------------
@njit(**HELPER)
def joint_transform(r0, p0, u, kind, q, c, s):
    """(R, p) of a joint at q (c = cos q, s = sin q): R = R0 Rj(q) rotates child to parent axes,
    p is the child's origin in the parent's frame."""
    if kind == PRISMATIC:      # slide along u
        return r0, vadd(p0, vscale(q, mv(r0, u)))
    (a0, a1, a2), (b0, b1, b2), (d0, d1, d2) = r0
    if kind == REVOLUTE_Z:     # about +z: columns 0 and 1 of R0 turn in their plane, column 2 stays
        return ((c * a0 + s * a1, c * a1 - s * a0, a2), (c * b0 + s * b1, c * b1 - s * b0, b2),
                (c * d0 + s * d1, c * d1 - s * d0, d2)), p0
    if kind == REVOLUTE_Y:     # about +y: columns 2 and 0 turn
        return ((c * a0 - s * a2, a1, c * a2 + s * a0), (c * b0 - s * b2, b1, c * b2 + s * b0),
                (c * d0 - s * d2, d1, c * d2 + s * d0)), p0
    if kind == REVOLUTE_X:     # about +x: columns 1 and 2 turn
        return ((a0, c * a1 + s * a2, c * a2 - s * a1), (b0, c * b1 + s * b2, c * b2 - s * b1),
                (d0, c * d1 + s * d2, c * d2 - s * d1)), p0
    ux, uy, uz = u
    t = 1.0 - c                # Rodrigues' rotation about a general unit axis u by q
    rj = ((t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy),
          (t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux),
          (t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c))
    return mm(r0, rj), p0


@njit(**HELPER)
def body_motion(r, p, u, prismatic, qd, qdd, wp, wdp, ap):
    """One forward step: (w_i, wd_i, a_i) of body i from its parent's (body frames).

    a_i = R^T (a_p + wd_p x p + w_p x (w_p x p)); then the joint adds
    revolute:  w += u qd,  wd += w x u qd + u qdd;   prismatic:  a += 2 w x u qd + u qdd."""
    ak = mtv(r, vadd(ap, vadd(vcross(wdp, p), vcross(wp, vcross(wp, p)))))
    wk, wdk = mtv(r, wp), mtv(r, wdp)
    u_qd = vscale(qd, u)
    if not prismatic:
        wk = vadd(wk, u_qd)
        wdk = vadd(wdk, vadd(vcross(wk, u_qd), vscale(qdd, u)))
    else:
        ak = vadd(ak, vadd(vscale(2.0, vcross(wk, u_qd)), vscale(qdd, u)))
    return wk, wdk, ak


@njit(**HELPER)
def com_acceleration(c, w, wd, a):
    """a + wd x c + w x (w x c): acceleration of a body's centre of mass (body frame)."""
    return vadd(a, vadd(vcross(wd, c), vcross(w, vcross(w, c))))


@njit(**HELPER)
def body_wrench(m, c, inertia, w, wd, a):
    """The wrench a body needs for its motion, about its origin: f = m a_c,  n = I_c wd + w x I_c w + c x f."""
    f = vscale(m, com_acceleration(c, w, wd, a))
    return f, vadd(mv(inertia, wd), vadd(vcross(w, mv(inertia, w)), vcross(c, f)))


@njit(**HELPER)
def joint_torque(u, prismatic, f, n, qd, qdd, friction):
    """tau_i = u . n_i (revolute) or u . f_i (prismatic), plus friction and armature
    (``friction`` = (viscous, Coulomb, armature))."""
    tau = vdot(u, f) if prismatic else vdot(u, n)
    viscous, coulomb, armature = friction
    return tau + viscous * qd + coulomb * np.sign(qd) + armature * qdd


@njit(**HELPER)
def parent_share(r, p, f, n):
    """What body i's wrench adds to its parent's, in parent axes: (R f, R n + p x R f)."""
    f_parent = mv(r, f)
    return f_parent, vadd(mv(r, n), vcross(p, f_parent))


# --- the two passes over the tree (these touch arrays: inlined) ----------------------------------
@njit(**INLINE)
def forward_pass(model, q, qd, qdd, ws, world, velocity):
    """Poses, angular velocity/acceleration and origin velocity/acceleration of every body into ``ws``.

    Rows P, W, WD, A and ROT always; ``world`` adds the world poses (P_W, ROT_W) and, with
    ``velocity``, the origins' linear velocities (V).  The base's slot is the workspace's.
    """
    p, p_w, w, wd, v, a = ws[P], ws[P_W], ws[W], ws[WD], ws[V], ws[A]
    rot, rot_w = ws[ROT:ROT + 3], ws[ROT_W:ROT_W + 3]
    for i in range(n_bodies(model)):
        k, kp = i + 1, parent_of(model, i) + 1
        r0, p0, u, kind = joint_geometry(model, i)
        r, pk = joint_transform(r0, p0, u, kind, q[i], math.cos(q[i]), math.sin(q[i]))
        prismatic = kind == PRISMATIC
        wk, wdk, ak = body_motion(r, pk, u, prismatic, qd[i], qdd[i], load(w, kp), load(wd, kp), load(a, kp))
        store_mat(rot, k, r)
        store(p, k, pk)
        if world:               # world pose
            rwp = load_mat(rot_w, kp)
            store_mat(rot_w, k, mm(rwp, r))
            store(p_w, k, vadd(load(p_w, kp), mv(rwp, pk)))
            if velocity:        # v_i = R^T (v_p + w_p x p) (+ u qd, prismatic)
                vk = mtv(r, vadd(load(v, kp), vcross(load(w, kp), pk)))
                store(v, k, vadd(vk, vscale(qd[i], u)) if prismatic else vk)
        store(w, k, wk)
        store(wd, k, wdk)
        store(a, k, ak)


@njit(**INLINE)
def body_wrenches(model, ws):
    """Rows F and N of ``ws``: the wrench each body needs for its own motion, about its origin (body axes)."""
    w, wd, a, f, nm = ws[W], ws[WD], ws[A], ws[F], ws[N]
    for i in range(n_bodies(model)):
        m, c, inertia = body_inertial(model, i)
        fk, nk = body_wrench(m, c, inertia, load(w, i + 1), load(wd, i + 1), load(a, i + 1))
        store(f, i + 1, fk)
        store(nm, i + 1, nk)


@njit(**INLINE)
def external_wrenches(model, fext, fext_world, ws):
    """Take the environment's wrench on each body (``fext`` (n, 6): force, moment about the body origin;
    world axes when ``fext_world``, which needs the world poses in ``ws``) off rows F and N."""
    f, nm, rot_w = ws[F], ws[N], ws[ROT_W:ROT_W + 3]
    for i in range(n_bodies(model)):
        fe, ne = (fext[i, 0], fext[i, 1], fext[i, 2]), (fext[i, 3], fext[i, 4], fext[i, 5])
        if fext_world:
            rw = load_mat(rot_w, i + 1)
            fe, ne = mtv(rw, fe), mtv(rw, ne)
        store(f, i + 1, vsub(load(f, i + 1), fe))
        store(nm, i + 1, vsub(load(nm, i + 1), ne))


@njit(**INLINE)
def backward_pass(model, qd, qdd, ws, tau):
    """Tips to base: each body's wrench (rows F, N) becomes the joint wrench f_i, n_i (about joint i's
    origin, joint i's frame) by adding what its children pass on; tau_i its projection on the axis."""
    p, f, nm, rot = ws[P], ws[F], ws[N], ws[ROT:ROT + 3]
    for i in range(n_bodies(model) - 1, -1, -1):
        k, kp = i + 1, parent_of(model, i) + 1
        fk, nk = load(f, k), load(nm, k)
        _, _, u, kind = joint_geometry(model, i)
        tau[i] = joint_torque(u, kind == PRISMATIC, fk, nk, qd[i], qdd[i], joint_friction(model, i))
        if kp > 0:      # the parent carries this body
            f_add, n_add = parent_share(load_mat(rot, k), load(p, k), fk, nk)
            store(f, kp, vadd(load(f, kp), f_add))
            store(nm, kp, vadd(load(nm, kp), n_add))


@njit(**HELPER)
def finite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@njit(**INLINE)
def rne_sample(model, q, qd, qdd, fext, fext_world, ws, tau, loads, loads_world):
    """One state: tau (n,) and, when ``loads`` has rows, the joint wrenches (n, 6) = (force, moment);
    ``fext`` (n, 6) or 0 rows.

    Returns NONFINITE when a torque is not finite.  IEEE arithmetic carries a NaN or an infinity
    in any input into some torque (even 0 * NaN is NaN), so checking the n outputs catches every
    non-finite input at a third of the cost of checking the inputs, and overflow as well; the
    caller then names the offending argument."""
    forward_pass(model, q, qd, qdd, ws, fext_world or loads_world, False)
    body_wrenches(model, ws)
    if fext.shape[0] > 0:
        external_wrenches(model, fext, fext_world, ws)
    backward_pass(model, qd, qdd, ws, tau)
    if not finite(tau):
        return NONFINITE
    if loads.shape[0] > 0:
        f, nm, rot_w = ws[F], ws[N], ws[ROT_W:ROT_W + 3]
        for i in range(n_bodies(model)):
            fk, nk = load(f, i + 1), load(nm, i + 1)
            if loads_world:
                rw = load_mat(rot_w, i + 1)
                fk, nk = mv(rw, fk), mv(rw, nk)
            for r in range(3):
                loads[i, r] = fk[r]
                loads[i, 3 + r] = nk[r]
    return OK


@njit(**JIT)
def tau_single(model, q, qd, qdd, tau):
    """Torques of one state (no external wrench): the common single call.  BAD_SHAPE for wrong lengths
    (the caller's full path then names the argument); NONFINITE as :func:`rne_sample`."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or tau.shape[0] != n:
        return BAD_SHAPE
    ws = workspace(model)
    forward_pass(model, q, qd, qdd, ws, False, False)
    body_wrenches(model, ws)
    backward_pass(model, qd, qdd, ws, tau)
    return OK if finite(tau) else NONFINITE


@njit(**JIT)
def loads_single(model, q, qd, qdd, tau, loads, loads_world):
    """Torques and joint wrenches (n, 6) of one state (no external wrench), world or joint axes."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or tau.shape[0] != n \
            or loads.shape[0] != n or loads.shape[1] != 6:
        return BAD_SHAPE
    ws = workspace(model)
    return rne_sample(model, q, qd, qdd, ws[0, :0, :], False, ws, tau, loads, loads_world)


@njit(**JIT)
def rne_block(model, q, qd, qdd, fext, tau, loads, loads_world, fext_world, start, stop):
    """Torques and joint wrenches of samples start..stop-1 (rows of q, qd, qdd, tau, loads; fext may have
    0 rows) with one workspace; returns (status, first bad sample)."""
    ws = workspace(model)
    no_rows = ws[0, :0, :]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        ld = loads[s] if loads.shape[0] > 0 else no_rows
        if rne_sample(model, q[s], qd[s], qdd[s], fe, fext_world, ws, tau[s], ld, loads_world) != OK:
            return NONFINITE, s
    return OK, 0


@njit(**JIT)
def kinematics_block(model, q, qd, qdd, out, start, stop):
    """Per-body kinematics without gravity, samples start..stop-1: out[s, i] = (R_w (9), p_w, w, wd, v, a, a_c),
    body-frame vectors.  Returns (status, first bad sample)."""
    ws = workspace(model)
    for r in range(3):
        ws[A, 0, r] = 0.0           # kinematics only: the base does not accelerate
    for s in range(start, stop):
        if nonfinite(q[s]) or nonfinite(qd[s]) or nonfinite(qdd[s]):
            return NONFINITE, s
        forward_pass(model, q[s], qd[s], qdd[s], ws, True, True)
        for i in range(n_bodies(model)):
            k = i + 1
            _, c, _ = body_inertial(model, i)
            acc_c = com_acceleration(c, load(ws[W], k), load(ws[WD], k), load(ws[A], k))
            for r in range(3):
                for col in range(3):
                    out[s, i, 3 * r + col] = ws[ROT_W + r, k, col]
                for slot, row in enumerate((P_W, W, WD, V, A)):
                    out[s, i, 9 + 3 * slot + r] = ws[row, k, r]
                out[s, i, 24 + r] = acc_c[r]
    return OK, 0


# The specs of this module's entry points (nedyn.kernels.spec): what the dynamics layer calls them with.
STATES = ("q", "qd", "qdd")
TORQUE_OVERFLOW = "inverse dynamics overflowed to a non-finite torque"
LOADS_EXT = KernelSpec(None, rne_block, STATES, (("n",), ("n", 6)), (("world", "boolean"),), TORQUE_OVERFLOW,
                       wrenches=True)
KINEMATICS = KernelSpec(None, kinematics_block, STATES, (("n", 27),), overflow="link kinematics")
