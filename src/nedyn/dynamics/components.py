"""Bearing components of the joint reaction loads: axial and radial force, tilting moment, torque.

A joint's output bearing sees the wrench the parent body exerts on the child through the joint
(:class:`nedyn.JointLoads`: force and moment about the joint origin).  Split along the joint
axis ``a`` (unit) it gives what bearing catalogues ask for:

- axial force   F_a = f . a                (signed, N)
- radial force  F_r = |f - F_a a|          (N)
- torque        T   = n . a                (N m; a prismatic joint: F_a, N)
- tilting       M   = |n_c - (n_c . a) a|  (N m), with n_c = n - d (a x f) the moment about
  the bearing's centre, ``d`` metres along the axis from the joint origin (``offset``).

The split is done in a right-handed basis (u, v, a) of each joint's frame, where a x f has
components (-f_v, f_u, 0); the basis is constant for loads in local axes, so loads in world
axes are first turned into each joint's frame.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.batch import check_robot
from nedyn.dynamics.kinematics import link_kinematics

if TYPE_CHECKING:
    from nedyn.model.robot import Robot


class JointWrenches(Protocol):
    """What :func:`bearing_loads` reads of a :class:`nedyn.JointLoads` (a Protocol, because the module of
    JointLoads imports this one)."""

    @property
    def force(self) -> np.ndarray: ...

    @property
    def moment(self) -> np.ndarray: ...

    @property
    def axes(self) -> str: ...


@dataclass(frozen=True)
class BearingLoads:
    """Per-joint bearing loads, each ``(..., n)``: what a bearing or gear catalogue asks for.

    Attributes
    ----------
    axial : ndarray (..., n)
        Signed force along the joint axis (N), positive along the axis.
    radial : ndarray (..., n)
        Magnitude of the force across the axis (N).
    tilting : ndarray (..., n)
        Magnitude of the moment across the axis about the bearing centre (N m).
    torque : ndarray (..., n)
        Moment about the axis (N m); for a prismatic joint the force along it (N).  It excludes the
        model's joint friction and armature, which act inside the joint (``JointLoads.tau`` includes them).
    offset : ndarray (n,)
        The bearing centre's distance along each joint axis from the joint origin (m).
    """

    axial: np.ndarray
    radial: np.ndarray
    tilting: np.ndarray
    torque: np.ndarray
    offset: np.ndarray


MAX_OFFSET = 1e3        # m: a bearing centre farther from its joint is a slip of units (and squares overflow)


def joint_offsets(offset: ArrayLike, n: int, name: str = "offset") -> NDArray[np.float64]:
    """``offset`` (scalar or one value per joint, m) as a finite ``(n,)`` array of at most MAX_OFFSET in size."""
    arr = np.asarray(offset, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] != n):
        raise ValueError(f"{name}: expected one value or {n} values (one per joint, m), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite (m along the joint axis)")
    if np.any(np.abs(arr) > MAX_OFFSET):
        worst = float(np.ravel(arr)[int(np.argmax(np.abs(np.ravel(arr))))])
        raise ValueError(f"{name}: a bearing centre {worst:g} m along the joint axis; at most {MAX_OFFSET:g} m "
                         "either way")
    return np.broadcast_to(arr, (n,)).astype(float)


@functools.lru_cache(maxsize=32)
def axis_bases(robot: Robot) -> NDArray[np.float64]:
    """``(n, 3, 3)``: rows u, v, a of a right-handed orthonormal basis per joint, a = the joint axis (body frame).

    For an axis along a coordinate axis (+-e_k), u and v are the other two coordinate axes taken
    positive, so the split is a choice of components.  Cached per robot (a Robot is immutable).
    """
    out = np.empty((len(robot.bodies), 3, 3))       # every joint of the tree, mimic joints included
    eye = np.eye(3)
    for i, body in enumerate(robot.bodies):
        a = np.asarray(body.axis, dtype=float)
        k = int(np.argmax(np.abs(a)))
        if np.count_nonzero(a) == 1:
            first, second = (k + 1) % 3, (k + 2) % 3
            out[i] = (eye[first], eye[second], a) if a[k] > 0 else (eye[second], eye[first], a)
            continue
        u = np.cross(a, eye[int(np.argmin(np.abs(a)))])
        u /= np.linalg.norm(u)
        out[i] = (u, np.cross(a, u), a)
    out.setflags(write=False)
    return out


def _parts(x, j, basis):
    """Components (u, v, a) of joint j's vectors ``x[..., j, :]``: views of x for a coordinate axis."""
    out = []
    for row in basis:
        nonzero = np.flatnonzero(row)
        if nonzero.size == 1 and row[nonzero[0]] == 1.0:
            out.append(x[..., j, nonzero[0]])
        elif nonzero.size == 1:
            out.append(row[nonzero[0]] * x[..., j, nonzero[0]])
        else:
            out.append(x[..., j, :] @ row)
    return out


