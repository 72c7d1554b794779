"""Joints fixed at values: their bodies merged into the parent, every frame kept (:meth:`nedyn.Robot.locked`).

A locked joint no longer moves, so the body it carries is rigidly part of its parent: at the
joint's value ``v`` body ``k`` sits at ``T_pk(v) = (R0 Rj(v), p0)`` (revolute) or
``(R0, p0 + v R0 u)`` (prismatic) in its parent's frame.  Its mass, centre of mass and inertia
are carried into the parent's frame and added to the parent's (the rigid-body sum of
:func:`nedyn.model.spatial.combine_rigid`); its children hang from the parent through the
composed fixed transform; every frame the model kept on it (and the body's own frame, by its
name) moves to the parent with the same composition, so ``frame="panda_leftfinger"`` still
names the same place.  A locked joint whose parent is the base merges its body into the base
(its mass no longer matters to any joint).  This is Pinocchio's ``buildReducedModel``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from nedyn.errors import ModelError
from nedyn.model.body import Body, Frame
from nedyn.model.spatial import combine_rigid


def joint_pose(body: Body, value: float) -> np.ndarray:
    """4x4 pose of ``body``'s frame in its parent's frame with its joint at ``value`` (rad or m)."""
    out = np.eye(4)
    r0, p0, u = (np.asarray(x, dtype=float) for x in (body.rotation, body.translation, body.axis))
    if body.joint_type == "prismatic":
        out[:3, :3], out[:3, 3] = r0, p0 + value * (r0 @ u)
        return out
    c, s, t = np.cos(value), np.sin(value), 1.0 - np.cos(value)
    x, y, z = u
    turn = np.array([[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                     [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                     [t * x * z - s * y, t * y * z + s * x, t * z * z + c]])
    out[:3, :3], out[:3, 3] = r0 @ turn, p0
    return out


def checked_values(bodies: Sequence[Body], values: Mapping[str, float], robot_name: str) -> dict[str, float]:
    """{joint name: value} with every joint known, every value a finite number within the joint's limits."""
    if not isinstance(values, Mapping):
        raise ModelError(f"lock: expected a mapping of joint names to values, got {type(values).__name__}")
    joints = {b.joint: b for b in bodies}
    out = {}
    for name, value in values.items():
        if name not in joints:
            raise ModelError(f"lock: robot '{robot_name}' has no joint {name!r} (joints: {', '.join(joints)})")
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ModelError(f"lock: joint '{name}': expected a number (rad or m), got {value!r}")
        body, number = joints[name], float(value)
        if not np.isfinite(number) or not body.lower <= number <= body.upper:
            unit = "rad" if body.joint_type == "revolute" else "m"
            raise ModelError(f"lock: joint '{name}' at {number:g} {unit} is outside its limits "
                             f"[{body.lower:g}, {body.upper:g}] {unit}")
        out[name] = number
    return out


def _carried(body: Body, pose: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, inertia about it) of ``body`` in the frame where its own frame sits at ``pose``."""
    rot = pose[:3, :3]
    return float(body.mass), rot @ np.asarray(body.com, dtype=float) + pose[:3, 3], \
        rot @ np.asarray(body.inertia, dtype=float) @ rot.T


def locked_bodies(bodies: Sequence[Body], frames: Sequence[Frame], values: Mapping[str, float], robot_name: str
                  ) -> tuple[tuple[Body, ...], tuple[Frame, ...]]:
    """(bodies, frames) of the tree with the joints of ``values`` fixed there (see the module docstring)."""
    values = checked_values(bodies, values, robot_name)
    place: list[tuple[int, np.ndarray]] = []        # old body -> (new body or -1, its frame's pose in that one)
    kept: list[Body] = []
    for body in bodies:
        parent, above = (-1, np.eye(4)) if body.parent < 0 else place[body.parent]
        if body.joint in values:
            pose = above @ joint_pose(body, values[body.joint])
            place.append((parent, pose))
            if parent >= 0:             # the body rides on the new parent (on the base it no longer matters)
                host = kept[parent]
                m, c, inertia = combine_rigid(host.mass, host.com, host.inertia, *_carried(body, pose))
                kept[parent] = host.replace(mass=m, com=c, inertia=0.5 * (inertia + inertia.T))
            continue
        rot, pos = above[:3, :3], above[:3, 3]
        kept.append(body.replace(parent=parent, rotation=rot @ np.asarray(body.rotation, dtype=float),
                                 translation=rot @ np.asarray(body.translation, dtype=float) + pos))
        place.append((len(kept) - 1, np.eye(4)))
    if not kept:
        raise ModelError(f"lock: locks every joint of robot '{robot_name}'; a robot needs one joint that moves")
    out_frames = [frame if frame.body < 0 else
                  Frame(frame.name, place[frame.body][0], place[frame.body][1] @ np.asarray(frame.transform, float))
                  for frame in frames]
    names = {f.name for f in out_frames}
    out_frames += [Frame(b.name, *place[i]) for i, b in enumerate(bodies)
                   if b.joint in values and b.name not in names]
    return tuple(kept), tuple(out_frames)
