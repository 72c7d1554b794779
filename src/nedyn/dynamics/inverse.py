"""Inverse dynamics: joint torques by the recursive Newton-Euler method (the wrapper around the RNE kernels).

Each wrapper checks and broadcasts its inputs, calls the compiled kernel (single sample or
batched), and shapes the result.  The recursion itself is in :mod:`nedyn.kernels.rne`;
the kernels' arguments are declared beside them (:mod:`nedyn.kernels.spec`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import Kernel
from nedyn.kernels import rne, rne_lanes

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

AXES = ("world", "local")
TORQUES = Kernel(rne_lanes.TORQUES, ((0,),))       # tau: single calls, and batches eight samples abreast
LOADS_EXT = Kernel(rne.LOADS_EXT, ((0,), ()))       # tau and joint wrenches with external wrenches (joint_loads' too)


def check_axes(axes: str, name: str = "axes") -> None:
    """ValueError unless ``axes`` is "world" or "local" (``name`` is the argument's name)."""
    if axes not in AXES:
        raise ValueError(f"{name}: expected 'world' or 'local', got {axes!r}")


def inverse_dynamics(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, f_ext: ArrayLike | None = None,
                     f_ext_axes: str = "world") -> NDArray[np.float64]:
    """Joint torques (revolute, N m) and forces (prismatic, N) by recursive Newton-Euler.

    tau = M(q) qdd + C(q, qd) qd + g(q) + friction(qd) + armature * qdd - J^T f_ext

    Parameters
    ----------
    robot : nedyn.Robot
    q, qd, qdd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m), velocities and accelerations.  Leading shapes broadcast.
    f_ext : array_like, shape (..., bodies, 6), optional
        External wrench that the environment applies to each body: rows ``[fx, fy, fz, mx, my, mz]``
        (N, N m), the moment about the body frame's origin.  Use :func:`external_wrench`
        to build one for a single body.  One row per body (``len(robot.bodies)``, which is n
        unless joints mimic others).
    f_ext_axes : {"world", "local"}
        Axes of ``f_ext``: world (base) axes, or each body's own frame (as Pinocchio's ``fext``).

    Returns
    -------
    tau : ndarray, shape (..., n)
        For a robot with mimic joints (:class:`nedyn.Mimic`), the torques of its coordinates:
        ``G^T tau_tree``, the followers' torques supplied through the constraint.
    """
    if f_ext is None:
        return TORQUES.fast(robot, q, qd, qdd)
    check_axes(f_ext_axes, "f_ext_axes")
    return LOADS_EXT.call(robot, (q, qd, qdd), (False,), f_ext, f_ext_axes == "world")[0]
