"""Payload identification: mass, centre of mass and inertia of a load from joint positions and torques.

The load adds its ten parameters dpi = [m, m c, I_O] to the body carrying it, so the torque
it causes is linear in them: tau_load = Y_l(q, qd, qdd) dpi, with Y_l the body's ten columns
of the regressor.  The torque the load causes is measured as

* ``tau - tau_unloaded``: the same motion run with and without the load (the industrial
  procedure).  Whatever the model gets wrong about the robot itself (link masses, friction,
  motor constants) is the same in both runs and cancels; only the kinematics are used.
* ``tau - inverse_dynamics(robot, ...)`` otherwise: the model must then be right, or its
  friction is identified jointly (``friction=True``) as a correction.

Solve: the joints' rows are weighted by the inverse of their residual noise (two passes of
least squares), the parameter directions that the data cannot see are found by SVD and left
out, and when the least-squares answer is not a physically possible body (or some
directions are unseen) a constrained solve over the log-Cholesky form of the pseudo-inertia
finds the nearest consistent one (see :mod:`.consistency`).  Standard deviations come from a
HAC covariance that holds for residuals correlated in time (:mod:`.uncertainty`); logs that
cannot be right are errors and fits the model does not explain are flagged (:mod:`.guards`).
The estimate is expressed in any frame of the carrying body (``frame="tool0"``).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

from nedyn import checks
from nedyn.dynamics.reduction import independent_only
from nedyn.identification import consistency as cs
from nedyn.identification import guards
from nedyn.identification.base_parameters import payload_directions, visible_subspace
from nedyn.identification.estimate import PayloadEstimate, frame_map, matrix
from nedyn.identification.measurement import from_logs, measured_load, payload_columns
from nedyn.identification.uncertainty import hac_covariance
from nedyn.renamed import refuses

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from nedyn.logs.log import Log
    from nedyn.model.robot import Robot

# Relative singular value (columns scaled to unit length) below which a direction is unseen.
DATA_TOL = 1e-6
# A payload mass below this fraction of the robot's is no load (rounding of a log without one).
NO_LOAD = 1e-12
# Condition number of the payload regressor above which the motion excites the load too weakly.
MAX_CONDITION = 1e3


class IdentificationWarning(UserWarning):
    """The data determine the payload poorly (weak excitation, unseen parameters)."""


def _chain(robot, body):
    """Joints that carry body ``body`` (the ones whose torque the payload changes)."""
    out, i = [], body
    while i >= 0:
        out.append(i)
        i = robot.bodies[i].parent
    return sorted(out)


def _excitation_hint(robot, q, joints):
    spans = np.ptp(q[:, joints], axis=0)
    still = [j + 1 for j, s in zip(joints, spans, strict=True) if s < max(0.2, 0.1 * spans.max())]
    if still:
        who = " and ".join(", ".join(map(str, still)).rsplit(", ", 1))
        return f"move joint{'s' if len(still) > 1 else ''} {who} more, e.g. along nedyn.excitation_trajectory"
    return "use a richer, faster motion, e.g. nedyn.excitation_trajectory"


def _unseen_warning(robot, index):
    """A word, before any NaN: which of the ten quantities no motion of this robot can reveal on this body."""
    null = payload_directions(robot, index)[1]
    if not null.size:
        return
    seen = np.linalg.norm(null, axis=1) < 1e-6
    hidden = [name for name in cs.NAMES if not all(seen[j] for j in cs.NEEDS[name])]
    if hidden:
        warnings.warn(f"body '{robot.bodies[index].name}': {', '.join(hidden)} of a payload on this body cannot be "
                      "identified from joint torques by any motion of this robot (reported as NaN); a payload "
                      "further out along the chain, or a body with more joints below it, shows more",
                      IdentificationWarning, stacklevel=3)


def _frame_name(robot, frame, index):
    if isinstance(frame, str) and frame not in (robot.bodies[index].name, robot.bodies[index].joint):
        return frame
    return robot.bodies[index].name


@refuses(link="frame")
def identify_payload(robot: Robot, t: ArrayLike | Log, q: ArrayLike | None = None, tau: ArrayLike | None = None,
                     qd: ArrayLike | None = None, qdd: ArrayLike | None = None,
                     tau_unloaded: ArrayLike | Log | None = None, frame: int | str | None = None,
                     friction: bool = False, smoothing: float = 0.1, consistent: bool = True,
                     max_condition: float = MAX_CONDITION) -> PayloadEstimate:
    """Identify a payload's mass, centre of mass and inertia from joint positions and torques.

    Parameters
    ----------
    robot : nedyn.Robot
        The robot without the payload (its kinematics must be right; with ``tau_unloaded``
        its inertial and friction parameters need not be).
    t : (N,) time stamps (s), increasing, or a :class:`nedyn.Log` (from :func:`nedyn.read_log`)
        holding t, q, tau (and qd, qdd when logged); evenly spaced when qd/qdd are estimated
        (uneven stamps are then an error: resample the log), any spacing when qd and qdd are given
    q : (N, n) joint positions (rad, m) measured with the payload, within the model's limits
    tau : (N, n) joint torques (N m, N) measured with the payload
    qd, qdd : (N, n), optional
        Joint velocities and accelerations; estimated from ``q`` by a zero-phase
        Savitzky-Golay filter of ``smoothing`` seconds when omitted (see :mod:`nedyn.logs.signals`;
        ``q`` itself is then smoothed too; a measured ``qd`` alone is kept and differentiated).
    tau_unloaded : (N, n) or Log, optional
        Torques of the same motion without the payload; the difference cancels model errors.
    frame : int or str, optional
        Body carrying the payload (index, body or joint name), or any frame the model keeps
        on it (``"tool0"``, a flange): ``com`` and ``inertia`` are then expressed in that frame.
        Default: the last body of a serial robot (a tree must name it).
    friction : bool
        Without ``tau_unloaded``: identify viscous and Coulomb friction corrections per joint jointly.
    smoothing : float
        Window of the derivative filter (s).
    consistent : bool
        Enforce a physically consistent payload (positive mass, positive definite inertia,
        triangle inequality) by a constrained solve when least squares breaks it.
    max_condition : float
        Warn (:class:`IdentificationWarning`) above this condition number.

    Returns
    -------
    PayloadEstimate
        ``fit_ok`` False (with ``warnings``) when the model does not explain the data.

    Raises
    ------
    ValueError
        Bad arrays; joint positions outside the model's limits (a log in degrees); no torque
        signal; no motion; a motion that does not excite the payload at all.
    """
    independent_only(robot, "identify_payload")
    notes: list[str] = []
    smoothing = checks.positive(smoothing, "smoothing", unit="seconds")
    max_condition = checks.positive(max_condition, "max_condition", allow_inf=True)
    t, q, tau, qd, qdd, tau_unloaded = from_logs(robot, t, q, tau, qd, qdd, tau_unloaded, notes)
    index, pose = robot.attachment(frame)
    _unseen_warning(robot, index)
    use_friction = bool(friction) and tau_unloaded is None
    rates = ("qd, qdd given" if qd is not None and qdd is not None else
             ("qd given, qdd estimated from it" if qd is not None else "qd, qdd estimated from q")
             + f" by a Savitzky-Golay filter (degree 4, {smoothing} s window)")
    t, q, qd, qdd, meas = measured_load(robot, t, q, tau, qd, qdd, tau_unloaded, smoothing)
    joints = _chain(robot, index)
    guards.check_signal(robot, q, np.asarray(tau, dtype=float), meas, joints, tau_unloaded is not None,
                        None if tau_unloaded is None else np.asarray(tau_unloaded, dtype=float))
    Yfull = payload_columns(robot, q, qd, qdd, index, use_friction)       # (N, n, p)
    if use_friction:        # friction of joints that do not carry the load stays out
        keep = list(range(10)) + [10 + j for j in joints] + [10 + robot.n + j for j in joints]
        Yfull = Yfull[..., keep]
    Y, b = Yfull[:, joints, :], meas[:, joints]
    notes += [rates,
              "load torque = tau - tau_unloaded" + (" (friction cancels; friction=True not needed)" if friction else "")
              if tau_unloaded is not None else
              "load torque = tau - inverse_dynamics(model)" + (" with friction corrections" if use_friction else "")]
    seen, null10, theta, Ww, bw, cov, spread = _solve(robot, q, joints, Y, b, notes)
    condition = _condition(robot, q, index, joints, Y, max_condition, notes)
    pi, nuisance, constrained = _consistent_payload(Ww, bw, theta, seen, null10, consistent, notes)
    theta_final = np.concatenate([pi, nuisance])
    pred_full = Yfull @ theta_final
    fit_ok, warned, diagnostics = guards.fit_quality(robot, t, meas, meas - pred_full, qd, joints, use_friction,
                                                     tau_unloaded is not None)
    white = spread.pop("white")
    diagnostics.update(spread)
    notes += [f"warning: {w}" for w in warned]
    return _estimate(robot, index, pose, _frame_name(robot, frame, index), pi, cov, seen[:10], condition,
                     dict(t=t, measured=meas, predicted=pred_full, residual=meas - pred_full,
                          friction=_friction_vector(robot, joints, theta_final) if use_friction else None,
                          constrained=constrained, fit_ok=fit_ok, warnings=warned, diagnostics=diagnostics,
                          notes=tuple(notes)), smoothing, white)


def _solve(robot, q, joints, Y, b, notes):
    """Two passes of weighted least squares and the HAC covariance: (seen, null10, theta, Ww, bw, cov, spread)."""
    N, k, p = Y.shape
    W = Y.reshape(N * k, p)
    rank, null = visible_subspace(W, DATA_TOL)          # which directions do the data see?
    if rank == 0:
        raise ValueError("the motion does not excite the payload at all (the load's regressor is zero); "
                         + _excitation_hint(robot, q, joints))
    seen = np.linalg.norm(null[:10], axis=1) < 1e-6 if null.size else np.ones(10, bool)
    seen = np.concatenate([seen, np.ones(p - 10, bool)]) if p > 10 else seen
    # equal weights first, then rows weighted by 1/sigma of each joint's residual
    weights = np.ones(k)
    for _ in range(2):
        Ww = (Y * weights[None, :, None]).reshape(N * k, p)
        bw = (b * weights[None, :]).reshape(N * k)
        theta = np.linalg.lstsq(Ww, bw, rcond=DATA_TOL)[0]
        res = b - Y @ theta
        sigma = np.sqrt(np.sum(res ** 2, axis=0) / max(N - p / k, 1))
        # relative weights (the solution and covariance do not depend on their scale): finite even when
        # a noise-free log fits exactly, where 1 / sigma would be infinite
        top = sigma.max()
        weights = top / np.maximum(sigma, 1e-12 * top) if top > 0 else np.ones(k)
    Ww = (Y * weights[None, :, None]).reshape(N * k, p)
    bw = (b * weights[None, :]).reshape(N * k)
    theta = np.linalg.lstsq(Ww, bw, rcond=DATA_TOL)[0]
    cov, white, bandwidth = hac_covariance(Y * weights[None, :, None], (bw - Ww @ theta).reshape(N, k), DATA_TOL)
    d_cov, d_white = np.diag(cov)[:10], np.diag(white)[:10]
    ok = d_white > 0
    inflation = float(np.sqrt(np.max(d_cov[ok] / d_white[ok]))) if ok.any() else 1.0
    notes.append(f"standard deviations from a HAC covariance (Bartlett kernel, bandwidth {bandwidth} samples, "
                 f"Andrews' rule): up to {inflation:.3g} x the white-noise ones, the residuals being correlated "
                 "in time" if inflation > 1.5 else
                 f"standard deviations from a HAC covariance (Bartlett kernel, bandwidth {bandwidth} samples); "
                 "the residuals are close to white")
    null10 = visible_subspace(W[:, :10], DATA_TOL)[1]
    return seen, null10, theta, Ww, bw, cov, dict(bandwidth=bandwidth, std_inflation=inflation, white=white)


def _condition(robot, q, index, joints, Y, max_condition, notes):
    """Condition number of the payload's ten columns; warns when the motion excites the load weakly."""
    N, k, _ = Y.shape
    W10 = Y[..., :10].reshape(N * k, 10)
    rank10 = visible_subspace(W10, DATA_TOL)[0]
    sp = np.linalg.svd(W10, compute_uv=False)
    condition = float(sp[0] / sp[rank10 - 1]) if rank10 and sp[rank10 - 1] > 0 else np.inf
    structural = payload_directions(robot, index)[0]
    if rank10 < structural or condition > max_condition:
        msg = (f"the motion excites the payload weakly (condition number {condition:.3g}, "
               f"{rank10} of {structural} parameter directions seen); " + _excitation_hint(robot, q, joints))
        warnings.warn(msg, IdentificationWarning, stacklevel=3)
        notes.append("warning: " + msg)
    return condition


