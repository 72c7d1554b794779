"""Batched inverse dynamics, eight samples abreast: torques and joint wrenches.

The same per-body steps as :mod:`nedyn.kernels.rne` (``joint_transform``, ``body_motion``,
``body_wrench``, ``joint_torque``, ``parent_share``), applied to a block of ``LANES`` samples
at a time: the workspace is one (slot, row, lane) array, its rows named below, and the innermost
loop runs over the lanes, so consecutive samples sit side by side in memory.  Each body's lane
loop is compiled apart for the two commonest joint kinds (revolute about +z and +y: the kind is
a constant at those call sites, so their loop has no branch; measured 27 % faster than one loop
for every kind) and once more for the rest.  The sines and cosines are taken first, in their own loop.

Blocks share the pass (``lanes_pass``): torques (the common batch), torques and joint wrenches
(``joint_loads`` without external wrenches) here, and the workspace envelope's reduction of the
wrenches to their K worst bearing loads in :mod:`nedyn.kernels.worst_loads`.
"""

import math

import numpy as np
from numba import njit

from nedyn.kernels.common import (
    HELPER,
    INLINE,
    JIT,
    NONFINITE,
    OK,
    PRISMATIC,
    REVOLUTE_Y,
    REVOLUTE_Z,
    body_inertial,
    gravity_of,
    joint_friction,
    joint_geometry,
    joint_kind,
    n_bodies,
    offsets,
    parent_of,
)
from nedyn.kernels.rne import (
    STATES,
    TORQUE_OVERFLOW,
    body_motion,
    body_wrench,
    joint_torque,
    joint_transform,
    loads_single,
    parent_share,
    tau_single,
)
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.vec3 import mm, mv, vadd

LANES = 8          # samples abreast in one block of this kernel
# Rows of the lane workspace (n + 1, LANE_ROWS, LANES) (nedyn.kernels.common.offsets), per slot k (0 the base,
# body i at i + 1) and lane: rotation parent <- body (9, row-major), origin in the parent, angular velocity
# and acceleration, origin acceleration, the body's wrench (force, moment; after the backward pass the joint
# wrench), joint i's q, qd, qdd, cos q, sin q (the torque overwrites q: TAU), world <- body (9, loads only).
ROT, POS, W, WD, A, F, NM, Q, QD, QDD, COS, SIN, ROT_W, LANE_ROWS = offsets(9, 3, 3, 3, 3, 3, 3, 1, 1, 1, 1, 1, 9)
TAU = Q


@njit(**INLINE)
def lane_vector(ws, row, k, lane):
    """The 3-vector in rows row..row+2 of slot k, one lane."""
    return (ws[k, row, lane], ws[k, row + 1, lane], ws[k, row + 2, lane])


@njit(**INLINE)
def _put(ws, row, k, lane, v):
    ws[k, row, lane] = v[0]
    ws[k, row + 1, lane] = v[1]
    ws[k, row + 2, lane] = v[2]


@njit(**INLINE)
def _get_mat(ws, row, k, lane):
    """The 3x3 matrix in rows row..row+8 of slot k (row-major), one lane."""
    return (lane_vector(ws, row, k, lane), lane_vector(ws, row + 3, k, lane), lane_vector(ws, row + 6, k, lane))


@njit(**INLINE)
def _put_mat(ws, row, k, lane, m):
    for r in range(3):
        _put(ws, row + 3 * r, k, lane, m[r])


@njit(**HELPER)
def lanes_workspace(model):
    """The lane workspace (n + 1, LANE_ROWS, LANES), the base's acceleration -g in every lane."""
    ws = np.zeros((n_bodies(model) + 1, LANE_ROWS, LANES))
    g = gravity_of(model)
    for lane in range(LANES):
        _put(ws, A, 0, lane, (-g[0], -g[1], -g[2]))     # the base accelerates up at -g: gravity for free
    return ws


@njit(**HELPER)
def _forward_lanes(kind, i, k, kp, model, ws):
    """Body i's forward step and the wrench it needs, in every lane; ``kind`` is a constant."""
    r0, p0, u, _ = joint_geometry(model, i)
    prismatic = kind == PRISMATIC
    m, c, inertia = body_inertial(model, i)
    for lane in range(LANES):
        r, pk = joint_transform(r0, p0, u, kind, ws[k, Q, lane], ws[k, COS, lane], ws[k, SIN, lane])
        wk, wdk, ak = body_motion(r, pk, u, prismatic, ws[k, QD, lane], ws[k, QDD, lane],
                                  lane_vector(ws, W, kp, lane), lane_vector(ws, WD, kp, lane),
                                  lane_vector(ws, A, kp, lane))
        fk, nk = body_wrench(m, c, inertia, wk, wdk, ak)
        _put_mat(ws, ROT, k, lane, r)
        _put(ws, POS, k, lane, pk)
        _put(ws, W, k, lane, wk)
        _put(ws, WD, k, lane, wdk)
        _put(ws, A, k, lane, ak)
        _put(ws, F, k, lane, fk)
        _put(ws, NM, k, lane, nk)


