"""The joint torque split as the lecture writes it: inertial + centripetal + Coriolis + gravity + friction.

    tau = M(q) qdd + sum_j h_ij(q) qd_j^2 + sum_{j<k} c_ijk(q) qd_j qd_k + g(q) + friction(qd)

The velocity terms C(q, qd) qd are quadratic in qd; their squares are the centripetal part
and their cross products the Coriolis part (NPTEL lecture 39, after Asada ch. 7).  The
coefficient of qd_j^2 in tau_i is the torque of the frictionless arm at qd = e_j (joint j
alone at unit rate), qdd = 0, less gravity: one batched inverse-dynamics call over the n unit
rates gives every h_ij; the Coriolis part is what remains of C qd.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import check_robot
from nedyn.dynamics.inputs import as_joint_array
from nedyn.dynamics.inverse import inverse_dynamics
from nedyn.dynamics.reduction import joint_friction
from nedyn.dynamics.terms import gravity_torques, mass_matrix

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

TERMS = ("inertial", "centripetal", "coriolis", "gravity", "friction")


@dataclass(frozen=True)
class TorqueTerms:
    """The parts of the joint torques, each ``(..., n)`` (N m for revolute, N for prismatic joints).

    Attributes
    ----------
    inertial : ndarray (..., n)
        M(q) qdd, armature included.
    centripetal : ndarray (..., n)
        sum_j h_ij qd_j^2, the squared-rate part of C(q, qd) qd.
    coriolis : ndarray (..., n)
        sum_{j<k} c_ijk qd_j qd_k, the cross-rate part of C(q, qd) qd.
    gravity : ndarray (..., n)
        g(q), the torques that hold the arm still.
    friction : ndarray (..., n)
        viscous * qd + coulomb * sign(qd).
    """

    inertial: np.ndarray
    centripetal: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray
    friction: np.ndarray

    @property
    def total(self) -> np.ndarray:
        """The sum of the parts, which is :func:`nedyn.inverse_dynamics` at the same state."""
        return self.inertial + self.centripetal + self.coriolis + self.gravity + self.friction

    def items(self) -> list[tuple[str, np.ndarray]]:
        """(name, array) for each part in the lecture's order."""
        return [(name, getattr(self, name)) for name in TERMS]


def centripetal_coefficients(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """h[..., i, j]: the coefficient of qd_j^2 in tau_i (N m s^2/rad^2), shape (..., n, n).

    Friction left out: the torque of the frictionless arm at qd = e_j, qdd = 0, minus g(q).
    """
    n = check_robot(robot).n
    q = as_joint_array(q, "q", n)
    flat = q.reshape(-1, 1, n)          # a batch of any rank (up to numpy's 32 dimensions) as one
    frictionless = _frictionless(robot)
    unit = inverse_dynamics(frictionless, flat, np.eye(n), np.zeros(n))   # (count, j, i)
    h = np.swapaxes(unit, -1, -2) - gravity_torques(frictionless, flat[:, 0])[..., :, None]
    return h.reshape(q.shape[:-1] + (n, n))


def torque_terms(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> TorqueTerms:
    """Split the joint torques of ``robot`` at (q, qd, qdd) into the lecture's terms.

    Parameters
    ----------
    robot : nedyn.Robot
    q, qd, qdd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m), velocities and accelerations; leading shapes broadcast.

    Returns
    -------
    TorqueTerms
        ``.inertial``, ``.centripetal``, ``.coriolis``, ``.gravity``, ``.friction``, each
        of the broadcast shape ``(..., n)``; they sum to ``inverse_dynamics(robot, q, qd, qdd)``.
    """
    total = inverse_dynamics(robot, q, qd, qdd)         # validates the arrays (shapes, finiteness)
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    frictionless = _frictionless(robot)
    gravity = gravity_torques(robot, q)
    velocity = inverse_dynamics(frictionless, q, qd, np.zeros(robot.n)) - gravity_torques(frictionless, q)
    centripetal = np.einsum("...ij,...j->...i", centripetal_coefficients(robot, q), qd * qd)
    inertial = np.einsum("...ij,...j->...i", mass_matrix(robot, q), qdd)
    friction = joint_friction(robot, qd)
    parts = (inertial, centripetal, velocity - centripetal, gravity, friction)
    return TorqueTerms(*(np.array(np.broadcast_to(p, total.shape)) for p in parts))


def _frictionless(robot: Robot) -> Robot:
    if all(b.viscous == 0 and b.coulomb == 0 for b in robot.bodies):
        return robot
    return robot.with_joint_params(viscous=0.0, coulomb=0.0)
