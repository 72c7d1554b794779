"""A payload from a wrist force/torque sensor: the ten parameters and the sensor's bias, by linear least squares.

Convention (nedyn's): the wrench ``[f, n]`` is the one the sensor exerts **on the load**, in the
sensor's axes, the moment about the sensor frame's origin O.  A load hanging still then reads
f = -m g (upwards).  Most sensors report the opposite -- the wrench the load exerts on them -- and
are read with ``sign=-1``; a fit whose mass comes out negative says so.  Newton and Euler for the
load, in the sensor frame (g the gravity vector there, a the acceleration of O, omega the angular
velocity; h = m c, I_O the inertia about O), the form of Kubus, Kroeger and Wahl (ICRA 2008)::

    f = m (a - g) + omega_dot x h + omega x (omega x h)
    n = I_O omega_dot + omega x (I_O omega) + h x (a - g)

is linear in pi = [m, h, I_O] (nedyn's order, :func:`nedyn.inertial_parameters`); with a constant
bias b (6) of the sensor, each sample gives six rows of ``[A(a - g, omega, omega_dot) | 1] [pi; b]``.
The sensor's motion comes from the robot's kinematics at the logged joint positions
(velocities and accelerations by the zero-phase Savitzky-Golay differentiation used elsewhere), or
from a given orientation (and optionally position) differentiated the same way.  Channels are
weighted by the inverse of their residual noise: three weighted solves, each setting the weights
from its residuals' rms per channel, then a final solve with the last weights; the covariance is the HAC one of
:mod:`.uncertainty`, an impossible body is made consistent by the constrained solve, and the fit
is flagged when its residual follows the motion (as :mod:`.guards` does for joint torques).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn import checks
from nedyn.identification import consistency as cs
from nedyn.identification.base_parameters import visible_subspace
from nedyn.identification.constrained import consistent_payload
from nedyn.identification.estimate import PayloadEstimate
from nedyn.identification.frames import in_frame, matrix
from nedyn.identification.guards import MAX_SYSTEMATIC, systematic_residual
from nedyn.identification.uncertainty import hac_covariance
from nedyn.logs.signals import derivatives

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.logs.log import Log
    from nedyn.model.robot import Robot

CHANNELS = ("fx", "fy", "fz", "nx", "ny", "nz")
DATA_TOL = 1e-6


def _skew(v):
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _inertia_map(v):
    """(..., 3, 6): I v for I's entries in nedyn's order (ixx, ixy, iyy, ixz, iyz, izz)."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    zero = np.zeros_like(x)
    return np.stack([np.stack([x, y, zero, z, zero, zero], -1), np.stack([zero, x, y, zero, z, zero], -1),
                     np.stack([zero, zero, zero, x, y, z], -1)], -2)


def ft_regressor(omega: ArrayLike, omega_dot: ArrayLike, acceleration: ArrayLike, gravity: ArrayLike
                 ) -> NDArray[np.float64]:
    """(N, 6, 10) rows of the wrench in pi = [m, m c, I_O] (module docstring), all vectors in the sensor's axes."""
    w, wd, a, g = (np.asarray(x, dtype=float) for x in (omega, omega_dot, acceleration, gravity))
    N = w.shape[0]
    A = np.zeros((N, 6, 10))
    lin = a - g
    A[:, :3, 0] = lin
    A[:, :3, 1:4] = _skew(wd) + _skew(w) @ _skew(w)
    A[:, 3:, 1:4] = -_skew(lin)
    A[:, 3:, 4:] = _inertia_map(wd) + _skew(w) @ _inertia_map(w)
    return A


def _rotation_rates(t, R, smoothing):
    """omega and omega_dot (sensor axes) of orientations R (N, 3, 3) by differentiating their entries."""
    flat = R.reshape(-1, 9)
    smooth, rate, _ = derivatives(t, flat, smoothing)
    Rs, Rd = smooth.reshape(-1, 3, 3), rate.reshape(-1, 3, 3)
    W = np.einsum("nji,njk->nik", Rs, Rd)              # R^T R_dot = [omega]x in the sensor's axes
    omega = 0.5 * np.stack([W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], -1)
    _, omega_dot, _ = derivatives(t, omega, smoothing)   # d/dt of the body-axes omega is omega_dot there
    return omega, omega_dot


