"""Model-based joint controllers: ``tau = controller(t, q, qd, ref)`` with ``ref = (q_ref, qd_ref, qdd_ref)``.

The ``model`` a controller holds may differ from the simulated plant: give the plant a
payload the model does not know and the tracking error shows it; add the payload to the
model (after calibrating it) and the error goes back down.  :class:`LinearQuadratic`
regulates the arm to one equilibrium (the point its gain was designed at).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.dynamics.inverse import inverse_dynamics
from nedyn.dynamics.linearize import Linearization, linearize
from nedyn.dynamics.terms import gravity_torques
from nedyn.simulation.trajectory import joint_vector

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot
    from nedyn.simulation.trajectory import Motion


def _gain(value: ArrayLike, name: str, n: int) -> NDArray[np.float64]:
    arr = np.asarray(value, dtype=float)
    try:
        arr = np.broadcast_to(arr, (n,)).copy()
    except ValueError:
        raise ValueError(f"{name}: expected a scalar or one gain per joint ({n},), got shape {arr.shape}") from None
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name}: gains must be finite and non-negative, got {arr}")
    return arr


class _JointController:
    def __init__(self, model: Robot, kp: ArrayLike, kd: ArrayLike) -> None:
        self.model = model
        self.kp = _gain(kp, "kp", model.n)
        self.kd = _gain(kd, "kd", model.n)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(model={self.model!r}, kp={self.kp.tolist()}, kd={self.kd.tolist()})"


class ComputedTorque(_JointController):
    """Computed-torque control: inverse dynamics of the model at a PD-corrected acceleration.

    tau = ID_model(q, qd, qdd_ref + kd (qd_ref - qd) + kp (q_ref - q))

    With an exact model the error obeys e'' + kd e' + kp e = 0 on every joint.

    Parameters
    ----------
    model : nedyn.Robot
        The controller's idea of the arm (may differ from the simulated plant).
    kp, kd : float or (n,) array
        Position (1/s^2) and velocity (1/s) gains; critical damping is ``kd = 2 sqrt(kp)``.
    """

    def __call__(self, t: float, q: NDArray[np.float64], qd: NDArray[np.float64], ref: Motion) -> NDArray[np.float64]:
        """Joint torques (N m, N) at time ``t`` (s) in state ``q, qd``, tracking ``ref = (q_ref, qd_ref, qdd_ref)``."""
        q_ref, qd_ref, qdd_ref = ref
        v = qdd_ref + self.kd * (qd_ref - qd) + self.kp * (q_ref - q)
        return inverse_dynamics(self.model, q, qd, v)


class PDGravity(_JointController):
    """PD control with gravity compensation from the model.

    tau = kp (q_ref - q) + kd (qd_ref - qd) + g_model(q)

    Parameters
    ----------
    model : nedyn.Robot
    kp, kd : float or (n,) array
        Stiffness (N m/rad) and damping (N m s/rad) per joint.
    """

    def __call__(self, t: float, q: NDArray[np.float64], qd: NDArray[np.float64], ref: Motion) -> NDArray[np.float64]:
        """Joint torques (N m, N) at time ``t`` (s) in state ``q, qd``, tracking ``ref = (q_ref, qd_ref, qdd_ref)``."""
        q_ref, qd_ref, _ = ref
        return self.kp * (q_ref - q) + self.kd * (qd_ref - qd) + gravity_torques(self.model, q)


def _weight(value: ArrayLike, name: str, size: int, definite: bool) -> NDArray[np.float64]:
    """A symmetric (size, size) weight from a scalar, a diagonal (size,) or the matrix itself; ValueError
    unless positive semidefinite (``definite``: positive definite)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 2:
        try:
            arr = np.diag(np.broadcast_to(arr, (size,)))
        except ValueError:
            raise ValueError(f"{name}: expected a scalar, {size} diagonal entries or a ({size}, {size}) matrix, "
                             f"got shape {arr.shape}") from None
    if arr.shape != (size, size) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected a finite ({size}, {size}) matrix, got shape {arr.shape}")
    scale = max(1.0, float(np.abs(arr).max()))
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12 * scale):
        raise ValueError(f"{name}: the weight must be symmetric")
    low = float(np.linalg.eigvalsh(arr)[0])
    if low < -1e-12 * scale or (definite and low <= 1e-12 * scale):
        raise ValueError(f"{name}: the weight must be positive {'definite' if definite else 'semidefinite'} "
                         f"(smallest eigenvalue {low:g})")
    return 0.5 * (arr + arr.T)


class LinearQuadratic:
    """Linear-quadratic regulator of the arm about an equilibrium at rest, ``q_ref`` (e.g. upright).

    tau = tau_ref - K (x - x_ref),   x = (q, qd),  x_ref = (q_ref, 0),  tau_ref = g_model(q_ref)

    with K = R^-1 B^T P from SciPy's continuous algebraic Riccati equation on the model's
    linearisation there (:func:`nedyn.linearize`), the gain that minimises the integral of
    dx^T Q dx + du^T R du for the linearised arm.  It stabilises an unstable equilibrium (both links
    of the lecture's arm above the shoulder) from small disturbances.  ``simulate`` drives it like
    :class:`ComputedTorque`; it regulates to ``q_ref`` whatever reference ``simulate`` passes.

    Parameters
    ----------
    model : nedyn.Robot
        The controller's idea of the arm (may differ from the simulated plant).
    q_ref : (n,) array
        The equilibrium to hold (rad, m).
    Q : float, (2n,) or (2n, 2n) array
        Weight of the state deviation (q - q_ref, qd): a scalar times the identity, a diagonal, or
        the symmetric positive semidefinite matrix (per rad^2, per (rad/s)^2).
    R : float, (n,) or (n, n) array
        Weight of the torque deviation, symmetric positive definite (per (N m)^2).

    Attributes
    ----------
    K : ndarray (n, 2n)
        The gain (N m/rad, N m s/rad).
    P : ndarray (2n, 2n)
        The Riccati solution.
    tau_ref : ndarray (n,)
        The model's torque that holds ``q_ref`` (N m, N).
    linearization : nedyn.dynamics.linearize.Linearization
        The model's (A, B) at the equilibrium.
    """

    def __init__(self, model: Robot, q_ref: ArrayLike, Q: ArrayLike, R: ArrayLike) -> None:
        from scipy.linalg import solve_continuous_are  # here, not at import: `import nedyn` stays light

        n = model.n
        self.model = model
        self.q_ref = joint_vector(q_ref, "q_ref", n)
        weight_q, weight_r = _weight(Q, "Q", 2 * n, False), _weight(R, "R", n, True)
        self.linearization: Linearization = linearize(model, self.q_ref, np.zeros(n))
        a, b = self.linearization
        try:
            self.P = solve_continuous_are(a, b, weight_q, weight_r)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError(f"Q, R: the Riccati equation has no stabilising solution at q_ref ({exc})") from None
        self.K = np.linalg.solve(weight_r, b.T @ self.P)
        self.tau_ref = self.linearization.tau

    def __call__(self, t: float, q: NDArray[np.float64], qd: NDArray[np.float64], ref: Motion) -> NDArray[np.float64]:
        """Joint torques (N m, N) at time ``t`` (s) in state ``q, qd``; ``ref`` is not used (see above)."""
        return self.tau_ref - self.K @ np.concatenate([q - self.q_ref, qd])

    def __repr__(self) -> str:
        return f"LinearQuadratic(model={self.model!r}, q_ref={self.q_ref.tolist()})"
