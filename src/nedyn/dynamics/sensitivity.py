"""Payload sensitivity: the joint loads per unit inertial parameter of a payload (they are linear in them).

A payload fixed to a frame F of body b, with parameters

    pi = [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]

(kg, kg m, kg m^2: centre of mass c and inertia about F's origin, F's axes; Pinocchio's order),
adds to every joint that carries b a wrench linear in pi.  So for any payload on F,

    joint_loads(robot with the payload) = joint_loads(robot) + S pi     exactly,

and S = d(loads)/d(pi) is what a designer reads as "N m of tilting moment per kg of payload".
The kernel (:mod:`nedyn.kernels.regressor`) gives S for parameters about b's origin in b's axes;
the map to F's parameters is linear too (:func:`frame_parameters_map`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import Kernel, check_robot
from nedyn.dynamics.inverse import check_axes
from nedyn.dynamics.loads import JointLoads
from nedyn.dynamics.reduction import independent_only
from nedyn.kernels import regressor

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

# a robot with mimic joints is refused by name (its payload sensitivity is not a contraction of the tree's)
SENSITIVITY = Kernel(regressor.PAYLOAD_SENSITIVITY,
                     constrained=lambda robot, *_: independent_only(robot, "payload_sensitivity"))
_PAIRS = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))      # the six inertia entries, Pinocchio's order


def _six(inertia: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([inertia[r, c] for r, c in _PAIRS])


def _matrix(six: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.empty((3, 3))
    for v, (r, c) in zip(six, _PAIRS, strict=True):
        out[r, c] = out[c, r] = v
    return out


def point_mass_direction(com: ArrayLike) -> NDArray[np.float64]:
    """d pi / d m of a point mass at ``com``: the parameters of 1 kg there, about the frame's origin.

    ``[1, cx, cy, cz, |c|^2 - cx^2, -cx cy, |c|^2 - cy^2, -cx cz, -cy cz, |c|^2 - cz^2]`` for ``com`` = c
    (m, the frame's axes).  ``S @ point_mass_direction(c)`` is the loads per kg of payload at c (its
    own inertia about c held fixed: a payload that grows in mass, not in size).
    """
    c = np.asarray(com, dtype=float)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ValueError(f"com: expected 3 finite numbers (m), got {np.asarray(com).tolist()!r:.80}")
    return np.concatenate([[1.0], c, _six((c @ c) * np.eye(3) - np.outer(c, c))])


def frame_parameters_map(pose: ArrayLike) -> NDArray[np.float64]:
    """T (10, 10) with pi_body = T pi_frame: parameters about a frame at ``pose`` (4x4, in the body's frame)
    as parameters about the body's origin in its axes.

    m stays; h_b = R h + m p; I_b = R I R^T + m (|p|^2 1 - p p^T) + 2 (p . h_w) 1 - p h_w^T - h_w p^T,
    h_w = R h (the parallel-axis rule for an inertia about a point that is not the centre of mass).
    """
    pose = np.asarray(pose, dtype=float)
    rot, p = pose[:3, :3], pose[:3, 3]
    out = np.empty((10, 10))
    for k in range(10):
        unit = np.zeros(10)
        unit[k] = 1.0
        m, h, inertia = unit[0], rot @ unit[1:4], rot @ _matrix(unit[4:]) @ rot.T
        inertia = inertia + m * ((p @ p) * np.eye(3) - np.outer(p, p)) \
            + 2 * (p @ h) * np.eye(3) - np.outer(p, h) - np.outer(h, p)
        out[:, k] = np.concatenate([[m], h + m * p, _six(inertia)])
    return out


@dataclass(frozen=True, eq=False)
class PayloadSensitivity:
    """Joint loads and torques per unit inertial parameter of a payload on one frame (an immutable record).

    Attributes
    ----------
    tau : ndarray (..., n, 10)
        d tau_i / d pi_k (N m per unit parameter); zero rows for joints that do not carry the frame.
    wrench : ndarray (..., n, 6, 10)
        d (force, moment about joint i's origin) / d pi_k, in ``axes``; ``force``, ``moment`` its halves
        ``(..., n, 3, 10)``: per kg (N/kg, N m/kg) for k = 0, per kg m for k = 1..3, per kg m^2 after.
    axes : {"world", "local"}
    frame : str or int or None
        The frame the parameters are about (as given; None: the last body).
    robot : nedyn.Robot
    q : array_like (..., n)
        The positions the sensitivity was computed at.
    """

    tau: np.ndarray
    wrench: np.ndarray
    axes: str
    frame: Any
    robot: Robot
    q: ArrayLike

    @property
    def force(self) -> np.ndarray:
        return self.wrench[..., :3, :]

    @property
    def moment(self) -> np.ndarray:
        return self.wrench[..., 3:, :]

    def along(self, direction: ArrayLike) -> JointLoads:
        """The loads per unit step along a direction ``d`` (10,) of the parameters: tau @ d, wrench @ d.

        A :class:`nedyn.JointLoads` (its ``robot`` and ``q`` set), so ``.components()`` splits it along
        the joint axes; its tilting and radial magnitudes are those of the rate vectors."""
        d = np.asarray(direction, dtype=float)
        if d.shape != (10,):
            raise ValueError(f"direction: expected 10 parameters (Pinocchio's order), got shape {d.shape}")
        return JointLoads(self.tau @ d, self.wrench @ d, self.axes, self.robot, self.q)

    def added_to(self, loads: JointLoads, mass: float, com: ArrayLike = (0.0, 0.0, 0.0),
                 inertia: ArrayLike | None = None) -> JointLoads:
        """``loads`` (of the same states and axes) with a payload added on the frame, exactly, without a new model.

        ``mass`` (kg), ``com`` (m) and ``inertia`` (about the centre of mass, kg m^2) in the frame's axes,
        as :meth:`nedyn.Robot.with_payload` takes them; a negative mass takes a payload away."""
        if loads.axes != self.axes or loads.wrench.shape != self.wrench.shape[:-1]:
            raise ValueError(f"loads: expected loads in {self.axes!r} axes of shape {self.wrench.shape[:-1]} (the "
                             f"states of the sensitivity), got {loads.axes!r} {loads.wrench.shape}")
        pi = float(mass) * point_mass_direction(com)
        if inertia is not None:
            pi[4:] += _six(np.asarray(inertia, dtype=float))
        share = self.along(pi)
        return JointLoads(loads.tau + share.tau, loads.wrench + share.wrench, self.axes, loads.robot, loads.q)

    def per_kg(self, com: ArrayLike = (0.0, 0.0, 0.0)) -> JointLoads:
        """The loads per kg of payload at ``com`` (m, the frame's axes): :meth:`along` the
        :func:`point_mass_direction`.  N/kg and N m/kg; exact for any mass, the loads being linear in it."""
        return self.along(point_mass_direction(com))


def payload_sensitivity(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, frame: int | str | None = None,
                        axes: str = "world") -> PayloadSensitivity:
    """The derivatives of the joint loads and torques with respect to a payload's ten inertial parameters.

    Parameters
    ----------
    robot : nedyn.Robot
    q, qd, qdd : array_like, shape (n,) or (..., n)
        Joint positions (rad, m), velocities and accelerations.
    frame : int or str, optional
        Where the payload sits, as :meth:`nedyn.Robot.with_payload` takes it (a body or a kept frame
        such as ``tool0``; default the last body of a serial robot).  The parameters are about this
        frame's origin, in its axes.
    axes : {"world", "local"}
        Axes of the loads, as :func:`nedyn.joint_loads`.

    Returns
    -------
    PayloadSensitivity
        ``.wrench (..., n, 6, 10)``, ``.force``, ``.moment``, ``.tau (..., n, 10)``; ``.per_kg(com)`` the loads
        per kg at a centre of mass.  ``joint_loads(robot.with_payload(m, c, I, frame))`` equals
        ``joint_loads(robot)`` plus ``.wrench @ pi`` (to rounding), pi the payload's parameters.
    """
    check_axes(axes)
    body, pose = check_robot(robot).attachment(frame)
    sens, dtau = SENSITIVITY.fast(robot, q, qd, qdd, int(body), axes == "world")
    if not np.array_equal(pose, np.eye(4)):
        t = frame_parameters_map(pose)
        sens, dtau = sens @ t, dtau @ t
    return PayloadSensitivity(dtau, sens, axes, frame, robot, q)
