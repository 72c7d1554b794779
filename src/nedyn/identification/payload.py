"""Payload identification: mass, centre of mass and inertia of a load from joint positions and torques.

The load adds its ten parameters dpi = [m, m c, I_O] to the body carrying it, so the torque
it causes is linear in them: tau_load = Y_l(q, qd, qdd) dpi, with Y_l the body's ten columns
of the regressor.  The torque the load causes is measured as

* ``tau - tau_unloaded``: the same motion run with and without the load (the industrial
  procedure).  Whatever the model gets wrong about the robot itself (link masses, friction,
  motor constants) is the same in both runs and cancels; only the kinematics are used.
* ``tau - inverse_dynamics(robot, ...)`` otherwise: the model must then be right, or its
  friction is identified jointly (``friction=True``) as a correction.

Solve: the joints' rows are weighted by the inverse of their residual noise (two solves, each
setting the weights from its residuals, then the final weighted solve), the parameter directions
that the data cannot see are found by SVD and left out, and when the least-squares answer is not
a physically possible body (or some directions are unseen) a constrained solve over the
log-Cholesky form of the pseudo-inertia finds the nearest consistent one (see :mod:`.consistency`).
Standard deviations come from a HAC covariance that holds for residuals correlated in time
(:mod:`.uncertainty`); logs that cannot be right are errors and fits the model does not explain
are flagged (:mod:`.guards`).
The estimate is expressed in any frame of the carrying body (``frame="tool0"``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from nedyn import checks
from nedyn.dynamics.reduction import independent_only
from nedyn.identification import consistency as cs
from nedyn.identification import guards, plausibility
from nedyn.identification.base_parameters import payload_directions, visible_subspace
from nedyn.identification.constrained import consistent_payload
from nedyn.identification.estimate import PayloadEstimate
from nedyn.identification.frames import frame_map, matrix
from nedyn.identification.measurement import carrying_joints, from_logs, measured_load, payload_columns
from nedyn.identification.plausibility import PAYLOAD_RADIUS
from nedyn.identification.uncertainty import hac_covariance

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


def identify_payload(robot: Robot, t: ArrayLike | Log, q: ArrayLike | None = None, tau: ArrayLike | None = None,
                     qd: ArrayLike | None = None, qdd: ArrayLike | None = None,
                     tau_unloaded: ArrayLike | Log | None = None, frame: int | str | None = None,
                     friction: bool = False, smoothing: float = 0.1, consistent: bool = True,
                     max_condition: float = MAX_CONDITION, lock: Mapping[str, float] | None = None,
                     rated_payload: float | None = None, payload_radius: float = PAYLOAD_RADIUS) -> PayloadEstimate:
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
    lock : dict, optional
        Joints to fix at values (rad, m) first, ``{"panda_finger_joint1": 0.04, ...}``: the fit uses
        ``robot.locked(lock)`` (:meth:`nedyn.Robot.locked`), so a log without those joints fits.
    rated_payload : float, optional
        The robot's rated payload (kg); default the datasheet value for a model name nedyn knows
        (:data:`nedyn.identification.plausibility.RATED_PAYLOADS`).  A mass above it is a flagged fit.
    payload_radius : float
        m: the payload lies within this distance of ``frame``'s origin; a centre of mass beyond it,
        or an inertia more than a body of that mass and size can have, is a flagged fit
        (:mod:`nedyn.identification.plausibility`).

    Returns
    -------
    PayloadEstimate
        ``fit_ok`` False (with ``warnings``) when the model does not explain the data, or the
        estimate is beyond the rated payload or a body's bounds.

    Raises
    ------
    ValueError
        Bad arrays; joint positions outside the model's limits (a log in degrees); torques beyond
        3 x the effort limits (a log in N mm); no torque signal; no motion; a motion that does not
        excite the payload at all; an unloaded run that is not the same motion.
    """
    independent_only(robot, "identify_payload")
    notes: list[str] = []
    smoothing = checks.positive(smoothing, "smoothing", unit="seconds")
    max_condition = checks.positive(max_condition, "max_condition", allow_inf=True)
    payload_radius = checks.positive(payload_radius, "payload_radius", unit="m")
    robot = _locked(robot, lock, notes)
    rated = plausibility.rated_payload_of(robot, rated_payload)
    t, q, tau, qd, qdd, tau_unloaded, context = from_logs(robot, t, q, tau, qd, qdd, tau_unloaded, notes)
    index, pose = robot.attachment(frame)
    _unseen_warning(robot, index)
    use_friction = bool(friction) and tau_unloaded is None
    rates = ("qd, qdd given" if qd is not None and qdd is not None else
             ("qd given, qdd estimated from it" if qd is not None else "qd, qdd estimated from q")
             + f" by a Savitzky-Golay filter (degree 4, {smoothing} s window)")
    t, q, qd, qdd, meas = measured_load(robot, t, q, tau, qd, qdd, tau_unloaded, smoothing)
    joints = carrying_joints(robot, index)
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
    pi, nuisance, constrained = consistent_payload(Ww, bw, theta, seen, null10, consistent, notes)
    theta_final = np.concatenate([pi, nuisance])
    pred_full = Yfull @ theta_final
    fit_ok, warned, diagnostics = guards.fit_quality(robot, t, meas, meas - pred_full, qd, joints, use_friction,
                                                     tau_unloaded is not None)
    white = spread.pop("white")
    diagnostics.update(spread)
    notes += [f"warning: {w}" for w in warned]
    diagnostics.update(context, lock=dict(lock or {}), payload_radius=payload_radius, rated_payload=rated[0],
                       rated_source=rated[1], friction=bool(use_friction), unloaded=tau_unloaded is not None)
    est = _estimate(robot, index, pose, _frame_name(robot, frame, index), pi, cov, seen[:10], condition,
                    dict(t=t, measured=meas, predicted=pred_full, residual=meas - pred_full,
                         friction=_friction_vector(robot, joints, theta_final) if use_friction else None,
                         constrained=constrained, fit_ok=fit_ok, warnings=warned, diagnostics=diagnostics,
                         notes=tuple(notes)), smoothing, white)
    return judged(est)


