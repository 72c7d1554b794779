"""Joint reaction loads: the torque and the wrench the parent exerts on each body through its joint."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from nedyn.dynamics.batch import Kernel
from nedyn.dynamics.components import BearingLoads, bearing_loads
from nedyn.dynamics.inverse import LOADS_EXT, check_axes
from nedyn.kernels import rne_lanes

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

LOADS = Kernel(rne_lanes.LOADS, ((0,), ()))      # tau and the joint wrenches (bodies, 6), world or joint axes


class WrenchHalves:
    """``force`` and ``moment``: the two halves of a record's ``wrench`` (..., n, 6), as views."""

    wrench: np.ndarray

    @property
    def force(self) -> np.ndarray:
        return self.wrench[..., :3]

    @property
    def moment(self) -> np.ndarray:
        return self.wrench[..., 3:]


@dataclass(frozen=True, eq=False, init=False)
class JointLoads(WrenchHalves):
    """Joint torques and the reaction wrench at every joint (an immutable record).

    Attributes
    ----------
    tau : ndarray (..., n)
        Joint torques / forces, as :func:`inverse_dynamics` (friction and armature included).
    wrench : ndarray (..., n, 6)
        ``force`` and ``moment`` side by side.
    axes : {"world", "local"}
        Axes of ``force`` and ``moment``: base coordinates, or joint i's own frame
        (then ``(force, moment)`` equals Pinocchio's ``data.f[i]`` after ``rnea``).
    robot : nedyn.Robot
        The robot the loads were computed for (for :meth:`components`).
    q : array_like (..., n)
        The joint positions they were computed at (rad, m).
    force : ndarray (..., n, 3)
        f_{i-1,i}: force the parent body exerts on body i through joint i (N).
    moment : ndarray (..., n, 3)
        n_{i-1,i}: moment the parent exerts on body i, about the origin of joint i's frame (N m).
        Friction and armature act inside the joint, so they appear in ``tau`` but not here.
    """

    tau: np.ndarray
    wrench: np.ndarray
    axes: str
    robot: Robot | None = None
    q: ArrayLike | None = None

    def __init__(self, tau: np.ndarray, wrench: np.ndarray, axes: str, robot: Robot | None = None,
                 q: ArrayLike | None = None) -> None:
        # the fields stored in the instance's dict one by one: the frozen dataclass's own __init__ sets each
        # by object.__setattr__ (0.4 us of a 2.5 us single call), one update() with keywords costs as much
        fields = self.__dict__
        fields["tau"], fields["wrench"], fields["axes"], fields["robot"], fields["q"] = tau, wrench, axes, robot, q

    def components(self, offset: ArrayLike = 0.0, robot: Robot | None = None,
                   q: ArrayLike | None = None) -> BearingLoads:
        """Axial and radial force, tilting moment and torque at every joint (:func:`nedyn.bearing_loads`).

        ``offset`` (m, scalar or one per joint) places each bearing's centre along its joint axis;
        ``robot`` and ``q`` default to those the loads were computed for."""
        robot = self.robot if robot is None else robot
        if robot is None:
            raise TypeError("components() needs robot= (the joint axes; and q= for loads in world axes)")
        return bearing_loads(robot, self, self.q if q is None else q, offset)


def joint_loads(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, f_ext: ArrayLike | None = None,
                axes: str = "world", f_ext_axes: str = "world") -> JointLoads:
    """Joint torques and the reaction forces and moments at every joint (recursive Newton-Euler).

    Parameters are those of :func:`inverse_dynamics`; ``axes`` picks the axes of the result
    ("world": base coordinates; "local": joint i's frame).  Returns a :class:`JointLoads`.
    For the planar arm in world coordinates the moment is (0, 0, tau_i), as in the lecture.
    With mimic joints ``tau`` is the coordinates' (n) and the wrenches are every joint's of the
    tree (``len(robot.bodies)``), the followers' included.
    """
    world = axes == "world"
    if f_ext is None and (world or axes == "local"):
        tau, loads = LOADS.fast(robot, q, qd, qdd, world)
    else:
        check_axes(axes)
        check_axes(f_ext_axes, "f_ext_axes")
        tau, loads = LOADS_EXT.call(robot, (q, qd, qdd), (world,), f_ext, f_ext_axes == "world")
    return JointLoads(tau, loads, axes, robot, q)

