"""Joint torque regressor Y(q, qd, qdd) with tau = Y pi (numba kernels).

The wrench that body ``j`` needs for its own motion, about its frame's origin and in its
own frame, is linear in its ten inertial parameters
pi_j = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] (inertia about the body
frame's origin, Pinocchio's order):

    f = m a + wd x h + w x (w x h)                 (h = m c)
    n = I_O wd + w x (I_O w) + h x a

with ``a`` the origin's acceleration (gravity included through the base acceleration
``-g``), ``w``, ``wd`` the angular velocity and acceleration, all from the Newton-Euler
forward pass (:func:`nedyn.kernels.rne.forward_pass`).  Each of the ten unit parameters
gives one such wrench; the backward loop carries it from body ``j`` through every joint
on the way to the base (f_p = R f, n_p = R n + p x R f) and projects it on each joint's
axis, exactly as the RNE backward pass does for the summed wrenches.

The payload sensitivity is that walk for one body, keeping the wrenches: a payload fixed to
body ``b`` adds to every joint that carries b a wrench linear in its ten parameters, so the
joint loads per unit parameter (``sens (n, 6, 10)``: force, moment about joint i's origin) and
the torques per unit parameter (``dtau (n, 10)``, b's columns of Y) are exact derivatives:
loads(robot with payload pi on b) = loads(robot) + sens pi, for any pi.
"""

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
    joint_geometry,
    n_bodies,
    nonfinite,
    parent_of,
)
from nedyn.kernels.rne import ROT, ROT_W, WD, A, P, W, forward_pass, parent_share, workspace
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.vec3 import load, load_mat, mv, vadd, vcross, vdot

# (row, col) of the symmetric unit inertia of parameters 4..9: Ixx, Ixy, Iyy, Ixz, Iyz, Izz
_IDX = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))


@njit(**HELPER)
def _unit(c):
    return (1.0 if c == 0 else 0.0, 1.0 if c == 1 else 0.0, 1.0 if c == 2 else 0.0)


@njit(**HELPER)
def _sym_unit_times(r, c, v):
    """E v for the symmetric unit matrix E with ones at (r, c) and (c, r)."""
    out0 = (v[c] if r == 0 else 0.0) + (v[r] if c == 0 and r != c else 0.0)
    out1 = (v[c] if r == 1 else 0.0) + (v[r] if c == 1 and r != c else 0.0)
    out2 = (v[c] if r == 2 else 0.0) + (v[r] if c == 2 and r != c else 0.0)
    return (out0, out1, out2)


@njit(**HELPER)
def unit_wrench(k, w, wd, a):
    """(f, n) of body-frame unit parameter k (Pinocchio's order), about the frame's origin.

    k = 0, mass: f = a.  k = 1..3, first moment h = e: f = wd x e + w x (w x e), n = e x a.
    k = 4..9, inertia entry E: n = E wd + w x (E w)."""
    zero = (0.0, 0.0, 0.0)
    if k == 0:
        return a, zero
    if k < 4:
        e = _unit(k - 1)
        return vadd(vcross(wd, e), vcross(w, vcross(w, e))), vcross(e, a)
    r, c = _IDX[k - 4]
    return zero, vadd(_sym_unit_times(r, c, wd), vcross(w, _sym_unit_times(r, c, w)))


@njit(**INLINE)
def regressor_sample(model, q, qd, qdd, ws, Y, friction):
    """Fill Y (n, 10 n [+ 2 n]) for one state; NONFINITE for a non-finite input."""
    if nonfinite(q) or nonfinite(qd) or nonfinite(qdd):
        return NONFINITE
    forward_pass(model, q, qd, qdd, ws, False, False)
    p, w, wd, a, rot = ws[P], ws[W], ws[WD], ws[A], ws[ROT:ROT + 3]
    n = n_bodies(model)
    Y[:, :] = 0.0
    for j in range(n):
        wj, wdj, aj = load(w, j + 1), load(wd, j + 1), load(a, j + 1)
        for k in range(10):
            f, m = unit_wrench(k, wj, wdj, aj)
            i = j
            while True:     # through joint j and every joint that carries body j
                _, _, u, kind = joint_geometry(model, i)
                Y[i, 10 * j + k] = vdot(u, f) if kind == PRISMATIC else vdot(u, m)
                parent = parent_of(model, i)
                if parent < 0:
                    break
                f, m = parent_share(load_mat(rot, i + 1), load(p, i + 1), f, m)
                i = parent
    if friction:
        for i in range(n):
            Y[i, 10 * n + i] = qd[i]
            Y[i, 11 * n + i] = np.sign(qd[i])
    return OK


