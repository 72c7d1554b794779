"""Mass matrix by the composite rigid body algorithm, and forward dynamics through it (numba kernels).

Composite rigid body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 6),
in world coordinates as Pinocchio runs it: every body's spatial inertia about the world
origin, ``(m, h = m c, I_O)`` in world axes, is summed into its parent's, tips first, so
that body i's composite is the whole subtree it carries -- a plain sum, since all of them
are about the same point in the same axes.  With S_i joint i's axis as a spatial motion
(revolute through p: ``(u ; p x u)``, prismatic: ``(0 ; u)``), the subtree's momentum for a
unit rate of joint i is ``F_i = I^C_i S_i`` and column i of M holds its projections on the
axes of joint i and its ancestors:

    M[j, i] = M[i, j] = S_j . F_i,    F_i = (I_O sa + h x sl ; m sl - h x sa).

Forward dynamics solves M(q) qdd = tau - b(q, qd) with b from the Newton-Euler pass at
qdd = 0 (gravity, velocity terms, friction and external wrenches included, exactly as
:func:`nedyn.inverse_dynamics` adds them) and the armature on M's diagonal.  M is
factored as L^T L along the parent array (Featherstone's LTL, which keeps a tree's
sparsity); a pivot that is not clearly positive means a singular mass matrix.
"""

import math

import numpy as np
from numba import njit

from nedyn.kernels.assuming import assuming
from nedyn.kernels.common import (
    BAD_SHAPE,
    HELPER,
    INLINE,
    JIT,
    NONFINITE,
    OK,
    PRISMATIC,
    SINGULAR,
    body_inertial,
    joint_friction,
    joint_geometry,
    n_bodies,
    nonfinite,
    offsets,
    parent_of,
)
from nedyn.kernels.rne import (
    P_W,
    ROT_W,
    backward_pass,
    body_wrenches,
    external_wrenches,
    finite,
    forward_pass,
    joint_transform,
    workspace,
)
from nedyn.kernels.spatial import inertia_times, world_axis, world_inertia
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.vec3 import load, load_mat, mm, mv, store, store_mat, vadd, vdot

# A pivot below this fraction of the largest diagonal entry of M is taken as zero.
PIVOT_RTOL = 1e-12
# Columns of a composite-inertia row (nedyn.kernels.common.offsets): m, h = m c, I_O (row-major).
C_M, C_H, C_IO, COMPOSITE = offsets(1, 3, 9)
# Columns of a joint-axis row: S = (angular ; linear).
S_A, S_L, AXIS = offsets(3, 3)


@njit(**HELPER)
def composite_workspace(n):
    """Scratch of the composite algorithm, one sample: composites (n+1, COMPOSITE), joint axes S (n+1, AXIS),
    and zeros (n,) (the zero acceleration of forward dynamics' bias)."""
    return np.zeros((n + 1, COMPOSITE)), np.zeros((n + 1, AXIS)), np.zeros(n)


@njit(**HELPER)
def load_inertia(comp, k):
    """Row k of a composite array as (m, h, I_O) tuples."""
    h, io = C_H, C_IO
    return comp[k, C_M], (comp[k, h], comp[k, h + 1], comp[k, h + 2]), \
        ((comp[k, io], comp[k, io + 1], comp[k, io + 2]), (comp[k, io + 3], comp[k, io + 4], comp[k, io + 5]),
         (comp[k, io + 6], comp[k, io + 7], comp[k, io + 8]))


@njit(**HELPER)
def load_axis(axes, k):
    """Row k of a joint-axis array as (S_a, S_l) tuples."""
    return (axes[k, S_A], axes[k, S_A + 1], axes[k, S_A + 2]), (axes[k, S_L], axes[k, S_L + 1], axes[k, S_L + 2])


@njit(**HELPER)
def store_world_inertia(comp, k, m, c, inertia, rw, pw):
    """comp[k] = (m, m c_w, I_O): a body's inertia about the world origin, world axes, at pose (rw, pw)
    (:func:`nedyn.kernels.spatial.world_inertia`)."""
    m, h, io = world_inertia(m, c, inertia, rw, pw)
    comp[k, C_M] = m
    for r in range(3):
        comp[k, C_H + r] = h[r]
        for col in range(3):
            comp[k, C_IO + 3 * r + col] = io[r][col]