def _locked(robot, lock, notes):
    """``robot.locked(lock)`` (said in the notes), or ``robot`` itself without a lock."""
    if not lock:
        return robot
    locked = robot.locked(lock)
    notes.append("joints locked (their bodies merged into their parents): "
                 + ", ".join(f"{name} = {float(value):g}" for name, value in lock.items()))
    return locked


def judged(est: PayloadEstimate) -> PayloadEstimate:
    """``est`` flagged (``fit_ok`` False, a warning each) when beyond the rated payload or a body's bounds, or
    when motor currents' friction went unmodelled in a poor fit (:mod:`.plausibility`)."""
    d = est.diagnostics
    found = plausibility.bound_violations(est.mass, est.com, est.inertia, est.std, d.get("rated_payload"),
                                          d.get("payload_radius", PAYLOAD_RADIUS))
    currents = "current" in (d.get("torque_source") or {}).values()
    if currents and not est.fit_ok and not d.get("unloaded") and not d.get("friction"):
        found.append("likely cause: the torques come from motor currents, which carry the drives' friction and "
                     "the motors' own inertia; record an unloaded run (--unloaded) or identify friction jointly "
                     "(--friction)")
    if not found:
        return est
    return replace(est, fit_ok=False, warnings=est.warnings + tuple(found),
                   notes=est.notes + tuple(f"warning: {w}" for w in found))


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
        _setup=dict(smoothing=smoothing, robot=robot, seen_body=seen_body, lock=fields["diagnostics"].get("lock")),
        **fields)


def _friction_vector(robot, joints, theta):
    out = np.zeros(2 * robot.n)
    k = len(joints)
    out[np.array(joints)] = theta[10:10 + k]
    out[robot.n + np.array(joints)] = theta[10 + k:10 + 2 * k]
    return out
