"""Link kinematics from the Newton-Euler forward pass: poses, velocities and accelerations of every body."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import Kernel, check_robot
from nedyn.dynamics.inverse import check_axes
from nedyn.kernels import rne

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

KINEMATICS = Kernel(rne.KINEMATICS, ((),))      # per body: rotation, position, w, wd, v, a, a_c (27 numbers)


def external_wrench(robot: Robot, force: ArrayLike = (0.0, 0.0, 0.0), moment: ArrayLike = (0.0, 0.0, 0.0),
                    frame: int | str | None = None, point: ArrayLike | None = None) -> NDArray[np.float64]:
    """An ``f_ext`` array (n, 6) holding one wrench on one body, zeros elsewhere.

    ``force`` (N) and ``moment`` (N m) are given in whatever axes the caller will name in
    ``f_ext_axes``; ``point`` (m, same axes, relative to the body origin) is where the force
    acts, adding ``point x force`` to the moment.  ``frame``: the body (index, body or joint
    name) or a frame the model keeps at that body's origin (a merged URDF link); default the
    last body.  A kept frame placed elsewhere on the body (``tool0``) is a ValueError: the
    wrench is about the body's origin in world or body axes, which this function does not
    know, so give the body and ``point`` (the frame's origin, e.g. from :func:`frame_pose`).
    """
    index = len(check_robot(robot).bodies) - 1 if frame is None else _wrench_body(robot, frame)
    force = np.asarray(force, dtype=float).reshape(3)
    moment = np.asarray(moment, dtype=float).reshape(3)
    if point is not None:
        moment = moment + np.cross(np.asarray(point, dtype=float).reshape(3), force)
    out = np.zeros((len(robot.bodies), 6))         # a row per body (the tree's, mimic joints' bodies included)
    out[index] = np.concatenate([force, moment])
    return out


def _wrench_body(robot: Robot, frame: int | str) -> int:
    """The body index of ``frame`` for :func:`external_wrench`: a body, or a kept frame at its origin."""
    index, pose = robot.attachment(frame)
    if not np.allclose(np.asarray(pose, dtype=float), np.eye(4), rtol=0.0, atol=1e-12):
        body = robot.bodies[index].name
        raise ValueError(f"frame: '{frame}' is offset or turned from the origin of body '{body}', about which "
                         f"f_ext is given; pass frame='{body}' and point= (the frame's origin in f_ext's axes, "
                         "e.g. from nedyn.frame_pose)")
    return index


@dataclass(frozen=True)
class LinkKinematics:
    """The forward pass of the recursion, per body, without gravity.

    All attributes are ``(..., n, 3)`` unless stated, in the axes named by ``axes``.

    Attributes
    ----------
    rotation : ndarray (..., n, 3, 3)
        World <- body rotation of each body frame (always world).
    position : ndarray (..., n, 3)
        Body frame origin in world coordinates (m), always world.
    omega, omega_dot : ndarray (..., n, 3)
        Angular velocity (rad/s) and acceleration (rad/s^2) of body i.
    velocity, acceleration : ndarray (..., n, 3)
        Linear velocity and acceleration of joint i's origin (m/s, m/s^2).
    com_acceleration : ndarray (..., n, 3)
        Acceleration of body i's centre of mass (m/s^2).
    axes : {"world", "local"}
        The axes of the vectors: world (base) axes, or each body's own frame.
    """

    rotation: np.ndarray
    position: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    com_acceleration: np.ndarray
    axes: str


def link_kinematics(robot: Robot, q: ArrayLike, qd: ArrayLike | None = None, qdd: ArrayLike | None = None,
                    axes: str = "world") -> LinkKinematics:
    """Per-body poses, velocities and accelerations from the Newton-Euler forward pass.

    ``qd`` and ``qdd`` default to zero; ``axes`` ("world" or "local": each body's frame) are
    the axes of the vectors.  Returns a :class:`LinkKinematics`.
    """
    check_axes(axes)
    n = check_robot(robot).n
    qd = np.zeros(n) if qd is None else qd
    qdd = np.zeros(n) if qdd is None else qdd
    out = KINEMATICS.fast(robot, q, qd, qdd)
    batch, bodies = out.shape[:-2], out.shape[-2]
    rot = out[..., 0:9].reshape(batch + (bodies, 3, 3))

    def turned(v: np.ndarray) -> np.ndarray:      # body-frame vectors into the requested axes
        return np.einsum("...ij,...j->...i", rot, v) if axes == "world" else v

    return LinkKinematics(rotation=rot, position=out[..., 9:12], omega=turned(out[..., 12:15]),
                          omega_dot=turned(out[..., 15:18]), velocity=turned(out[..., 18:21]),
                          acceleration=turned(out[..., 21:24]), com_acceleration=turned(out[..., 24:27]),
                          axes=axes)


def body_poses(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """World poses of every body frame: ``(..., n, 4, 4)`` homogeneous transforms (world <- body, translation in m)."""
    kin = link_kinematics(robot, q, axes="local")
    out = np.zeros(kin.rotation.shape[:-2] + (4, 4))
    out[..., :3, :3] = kin.rotation
    out[..., :3, 3] = kin.position
    out[..., 3, 3] = 1.0
    return out


def frame_pose(robot: Robot, q: ArrayLike, frame: int | str | None = None) -> NDArray[np.float64]:
    """World pose ``(..., 4, 4)`` of a frame: one the model keeps, or a body's (by name, joint name or index;
    default: ``tool``, else the last body); see :meth:`nedyn.Robot.frame`.

    The homogeneous transform world <- frame, its translation in m."""
    fr = check_robot(robot).frame(frame)
    poses = body_poses(robot, q)
    fixed = np.asarray(fr.transform, dtype=float)
    if fr.body < 0:
        return np.broadcast_to(fixed, poses.shape[:-3] + (4, 4)).copy()
    return poses[..., fr.body, :, :] @ fixed
