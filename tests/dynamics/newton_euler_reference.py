"""A plain numpy Newton-Euler pass over the compiled model that also runs on complex numbers (a test helper).

The oracle for complex-step differentiation, d f / d x = Im f(x + i h) / h (h = 1e-30: no
subtraction, so exact to rounding), of the joint loads and torques that Pinocchio does not
differentiate: friction, armature, external wrenches in world or local axes, joint loads in
world or local axes.  Written apart from the kernels (numpy, every revolute joint by Rodrigues'
formula, the lecture's body-frame recursion), and checked against ``nedyn.joint_loads`` on real
inputs (tests/dynamics/test_derivatives_differences.py) before it is trusted.  Coulomb friction
uses the sign of the real part (the kernels' convention: a derivative of 0).

Also the central differences the derivative tests compare with (:func:`central`).
"""

import numpy as np

from nedyn.model.compiled import COLUMNS, PRISMATIC

H = 1e-6      # the central differences' step: truncation h^2 and rounding eps / h both about 1e-10 to 1e-12


def _rodrigues(u, angle):
    """Rotations about the unit axis u by ``angle`` (B,): (B, 3, 3)."""
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + np.sin(angle)[:, None, None] * k + (1 - np.cos(angle))[:, None, None] * (k @ k)


def _mv(r, v):
    return np.einsum("...ij,...j->...i", r, v)


def _mtv(r, v):
    return np.einsum("...ji,...j->...i", r, v)


def _model(arr):
    n = arr.shape[0] - 1
    rows = arr[:n]
    return dict(n=n, g=arr[n, :3], r0=rows[:, COLUMNS["rotation"]].reshape(n, 3, 3), p0=rows[:, COLUMNS["translation"]],
                u=rows[:, COLUMNS["axis"]], m=rows[:, COLUMNS["mass"]], c=rows[:, COLUMNS["com"]],
                inertia=rows[:, COLUMNS["inertia"]].reshape(n, 3, 3), viscous=rows[:, COLUMNS["viscous"]],
                coulomb=rows[:, COLUMNS["coulomb"]], armature=rows[:, COLUMNS["armature"]],
                parent=rows[:, COLUMNS["parent"]].astype(int), kind=rows[:, COLUMNS["joint_kind"]].astype(int))


def joint_loads(arr, q, qd, qdd, fext=None, fext_world=True, local=False):
    """(tau (..., n), wrench (..., n, 6)): as ``nedyn.joint_loads`` (force, moment about joint i's origin) for
    states (..., n), real or complex; ``fext`` (n, 6) the same for every state."""
    md = _model(arr)
    n, dtype = md["n"], np.result_type(q, qd, qdd, float if fext is None else fext)
    lead = np.broadcast_shapes(np.shape(q), np.shape(qd), np.shape(qdd))[:-1]
    q, qd, qdd = (np.broadcast_to(x, lead + (n,)).reshape(-1, n).astype(dtype) for x in (q, qd, qdd))
    count = q.shape[0]
    rot, rot_w = np.zeros((count, n, 3, 3), dtype), np.zeros((count, n, 3, 3), dtype)
    pos, w, wd, a, f, nm = (np.zeros((count, n, 3), dtype) for _ in range(6))
    for i in range(n):
        p, u, r0 = md["parent"][i], md["u"][i], md["r0"][i]
        if p >= 0:
            wp, wdp, ap, rwp = w[:, p], wd[:, p], a[:, p], rot_w[:, p]
        else:
            wp, wdp, ap, rwp = 0 * w[:, 0], 0 * w[:, 0], -md["g"] + 0 * w[:, 0], np.eye(3)
        prismatic = md["kind"][i] == PRISMATIC
        rot[:, i] = r0 if prismatic else r0 @ _rodrigues(u, q[:, i])
        pos[:, i] = md["p0"][i] + (q[:, i, None] * (r0 @ u) if prismatic else 0)
        r, pk = rot[:, i], pos[:, i]
        rot_w[:, i] = rwp @ r
        w[:, i], wd[:, i] = _mtv(r, wp), _mtv(r, wdp)
        a[:, i] = _mtv(r, ap + np.cross(wdp, pk) + np.cross(wp, np.cross(wp, pk)))
        rate, acc = u * qd[:, i, None], u * qdd[:, i, None]
        if prismatic:
            a[:, i] += 2 * np.cross(w[:, i], rate) + acc
        else:
            w[:, i] += rate
            wd[:, i] += np.cross(w[:, i], rate) + acc
        c, ic, m = md["c"][i], md["inertia"][i], md["m"][i]
        ac = a[:, i] + np.cross(wd[:, i], c) + np.cross(w[:, i], np.cross(w[:, i], c))
        f[:, i] = m * ac
        nm[:, i] = _mv(ic, wd[:, i]) + np.cross(w[:, i], _mv(ic, w[:, i])) + np.cross(c, f[:, i])
        if fext is not None:
            fe, ne = fext[i, :3], fext[i, 3:]
            if fext_world:
                fe, ne = _mtv(rot_w[:, i], fe), _mtv(rot_w[:, i], ne)
            f[:, i] -= fe
            nm[:, i] -= ne
    tau = np.zeros((count, n), dtype)
    for i in range(n - 1, -1, -1):
        u, p = md["u"][i], md["parent"][i]
        tau[:, i] = (f[:, i] @ u if md["kind"][i] == PRISMATIC else nm[:, i] @ u) + md["viscous"][i] * qd[:, i] \
            + md["coulomb"][i] * np.sign(np.real(qd[:, i])) + md["armature"][i] * qdd[:, i]
        if p >= 0:
            fp = _mv(rot[:, i], f[:, i])
            f[:, p] += fp
            nm[:, p] += _mv(rot[:, i], nm[:, i]) + np.cross(pos[:, i], fp)
    if not local:
        f, nm = _mv(rot_w, f), _mv(rot_w, nm)
    return tau.reshape(lead + (n,)), np.concatenate([f, nm], axis=-1).reshape(lead + (n, 6))


def complex_step(arr, q, qd, qdd, which, fext=None, fext_world=True, local=False, h=1e-30):
    """(dtau (n, n), dwrench (n, 6, n)) with respect to q, qd or qdd (``which`` 0, 1, 2) by complex steps,
    all n columns in one batched pass."""
    n = len(q)
    states = [np.repeat(np.asarray(x, dtype=complex)[None], n, axis=0) for x in (q, qd, qdd)]
    states[which] += 1j * h * np.eye(n)
    tau, wrench = joint_loads(arr, *states, fext=fext, fext_world=fext_world, local=local)
    return tau.imag.T / h, np.moveaxis(wrench.imag, 0, -1) / h


def central(f, states, which, n, h=H):
    """Central differences of f(*states) along each joint's ``which`` state, in one batched call: (..., n)."""
    pert = [np.repeat(np.asarray(s, dtype=float)[None], 2 * n, axis=0) for s in states]
    for j in range(n):
        pert[which][2 * j, j] += h
        pert[which][2 * j + 1, j] -= h
    values = np.asarray(f(*pert))
    return np.moveaxis((values[0::2] - values[1::2]) / (2 * h), 0, -1)
