"""Derivatives of inverse and forward dynamics (numba entry points).

Inverse dynamics: one pass of :mod:`nedyn.kernels.passes` and :func:`nedyn.kernels.columns.tau_columns` gives tau and
dtau/dq, dtau/dqd, M = dtau/dqdd (Carpentier and Mansard's RNEA derivatives, world frame).

Forward dynamics, by dqdd/dx = -M^-1 dtau/dx at qdd = FD(q, qd, tau): dtau/dqd and M do not
depend on qdd, so the first column pass at qdd = 0 gives them with the bias b (friction and
external wrenches included); M = L^T L by the tree's factor (:func:`nedyn.kernels.crba.ltl_factor`,
which also reports a singular M), M^-1 = L^-1 L^-T, qdd = M^-1 (tau - b); the accelerations and
forces are then redone at that qdd (the kinematics and inertias are kept) for dtau/dq, and the
two products with M^-1 finish.  The two stages run in one loop so that the inlined passes are
compiled once.

Outputs: ``out`` (3, n, n) = (dtau/dq, dtau/dqd, M) or (dqdd/dq, dqdd/dqd, M^-1), and ``tau``
or ``qdd`` (n,).  Status codes of :mod:`nedyn.kernels.common`.
"""

import numpy as np
from numba import njit

from nedyn.kernels.columns import tau_columns
from nedyn.kernels.common import BAD_SHAPE, HELPER, INLINE, JIT, NO, NONFINITE, OK, YES, n_bodies, offsets
from nedyn.kernels.crba import ltl_factor
from nedyn.kernels.passes import (
    ALL_ROWS,
    FF,
    FN,
    FORCE_ROWS,
    MASS,
    acceleration_pass,
    composite_pass,
    kinematics_pass,
    workspace,
)
from nedyn.kernels.rne import finite
from nedyn.kernels.spec import KernelSpec


@njit(**INLINE)
def id_derivatives_sample(model, q, qd, qdd, fext, fext_world, ws, tau, out):
    """tau and (dtau/dq, dtau/dqd, M) of one state (``fext`` (n, 6) or 0 rows); NONFINITE for a non-finite
    result (IEEE arithmetic carries a non-finite input into one)."""
    drift = fext_world and fext.shape[0] > 0
    kinematics_pass(model, q, qd, ws)
    acceleration_pass(model, qd, qdd, fext, fext_world, ws)
    composite_pass(model, ws, MASS, ALL_ROWS if drift else FORCE_ROWS)
    tau_columns(model, qd, qdd, ws, tau, out[0], out[1], out[2], YES, YES, drift)
    return OK if finite(tau) and finite(out.reshape(out.size)) else NONFINITE


@njit(**JIT)
def id_derivatives_single(model, q, qd, qdd, tau, out):
    """One state, no external wrench: the common single call; BAD_SHAPE for wrong lengths."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or tau.shape[0] != n \
            or out.shape[0] != 3 or out.shape[1] != n or out.shape[2] != n:
        return BAD_SHAPE
    ws = workspace(model)
    return id_derivatives_sample(model, q, qd, qdd, ws[:0], NO, ws, tau, out)


@njit(**JIT)
def id_derivatives_block(model, q, qd, qdd, fext, tau, out, fext_world, start, stop):
    """Samples start..stop-1 (``fext`` (N, n, 6) or 0 rows); returns (status, first bad sample)."""
    ws = workspace(model)
    no_rows = ws[:0]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        if id_derivatives_sample(model, q[s], qd[s], qdd[s], fe, fext_world, ws, tau[s], out[s]) != OK:
            return NONFINITE, s
    return OK, 0


# Forward dynamics' scratch (nedyn.kernels.common.offsets): matrices dtau/dq, dtau/dqd, the factor of M, L^-1;
# vectors: the accelerations (zeros for the bias pass), the bias b (tau at qdd = 0).
DQ, DV, FACTOR, L_INV, MATS = offsets(1, 1, 1, 1)
ACC, BIAS, VECS = offsets(1, 1)


@njit(**HELPER)
def fd_scratch(n):
    """The matrices (MATS, n, n) and vectors (VECS, n) of forward dynamics' derivatives, named below."""
    return np.zeros((MATS, n, n)), np.zeros((VECS, n))