@njit(**HELPER)
def _backward_lanes(prismatic, i, k, kp, model, ws):
    """Joint i's torque in every lane, and body i's wrench onto its parent's; ``prismatic`` is a constant."""
    _, _, u, _ = joint_geometry(model, i)
    friction = joint_friction(model, i)
    for lane in range(LANES):
        fk, nk = lane_vector(ws, F, k, lane), lane_vector(ws, NM, k, lane)
        ws[k, TAU, lane] = joint_torque(u, prismatic, fk, nk, ws[k, QD, lane], ws[k, QDD, lane], friction)
        if kp > 0:
            f_add, n_add = parent_share(_get_mat(ws, ROT, k, lane), lane_vector(ws, POS, k, lane), fk, nk)
            _put(ws, F, kp, lane, vadd(lane_vector(ws, F, kp, lane), f_add))
            _put(ws, NM, kp, lane, vadd(lane_vector(ws, NM, kp, lane), n_add))


@njit(**INLINE)
def lanes_pass(model, q, qd, qdd, first, stop, ws):
    """The recursion for samples first..first+LANES-1 (a short last block repeats sample stop-1): afterwards
    rows F, NM hold every joint's wrench in its own frame and row TAU the torques, per lane."""
    n = n_bodies(model)
    for i in range(n):
        k = i + 1
        for lane in range(LANES):
            s = min(first + lane, stop - 1)
            ws[k, Q, lane], ws[k, QD, lane], ws[k, QDD, lane] = q[s, i], qd[s, i], qdd[s, i]
            ws[k, COS, lane], ws[k, SIN, lane] = math.cos(q[s, i]), math.sin(q[s, i])
    for i in range(n):                  # forward: velocities and accelerations, then each body's wrench
        k, kp, kind = i + 1, parent_of(model, i) + 1, joint_kind(model, i)
        if kind == REVOLUTE_Z:          # the common kinds get a lane loop of their own, without branches
            _forward_lanes(REVOLUTE_Z, i, k, kp, model, ws)
        elif kind == REVOLUTE_Y:
            _forward_lanes(REVOLUTE_Y, i, k, kp, model, ws)
        else:
            _forward_lanes(kind, i, k, kp, model, ws)
    for i in range(n - 1, -1, -1):      # backward: torques, and each body's wrench onto its parent
        k, kp = i + 1, parent_of(model, i) + 1
        _backward_lanes(joint_kind(model, i) == PRISMATIC, i, k, kp, model, ws)


@njit(**INLINE)
def bad_lane(ws, n, first, stop):
    """The first sample of the block whose torques are not finite, or -1."""
    for lane in range(min(LANES, stop - first)):
        for i in range(n):
            if not math.isfinite(ws[i + 1, TAU, lane]):
                return first + lane
    return -1


@njit(**JIT)
def tau_lanes_block(model, q, qd, qdd, tau, start, stop):
    """Torques of samples start..stop-1, LANES at a time; returns (status, first bad sample)."""
    n = n_bodies(model)
    ws = lanes_workspace(model)
    for first in range(start, stop, LANES):
        lanes_pass(model, q, qd, qdd, first, stop, ws)
        bad = bad_lane(ws, n, first, stop)
        if bad >= 0:
            return NONFINITE, bad
        for lane in range(min(LANES, stop - first)):
            for i in range(n):
                tau[first + lane, i] = ws[i + 1, TAU, lane]
    return OK, 0


@njit(**HELPER)
def _world_rotations(model, ws):
    """Rows ROT_W: world <- body k in every lane, from the parent <- child rotations of the pass."""
    for lane in range(LANES):
        _put_mat(ws, ROT_W, 0, lane, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
    for i in range(n_bodies(model)):
        k, kp = i + 1, parent_of(model, i) + 1
        for lane in range(LANES):
            _put_mat(ws, ROT_W, k, lane, mm(_get_mat(ws, ROT_W, kp, lane), _get_mat(ws, ROT, k, lane)))


@njit(**JIT)
def loads_lanes_block(model, q, qd, qdd, tau, loads, loads_world, start, stop):
    """Torques and joint wrenches (N, n, 6) of samples start..stop-1, in each joint's frame or in world axes."""
    n = n_bodies(model)
    ws = lanes_workspace(model)
    for first in range(start, stop, LANES):
        lanes_pass(model, q, qd, qdd, first, stop, ws)
        bad = bad_lane(ws, n, first, stop)
        if bad >= 0:
            return NONFINITE, bad
        if loads_world:
            _world_rotations(model, ws)
        for lane in range(min(LANES, stop - first)):
            s = first + lane
            for i in range(n):
                fk, nk = lane_vector(ws, F, i + 1, lane), lane_vector(ws, NM, i + 1, lane)
                if loads_world:
                    rw = _get_mat(ws, ROT_W, i + 1, lane)
                    fk, nk = mv(rw, fk), mv(rw, nk)
                tau[s, i] = ws[i + 1, TAU, lane]
                for r in range(3):
                    loads[s, i, r] = fk[r]
                    loads[s, i, 3 + r] = nk[r]
    return OK, 0


# The specs of the entry points (nedyn.kernels.spec): single samples by the scalar passes of rne.py,
# batches eight samples abreast here.
TORQUES = KernelSpec(tau_single, tau_lanes_block, STATES, (("n",),), overflow=TORQUE_OVERFLOW,
                     output_names=("tau",), program="inverse_dynamics", summary="joint torques (N m, N)",
                     checked="tau")
LOADS = KernelSpec(loads_single, loads_lanes_block, STATES, (("n",), ("n", 6)), (("world", "boolean"),),
                   TORQUE_OVERFLOW, output_names=("tau", "loads"), program="joint_loads",
                   summary="joint torques and joint wrenches (force, moment about the joint origin)", checked="tau")
