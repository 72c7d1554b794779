"""A quick mass check from static poses: mass and centre of mass from the torques the arm holds at rest.

At rest (qd = qdd = 0) a payload's torque is its weight's: linear in the first four of its ten
parameters, tau_load = Y_g(q) [m, m c] (the payload columns of the regressor at rest).  A few
poses that turn the carrying body differently against gravity determine all four; the inertia
does not act at rest and is not estimated.  The load's torque is ``tau - tau_unloaded`` (the same
poses without the load) or ``tau - gravity_torques(robot, q)`` (the model must be right).

Rows are weighted by each joint's rms torque over the poses (a noise proportional to the
signal, as a sensor's resolution is), standard deviations are least squares' (sigma^2 (A^T A)^-1
with sigma from the residual), and the poses' conditioning -- the condition number of the
column-scaled regressor -- is reported; above :data:`MAX_CONDITION` the poses are too alike
(a warning, and the fit is flagged).  :func:`static_poses` suggests a well-spread set.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.dynamics.terms import gravity_torques
from nedyn.identification.frames import frame_map
from nedyn.identification.measurement import carrying_joints, payload_columns
from nedyn.identification.plausibility import PAYLOAD_RADIUS, bound_violations, check_effort, rated_payload_of

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

MAX_CONDITION = 100.0       # condition number of the scaled static regressor above which the poses are too alike
MIN_POSES = 3
UNSEEN = 1e7                # a condition number above this: some combination of mass and com is not seen at all
STILL = 1e-3                # rad (or m): samples within this of a segment's first belong to one still pose
HOLD = 0.25                 # s: a still segment shorter than this is motion, not a pose


@dataclass(frozen=True)
class StaticEstimate:
    """Mass and centre of mass from static poses (:func:`identify_payload_static`).

    Attributes
    ----------
    mass, mass_std : float  kg
    com, com_std : (3,)  m, in frame ``frame``
    frame : str ; body : int ; body_name : str
    condition : float  condition number of the column-scaled regressor (the poses' conditioning)
    poses : (P, n)  the joint positions used (rad, m)
    residual : (P, n)  load torque minus its fit (N m, N)
    fit_ok : bool ; warnings : tuple of str  as for :class:`PayloadEstimate` (conditioning, rated payload, bounds)
    notes : tuple of str
    """

    mass: float
    com: NDArray[np.float64]
    mass_std: float
    com_std: NDArray[np.float64]
    frame: str
    body: int
    body_name: str
    condition: float
    poses: NDArray[np.float64]
    residual: NDArray[np.float64]
    fit_ok: bool = True
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def values(self) -> dict[str, float]:
        """mass (kg) and com_x, com_y, com_z (m) by name."""
        return dict(zip(("mass", "com_x", "com_y", "com_z"), [self.mass, *map(float, self.com)], strict=True))

    @property
    def std(self) -> dict[str, float]:
        """Their standard deviations, by name."""
        return dict(zip(("mass", "com_x", "com_y", "com_z"), [self.mass_std, *map(float, self.com_std)],
                        strict=True))


def _scaled(A):
    """A with unit-norm columns, and the condition number of that."""
    norms = np.linalg.norm(A, axis=0)
    scaled = A / np.where(norms > 0, norms, 1.0)
    s = np.linalg.svd(scaled, compute_uv=False)
    return scaled, float(s[0] / s[-1]) if s[-1] > 0 else np.inf


def _static_columns(robot, q, index, joints):
    zero = np.zeros_like(q)
    return payload_columns(robot, q, zero, zero, index, False)[:, joints, :4]       # (P, k, 4): m, m c


def _checked_poses(robot, q_poses, tau_poses, tau_unloaded):
    q = np.atleast_2d(np.asarray(q_poses, dtype=float))
    tau = np.atleast_2d(np.asarray(tau_poses, dtype=float))
    if q.ndim != 2 or q.shape[1] != robot.n or tau.shape != q.shape:
        raise ValueError(f"q_poses, tau_poses: expected two (poses, {robot.n}) arrays, got {q.shape} and {tau.shape}")
    if q.shape[0] < MIN_POSES:
        raise ValueError(f"q_poses: {q.shape[0]} poses are too few; the mass and centre of mass need at least "
                         f"{MIN_POSES} well-spread ones (nedyn.static_poses suggests a set)")
    for name, x in (("q_poses", q), ("tau_poses", tau)):
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name}: NaN or infinite value")
    check_effort(robot, tau, "tau_poses")
    if tau_unloaded is None:
        return q, tau - gravity_torques(robot, q), "load torque = tau - gravity_torques(model)"
    unloaded = np.atleast_2d(np.asarray(tau_unloaded, dtype=float))
    if unloaded.shape != q.shape or not np.all(np.isfinite(unloaded)):
        raise ValueError(f"tau_unloaded: expected a finite ({q.shape[0]}, {robot.n}) array, got {unloaded.shape}")
    check_effort(robot, unloaded, "tau_unloaded")
    return q, tau - unloaded, "load torque = tau - tau_unloaded (the same poses without the load)"


def identify_payload_static(robot: Robot, q_poses: ArrayLike, tau_poses: ArrayLike,
                            tau_unloaded: ArrayLike | None = None, frame: int | str | None = None,
                            lock: Mapping[str, float] | None = None, rated_payload: float | None = None,
                            payload_radius: float = PAYLOAD_RADIUS) -> StaticEstimate:
    """Mass and centre of mass of a payload from the torques of a few static poses (module docstring).

    Parameters
    ----------
    robot : nedyn.Robot  without the payload
    q_poses, tau_poses : (P, n)  joint positions (rad, m) and torques (N m, N) held at rest, P >= 3
    tau_unloaded : (P, n), optional  the same poses without the payload
    frame : int or str, optional  the body or frame carrying the payload (default the last body)
    lock, rated_payload, payload_radius : as for :func:`nedyn.identify_payload`

    Returns
    -------
    StaticEstimate
    """
    robot = robot.locked(lock) if lock else robot
    q, meas, how = _checked_poses(robot, q_poses, tau_poses, tau_unloaded)
    index, pose = robot.attachment(frame)
    joints = carrying_joints(robot, index)
    Y, b = _static_columns(robot, q, index, joints), meas[:, joints]
    weights = 1.0 / np.maximum(np.sqrt(np.mean(np.asarray(tau_poses, dtype=float)[:, joints] ** 2, axis=0)), 1e-9)
    A, rhs = (Y * weights[None, :, None]).reshape(-1, 4), (b * weights[None, :]).reshape(-1)
    condition = _scaled(A)[1]
    if not condition < UNSEEN:
        raise ValueError("q_poses: the poses do not determine the mass and the centre of mass (they turn the "
                         f"carrying body '{robot.bodies[index].name}' too little against gravity); use poses that "
                         "differ in the wrist's orientation, e.g. nedyn.static_poses")
    x, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    res = rhs - A @ x
    sigma2 = float(res @ res) / max(A.shape[0] - 4, 1)
    cov = sigma2 * np.linalg.inv(A.T @ A)
    pi10 = np.zeros(10)
    pi10[:4] = x
    D, offset = frame_map(np.asarray(pose, dtype=float))
    com = D[1:4, 1:4] @ (x[1:4] / x[0]) + offset[1:4]
    J = np.zeros((4, 4))        # d(mass, com in the frame) / d(m, m c)
    J[0, 0] = 1.0
    J[1:, 0] = -D[1:4, 1:4] @ x[1:4] / x[0] ** 2
    J[1:, 1:] = D[1:4, 1:4] / x[0]
    std = np.sqrt(np.maximum(np.diag(J @ cov @ J.T), 0.0))
    residual = np.zeros_like(meas)
    residual[:, joints] = b - Y @ x
    name = frame if isinstance(frame, str) else robot.bodies[index].name
    est = StaticEstimate(mass=float(x[0]), com=com, mass_std=float(std[0]), com_std=std[1:], frame=name, body=index,
                         body_name=robot.bodies[index].name, condition=condition, poses=q, residual=residual,
                         notes=(how, f"{q.shape[0]} static poses; condition number of the scaled regressor "
                                     f"{condition:.3g} (above {MAX_CONDITION:g}: the poses are too alike)"))
    return _judged_static(robot, est, rated_payload, payload_radius)


def _judged_static(robot, est, rated_payload, payload_radius):
    rated = rated_payload_of(robot, rated_payload)
    found = bound_violations(est.mass, est.com, np.zeros((3, 3)), est.std, rated[0], payload_radius)
    if est.condition > MAX_CONDITION:
        msg = (f"the static poses are too alike (condition number {est.condition:.3g}, above {MAX_CONDITION:g}); "
               "use poses that turn the wrist further, e.g. nedyn.static_poses")
        warnings.warn(msg, UserWarning, stacklevel=3)
        found.insert(0, msg)
    diagnostics = dict(rated_payload=rated[0], rated_source=rated[1], payload_radius=payload_radius)
    return replace(est, fit_ok=not found, warnings=tuple(found), diagnostics=diagnostics,
                   notes=est.notes + tuple(f"warning: {w}" for w in found))


def _candidates(robot, joints, count, rng):
    lower, upper = robot.lower.astype(float), robot.upper.astype(float)
    lo = np.where(np.isfinite(lower), lower, -np.pi)
    hi = np.where(np.isfinite(upper), upper, np.pi)
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)        # one turn is every orientation
    middle, half = 0.5 * (lo + hi), 0.4 * (hi - lo)               # the middle 80 % of each range
    q = np.tile(middle, (count, 1))
    moving = [j for j in joints if j != joints[0]]                # the first joint only spins the arm about gravity
    q[:, moving] = middle[moving] + half[moving] * rng.uniform(-1.0, 1.0, (count, len(moving)))
    return q


def static_poses(robot: Robot, count: int = 6, frame: int | str | None = None, seed: int = 0,
                 candidates: int = 2000) -> NDArray[np.float64]:
    """``count`` static poses (count, n) that determine a payload's mass and centre of mass well.

    Chosen among ``candidates`` random poses (the middle 80 % of each joint's range; joints that do
    not carry ``frame`` at their range's middle) greedily by D-optimality of the scaled static
    regressor, then improved by exchanges.  Check them for collisions with the cell before use.
    """
    if count < MIN_POSES:
        raise ValueError(f"count: expected at least {MIN_POSES} poses, got {count}")
    rng = np.random.default_rng(seed)
    index, _ = robot.attachment(frame)
    joints = carrying_joints(robot, index)
    pool = _candidates(robot, joints, int(candidates), rng)
    rows = _static_columns(robot, pool, index, joints)           # (C, k, 4)
    # each joint's rows weighted as the fit weights them: by the joint's typical torque (the arm's own weight)
    typical = np.sqrt(np.mean(gravity_torques(robot, pool)[:, joints] ** 2, axis=0))
    rows = rows / np.maximum(typical, 1e-9 * max(typical.max(), 1e-300))[None, :, None]
    scale = np.linalg.norm(rows.reshape(-1, 4), axis=0)
    rows = rows / np.where(scale > 0, scale, 1.0)
    info = np.einsum("cki,ckj->cij", rows, rows)                  # each pose's information (4 x 4)

    def best_with(rest):
        """The candidate that, added to ``rest``, maximises log det of the information (all at once)."""
        sign, value = np.linalg.slogdet(info[rest].sum(axis=0) + info + 1e-9 * np.eye(4))
        value = np.where(sign > 0, value, -np.inf)
        value[rest] = -np.inf
        return int(np.argmax(value))

    chosen: list[int] = []
    for _ in range(count):
        chosen.append(best_with(chosen))
    for _ in range(2):                                            # exchange passes
        for k in range(count):
            chosen[k] = best_with(chosen[:k] + chosen[k + 1:])
    return pool[chosen]


def still_poses(t: ArrayLike, q: ArrayLike, tau: ArrayLike, still: float = STILL, hold: float = HOLD
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[tuple[float, float]]]:
    """(q, tau, spans): each still segment of a log averaged into one pose.

    A segment is a run of samples within ``still`` (rad, m) of its first sample on every joint,
    lasting ``hold`` s or more (its samples times the median step: a table of one row per pose with
    t = 0, 1, 2, ... is one pose a row).  ``spans``: each segment's first and last stamp (s).
    """
    t, q, tau = np.asarray(t, dtype=float), np.asarray(q, dtype=float), np.asarray(tau, dtype=float)
    step = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    out_q, out_tau, spans, start = [], [], [], 0
    for k in range(1, t.size + 1):
        if k < t.size and np.all(np.abs(q[k] - q[start]) <= still):
            continue
        if (k - start) * step >= hold:
            out_q.append(q[start:k].mean(axis=0))
            out_tau.append(tau[start:k].mean(axis=0))
            spans.append((float(t[start]), float(t[k - 1])))
        start = k
    return np.array(out_q).reshape(-1, q.shape[1]), np.array(out_tau).reshape(-1, q.shape[1]), spans
