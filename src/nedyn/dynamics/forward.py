"""Forward dynamics: joint accelerations from joint torques.

qdd = (M(q) + armature)^-1 (tau - C(q, qd) qd - g(q) - friction(qd) + J^T f_ext), the exact
inverse of :func:`nedyn.inverse_dynamics`: the bias comes from the Newton-Euler recursion
at qdd = 0 and M from the composite rigid body algorithm, in one compiled pass
(:mod:`nedyn.kernels.crba`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import Kernel, fail
from nedyn.dynamics.inputs import as_joint_array, raise_bad_result
from nedyn.dynamics.inverse import LOADS_EXT, TORQUES, check_axes
from nedyn.dynamics.terms import MASS_MATRIX
from nedyn.kernels import crba
from nedyn.kernels.common import SINGULAR

if TYPE_CHECKING:
    from nedyn.model.robot import Robot


def _constrained(robot: Robot, states: tuple[ArrayLike, ...], flags: tuple[Any, ...], f_ext: ArrayLike | None,
                 f_ext_world: bool) -> NDArray[np.float64]:
    """qdd of a robot with mimic joints: the reduced system G^T M G qdd = tau - G^T b(q, qd, f_ext)."""
    q, qd, tau = states
    zero = np.zeros(robot.n)
    if f_ext is None:
        bias = TORQUES.call(robot, (q, qd, zero))
    else:
        bias = LOADS_EXT.call(robot, (q, qd, zero), (False,), f_ext, f_ext_world)[0]
    mass = MASS_MATRIX.call(robot, (q,))
    tau = as_joint_array(tau, "tau", robot.n)
    bad = ~np.all(np.isfinite(tau), axis=-1)
    if np.any(bad):
        raise_bad_result(("tau",), (tau.reshape(-1, robot.n),), int(np.argmax(bad.ravel())), bad.shape, "")
    rhs = tau - bias
    batch = rhs.shape[:-1]
    mass = np.broadcast_to(mass, batch + mass.shape[-2:])
    # singular (as the kernels' factorisation judges a pivot): the least eigenvalue under PIVOT_RTOL of the
    # largest diagonal entry
    scale = np.max(np.abs(np.diagonal(mass, axis1=-2, axis2=-1)), axis=-1)
    singular = np.linalg.eigvalsh(mass)[..., 0] <= crba.PIVOT_RTOL * scale
    if np.any(singular):
        sample = int(np.argmax(singular.ravel()))
        fail(SINGULAR, (), (), sample, batch, "forward dynamics")
    return np.linalg.solve(mass, rhs[..., None])[..., 0]


FORWARD = Kernel(crba.FORWARD, ((0,),), constrained=_constrained)


def forward_dynamics(robot: Robot, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, f_ext: ArrayLike | None = None,
                     f_ext_axes: str = "world") -> NDArray[np.float64]:
    """Joint accelerations (rad/s^2, m/s^2) under joint torques, gravity, friction and external wrenches.

    Parameters
    ----------
    robot : nedyn.Robot
    q, qd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m) and velocities (rad/s, m/s).
    tau : array_like, shape (n,) or (..., n)
        Joint torques (N m) and forces (N).  Leading shapes broadcast with q and qd.
    f_ext : array_like, shape (..., n, 6), optional
        External wrench on each body, rows ``[force, moment about the body origin]``, as
        in :func:`nedyn.inverse_dynamics`.
    f_ext_axes : {"world", "local"}
        Axes of ``f_ext``: world (base) axes or each body's frame.

    Returns
    -------
    qdd : ndarray, shape (..., n)

    Raises
    ------
    ValueError
        Bad shapes or non-finite values (naming the argument).
    nedyn.ModelError
        A singular mass matrix (a joint that moves neither mass nor armature).
    """
    if f_ext is None:
        return FORWARD.fast(robot, q, qd, tau)
    check_axes(f_ext_axes, "f_ext_axes")
    return FORWARD.call(robot, (q, qd, tau), (), f_ext, f_ext_axes == "world")