def split_loads(robot: Robot, force: np.ndarray, moment: np.ndarray, offset: np.ndarray) -> NDArray[np.float64]:
    """``(4, n, ...)``: torque, axial, radial and tilting of loads in each joint's own axes, joint-major.

    One joint at a time on strided views (no copy of the loads), each result row contiguous,
    so that per-joint maxima over the samples are cheap.
    """
    bases = axis_bases(robot)
    out = np.empty((4, len(robot.bodies)) + force.shape[:-2])
    for j, body in enumerate(robot.bodies):
        fu, fv, fa = _parts(force, j, bases[j])
        mu, mv, ma = _parts(moment, j, bases[j])
        if offset[j] != 0.0:                # moment about the bearing centre: n - d (a x f)
            mu, mv = mu + offset[j] * fv, mv - offset[j] * fu
        out[0, j] = fa if body.joint_type == "prismatic" else ma
        out[1, j] = fa
        _norm(fu, fv, out[2, j:j + 1])      # a slice, so that one sample is an array too
        _norm(mu, mv, out[3, j:j + 1])
    return out


def _norm(x, y, out):
    """sqrt(x^2 + y^2) into ``out``: four times faster than np.hypot, whose overflow guard loads never need."""
    np.multiply(x, x, out=out)
    out += y * y
    np.sqrt(out, out=out)


def local_components(robot: Robot, force: np.ndarray, moment: np.ndarray,
                     offset: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The bearing split of loads in each joint's own axes: ``(axial, radial, tilting, torque)``, each (..., n)."""
    torque, axial, radial, tilting = (np.moveaxis(part, 0, -1) for part in split_loads(robot, force, moment, offset))
    return axial, radial, tilting, torque


def bearing_loads(robot: Robot, loads: JointWrenches, q: ArrayLike | None = None,
                  offset: ArrayLike = 0.0) -> BearingLoads:
    """Axial, radial, tilting and torque at every joint from a :class:`nedyn.JointLoads`.

    Parameters
    ----------
    robot : Robot
        The robot the loads were computed for (its joint axes).
    loads : JointLoads
        From :func:`nedyn.joint_loads`, in world or local axes (the result does not depend on which).
    q : array_like (..., n), optional
        The positions the loads were computed at; needed for loads in world axes (to turn them
        into each joint's frame), ignored for local axes.
    offset : float or (n,) array
        Bearing centre along each joint axis from the joint origin (m); moves the tilting moment.

    Returns
    -------
    BearingLoads
    """
    n = len(check_robot(robot).bodies)       # the tree's joints: a mimic joint's bearing carries loads too
    if loads.force.shape[-2:] != (n, 3):
        raise ValueError(f"loads: computed for {loads.force.shape[-2]} joints, the robot has {n}")
    offset = joint_offsets(offset, n)
    force, moment = loads.force, loads.moment
    if loads.axes == "world":
        if q is None:
            raise ValueError("q: loads in world axes need the positions they were computed at "
                             "(or compute them with axes='local')")
        rot = link_kinematics(robot, q, axes="local").rotation        # world <- body
        force = np.einsum("...ji,...j->...i", rot, force)
        moment = np.einsum("...ji,...j->...i", rot, moment)
    axial, radial, tilting, torque = local_components(robot, force, moment, offset)
    return BearingLoads(axial=axial, radial=radial, tilting=tilting, torque=torque, offset=offset)