def _orientations(orientation):
    R = np.asarray(orientation, dtype=float)
    if R.ndim == 2 and R.shape[1] == 4:                  # quaternions w, x, y, z
        from scipy.spatial.transform import Rotation

        R = Rotation.from_quat(R[:, [1, 2, 3, 0]]).as_matrix()
    if R.ndim != 3 or R.shape[1:] != (3, 3):
        raise ValueError(f"orientation: expected (N, 3, 3) rotations (world <- sensor) or (N, 4) quaternions "
                         f"[w, x, y, z], got shape {R.shape}")
    return R


def sensor_motion(t, robot=None, q=None, frame=None, orientation=None, position=None, smoothing=0.1, notes=None):
    """(R world<-sensor (N,3,3), omega, omega_dot, a (N,3) in the sensor's axes, gravity (3,) in the world)."""
    notes = [] if notes is None else notes
    if robot is not None and q is not None:
        from nedyn.dynamics.kinematics import link_kinematics

        index, pose = robot.attachment(frame)
        qs, qd, qdd = derivatives(t, np.asarray(q, dtype=float), smoothing)
        kin = link_kinematics(robot, qs, qd, qdd, axes="local")
        rot, p = np.asarray(pose, dtype=float)[:3, :3], np.asarray(pose, dtype=float)[:3, 3]
        w, wd, a = kin.omega[:, index], kin.omega_dot[:, index], kin.acceleration[:, index]
        a = a + np.cross(wd, p) + np.cross(w, np.cross(w, p))
        notes.append(f"sensor motion from the kinematics of '{robot.name}' at the logged q (Savitzky-Golay, "
                     f"{smoothing} s)")
        return (kin.rotation[:, index] @ rot, w @ rot, wd @ rot, a @ rot, np.asarray(robot.gravity, dtype=float))
    if orientation is None:
        raise ValueError("orientation: an F/T log needs the sensor's orientation: give orientation= (world <- "
                         "sensor rotations), or robot= and q= to compute it from the kinematics")
    R = _orientations(orientation)
    omega, omega_dot = _rotation_rates(t, R, smoothing)
    if position is None:
        a = np.zeros_like(omega)
        notes.append("sensor orientation given, no position: the sensor's linear acceleration taken as zero")
    else:
        _, _, acc = derivatives(t, np.asarray(position, dtype=float), smoothing)
        a = np.einsum("nji,nj->ni", R, acc)
    return R, omega, omega_dot, a, np.array([0.0, 0.0, -9.81])


def _solve(Y, b):
    """Channel-weighted least squares: three solves re-weighting the channels by their residuals' rms, then the
    final solve; (theta, Ww, bw, weighted rows, weighted residual)."""
    N, k, p = Y.shape
    weights = np.ones(k)
    for _ in range(3):
        Yw = Y * weights[None, :, None]
        theta = np.linalg.lstsq(Yw.reshape(N * k, p), (b * weights).reshape(-1), rcond=DATA_TOL)[0]
        sigma = np.sqrt(np.mean((b - Y @ theta) ** 2, axis=0))
        top = sigma.max()
        weights = top / np.maximum(sigma, 1e-12 * top) if top > 0 else np.ones(k)
    Yw = Y * weights[None, :, None]
    Ww, bw = Yw.reshape(N * k, p), (b * weights).reshape(-1)
    theta = np.linalg.lstsq(Ww, bw, rcond=DATA_TOL)[0]
    return theta, Ww, bw, Yw, (bw - Ww @ theta).reshape(N, k)