def _consistent_payload(Ww, bw, theta, seen, null10, consistent, notes):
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


def _estimate(robot, index, pose, frame, pi, cov, seen_body, condition, fields, smoothing, white):
    """The PayloadEstimate: physical quantities and standard deviations carried into ``frame``."""
    # no load at all (a noise-free log of the bare arm): the mass comes out zero to rounding, and the centre
    # of mass and the inertia about it (first moment / mass) are undefined; say so rather than divide by zero
    no_load = not pi[0] > NO_LOAD * max(sum(float(b.mass) for b in robot.bodies), 1.0)
    if no_load:
        msg = (f"the estimated payload mass is {pi[0]:.3g} kg: the log shows no load on body "
               f"'{robot.bodies[index].name}'; its centre of mass and inertia are undefined (NaN)")
        warnings.warn(msg, IdentificationWarning, stacklevel=3)
        fields["notes"] = fields["notes"] + ("warning: " + msg,)
    D, offset = frame_map(pose)
    with np.errstate(divide="ignore", invalid="ignore"):
        Jp = D @ cs.physical_jacobian(pi)
        phys = D @ cs.physical_vector(pi) + offset
        std, std_white = (np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", Jp, c[:10, :10], Jp), 0.0))
                          for c in (cov, white))
    mask = ~np.any((np.abs(D) > 1e-12) & ~seen_body[None, :], axis=1)
    ident = tuple(n for n, ok in zip(cs.NAMES, mask, strict=True) if ok)
    shown, std_shown = np.where(mask, phys, np.nan), np.where(mask, std, np.nan)
    if no_load:
        shown[1:], std_shown[1:] = np.nan, np.nan
    fields["diagnostics"]["white_noise_std"] = dict(zip(cs.NAMES, np.where(mask, std_white, np.nan), strict=True))
    return PayloadEstimate(
        mass=float(shown[0]), com=shown[1:4], inertia=matrix(shown[4:]),
        mass_std=float(std_shown[0]), com_std=std_shown[1:4], inertia_std=matrix(std_shown[4:]),
        identifiable=ident, not_identifiable=tuple(n for n in cs.NAMES if n not in ident),
        condition=condition, parameters=pi, covariance=cov[:10, :10], body=index,
        body_name=robot.bodies[index].name, frame=frame, frame_pose=np.asarray(pose, dtype=float),
        _setup=dict(smoothing=smoothing, robot=robot, seen_body=seen_body), **fields)


def _friction_vector(robot, joints, theta):
    out = np.zeros(2 * robot.n)
    k = len(joints)
    out[np.array(joints)] = theta[10:10 + k]
    out[robot.n + np.array(joints)] = theta[10 + k:10 + 2 * k]
    return out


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