@njit(**INLINE)
def crba_pass(model, rot_w, p_w, comp, axes, mass):
    """The composite rigid body algorithm over world poses (slots i + 1 of ``rot_w`` (3, n+1, 3) and
    ``p_w`` (n+1, 3)): fills ``mass`` (n, n), armature on the diagonal."""
    n = n_bodies(model)
    for i in range(n):
        k = i + 1
        rw, pw = load_mat(rot_w, k), load(p_w, k)
        m, c, inertia = body_inertial(model, i)
        store_world_inertia(comp, k, m, c, inertia, rw, pw)
        _, _, u, kind = joint_geometry(model, i)
        sa, sl = world_axis(u, kind == PRISMATIC, rw, pw)
        for r in range(3):
            axes[k, S_A + r], axes[k, S_L + r] = sa[r], sl[r]
    for i in range(n - 1, -1, -1):
        k, kp = i + 1, parent_of(model, i) + 1
        m, h, io = load_inertia(comp, k)
        sa, sl = load_axis(axes, k)
        fa, fl = inertia_times(m, h, io, sa, sl)      # the subtree's momentum for a unit rate of joint i
        mass[i, i] = vdot(sa, fa) + vdot(sl, fl) + joint_friction(model, i)[2]
        for j in range(i):                            # zeros off the ancestor path (a tree's branches)
            mass[i, j] = mass[j, i] = 0.0
        j = parent_of(model, i)
        while j >= 0:
            ja, jl = load_axis(axes, j + 1)
            value = vdot(ja, fa) + vdot(jl, fl)
            mass[i, j] = mass[j, i] = value
            j = parent_of(model, j)
        if kp > 0:
            for r in range(COMPOSITE):
                comp[kp, r] += comp[k, r]


@njit(**INLINE)
def mass_matrix_sample(model, q, ws, comp, axes, mass):
    """M(q) into ``mass``; NONFINITE for a non-finite q."""
    if nonfinite(q):
        return NONFINITE
    rot_w, p_w = ws[ROT_W:ROT_W + 3], ws[P_W]
    for i in range(n_bodies(model)):   # world poses only: R_w = R_w,parent R ; p_w = p_w,parent + R_w,parent p
        k, kp = i + 1, parent_of(model, i) + 1
        r0, p0, u, kind = joint_geometry(model, i)
        r, pk = joint_transform(r0, p0, u, kind, q[i], math.cos(q[i]), math.sin(q[i]))
        rwp = load_mat(rot_w, kp)
        store_mat(rot_w, k, mm(rwp, r))
        store(p_w, k, vadd(load(p_w, kp), mv(rwp, pk)))
    crba_pass(model, rot_w, p_w, comp, axes, mass)
    return OK


@njit(**JIT)
def crba_single(model, q, mass):
    """Mass matrix (n, n) of one configuration; a status code (BAD_SHAPE for wrong lengths)."""
    n = n_bodies(model)
    if q.shape[0] != n or mass.shape[0] != n or mass.shape[1] != n:
        return BAD_SHAPE
    comp, axes, _ = composite_workspace(n)
    return mass_matrix_sample(model, q, workspace(model), comp, axes, mass)


@njit(**JIT)
def crba_block(model, q, mass, start, stop):
    """Mass matrices of samples start..stop-1: q (N, n) -> mass (N, n, n).  Returns (status, first bad sample)."""
    ws = workspace(model)
    comp, axes, _ = composite_workspace(n_bodies(model))
    for s in range(start, stop):
        status = mass_matrix_sample(model, q[s], ws, comp, axes, mass[s])
        if status != OK:
            return status, s
    return OK, 0


@njit(**HELPER)
def ltl_factor(model, mass):
    """In place M = L^T L along the parent array (L lower triangular, nonzero only towards ancestors).

    Returns OK or SINGULAR."""
    n = n_bodies(model)
    scale = 0.0
    for k in range(n):
        scale = max(scale, abs(mass[k, k]))
    for k in range(n - 1, -1, -1):
        with assuming(SINGULAR):        # the generated kernels test it at run time (nedyn.kernels.assuming)
            positive = mass[k, k] > PIVOT_RTOL * scale
        if not positive:
            return SINGULAR
        d = math.sqrt(mass[k, k])
        mass[k, k] = d
        i = parent_of(model, k)
        while i >= 0:
            mass[k, i] /= d
            i = parent_of(model, i)
        i = parent_of(model, k)
        while i >= 0:
            j = i
            while j >= 0:
                mass[i, j] -= mass[k, i] * mass[k, j]
                j = parent_of(model, j)
            i = parent_of(model, i)
    return OK


