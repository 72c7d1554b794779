"""Batched inverse dynamics, eight samples abreast.

The same per-body steps as :mod:`nedyn.kernels.rne` (``joint_motion_cs``, ``body_motion``,
``body_wrench``, ``joint_torque``, ``parent_share``), applied to a block of ``LANES`` samples
at a time: each per-body quantity is stored as ``(body, component, lane)``, and the innermost
loop runs over the lanes, so consecutive samples sit side by side in memory and the compiler
emits SIMD instructions for them.  The sines and cosines are taken first, in their own loop,
because library calls would stop that vectorisation.  Used for the common batch (torques
only, no external wrenches); the per-sample kernel serves the rest.
"""

import math

import numpy as np
from numba import njit, prange

from .rne import (BAD_RESULT, OK, _jit, _inl, body_motion, body_wrench, chunks, joint_motion_cs, joint_torque,
                  parent_share)
from .vec3 import vadd

LANES = 8


@njit(**_inl)
def _get(arr, k, lane):
    return (arr[k, 0, lane], arr[k, 1, lane], arr[k, 2, lane])


@njit(**_inl)
def _put(arr, k, lane, v):
    arr[k, 0, lane] = v[0]
    arr[k, 1, lane] = v[1]
    arr[k, 2, lane] = v[2]


@njit(**_inl)
def _get_mat(arr, k, lane):
    return ((arr[k, 0, lane], arr[k, 1, lane], arr[k, 2, lane]), (arr[k, 3, lane], arr[k, 4, lane], arr[k, 5, lane]),
            (arr[k, 6, lane], arr[k, 7, lane], arr[k, 8, lane]))


@njit(**_inl)
def _put_mat(arr, k, lane, m):
    for r in range(3):
        for c in range(3):
            arr[k, 3 * r + c, lane] = m[r][c]


@njit(**_jit)
def rne_lanes_range(ints, floats, gravity, q, qd, qdd, tau, start, stop):
    """Torques of samples start..stop-1, LANES at a time; returns (status, first bad sample)."""
    n = ints.shape[0]
    rot, pos = np.zeros((n + 1, 9, LANES)), np.zeros((n + 1, 3, LANES))
    w, wd, a = np.zeros((n + 1, 3, LANES)), np.zeros((n + 1, 3, LANES)), np.zeros((n + 1, 3, LANES))
    f, nm = np.zeros((n + 1, 3, LANES)), np.zeros((n + 1, 3, LANES))
    state = np.zeros((n, 5, LANES))      # q, qd, qdd, cos q, sin q; then tau in row 0
    for lane in range(LANES):
        for r in range(3):
            a[0, r, lane] = -gravity[r]     # the base accelerates up at -g: gravity for free
    for first in range(start, stop, LANES):
        for i in range(n):
            for lane in range(LANES):
                s = min(first + lane, stop - 1)     # a short last block repeats its last sample
                state[i, 0, lane], state[i, 1, lane], state[i, 2, lane] = q[s, i], qd[s, i], qdd[s, i]
                state[i, 3, lane], state[i, 4, lane] = math.cos(q[s, i]), math.sin(q[s, i])
        for i in range(n):                  # forward: velocities and accelerations, then each body's wrench
            k, kp, jtype = i + 1, ints[i, 0] + 1, ints[i, 1]
            for lane in range(LANES):
                r, pk = joint_motion_cs(floats, jtype, i, state[i, 0, lane], state[i, 3, lane], state[i, 4, lane])
                wk, wdk, ak = body_motion(floats, jtype, i, r, pk, state[i, 1, lane], state[i, 2, lane],
                                          _get(w, kp, lane), _get(wd, kp, lane), _get(a, kp, lane))
                fk, nk = body_wrench(floats, i, wk, wdk, ak)
                _put_mat(rot, k, lane, r)
                _put(pos, k, lane, pk)
                _put(w, k, lane, wk)
                _put(wd, k, lane, wdk)
                _put(a, k, lane, ak)
                _put(f, k, lane, fk)
                _put(nm, k, lane, nk)
        for i in range(n - 1, -1, -1):      # backward: torques, and each body's wrench onto its parent
            k, kp = i + 1, ints[i, 0] + 1
            for lane in range(LANES):
                fk, nk = _get(f, k, lane), _get(nm, k, lane)
                tau_i = joint_torque(floats, ints[i, 1], i, fk, nk, state[i, 1, lane], state[i, 2, lane])
                if kp > 0:
                    f_add, n_add = parent_share(_get_mat(rot, k, lane), _get(pos, k, lane), fk, nk)
                    _put(f, kp, lane, vadd(_get(f, kp, lane), f_add))
                    _put(nm, kp, lane, vadd(_get(nm, kp, lane), n_add))
                state[i, 0, lane] = tau_i
        for lane in range(min(LANES, stop - first)):
            for i in range(n):
                if not math.isfinite(state[i, 0, lane]):
                    return BAD_RESULT, first + lane
                tau[first + lane, i] = state[i, 0, lane]
    return OK, 0


@njit(parallel=True, **_jit)
def rne_lanes_batch(ints, floats, gravity, q, qd, qdd, tau):
    """Batched torques (rows of q, qd, qdd, tau), parallel over chunks; returns (status, first bad sample)."""
    bounds = chunks(q.shape[0])
    status = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    where = np.zeros(bounds.shape[0] - 1, dtype=np.int64)
    for c in prange(bounds.shape[0] - 1):
        status[c], where[c] = rne_lanes_range(ints, floats, gravity, q, qd, qdd, tau, bounds[c], bounds[c + 1])
    for c in range(status.shape[0]):
        if status[c] != OK:
            return status[c], where[c]
    return OK, 0
