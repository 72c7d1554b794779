"""Excitation trajectories for identification: periodic finite Fourier series (Swevers et al., 1997).

    q_j(t) = c_j + sum_l ( s_jl sin(l w t) + k_jl cos(l w t) ),   w = 2 pi / period

Periodic, so every period excites the same way and averaging is possible; smooth, so the
velocities and accelerations from differentiated positions stay accurate.  Rest at ``t = 0``
(and so at every multiple of the period) is two linear conditions per joint,
sum_l l s_jl = 0 (velocity) and sum_l l^2 k_jl = 0 (acceleration), kept exactly by
optimising in their null space.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
import scipy.optimize

from nedyn import checks
from nedyn.dynamics.reduction import independent_only
from nedyn.identification.base_parameters import payload_rank
from nedyn.kernels import regressor as _k

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

# Fraction of each limit that the trajectory may use (room for tracking errors).
LIMIT_MARGIN = 0.9


@dataclass(frozen=True)
class FourierTrajectory:
    """A periodic joint trajectory; ``traj(t)`` gives ``(q, qd, qdd)``, each ``(..., n)`` for ``t`` of shape ``(...)``.

    Attributes
    ----------
    center : ndarray (n,)
        Offsets c_j of the joint positions (rad, m).
    sin, cos : ndarray (n, harmonics)
        Amplitudes s_jl, k_jl of the position's sine and cosine terms (rad, m).
    period : float
        Base period (s).
    duration : float
        The length of the experiment (s), a whole number of periods by default.
    condition : float
        Condition number of the payload regressor over the sampled trajectory.
    """

    center: NDArray[np.float64]
    sin: NDArray[np.float64]
    cos: NDArray[np.float64]
    period: float
    duration: float
    condition: float = float("nan")

    def __call__(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(q, qd, qdd)`` at times ``t`` (s), each ``t.shape + (n,)`` (rad, rad/s, rad/s^2; m, m/s, m/s^2)."""
        # outside [0, duration] it holds its end point at rest, like nedyn's other trajectories
        times = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        w = 2 * np.pi / self.period
        ln = np.arange(1, self.sin.shape[1] + 1) * w           # (H,)
        phase = times[..., None] * ln                              # (..., H)
        s, c = np.sin(phase), np.cos(phase)
        q = self.center + s @ self.sin.T + c @ self.cos.T
        qd = (c * ln) @ self.sin.T - (s * ln) @ self.cos.T
        qdd = -(s * ln ** 2) @ self.sin.T - (c * ln ** 2) @ self.cos.T
        return q, qd, qdd

    def sample(self, rate: float
               ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Time stamps ``0, 1/rate, ..`` up to ``duration`` inclusive, and (q, qd, qdd) at them."""
        t = np.arange(round(float(self.duration * rate)) + 1) / rate
        return (t,) + self(t)


def _rest_basis(harmonics):
    """Bases of the amplitudes at rest for t = 0, with a spectrum falling as 1/l.

    With s_l = a_l / l and k_l = b_l / l the rest conditions read sum a_l = 0 and
    sum l b_l = 0; the columns returned map free coordinates to (s_l) and (k_l)."""
    ell = np.arange(1, harmonics + 1, dtype=float)
    return (scipy.linalg.null_space(np.ones((1, harmonics))) / ell[:, None],
            scipy.linalg.null_space(ell[None, :]) / ell[:, None])


def _check_arguments(duration, harmonics, period, margin, iterations, samples):
    """The scalar arguments of :func:`excitation_trajectory`, checked; the period rounded to fit the duration."""
    duration = checks.positive(duration, "duration", unit="seconds")
    harmonics = checks.count(harmonics, "harmonics (two go to the rest conditions)", minimum=3, maximum=100)
    if period is None:
        period = duration
    else:
        period = checks.positive(period, "period", unit="seconds")
        # a whole number of periods, so that the motion also ends at rest
        period = duration / max(1, round(duration / period))
    return (duration, harmonics, period, checks.fraction(margin, "margin"),
            checks.count(iterations, "iterations"),
            checks.count(samples, "samples (per period)", minimum=2 * harmonics + 1, maximum=100_000))


def _joint_values(value, name, n, positive=False):
    """A scalar or (n,) array of finite numbers (positive ones, inf allowed, with ``positive``)."""
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number or one per joint ({n},), got {value!r}") from None
    bad = ~(arr > 0) if positive else ~np.isfinite(arr)
    if bad.any():
        rule = "positive (inf: no limit)" if positive else "finite"
        raise ValueError(f"{name}: must be {rule}, got {arr[bad][0]} for joint {int(np.argmax(bad)) + 1}")
    return arr


def _limits(robot, acceleration_limit):
    lo, hi = robot.lower, robot.upper
    finite = np.isfinite(lo) & np.isfinite(hi)
    lo, hi = np.where(finite, lo, 0.0), np.where(finite, hi, 0.0)
    center = np.where(finite, 0.5 * (lo + hi), 0.0)
    half = np.where(finite, 0.5 * (hi - lo), np.pi)
    half = np.minimum(half, np.pi)     # a whole turn each way excites nothing more
    vel = np.where(np.isfinite(robot.velocity_limit), robot.velocity_limit, np.pi)
    acc = np.full(robot.n, np.inf) if acceleration_limit is None else \
        _joint_values(acceleration_limit, "acceleration_limit", robot.n, positive=True)
    return center, half, vel, acc


def _fit_limits(traj, t, half, vel, acc, margin):
    """Scale the amplitudes so the trajectory uses ``margin`` of the tightest limit."""
    q, qd, qdd = traj(t)
    ratio = max(np.max(np.abs(q - traj.center) / half), np.max(np.abs(qd) / vel), np.max(np.abs(qdd) / acc))
    s = margin / ratio if ratio > 0 else 1.0
    return FourierTrajectory(traj.center, traj.sin * s, traj.cos * s, traj.period, traj.duration)


def payload_condition(robot, q, qd, qdd, body, rank=10):
    """Condition number of the payload regressor (the 10 columns of body index ``body``) stacked over samples.

    ``q, qd, qdd``: (samples, n).  ``rank``: how many of the ten parameter directions the robot
    can see at all (see :func:`nedyn.identification.base_parameters.payload_directions`); the
    condition number is that of those directions, the ratio of the largest singular value to
    the ``rank``-th (from the 10x10 Gram matrix, built in one compiled loop)."""
    G = np.empty((10, 10))
    flat = [np.ascontiguousarray(x, dtype=float) for x in (q, qd, qdd)]
    if _k.payload_gram(robot.compiled.array, *flat, body, G):
        raise ValueError("q, qd, qdd must be finite")
    ev = np.linalg.eigvalsh(G)[::-1]            # squared singular values
    low = ev[rank - 1]
    return float(np.sqrt(ev[0] / low)) if low > 0 else np.inf


def excitation_trajectory(robot: Robot, duration: float, harmonics: int = 5, seed: int = 0, period: float | None = None,
                          frame: int | str | None = None, center: ArrayLike | None = None,
                          acceleration_limit: ArrayLike | None = None, margin: float = LIMIT_MARGIN,
                          iterations: int = 40, samples: int = 100) -> FourierTrajectory:
    """A periodic excitation trajectory that keeps a low condition number of the payload regressor.

    Parameters
    ----------
    robot : nedyn.Robot
    duration : float
        Length of the experiment (s).
    harmonics : int
        Number of harmonics of the Fourier series (at least 3: two go to the rest conditions).
    seed : int
        Seed of the random start of the optimisation (the result is deterministic for a seed).
    period : float, optional
        Base period (s); default ``duration`` (one period).  A shorter period repeats the motion;
        it is rounded so that ``duration`` holds a whole number of periods.
    frame : int or str, optional
        Body (index, body or joint name), or a frame the model keeps on it (``tool0``), whose
        payload is to be identified; default the last body.
    center : (n,) array, optional
        Mean joint positions; default the middle of the joint limits (0 where unlimited).
    acceleration_limit : float or (n,) array, optional
        Joint acceleration limits (rad/s^2); none by default.
    margin : float
        Fraction of every position (about ``center``, at most +-pi), velocity and acceleration
        limit the trajectory may use (unknown velocity limits count as pi rad/s).
    iterations : int
        Iterations of the optimiser (SciPy's L-BFGS-B) on the condition number.
    samples : int
        Samples per period at which the limits and the condition number are evaluated.

    Returns
    -------
    FourierTrajectory
        At rest (qd = qdd = 0) at t = 0 and at every multiple of the period.
    """
    independent_only(robot, "excitation_trajectory")
    duration, harmonics, period, margin, iterations, samples = _check_arguments(
        duration, harmonics, period, margin, iterations, samples)
    index = robot.attachment(frame)[0]     # a frame's name excites the body it is fixed to
    c0, half, vel, acc = _limits(robot, acceleration_limit)
    if center is not None:
        c0 = _joint_values(center, "center", robot.n)
    bs, bc = _rest_basis(harmonics)
    n, ks, kc = robot.n, bs.shape[1], bc.shape[1]
    t = np.linspace(0.0, period, samples, endpoint=False)
    rank = payload_rank(robot, index)

    def build(x: NDArray[np.float64]) -> FourierTrajectory:
        xs = x[:n * ks].reshape(n, ks)
        xc = x[n * ks:].reshape(n, kc)
        raw = FourierTrajectory(c0, xs @ bs.T, xc @ bc.T, period, float(duration))
        return _fit_limits(raw, t, half, vel, acc, margin)

    def cost(x: NDArray[np.float64]) -> float:
        traj = build(x)
        cond = payload_condition(robot, *traj(t), index, rank)
        return np.log(cond) if np.isfinite(cond) else 1e3

    rng = np.random.default_rng(seed)
    starts = [rng.normal(size=n * (ks + kc)) for _ in range(8)]
    x0 = min(starts, key=cost)
    res = scipy.optimize.minimize(cost, x0, method="L-BFGS-B", options=dict(maxiter=iterations))
    x = res.x if res.fun <= cost(x0) else x0
    best = build(x)
    cond = payload_condition(robot, *best(t), index, rank)
    return FourierTrajectory(best.center, best.sin, best.cos, period, float(duration), cond)
