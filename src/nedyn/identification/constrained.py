"""The constrained solve of a payload fit: the physically consistent body nearest the least-squares answer.

Least squares can give a body no object can be (negative mass, an inertia breaking the triangle
inequality) when the data are noisy or some directions are unseen; then the consistent body
nearest it in the data's metric is found over the log-Cholesky form of the pseudo-inertia
(:mod:`.consistency`), which maps every point of R^10 to a consistent body.
"""

from __future__ import annotations

import numpy as np

from nedyn.identification import consistency as cs


def consistent_payload(Ww, bw, theta, seen, null10, consistent, notes):
    """(pi, nuisance, constrained): least squares, made a possible body by the constrained solve when needed."""
    p = theta.size
    pi, nuisance = theta[:10], theta[10:]
    full = bool(np.all(seen[:10]))
    if consistent and (not full or not cs.is_consistent(pi)):
        pi, constrained = _constrained(Ww, bw, theta, p), True
        if not full and p == 10:
            # keep least squares exactly in the seen directions when the constrained completion of the
            # unseen ones makes that a possible body (boundary bodies, such as a point mass, included)
            seen_part = theta[:10] - null10 @ (null10.T @ (theta[:10] - pi))
            if seen_part[0] > 0 and not cs.is_consistent(seen_part, rtol=1e-9, strict=False):
                seen_part = _deepest_completion(seen_part, null10)
            # (the tolerance is relative to the largest eigenvalue, which a wild completion can inflate:
            # a negative mass must not pass as a boundary body)
            if seen_part[0] > 0 and cs.is_consistent(seen_part, rtol=1e-9, strict=False):
                pi, constrained = seen_part, False
        if p > 10:
            nuisance = _refit_nuisance(Ww, bw, pi)
        if full:
            notes.append("least squares gave an impossible body; the constrained solve made it consistent")
        return pi, nuisance, constrained
    if not cs.is_consistent(pi):
        notes.append("warning: the payload is not physically consistent (consistent=False)")
    return pi, nuisance, False


def _deepest_completion(x, null10):
    """``x`` with its unseen part (the columns of ``null10``) chosen to maximise the smallest eigenvalue of
    the pseudo-inertia: the completion as far inside the possible bodies as the seen part allows.

    The constrained solve's own completion is one of many the data cannot tell apart, and it sits just
    inside the boundary; next to the exact least-squares seen part it can fall outside by rounding,
    where this one (a concave maximisation, here by Nelder-Mead in at most ten dimensions) does not."""
    import scipy.optimize

    def neg_smallest(z):
        return -np.linalg.eigvalsh(cs.pseudo_inertia(x + null10 @ z))[0]

    res = scipy.optimize.minimize(neg_smallest, np.zeros(null10.shape[1]), method="Nelder-Mead",
                                  options=dict(xatol=1e-13, fatol=1e-16, maxiter=200 * null10.shape[1] ** 2))
    return x + null10 @ res.x


def _refit_nuisance(Ww, bw, pi):
    """Friction corrections refitted by least squares with the payload fixed."""
    return np.linalg.lstsq(Ww[:, 10:], bw - Ww[:, :10] @ pi, rcond=None)[0]


def _constrained(Ww, bw, theta, p):
    """Consistent payload nearest the weighted least squares in the data's metric.

    The data term ||Ww x - bw||^2 is reduced to ||R (x - x_ls)||^2 by a QR factorisation
    (so each step costs 10 x 10 work, not N).  Friction columns, when present, are
    eliminated first (a Schur complement).  A pull of relative weight 1e-9 towards the
    nearest consistent least-squares body picks one answer among those the data cannot tell
    apart (the unseen directions) and barely moves the seen ones.
    """
    import scipy.optimize  # here: `import nedyn` stays light

    R = np.linalg.qr(Ww, mode="r")
    if p > 10:      # project the nuisance block out: the payload block of the Schur complement
        H = R.T @ R
        A, B, C = H[:10, :10], H[:10, 10:], H[10:, 10:]
        S = A - B @ np.linalg.pinv(C) @ B.T
        ev, vec = np.linalg.eigh(0.5 * (S + S.T))
        R = (vec * np.sqrt(np.maximum(ev, 0.0))).T
    R = R[:10, :10] if p == 10 else R
    x_ls = theta[:10]
    ev0 = np.linalg.eigvalsh(cs.pseudo_inertia(x_ls))
    floor = 1e-6 * max(abs(ev0).max(), 1e-12)
    theta0 = cs.nearest_consistent_theta(x_ls, 2 * floor)
    prior = cs.from_log_cholesky(theta0)
    margin = 1e-3 * floor        # strictly consistent answers: J >= margin 1
    scale = np.linalg.norm(R, 2)
    reg = 1e-9 * scale
    cols = np.linalg.norm(R, axis=0)
    pull = reg * np.maximum(cols, 1e-3 * cols.mean()) / scale

    def residual(th):
        x = cs.from_log_cholesky(th, margin)
        return np.concatenate([R @ (x - x_ls), pull * (x - prior)])

    sol = scipy.optimize.least_squares(residual, theta0, method="lm", xtol=1e-13, ftol=1e-13, gtol=1e-13,
                                       max_nfev=3000)
    return cs.from_log_cholesky(sol.x, margin)
