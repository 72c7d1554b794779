"""Terms of the equation of motion, numeric and batched.

    tau = M(q) qdd + C(q, qd) qd + g(q) + friction(qd) - J^T f_ext

with the joint armature on M's diagonal.  Every function takes ``(n,)`` or ``(..., n)``
arrays (leading shapes broadcast) and returns the same leading shape: ``(..., n)``
vectors, ``(..., n, n)`` matrices, ``(...)`` energies.  The mass matrix comes from the
composite rigid body algorithm (:mod:`nedyn.kernels.crba`), C (the Christoffel matrix) from
the recursion of :mod:`nedyn.kernels.coriolis`, g and the velocity terms from the Newton-Euler
recursion itself (:func:`nedyn.inverse_dynamics`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import Kernel, check_robot
from nedyn.dynamics.inputs import as_joint_array
from nedyn.dynamics.inverse import inverse_dynamics
from nedyn.dynamics.kinematics import frame_pose, link_kinematics
from nedyn.kernels import coriolis, crba

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

MASS_MATRIX = Kernel(crba.MASS_MATRIX, ((0, 1),))
CORIOLIS = Kernel(coriolis.CORIOLIS, ((0, 1),))
ENERGIES = Kernel(coriolis.ENERGIES, ((),))


def mass_matrix(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """Joint-space inertia matrix M(q) by the composite rigid body algorithm.

    Parameters
    ----------
    robot : nedyn.Robot
    q : array_like, shape (n,) or (..., n)
        Joint positions (rad, m).

    Returns
    -------
    M : ndarray, shape (..., n, n)
        Symmetric, positive definite for a physical arm; kg m^2 (revolute-revolute), kg m
        (mixed) or kg (prismatic-prismatic).  Joint armature is included on the diagonal,
        as :func:`nedyn.inverse_dynamics` adds ``armature * qdd``.
    """
    return MASS_MATRIX.fast(robot, q)


def coriolis_matrix(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """Coriolis and centrifugal matrix C(q, qd) of the Christoffel symbols of the first kind of M.

    C_ij = sum_k c_ijk qd_k with c_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2: the matrix of
    the textbooks, of passivity-based controllers, of the symbolic ``EquationsOfMotion.C`` and of
    Pinocchio's ``computeCoriolisMatrix``, by an O(n^2) recursion over the tree (Echeandia and
    Wensing, 2021).  C qd are the velocity terms of the torques, dM/dt = C + C^T (so dM/dt - 2C is
    skew-symmetric), and dtau/dqd = 2 C plus viscous friction.  Friction is not part of C.

    Parameters
    ----------
    robot : nedyn.Robot
    q, qd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m) and velocities (rad/s, m/s); leading shapes broadcast.

    Returns
    -------
    C : ndarray, shape (..., n, n)
        N m s (revolute rows and columns).
    """
    return CORIOLIS.fast(robot, q, qd)


def gravity_torques(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """Joint torques g(q) that hold the arm still against gravity (N m, N), shape (..., n)."""
    zero = np.zeros(check_robot(robot).n)
    return inverse_dynamics(robot, q, zero, zero)


def nonlinear_effects(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """Torques needed at zero acceleration: C(q, qd) qd + g(q) + friction(qd) (N m, N), shape (..., n).

    That is ``inverse_dynamics(robot, q, qd, 0)``; for a frictionless model it equals
    Pinocchio's ``nonLinearEffects``.
    """
    return inverse_dynamics(robot, q, qd, np.zeros(check_robot(robot).n))


def _energies(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    return ENERGIES.fast(robot, q, qd)


def kinetic_energy(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """Kinetic energy 1/2 qd^T M(q) qd of the bodies and the joints' rotors (armature) (J), shape (...)."""
    return _energies(robot, q, qd)[..., 0]


def potential_energy(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """Gravitational potential energy -sum m_i g . c_i (J), zero with every centre of mass at the world origin."""
    q = as_joint_array(q, "q", check_robot(robot).n)
    return _energies(robot, q, np.zeros(robot.n))[..., 1]


def jacobian(robot: Robot, q: ArrayLike, frame: int | str | None = None) -> NDArray[np.float64]:
    """Geometric Jacobian of a frame (default: the end effector ``tool``, else the last body).

    Parameters
    ----------
    robot : nedyn.Robot
    q : array_like, shape (n,) or (..., n)
        Joint positions (rad, m).
    frame : str or int, optional
        A frame, body or joint name, or a body index (see :meth:`nedyn.Robot.frame`).

    Returns
    -------
    J : ndarray, shape (..., 6, n)
        Rows ``[vx, vy, vz, wx, wy, wz]``: linear velocity of the frame's origin (m/s) and
        angular velocity (rad/s), world axes, per unit joint rate; Pinocchio's
        ``LOCAL_WORLD_ALIGNED`` convention.  Columns of joints that do not move the frame are zero.
        The pose itself is :func:`nedyn.frame_pose`.
    """
    fr = check_robot(robot).frame(frame)
    q = as_joint_array(q, "q", robot.n)
    kin = link_kinematics(robot, q, axes="local")
    origin = frame_pose(robot, q, frame)[..., :3, 3]
    out = np.zeros(q.shape[:-1] + (6, len(robot.bodies)))      # a column per joint of the tree
    j = fr.body
    while j >= 0:
        body = robot.bodies[j]
        axis = kin.rotation[..., j, :, :] @ np.asarray(body.axis, dtype=float)
        if body.joint_type == "revolute":
            out[..., 0:3, j] = np.cross(axis, origin - kin.position[..., j, :])
            out[..., 3:6, j] = axis
        else:
            out[..., 0:3, j] = axis
        j = body.parent
    reduction = robot.compiled.reduction
    return out if reduction is None else out @ reduction.matrix       # J G: the coordinates' columns
