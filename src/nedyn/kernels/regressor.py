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
"""

import numpy as np
from numba import njit, prange

from ..model import AXIS
from .rne import OK, check_inputs, chunks, forward_pass, workspace
from .vec3 import add_cross, add_matvec, cross, dot, matvec, scaled

_jit = dict(cache=True, nogil=True)
_U = AXIS.start

# (row, col) of the symmetric unit inertia of parameters 4..9: Ixx, Ixy, Iyy, Ixz, Iyz, Izz
_IDX = np.array([[0, 0], [0, 1], [1, 1], [0, 2], [1, 2], [2, 2]])


@njit(**_jit)
def regressor_workspace(n):
    """Scratch of one sample: the RNE workspace and the 10 unit wrenches being carried."""
    return workspace(n), np.zeros((10, 2, 3)), np.zeros((4, 3))


@njit(**_jit)
def _unit_wrenches(w, wd, a, out, tmp):
    """out[k] = (f, n) of body-frame unit parameter k, about the frame's origin."""
    for k in range(10):
        for r in range(3):
            out[k, 0, r] = 0.0
            out[k, 1, r] = 0.0
    scaled(1.0, a, out[0, 0])                       # mass: f = a
    for c in range(3):                              # first moments h = e_c
        e = tmp[0]
        scaled(0.0, e, e)
        e[c] = 1.0
        cross(w, e, tmp[1])
        cross(wd, e, out[1 + c, 0])
        add_cross(w, tmp[1], out[1 + c, 0])
        cross(e, a, out[1 + c, 1])
    for k in range(6):                              # inertia entries: n = E wd + w x (E w)
        r, c = _IDX[k, 0], _IDX[k, 1]
        e, ew = tmp[2], tmp[3]
        scaled(0.0, e, e)
        scaled(0.0, ew, ew)
        e[r] += wd[c]
        ew[r] += w[c]
        if r != c:
            e[c] += wd[r]
            ew[c] += w[r]
        scaled(1.0, e, out[4 + k, 1])
        add_cross(w, ew, out[4 + k, 1])


@njit(**_jit)
def regressor_sample(ints, floats, gravity, q, qd, qdd, rws, Y, friction):
    """Fill Y (n, 10 n [+ 2 n]) for one state; returns a status code as :func:`rne_sample`."""
    status = check_inputs(q, qd, qdd, q[:0])
    if status != OK:
        return status
    ws, units, tmp = rws
    forward_pass(ints, floats, -gravity, q, qd, qdd, ws)
    rot, vecs = ws[0], ws[2]
    p, w, wd, a = vecs[0], vecs[2], vecs[3], vecs[5]
    fr, nr = vecs[6], vecs[7]       # rows reused as the carried wrench (f, n) and R f
    n = ints.shape[0]
    for r in range(Y.shape[0]):
        for c in range(Y.shape[1]):
            Y[r, c] = 0.0
    for j in range(n):
        _unit_wrenches(w[j + 1], wd[j + 1], a[j + 1], units, tmp)
        for k in range(10):
            col = 10 * j + k
            f, m = fr[0], nr[0]
            scaled(1.0, units[k, 0], f)
            scaled(1.0, units[k, 1], m)
            i = j
            while i >= 0:
                u = floats[i, _U:_U + 3]
                Y[i, col] = dot(u, m) if ints[i, 1] == 0 else dot(u, f)
                # carry to the parent: f_p = R f ; n_p = R n + p x (R f)
                kk = i + 1
                matvec(rot[kk], f, fr[1])
                scaled(0.0, nr[1], nr[1])
                add_matvec(rot[kk], m, nr[1])
                add_cross(p[kk], fr[1], nr[1])
                scaled(1.0, fr[1], f)
                scaled(1.0, nr[1], m)
                i = ints[i, 0]
    if friction:
        for i in range(n):
            Y[i, 10 * n + i] = qd[i]
            Y[i, 11 * n + i] = np.sign(qd[i])
    return OK


@njit(parallel=True, **_jit)
def regressor_batch(ints, floats, gravity, q, qd, qdd, friction, Y):
    """Y[s] for every sample row s, parallel over chunks of samples.  Returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        rws = regressor_workspace(ints.shape[0])
        for s in range(bounds[c], bounds[c + 1]):
            st = regressor_sample(ints, floats, gravity, q[s], qd[s], qdd[s], rws, Y[s], friction)
            if st != OK:
                status[c], where[c] = st, s
                break
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0


@njit(**_jit)
def payload_gram(ints, floats, gravity, q, qd, qdd, link, G):
    """G = sum over samples of Y_l^T Y_l, Y_l the 10 columns of body ``link`` (serial: many small calls
    from an optimiser, where starting threads would cost more than the work).  Returns a status."""
    n = ints.shape[0]
    rws = regressor_workspace(n)
    Y = np.empty((n, 10 * n))
    G[:, :] = 0.0
    for s in range(q.shape[0]):
        st = regressor_sample(ints, floats, gravity, q[s], qd[s], qdd[s], rws, Y, False)
        if st != OK:
            return st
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