def parameters_in(pi10: NDArray[np.float64], pose: NDArray[np.float64]) -> NDArray[np.float64]:
    """[m, m c, I_O] of a body given in a frame at ``pose`` (4x4) in another frame, in that other frame (linear).

    With ``r' = R r + p``: ``h' = R h + m p``,
    ``I_O' = R I_O R^T + m (|p|^2 1 - p p^T) + 2 (p . R h) 1 - p (R h)^T - (R h) p^T``.
    """
    m, h, inertia = pi10[0], pi10[1:4], matrix(pi10[4:])
    R, p = pose[:3, :3], pose[:3, 3]
    hb = R @ h
    Ib = (R @ inertia @ R.T + m * (p @ p * np.eye(3) - np.outer(p, p)) + 2 * (p @ hb) * np.eye(3)
          - np.outer(p, hb) - np.outer(hb, p))
    return np.concatenate([[m], hb + m * p, [Ib[0, 0], Ib[0, 1], Ib[1, 1], Ib[0, 2], Ib[1, 2], Ib[2, 2]]])


def _unpack(t, wrench, robot, q):
    """(t, wrench, q, the wrench's axes) from arrays or a Log (its wrench and q)."""
    from nedyn.logs.log import Log

    axes = "sensor"
    if isinstance(t, Log):
        log = t.for_robot(robot) if robot is not None else t
        if log.wrench is None:
            raise ValueError(f"wrench: the log {log.source} holds no force/torque sensor wrench")
        t, wrench, q, axes = log.t, log.wrench, (log.q if q is None else q), log.wrench_axes
    if wrench is None:
        raise ValueError("wrench: the sensor's force and moment (N, 6) are needed (or a nedyn.Log with them)")
    return np.asarray(t, dtype=float), np.asarray(wrench, dtype=float), q, axes


def identify_payload_ft(t: ArrayLike | Log, wrench: ArrayLike | None = None, orientation: ArrayLike | None = None,
                        robot: Robot | None = None, q: ArrayLike | None = None, frame: int | str | None = None,
                        sign: float = 1.0, position: ArrayLike | None = None, axes: str | None = None,
                        smoothing: float = 0.1, consistent: bool = True) -> PayloadEstimate:
    """The ten inertial parameters of a load, and the sensor's bias, from a wrist force/torque sensor.

    Parameters
    ----------
    t : (N,) evenly spaced stamps (s), or a :class:`nedyn.Log` with ``wrench`` (and ``q``)
    wrench : (N, 6)  force (N) and moment (N m) of the sensor on the load, in the sensor's axes (module docstring)
    orientation : (N, 3, 3) or (N, 4), optional  world <- sensor rotations, or quaternions [w, x, y, z]
    robot, q : optional  the robot and its joint positions (rad, m): the sensor's motion from the kinematics
    frame : int or str, optional  the robot's frame the sensor measures in (``tool0``); default the last body
    sign : {1, -1}  -1 for a sensor reporting the wrench the load exerts on it
    position : (N, 3), optional  the sensor's world position (m), for its linear acceleration without a robot
    axes : {"sensor", "world"}, optional  the wrench's axes (default: the log's; UR's ``actual_TCP_force`` is world)
    smoothing : float  s, the derivative filter's window
    consistent : bool  make an impossible body consistent by the constrained solve

    Returns
    -------
    PayloadEstimate
        In the sensor's frame; ``diagnostics["bias"]`` the six offsets (N, N m) with their std.
    """
    notes: list[str] = []
    smoothing = checks.positive(smoothing, "smoothing", unit="seconds")
    if sign not in (1, -1):
        raise ValueError(f"sign: expected 1 or -1, got {sign!r}")
    stamps, w, q, log_axes = _unpack(t, wrench, robot, q)
    if w.ndim != 2 or w.shape != (stamps.size, 6) or not np.all(np.isfinite(w)):
        raise ValueError(f"wrench: expected finite values of shape ({stamps.size}, 6), got {w.shape}")
    if robot is None and orientation is None:
        raise ValueError("orientation, robot: an F/T log needs the sensor's orientation: give orientation= (world "
                         "<- sensor), or robot= and q= to compute it from the kinematics")
    R, omega, omega_dot, acc, g_world = sensor_motion(stamps, robot, q, frame, orientation, position, smoothing, notes)
    if (axes or log_axes) == "world":         # world-axes wrench: into the sensor's
        w = np.concatenate([np.einsum("nji,nj->ni", R, w[:, :3]), np.einsum("nji,nj->ni", R, w[:, 3:])], axis=1)
        notes.append("wrench given in world axes, turned into the sensor's")
    w = sign * w
    Y = np.concatenate([ft_regressor(omega, omega_dot, acc, np.einsum("nji,j->ni", R, g_world)),
                        np.broadcast_to(np.eye(6), (stamps.size, 6, 6))], axis=2)
    return _fit(robot, frame, stamps, w, Y, consistent, notes)


