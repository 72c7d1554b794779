"""One rigid body and its joint (:class:`Body`), named frames fixed to bodies (:class:`Frame`), and
joints that follow others (:class:`Mimic`).

Body ``i`` is joined to its parent ``parent[i]`` (``-1``: the fixed base) by joint ``i``.
Body ``i``'s frame is joint ``i``'s frame: at ``q = 0`` it sits at ``translation`` with
orientation ``rotation`` in the parent body's frame; the joint then turns about (revolute)
or slides along (prismatic) ``axis``, a unit vector in the body's own frame.  This is
URDF's and Pinocchio's convention.  ``com`` is the centre of mass in the body frame (m),
``inertia`` the 3x3 inertia about the centre of mass in body-frame axes (kg m^2).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nedyn.errors import ModelError
from nedyn.model.spatial import is_symbolic
from nedyn.model.values import array as _array
from nedyn.model.values import check_inertia, inertia_policy
from nedyn.model.values import scalar as _scalar

JOINT_TYPES = ("revolute", "prismatic")


@dataclass(frozen=True, eq=False)
class Body:
    """One rigid body and the joint that attaches it to its parent.

    Parameters
    ----------
    name : str
        Body (link) name.
    joint : str
        Name of the joint between the parent and this body.
    parent : int
        Index of the parent body, ``-1`` for the fixed base.
    joint_type : {"revolute", "prismatic"}
    axis : (3,) array
        Joint axis in this body's frame (normalised when the robot is built).
    rotation, translation : (3, 3), (3,) arrays
        Pose of this body's frame in the parent's frame at ``q = 0`` (m).
    mass : float
        kg.
    com : (3,) array
        Centre of mass in this body's frame (m).
    inertia : (3, 3) array
        Inertia about the centre of mass, body-frame axes (kg m^2).
    lower, upper : float
        Joint position limits (rad or m); infinite when unknown.
    velocity_limit, effort_limit : float
        rad/s or m/s; N m or N.  Infinite when unknown.
    viscous, coulomb : float
        Joint friction: tau_f = viscous * qd + coulomb * sign(qd) (N m s/rad, N m).
    armature : float
        Rotor inertia reflected to the joint (kg m^2 or kg), added as armature * qdd.
    inertia_check : {"error", "warn"} or None
        What an inertia no rigid body can have (not positive semi-definite, or breaking the
        triangle inequality) does: raise :class:`nedyn.ModelError`, or warn with a
        :class:`nedyn.ModelWarning` and keep the values (a published model, knowingly).
        Non-finite or asymmetric inertias are always errors.  None (the default) is ``"error"``.
    """

    name: str
    joint: str
    parent: int
    joint_type: str = "revolute"
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    lower: float = -np.inf
    upper: float = np.inf
    velocity_limit: float = np.inf
    effort_limit: float = np.inf
    viscous: float = 0.0
    coulomb: float = 0.0
    armature: float = 0.0
    inertia_check: str | None = None

    def __post_init__(self) -> None:
        who = f"joint '{self.joint}'"
        body = f"body '{self.name}'"
        set_ = functools.partial(object.__setattr__, self)
        for name in ("name", "joint"):
            if not isinstance(getattr(self, name), str):
                raise ModelError(f"body {name}: expected a string, got {type(getattr(self, name)).__name__}")
        if isinstance(self.parent, (bool, np.bool_)) or not isinstance(self.parent, (int, np.integer)):
            raise ModelError(f"{body}: parent must be an integer index, got {self.parent!r}")
        policy = inertia_policy(self.inertia_check, what=f"{body}: inertia_check")
        set_("inertia_check", policy)
        if self.joint_type not in JOINT_TYPES:
            raise ModelError(f"{who}: unknown joint type {self.joint_type!r} (expected one of {JOINT_TYPES})")
        set_("parent", int(self.parent))
        axis = _array(self.axis, (3,), f"{who}: axis")
        if not is_symbolic(axis):
            largest = float(np.max(np.abs(axis)))
            if not np.isfinite(largest):
                raise ModelError(f"{who}: axis must be finite")
            if largest == 0:
                raise ModelError(f"{who}: axis has zero length")
            axis = axis / largest           # first, so that the squared norm of tiny components cannot underflow
            axis = _array(axis / np.linalg.norm(axis), (3,), f"{who}: axis")
        set_("axis", axis)
        rotation = _array(self.rotation, (3, 3), f"{who}: rotation")
        if not is_symbolic(rotation):
            if not np.all(np.isfinite(rotation)) or not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9) \
                    or np.linalg.det(rotation) < 0:
                raise ModelError(f"{who}: rotation is not a proper rotation matrix (orthonormal, det +1)")
        set_("rotation", rotation)
        set_("translation", _array(self.translation, (3,), f"{who}: translation"))
        set_("mass", _scalar(self.mass, f"{body}: mass"))
        set_("com", _array(self.com, (3,), f"{body}: com"))
        set_("inertia", _array(self.inertia, (3, 3), f"{body}: inertia"))
        for name in ("lower", "upper", "velocity_limit", "effort_limit", "viscous", "coulomb", "armature"):
            set_(name, _scalar(getattr(self, name), f"{who}: {name}"))
        self._check_physical(body, who, policy)

    def _check_physical(self, body: str, who: str, policy: str) -> None:
        if not is_symbolic(self.mass) and not (np.isfinite(self.mass) and self.mass >= 0):
            raise ModelError(f"{body}: mass must be finite and non-negative, got {self.mass}")
        for name in ("translation", "com"):
            value = getattr(self, name)
            if not is_symbolic(value) and not np.all(np.isfinite(value)):
                raise ModelError(f"{body}: {name} must be finite")
        if not is_symbolic(self.inertia):
            check_inertia(self.inertia, body, policy=policy)
        for name in ("viscous", "coulomb", "armature"):
            value = getattr(self, name)
            if not is_symbolic(value) and not (np.isfinite(value) and value >= 0):
                raise ModelError(f"{who}: {name} must be finite and non-negative, got {value}")
        self._check_limits(who)

    def _check_limits(self, who: str) -> None:
        """Position limits finite or infinite (never NaN), lower <= upper; rate limits positive (inf: none)."""
        for name in ("lower", "upper"):
            value = getattr(self, name)
            if not is_symbolic(value) and np.isnan(value):
                raise ModelError(f"{who}: {name} limit is NaN (use -inf/inf for no limit)")
        if not is_symbolic(self.lower) and not is_symbolic(self.upper) and self.lower > self.upper:
            raise ModelError(f"{who}: lower limit {self.lower} is above upper limit {self.upper}")
        for name in ("velocity_limit", "effort_limit"):
            value = getattr(self, name)
            if not is_symbolic(value) and not value > 0:
                raise ModelError(f"{who}: {name} must be positive (inf for none), got {value}")

    def replace(self, **changes: Any) -> Body:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True, eq=False)
class Frame:
    """A named frame fixed to a body (a tool flange, a sensor, a merged URDF link).

    ``body`` is the body index (``-1``: the base); ``transform`` the 4x4 pose of the frame in the body frame
    (rotation, and the frame's origin in m).
    """

    name: str
    body: int
    transform: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "transform", _array(self.transform, (4, 4), f"frame '{self.name}': transform"))


@dataclass(frozen=True, eq=False)
class Mimic:
    """A joint that follows another one: ``q[joint] = multiplier * q[leader] + offset`` (URDF's ``<mimic>``).

    A :class:`nedyn.Robot` given mimic joints (``mimic=``; ``nedyn.from_urdf(..., mimic="constrain")``) is
    the constrained system: its coordinates ``q`` are the other (independent) joints.

    Parameters
    ----------
    joint : str
        Name of the following joint.
    leader : str
        Name of the joint it follows (itself no mimic joint).
    multiplier : float
        Dimensionless for joints of one kind (rad/rad, m/m); m/rad or rad/m otherwise.
    offset : float
        rad for a revolute following joint, m for a prismatic one.
    """

    joint: str
    leader: str
    multiplier: float = 1.0
    offset: float = 0.0

    def __post_init__(self) -> None:
        for name in ("joint", "leader"):
            if not isinstance(getattr(self, name), str):
                raise ModelError(f"mimic {name}: expected a joint name, got {type(getattr(self, name)).__name__}")
        who = f"mimic joint '{self.joint}'"
        for name in ("multiplier", "offset"):
            value = _scalar(getattr(self, name), f"{who}: {name}")
            if is_symbolic(value) or not np.isfinite(value):
                raise ModelError(f"{who}: {name} must be a finite number, got {value}")
            object.__setattr__(self, name, value)
        if self.joint == self.leader:
            raise ModelError(f"{who}: follows itself")
