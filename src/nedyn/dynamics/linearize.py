"""Linearisation of the equations of motion for control: x = (q, qd), u = tau, xdot = f(x, u).

    f(x, u) = (qd, FD(q, qd, tau)),   A = df/dx = [[0, 1], [dqdd/dq, dqdd/dqd]],   B = df/du = [[0], [M^-1]]

from the analytic forward-dynamics derivatives (:func:`nedyn.forward_dynamics_derivatives`);
with a sampling period ``dt``, the zero-order-hold discretisation x[k+1] = Ad x[k] + Bd u[k] of the
deviations, ``[[Ad, Bd], [0, 1]] = expm([[A, B], [0, 0]] dt)`` (SciPy's matrix exponential).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from nedyn import checks
from nedyn.dynamics.batch import check_robot
from nedyn.dynamics.derivatives import forward_dynamics_derivatives
from nedyn.dynamics.inputs import as_joint_array
from nedyn.dynamics.inverse import inverse_dynamics

if TYPE_CHECKING:
    from nedyn.model.robot import Robot


@dataclass(frozen=True, eq=False)
class Linearization:
    """The linearised dynamics at an operating point (an immutable record); ``A, B = lin`` unpacks it.

    Attributes
    ----------
    A : ndarray (..., 2n, 2n)
        State matrix of the deviations (q - q0, qd - qd0): continuous (1/s, 1/s^2 blocks), or the
        discrete Ad when ``dt`` is given.
    B : ndarray (..., 2n, n)
        Input matrix (per N m or N of joint torque), continuous or the zero-order-hold Bd.
    q, qd, tau : ndarray (..., n)
        The operating point (rad, rad/s, N m; m, m/s, N for prismatic joints).
    qdd : ndarray (..., n)
        FD(q, qd, tau) there: zero at an equilibrium (qd = 0 and tau the gravity torques), else the
        drift the deviations are measured around.
    dt : float or None
        The sampling period of a discrete model (s), None for the continuous one.
    """

    A: np.ndarray
    B: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    qdd: np.ndarray
    dt: float | None = None

    def __iter__(self) -> Iterator[np.ndarray]:
        """``A, B = nedyn.linearize(...)``."""
        yield self.A
        yield self.B


def _zero_order_hold(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad, Bd) from the exponential of the augmented matrix [[A, B], [0, 0]] dt (batched)."""
    from scipy.linalg import expm  # here, not at import: `import nedyn` stays light

    states, inputs = a.shape[-1], b.shape[-1]
    big = np.zeros(a.shape[:-2] + (states + inputs, states + inputs))
    big[..., :states, :states] = a * dt
    big[..., :states, states:] = b * dt
    e = expm(big)
    return e[..., :states, :states], e[..., :states, states:]


def linearize(robot: Robot, q: ArrayLike, qd: ArrayLike, tau: ArrayLike | None = None,
              dt: float | None = None) -> Linearization:
    """Linearise xdot = f(x, u) (x = (q, qd), u = tau) at a state, continuous or zero-order-hold discrete.

    Parameters
    ----------
    robot : nedyn.Robot
        Friction and armature included (Coulomb friction's derivative taken as 0, see
        :mod:`nedyn.dynamics.derivatives`).
    q, qd : array_like, shape (n,) or (..., n)
        The operating point (rad, m; rad/s, m/s).
    tau : array_like, shape (n,) or (..., n), optional
        The torque there; default the torque that holds qdd = 0 (``nonlinear_effects``): at qd = 0 the
        gravity torques, which make the point an equilibrium.
    dt : float, optional
        Sampling period (s): return the zero-order-hold discretisation of the deviations instead.

    Returns
    -------
    Linearization
        ``.A (..., 2n, 2n)``, ``.B (..., 2n, n)`` (``A, B = linearize(...)``) and the operating point.
    """
    n = check_robot(robot).n
    q, qd = as_joint_array(q, "q", n), as_joint_array(qd, "qd", n)
    if dt is not None:
        dt = checks.positive(dt, "dt", unit="seconds (the sampling period)")
    if tau is None:
        tau = inverse_dynamics(robot, q, qd, np.zeros(n))
    fd = forward_dynamics_derivatives(robot, q, qd, tau)
    batch = fd.qdd.shape[:-1]
    a = np.zeros(batch + (2 * n, 2 * n))
    a[..., :n, n:] = np.eye(n)
    a[..., n:, :n] = fd.dqdd_dq
    a[..., n:, n:] = fd.dqdd_dqd
    b = np.zeros(batch + (2 * n, n))
    b[..., n:, :] = fd.Minv
    if dt is not None:
        a, b = _zero_order_hold(a, b, dt)
    shape = batch + (n,)
    q, qd, tau = (np.array(np.broadcast_to(x, shape)) for x in (q, qd, np.asarray(tau, dtype=float)))
    return Linearization(a, b, q, qd, tau, fd.qdd, dt)
