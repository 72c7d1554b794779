"""The joint torque regressor and the inertial parameter vector (linear form of the dynamics).

tau = Y(q, qd, qdd) pi, with ten parameters per body in Pinocchio's order
[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]: mass (kg), first moment m c (kg m, body
frame) and inertia about the body frame's origin (kg m^2, body-frame axes); optionally two
friction parameters per joint (viscous, Coulomb) after all bodies.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.dynamics.batch import Kernel
from nedyn.kernels import regressor as _k
from nedyn.model.spatial import parallel_axis

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

PARAMETERS = ("m", "mx", "my", "mz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz")
REGRESSOR = Kernel(_k.REGRESSOR, ((0,),))      # rows per joint (G^T Y with mimic joints), columns per body
# (row, col) of the inertia entries 4..9 in the 3x3 matrix
INERTIA_INDEX = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))


def regressor(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, friction: bool = False
              ) -> NDArray[np.float64]:
    """Joint torque regressor: tau = Y pi.

    Parameters
    ----------
    robot : nedyn.Robot
        Only its kinematics (joint placements, axes, gravity) enter Y.
    q, qd, qdd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m), velocities and accelerations; leading shapes broadcast.
    friction : bool
        Append 2 n friction columns: viscous ``qd_i`` then Coulomb ``sign(qd_i)`` for each joint.

    Returns
    -------
    Y : ndarray, shape (..., n, 10 n) or (..., n, 12 n)
        Columns ``10 j .. 10 j + 9`` belong to body ``j``, ordered as :func:`inertial_parameters`.
        Armature is not a column (add ``armature * qdd`` separately, or set it to zero).
    """
    return REGRESSOR.fast(robot, q, qd, qdd, bool(friction))


def body_parameters(mass: float, com: ArrayLike, inertia: ArrayLike) -> NDArray[np.float64]:
    """Ten-vector [m, m c, I_O] of one rigid body from its mass, centre of mass and inertia about the centre of mass."""
    com = np.asarray(com, dtype=float).reshape(3)
    inertia_o = parallel_axis(np.asarray(inertia, dtype=float).reshape(3, 3), mass, com)
    return np.concatenate([[mass], mass * com, [inertia_o[r, c] for r, c in INERTIA_INDEX]])


def inertia_matrix(pi10: NDArray[np.float64]) -> NDArray[np.float64]:
    """The symmetric 3x3 inertia (about the body origin) held in entries 4..9 of a ten-vector."""
    out = np.empty((3, 3))
    for k, (r, c) in enumerate(INERTIA_INDEX):
        out[r, c] = out[c, r] = pi10[4 + k]
    return out


def inertial_parameters(robot: Robot, friction: bool = False) -> NDArray[np.float64]:
    """The parameter vector pi with ``tau = regressor(robot, ...) @ pi`` (armature aside).

    Returns
    -------
    pi : ndarray (10 n,) or (12 n,)
        Per body [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] (kg, kg m, kg m^2; inertia
        about the body frame's origin, body-frame axes); with ``friction``, then the viscous
        (N m s/rad) and Coulomb (N m) coefficients of every joint.
    """
    pi = [body_parameters(b.mass, b.com, b.inertia) for b in robot.bodies]
    if friction:
        pi += [np.array([b.viscous for b in robot.bodies]), np.array([b.coulomb for b in robot.bodies])]
    return np.concatenate(pi)


def parameter_names(robot: Robot, friction: bool = False) -> list[str]:
    """Names of the entries of :func:`inertial_parameters`: ``m1, mx1, ..., izz1, m2, ...`` (1-based body index)."""
    count = len(robot.bodies)       # parameters are per body (and per joint of the tree), mimic joints included
    names = [f"{p}{j}" for j in range(1, count + 1) for p in PARAMETERS]
    if friction:
        names += [f"fv{i}" for i in range(1, count + 1)] + [f"fc{i}" for i in range(1, count + 1)]
    return names