def _fit(robot, frame, t, w, Y, consistent, notes):
    theta, Ww, bw, Yw, ew = _solve(Y, w)
    if theta[0] <= 0:
        raise ValueError(f"wrench: the fitted mass is {theta[0]:.4g} kg: the sensor reports the opposite sign (the "
                         "wrench the load exerts on it); pass sign=-1")
    cov, _, bandwidth = hac_covariance(Yw, ew, DATA_TOL)
    null10 = visible_subspace(Ww[:, :10], DATA_TOL)[1]
    seen = np.concatenate([np.linalg.norm(null10, axis=1) < 1e-6 if null10.size else np.ones(10, bool),
                           np.ones(6, bool)])
    pi, bias, constrained = consistent_payload(Ww, bw, theta, seen, null10, consistent, notes)
    residual = w - Y @ np.concatenate([pi, bias])
    load = w - bias
    excess = systematic_residual(t, residual)[0]
    systematic = float(np.sqrt(np.sum(np.maximum(excess, 0.0)) / max(np.sum(np.mean(load ** 2, axis=0)), 1e-300)))
    fit_ok = systematic <= MAX_SYSTEMATIC
    warned = () if fit_ok else (f"poor fit: the residual that follows the motion is {100 * systematic:.3g} % of the "
                                "load's wrench: the sensor's frame, sign, axes or timing may be wrong",)
    name, index, pose = "sensor", 0, np.eye(4)
    if robot is not None:
        index, pose = robot.attachment(frame)
        pose = np.asarray(pose, dtype=float)
        name = frame if isinstance(frame, str) else robot.bodies[index].name
    phys, mask = in_frame(pi, np.eye(4), seen[:10])          # in the sensor's frame, where pi is
    Jp = cs.physical_jacobian(pi)
    std = np.where(mask, np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", Jp, cov[:10, :10], Jp), 0.0)), np.nan)
    phys = np.where(mask, phys, np.nan)
    M = np.column_stack([parameters_in(e, pose) for e in np.eye(10)])     # sensor -> body frame (linear)
    bias_std = np.sqrt(np.maximum(np.diag(cov)[10:], 0.0))
    diagnostics: dict[str, Any] = dict(kind="ft", channels=CHANNELS, systematic=systematic, threshold=MAX_SYSTEMATIC,
                                       bandwidth=bandwidth, bias=dict(zip(CHANNELS, bias, strict=True)),
                                       bias_std=dict(zip(CHANNELS, bias_std, strict=True)))
    scaled = Ww[:, :10] / np.maximum(np.linalg.norm(Ww[:, :10], axis=0), 1e-300)
    return PayloadEstimate(
        mass=float(phys[0]), com=phys[1:4], inertia=matrix(phys[4:]), mass_std=float(std[0]), com_std=std[1:4],
        inertia_std=matrix(std[4:]), identifiable=tuple(n for n, ok in zip(cs.NAMES, mask, strict=True) if ok),
        not_identifiable=tuple(n for n, ok in zip(cs.NAMES, mask, strict=True) if not ok),
        condition=float(np.linalg.cond(scaled)), parameters=parameters_in(pi, pose), covariance=M @ cov[:10, :10] @ M.T,
        body=index, body_name=robot.bodies[index].name if robot is not None else "sensor", t=t, measured=load,
        predicted=load - residual, residual=residual, constrained=constrained, frame=name, frame_pose=pose,
        fit_ok=fit_ok, warnings=warned, diagnostics=diagnostics, notes=tuple(notes + [
            "wrench = [m (a - g) + wd x h + w x (w x h); I_O wd + w x I_O w + h x (a - g)] + bias (Kubus, Kroeger "
            "and Wahl 2008), linear least squares, channels weighted by their residual noise"]),
        _setup=dict(robot=robot, seen_body=seen[:10]))
