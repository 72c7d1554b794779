"""The Christoffel-consistent Coriolis matrix and the energies of the arm (numba kernels).

Coriolis matrix.  C_ij = sum_k c_ijk qd_k with c_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2,
the Christoffel symbols of the first kind of M(q): the matrix of the textbooks, of
passivity-based controllers, of the symbolic ``EquationsOfMotion.C`` and of Pinocchio's
``computeCoriolisMatrix``.  Because tau(q, qd, qdd) is quadratic in qd through
sum_jk c_ijk qd_j qd_k with c_ijk = c_ikj, its derivative is dtau/dqd = 2 C (+ viscous friction):
C is half of the velocity columns of :mod:`nedyn.kernels.columns`, from the composites of the
inertia and its variation only (no accelerations, no forces), O(n d) over the tree (d its depth).
In spatial terms C = sum_k J_k^T (Y_k Jd_k + B_k J_k) with B_k = D(v_k) / 2 (Echeandia and
Wensing, 2021; Pinocchio computes the same); dM/dt = C + C^T and C qd are the velocity terms of
the Newton-Euler bias.

Energies.  T = sum_k 1/2 (m_k |v_ck|^2 + w_k . I_k w_k) + 1/2 armature qd^2 and V = -sum_k m_k g . c_k,
from the body-frame forward pass of :mod:`nedyn.kernels.rne`.
"""

from numba import njit

from nedyn.kernels.columns import joint_vectors, velocity_pair
from nedyn.kernels.common import (
    BAD_SHAPE,
    INLINE,
    JIT,
    NO,
    NONFINITE,
    OK,
    YES,
    body_inertial,
    gravity_of,
    joint_friction,
    n_bodies,
    nonfinite,
    parent_of,
)
from nedyn.kernels.passes import (
    DA,
    INERTIAL_ROWS,
    MASS,
    RR,
    SA,
    VF,
    YS,
    composite_pass,
    get,
    kinematics_pass,
    load6,
)
from nedyn.kernels.passes import workspace as world_workspace
from nedyn.kernels.rne import P_W, ROT_W, V, W, finite, forward_pass, workspace
from nedyn.kernels.spatial import dot6
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.vec3 import load, load_mat, mv, vadd, vcross, vdot


@njit(**INLINE)
def christoffel_sample(model, q, qd, ws, cor):
    """C(q, qd) (n, n) into ``cor``; NONFINITE for a non-finite result."""
    n = n_bodies(model)
    kinematics_pass(model, q, qd, ws)
    composite_pass(model, ws, MASS, INERTIAL_ROWS)
    for i in range(n):
        for j in range(n):
            cor[i, j] = 0.0
    for i in range(n):
        k = i + 1
        joint_vectors(ws, k, NO, YES, NO)
        sa, sl = load6(ws, SA, k)
        ysn, ysf = load6(ws, YS, k)
        vfn, vff = load6(ws, VF, k)
        rr = get(ws, RR, k)
        cor[i, i] = 0.5 * dot6(sa, sl, vfn, vff)
        j = parent_of(model, i)
        while j >= 0:
            ja, jl = load6(ws, SA, j + 1)
            da, dl = load6(ws, DA, j + 1)
            upper, lower = velocity_pair(ysn, ysf, vfn, vff, rr, ja, jl, da, dl)
            cor[j, i], cor[i, j] = 0.5 * upper, 0.5 * lower
            j = parent_of(model, j)
    return OK if finite(cor.reshape(cor.size)) else NONFINITE


@njit(**JIT)
def christoffel_single(model, q, qd, cor):
    """C of one state; BAD_SHAPE for wrong lengths."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or cor.shape[0] != n or cor.shape[1] != n:
        return BAD_SHAPE
    return christoffel_sample(model, q, qd, world_workspace(model), cor)


@njit(**JIT)
def christoffel_block(model, q, qd, cor, start, stop):
    """C of samples start..stop-1 into cor (N, n, n); returns (status, first bad sample)."""
    ws = world_workspace(model)
    for s in range(start, stop):
        if christoffel_sample(model, q[s], qd[s], ws, cor[s]) != OK:
            return NONFINITE, s
    return OK, 0


@njit(**INLINE)
def energy_sample(model, q, qd, ws, out):
    """out = (kinetic, potential) energy (J) of one state; armature counts as rotor kinetic energy."""
    if nonfinite(q) or nonfinite(qd):
        return NONFINITE
    forward_pass(model, q, qd, qd, ws, True, True)      # poses and velocities
    rot_w, p_w, w, v = ws[ROT_W:ROT_W + 3], ws[P_W], ws[W], ws[V]
    g = gravity_of(model)
    kinetic, potential = 0.0, 0.0
    for i in range(n_bodies(model)):
        k = i + 1
        m, c, inertia = body_inertial(model, i)
        wk = load(w, k)
        vc = vadd(load(v, k), vcross(wk, c))       # centre-of-mass velocity v + w x c
        kinetic += 0.5 * (m * vdot(vc, vc) + vdot(wk, mv(inertia, wk))) \
            + 0.5 * joint_friction(model, i)[2] * qd[i] * qd[i]
        # centre of mass in world coordinates: p_w + R_w c
        potential -= m * vdot(g, vadd(load(p_w, k), mv(load_mat(rot_w, k), c)))
    out[0] = kinetic
    out[1] = potential
    return OK


@njit(**JIT)
def energy_single(model, q, qd, out):
    """Energies (kinetic, potential) of one state into ``out`` (2,); BAD_SHAPE for wrong lengths."""
    n = n_bodies(model)
    if q.shape[0] != n or qd.shape[0] != n or out.shape[0] != 2:
        return BAD_SHAPE
    return energy_sample(model, q, qd, workspace(model), out)


@njit(**JIT)
def energy_block(model, q, qd, out, start, stop):
    """Energies of rows of q, qd into out (N, 2).  Returns (status, first bad sample)."""
    ws = workspace(model)
    for s in range(start, stop):
        status = energy_sample(model, q[s], qd[s], ws, out[s])
        if status != OK:
            return status, s
    return OK, 0


# The specs of the entry points (nedyn.kernels.spec).
CORIOLIS = KernelSpec(christoffel_single, christoffel_block, ("q", "qd"), (("n", "n"),),
                      overflow="Coriolis matrix overflowed")
ENERGIES = KernelSpec(energy_single, energy_block, ("q", "qd"), ((2,),), overflow="energies overflowed")