@njit(**HELPER)
def ltl_solve(model, factor, x):
    """In place x <- M^-1 x from the factor of :func:`ltl_factor`."""
    n = n_bodies(model)
    for i in range(n - 1, -1, -1):       # L^T y = b
        x[i] /= factor[i, i]
        j = parent_of(model, i)
        while j >= 0:
            x[j] -= factor[i, j] * x[i]
            j = parent_of(model, j)
    for i in range(n):                   # L x = y
        j = parent_of(model, i)
        while j >= 0:
            x[i] -= factor[i, j] * x[j]
            j = parent_of(model, j)
        x[i] /= factor[i, i]


@njit(**INLINE)
def forward_sample(model, q, qd, tau, with_fext, fext, fext_world, ws, comp, axes, zero, mass, qdd):
    """qdd = (M + armature)^-1 (tau - b(q, qd, f_ext)) for one state (``fext`` (n, 6) or 0 rows).

    Returns NONFINITE when an acceleration is not finite (the inputs are checked through the
    outputs, as in :func:`nedyn.kernels.rne.rne_sample`), SINGULAR for a singular mass matrix."""
    n = n_bodies(model)
    forward_pass(model, q, qd, zero, ws, True, False)   # world poses for the mass matrix too
    body_wrenches(model, ws)
    if with_fext:       # False at the single call's site (no external wrenches there)
        external_wrenches(model, fext, fext_world, ws)
    backward_pass(model, qd, zero, ws, qdd)              # qdd <- b(q, qd, f_ext)
    for i in range(n):
        qdd[i] = tau[i] - qdd[i]
    crba_pass(model, ws[ROT_W:ROT_W + 3], ws[P_W], comp, axes, mass)
    status = ltl_factor(model, mass)
    if status != OK:
        return status
    ltl_solve(model, mass, qdd)
    return OK if finite(qdd) else NONFINITE


@njit(**JIT)
def forward_single(model, q, qd, tau, qdd):
    """Accelerations of one state (no external wrench): the common single call; BAD_SHAPE for wrong lengths."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or tau.shape[0] != n or qdd.shape[0] != n:
        return BAD_SHAPE
    comp, axes, zero = composite_workspace(n)
    ws = workspace(model)
    return forward_sample(model, q, qd, tau, False, ws[0, :0, :], False, ws, comp, axes, zero, np.empty((n, n)), qdd)


@njit(**JIT)
def forward_block(model, q, qd, tau, fext, qdd, fext_world, start, stop):
    """Accelerations of samples start..stop-1 (``fext`` (N, n, 6) or 0 rows).  Returns (status, sample)."""
    n = n_bodies(model)
    ws = workspace(model)
    comp, axes, zero = composite_workspace(n)
    mass = np.empty((n, n))
    no_rows = ws[0, :0, :]
    for s in range(start, stop):
        fe = fext[s] if fext.shape[0] > 0 else no_rows
        status = forward_sample(model, q[s], qd[s], tau[s], fext.shape[0] > 0, fe, fext_world, ws, comp, axes, zero,
                                mass, qdd[s])
        if status != OK:
            return status, s
    return OK, 0


# The specs of the entry points (nedyn.kernels.spec).
MASS_MATRIX = KernelSpec(crba_single, crba_block, ("q",), (("n", "n"),), overflow="mass matrix",
                         output_names=("mass",), program="mass_matrix",
                         summary="joint-space inertia matrix, armature on the diagonal", checked="q")
FORWARD = KernelSpec(forward_single, forward_block, ("q", "qd", "tau"), (("n",),),
                     overflow="forward dynamics overflowed to a non-finite acceleration", wrenches=True,
                     output_names=("qdd",), program="forward_dynamics",
                     summary="joint accelerations (rad/s^2, m/s^2) under the torques tau", checked="qdd")
