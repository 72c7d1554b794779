"""Analytic derivatives of inverse dynamics, forward dynamics and the joint loads.

Inverse dynamics: Carpentier and Mansard's derivatives of the recursive Newton-Euler algorithm
(RSS 2018), as Pinocchio's ``computeRNEADerivatives`` runs them, in world coordinates; the joint
loads' derivatives come from the same recursion (:mod:`nedyn.kernels.load_derivatives`).  Forward
dynamics by dqdd/dx = -M^-1 dtau/dx at qdd = FD(q, qd, tau).  Every function takes ``(n,)`` or
``(..., n)`` states (leading shapes broadcast) and runs single states and batches through the
same compiled kernels as :func:`nedyn.inverse_dynamics`.

Conventions
-----------
- Friction and armature are the model's: viscous friction b qd adds b to dtau/dqd's diagonal;
  armature adds to M's diagonal (so to M^-1 and dqdd/dx).  Coulomb friction c sign(qd) has the
  derivative 0 wherever qd != 0, and its derivative is **taken as 0 at qd = 0 too** (the
  subgradient the kernels use; a central difference straddling qd = 0 sees the jump 2 c / 2 h).
- ``f_ext`` is held fixed in its own axes while q varies: in world axes (default) a wrench keeps
  its direction in the world, with its moment about the moving body origin; in local axes it turns
  with the body (Pinocchio's ``fext``).
- Forward dynamics derivatives are at fixed tau and f_ext.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from nedyn.dynamics.batch import Kernel
from nedyn.dynamics.inverse import check_axes
from nedyn.dynamics.loads import WrenchHalves
from nedyn.dynamics.reduction import independent_only
from nedyn.kernels import derivatives, load_derivatives

if TYPE_CHECKING:
    from nedyn.model.robot import Robot



def _tree_only(what: str) -> Callable[..., Any]:
    """The ``constrained`` step of a derivative kernel: a robot with mimic joints is refused by name (the
    derivatives of the reduced system are not a contraction of the tree's, as forward dynamics' are not)."""
    def refuse(robot: Robot, *_: Any) -> Any:
        independent_only(robot, what)
    return refuse


INVERSE = Kernel(derivatives.INVERSE_DERIVATIVES, constrained=_tree_only("inverse_dynamics_derivatives"))
FORWARD = Kernel(derivatives.FORWARD_DERIVATIVES, constrained=_tree_only("forward_dynamics_derivatives"))
LOADS = Kernel(load_derivatives.LOAD_DERIVATIVES, constrained=_tree_only("joint_loads_derivatives"))


@dataclass(frozen=True, eq=False)
class InverseDynamicsDerivatives:
    """Joint torques and their derivatives at one state or a batch (an immutable record).

    Attributes
    ----------
    tau : ndarray (..., n)
        Joint torques (N m) / forces (N), as :func:`nedyn.inverse_dynamics`.
    dtau_dq : ndarray (..., n, n)
        [i, j] = dtau_i/dq_j (N m/rad, N/m, ...).
    dtau_dqd : ndarray (..., n, n)
        [i, j] = dtau_i/dqd_j (N m s/rad, ...); viscous friction on the diagonal.
    M : ndarray (..., n, n)
        dtau/dqdd: the mass matrix, armature on the diagonal (kg m^2, kg m, kg).
    """

    tau: np.ndarray
    dtau_dq: np.ndarray
    dtau_dqd: np.ndarray
    M: np.ndarray


@dataclass(frozen=True, eq=False)
class ForwardDynamicsDerivatives:
    """Joint accelerations and their derivatives at one state or a batch (an immutable record).

    Attributes
    ----------
    qdd : ndarray (..., n)
        qdd = FD(q, qd, tau) (rad/s^2, m/s^2), as :func:`nedyn.forward_dynamics`.
    dqdd_dq : ndarray (..., n, n)
        [i, j] = dqdd_i/dq_j (1/s^2) at fixed qd, tau and f_ext.
    dqdd_dqd : ndarray (..., n, n)
        [i, j] = dqdd_i/dqd_j (1/s).
    Minv : ndarray (..., n, n)
        dqdd/dtau = M^-1, armature included.
    """

    qdd: np.ndarray
    dqdd_dq: np.ndarray
    dqdd_dqd: np.ndarray
    Minv: np.ndarray


@dataclass(frozen=True, eq=False)
class JointLoadsDerivatives(WrenchHalves):
    """The joint loads of :func:`nedyn.joint_loads` and their derivatives (an immutable record).

    Arrays of derivatives are indexed [joint i, component c, variable j]: ``dforce_dq[..., i, c, j]``
    is d f_{i-1,i,c} / d q_j.

    Attributes
    ----------
    tau : ndarray (..., n)
        Joint torques, friction and armature included.
    wrench : ndarray (..., n, 6)
        Force (N) and moment about joint i's origin (N m), in ``axes``; ``force``, ``moment`` its halves.
    dwrench : ndarray (..., 3, n, 6, n)
        d wrench / d(q, qd, qdd) stacked: [variable kind, joint i, component, variable j].
    dtau : ndarray (..., 3, n, n)
        dtau/dq, dtau/dqd and M stacked (as :class:`InverseDynamicsDerivatives`).
    axes : {"world", "local"}
        Axes of the loads and of their derivatives: base axes, or joint i's own frame (which turns
        with q: its derivative is that of the components in the moving frame).
    dforce_dq, dforce_dqd, dforce_dqdd : ndarray (..., n, 3, n)
        N/rad (N/m), N s/rad, N s^2/rad.
    dmoment_dq, dmoment_dqd, dmoment_dqdd : ndarray (..., n, 3, n)
        N m/rad, N m s/rad, N m s^2/rad (per m for prismatic joints).
    dtau_dq, dtau_dqd, M : ndarray (..., n, n)
        Views of ``dtau``.
    """

    tau: np.ndarray
    wrench: np.ndarray
    dwrench: np.ndarray
    dtau: np.ndarray
    axes: str

    @property
    def dforce_dq(self) -> np.ndarray:
        return self.dwrench[..., 0, :, :3, :]

    @property
    def dforce_dqd(self) -> np.ndarray:
        return self.dwrench[..., 1, :, :3, :]

    @property
    def dforce_dqdd(self) -> np.ndarray:
        return self.dwrench[..., 2, :, :3, :]

    @property
    def dmoment_dq(self) -> np.ndarray:
        return self.dwrench[..., 0, :, 3:, :]

    @property
    def dmoment_dqd(self) -> np.ndarray:
        return self.dwrench[..., 1, :, 3:, :]

    @property
    def dmoment_dqdd(self) -> np.ndarray:
        return self.dwrench[..., 2, :, 3:, :]

    @property
    def dtau_dq(self) -> np.ndarray:
        return self.dtau[..., 0, :, :]

    @property
    def dtau_dqd(self) -> np.ndarray:
        return self.dtau[..., 1, :, :]

    @property
    def M(self) -> np.ndarray:
        return self.dtau[..., 2, :, :]


def _record(cls: Any, first: np.ndarray, out: np.ndarray) -> Any:
    """``cls(first, out[0], out[1], out[2])`` (``out`` (..., 3, n, n)).  A single state indexes plainly,
    twice as fast as views with ``...``."""
    if out.ndim == 3:
        return cls(first, out[0], out[1], out[2])
    return cls(first, out[..., 0, :, :], out[..., 1, :, :], out[..., 2, :, :])


def inverse_dynamics_derivatives(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                                 f_ext: ArrayLike | None = None, f_ext_axes: str = "world"
                                 ) -> InverseDynamicsDerivatives:
    """Joint torques and their analytic derivatives dtau/dq, dtau/dqd and M = dtau/dqdd.

    Parameters
    ----------
    robot : nedyn.Robot
    q, qd, qdd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m), velocities and accelerations; leading shapes broadcast.
    f_ext : array_like, shape (..., n, 6), optional
        External wrench on each body, as :func:`nedyn.inverse_dynamics`; held fixed in its axes
        while q varies (see the module's conventions).
    f_ext_axes : {"world", "local"}

    Returns
    -------
    InverseDynamicsDerivatives
        ``.tau (..., n)``, ``.dtau_dq``, ``.dtau_dqd``, ``.M`` ``(..., n, n)``.  Viscous friction is on
        dtau_dqd's diagonal, armature on M's; Coulomb friction's derivative is 0, at qd = 0 too.
    """
    if f_ext is None:
        tau, out = INVERSE.fast(robot, q, qd, qdd)
    else:
        check_axes(f_ext_axes, "f_ext_axes")
        tau, out = INVERSE.call(robot, (q, qd, qdd), (), f_ext, f_ext_axes == "world")
    return _record(InverseDynamicsDerivatives, tau, out)


def forward_dynamics_derivatives(robot: Robot, q: ArrayLike, qd: ArrayLike, tau: ArrayLike,
                                 f_ext: ArrayLike | None = None, f_ext_axes: str = "world"
                                 ) -> ForwardDynamicsDerivatives:
    """Joint accelerations qdd = FD(q, qd, tau) and their derivatives dqdd/dq, dqdd/dqd and M^-1 = dqdd/dtau.

    By dqdd/dx = -M^-1 dtau/dx at that qdd (the derivatives of :func:`inverse_dynamics_derivatives`),
    in one compiled pass.  Parameters as :func:`nedyn.forward_dynamics`.

    Returns
    -------
    ForwardDynamicsDerivatives
        ``.qdd (..., n)``, ``.dqdd_dq``, ``.dqdd_dqd``, ``.Minv`` ``(..., n, n)``.

    Raises
    ------
    ValueError
        Bad shapes or non-finite values (naming the argument).
    nedyn.ModelError
        A singular mass matrix.
    """
    if f_ext is None:
        qdd, out = FORWARD.fast(robot, q, qd, tau)
    else:
        check_axes(f_ext_axes, "f_ext_axes")
        qdd, out = FORWARD.call(robot, (q, qd, tau), (), f_ext, f_ext_axes == "world")
    return _record(ForwardDynamicsDerivatives, qdd, out)


def joint_loads_derivatives(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, f_ext: ArrayLike | None = None,
                            axes: str = "world", f_ext_axes: str = "world") -> JointLoadsDerivatives:
    """The joint loads of :func:`nedyn.joint_loads` with their analytic derivatives with respect to q, qd, qdd.

    Parameters are those of :func:`nedyn.joint_loads`: ``axes`` the axes of the loads ("world": base
    axes; "local": joint i's frame), ``f_ext`` and ``f_ext_axes`` as there (held fixed in their axes
    while q varies).  The torques' derivatives come with them (the recursion carries them).

    Returns
    -------
    JointLoadsDerivatives
        ``.dforce_dq`` ... ``.dmoment_dqdd`` ``(..., n, 3, n)`` [joint, component, variable],
        ``.dtau_dq``, ``.dtau_dqd``, ``.M``, and the loads themselves (``.tau``, ``.force``, ``.moment``).
        Friction and armature act inside the joints: in ``tau`` and its derivatives, not in the loads.
    """
    check_axes(axes)
    local = axes == "local"
    if f_ext is None:
        tau, dtau, wrench, dwrench = LOADS.fast(robot, q, qd, qdd, local)
    else:
        check_axes(f_ext_axes, "f_ext_axes")
        tau, dtau, wrench, dwrench = LOADS.call(robot, (q, qd, qdd), (local,), f_ext,
                                                   f_ext_axes == "world")
    return JointLoadsDerivatives(tau, wrench, dwrench, dtau, axes)