@njit(**HELPER)
def inverse_from_factor(factor, minv, x):
    """M^-1 = L^-1 L^-T into ``minv`` from M = L^T L (:func:`nedyn.kernels.crba.ltl_factor`: L in the lower
    triangle, zero off the ancestor pattern); ``x`` (n, n) scratch receives L^-1.  Dense loops: for the
    sizes of a manipulator they beat solves along the parent array, whose index walks cost more than the
    multiplications they skip."""
    n = factor.shape[0]
    for c in range(n):
        for i in range(n):
            if i < c:
                x[i, c] = 0.0
                continue
            acc = 1.0 if i == c else 0.0
            for j in range(c, i):
                acc -= factor[i, j] * x[j, c]
            x[i, c] = acc / factor[i, i]
    for i in range(n):
        for j in range(i + 1):
            acc = 0.0
            for k in range(j + 1):       # x is lower triangular: k <= min(i, j)
                acc += x[i, k] * x[j, k]
            minv[i, j] = minv[j, i] = acc


@njit(**HELPER)
def negated_products(a, b, c, out_b, out_c):
    """out_b = -a b and out_c = -a c (n, n each), in one sweep over a."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            out_b[i, j] = out_c[i, j] = 0.0
        for k in range(n):
            aik = a[i, k]
            for j in range(n):
                out_b[i, j] -= aik * b[k, j]
                out_c[i, j] -= aik * c[k, j]


@njit(**HELPER)
def accelerations(model, factor, minv, scratch, tau, bias, qdd):
    """qdd = M^-1 (tau - b) with M^-1 into ``minv``, from M (in ``factor``, factored in place); SINGULAR for a
    singular M."""
    status = ltl_factor(model, factor)
    if status != OK:
        return status
    inverse_from_factor(factor, minv, scratch)
    n = factor.shape[0]
    for i in range(n):
        total = 0.0
        for j in range(n):
            total += minv[i, j] * (tau[j] - bias[j])
        qdd[i] = total
    return OK


@njit(**INLINE)
def fd_derivatives_sample(model, q, qd, tau, fext, fext_world, ws, mats, vecs, qdd, out):
    """qdd = FD(q, qd, tau) and (dqdd/dq, dqdd/dqd, M^-1) of one state; SINGULAR or NONFINITE as forward dynamics."""
    drift = fext_world and fext.shape[0] > 0
    dq, dv, factor, scratch = mats[DQ], mats[DV], mats[FACTOR], mats[L_INV]
    acc, bias = vecs[ACC], vecs[BIAS]
    kinematics_pass(model, q, qd, ws)
    for stage in range(2):      # the passes written (and inlined) once: at qdd = 0, then at qdd = FD(q, qd, tau)
        first = stage == 0
        acceleration_pass(model, qd, acc, fext, fext_world, ws)
        # the first time every composite; then only the forces, which alone change with qdd
        start, stop = (MASS, ALL_ROWS if drift else FORCE_ROWS) if first else (FN, FF + 1)
        composite_pass(model, ws, start, stop)
        tau_columns(model, qd, acc, ws, bias, dq, dv, factor, not first, first, drift)  # b, dtau/dqd, M; dtau/dq
        if first:
            status = accelerations(model, factor, out[2], scratch, tau, bias, qdd)
            if status != OK:
                return status
            acc = qdd
    negated_products(out[2], dq, dv, out[0], out[1])
    return OK if finite(qdd) and finite(out.reshape(out.size)) else NONFINITE


@njit(**JIT)
def fd_derivatives_single(model, q, qd, tau, qdd, out):
    """One state, no external wrench; BAD_SHAPE for wrong lengths."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or tau.shape[0] != n or qdd.shape[0] != n \
            or out.shape[0] != 3 or out.shape[1] != n or out.shape[2] != n:
        return BAD_SHAPE
    mats, vecs = fd_scratch(n)
    ws = workspace(model)
    return fd_derivatives_sample(model, q, qd, tau, ws[:0], NO, ws, mats, vecs, qdd, out)


@njit(**JIT)
def fd_derivatives_block(model, q, qd, tau, fext, qdd, out, fext_world, start, stop):
    """Samples start..stop-1 (``fext`` (N, n, 6) or 0 rows); returns (status, first bad sample)."""
    ws = workspace(model)
    mats, vecs = fd_scratch(n_bodies(model))
    no_rows = ws[:0]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        status = fd_derivatives_sample(model, q[s], qd[s], tau[s], fe, fext_world, ws, mats, vecs, qdd[s], out[s])
        if status != OK:
            return status, s
    return OK, 0


# The specs of the entry points (nedyn.kernels.spec).
INVERSE_DERIVATIVES = KernelSpec(id_derivatives_single, id_derivatives_block, ("q", "qd", "qdd"),
                                 (("n",), (3, "n", "n")), overflow="inverse dynamics derivatives overflowed",
                                 wrenches=True)
FORWARD_DERIVATIVES = KernelSpec(fd_derivatives_single, fd_derivatives_block, ("q", "qd", "tau"),
                                 (("n",), (3, "n", "n")), overflow="forward dynamics derivatives overflowed",
                                 wrenches=True)