@njit(**JIT)
def regressor_single(model, q, qd, qdd, Y, friction):
    """Y (n, 10 n [+ 2 n]) of one state; a status code (BAD_SHAPE for wrong lengths)."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or Y.shape[0] != n \
            or Y.shape[1] != (12 if friction else 10) * n:
        return BAD_SHAPE
    return regressor_sample(model, q, qd, qdd, workspace(model), Y, friction)


@njit(**JIT)
def regressor_block(model, q, qd, qdd, Y, friction, start, stop):
    """Y[s] for samples start..stop-1 with one workspace; returns (status, first bad sample)."""
    ws = workspace(model)
    for s in range(start, stop):
        if regressor_sample(model, q[s], qd[s], qdd[s], ws, Y[s], friction) != OK:
            return NONFINITE, s
    return OK, 0


@njit(**JIT)
def payload_gram(model, q, qd, qdd, link, G):
    """G = sum over samples of Y_l^T Y_l, Y_l the 10 columns of body ``link`` (serial: many small calls
    from an optimiser, where handing work to threads would cost more than the work).  Returns a status."""
    n = n_bodies(model)
    ws = workspace(model)
    Y = np.empty((n, 10 * n))
    G[:, :] = 0.0
    for s in range(q.shape[0]):
        if regressor_sample(model, q[s], qd[s], qdd[s], ws, Y, False) != OK:
            return NONFINITE
        for a in range(10):
            for b in range(a, 10):
                acc = 0.0
                for r in range(n):
                    acc += Y[r, 10 * link + a] * Y[r, 10 * link + b]
                G[a, b] += acc
    for a in range(10):
        for b in range(a):
            G[a, b] = G[b, a]
    return OK


@njit(**INLINE)
def sensitivity_sample(model, q, qd, qdd, ws, sens, dtau, body, world):
    """sens (n, 6, 10) and dtau (n, 10) of one state for parameters of body ``body`` (about its origin,
    its axes); the loads in world axes or joint i's own.  NONFINITE for a non-finite result."""
    forward_pass(model, q, qd, qdd, ws, world, False)
    p, w, wd, a, rot, rot_w = ws[P], ws[W], ws[WD], ws[A], ws[ROT:ROT + 3], ws[ROT_W:ROT_W + 3]
    flat_sens, flat_tau = sens.reshape(sens.size), dtau.reshape(dtau.size)
    flat_sens[:] = 0.0      # joints that do not carry the body keep zeros
    flat_tau[:] = 0.0
    wb, wdb, ab = load(w, body + 1), load(wd, body + 1), load(a, body + 1)
    for par in range(10):
        f, m = unit_wrench(par, wb, wdb, ab)
        i = body
        while True:     # through the body's joint and every joint that carries it
            _, _, u, kind = joint_geometry(model, i)
            dtau[i, par] = vdot(u, f) if kind == PRISMATIC else vdot(u, m)
            fo, mo = f, m
            if world:
                rw = load_mat(rot_w, i + 1)
                fo, mo = mv(rw, f), mv(rw, m)
            for c in range(3):
                sens[i, c, par] = fo[c]
                sens[i, 3 + c, par] = mo[c]
            parent = parent_of(model, i)
            if parent < 0:
                break
            f, m = parent_share(load_mat(rot, i + 1), load(p, i + 1), f, m)
            i = parent
    return NONFINITE if nonfinite(flat_sens) else OK


@njit(**JIT)
def sensitivity_single(model, q, qd, qdd, sens, dtau, body, world):
    """The payload sensitivity of one state; BAD_SHAPE for wrong lengths or a body out of range."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or sens.shape[0] != n or dtau.shape[0] != n \
            or body < 0 or body >= n:
        return BAD_SHAPE
    return sensitivity_sample(model, q, qd, qdd, workspace(model), sens, dtau, body, world)


@njit(**JIT)
def sensitivity_block(model, q, qd, qdd, sens, dtau, body, world, start, stop):
    """The payload sensitivity of samples start..stop-1; returns (status, first bad sample)."""
    ws = workspace(model)
    for s in range(start, stop):
        if sensitivity_sample(model, q[s], qd[s], qdd[s], ws, sens[s], dtau[s], body, world) != OK:
            return NONFINITE, s
    return OK, 0


# The specs of the entry points (nedyn.kernels.spec): ten columns per body, two more per joint with friction.
REGRESSOR = KernelSpec(regressor_single, regressor_block, ("q", "qd", "qdd"),
                       (("n", lambda n, friction: (12 if friction else 10) * n),), (("friction", "boolean"),),
                       overflow="regressor")
PAYLOAD_SENSITIVITY = KernelSpec(sensitivity_single, sensitivity_block, ("q", "qd", "qdd"), (("n", 6, 10), ("n", 10)),
                                 (("body", "int64"), ("world", "boolean")), overflow="payload sensitivity")
