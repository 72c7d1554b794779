"""Robots with mimic joints: their coordinates mapped to the tree's joints, and results mapped back.

A joint that mimics another follows it, ``q_m = multiplier * q_l + offset`` (:class:`nedyn.Mimic`);
the robot's coordinates are the independent joints.  With G the constraint's Jacobian (constant)::

    q_tree = G q + offset,    qd_tree = G qd,    qdd_tree = G qdd

so the kernels run on the whole tree unchanged and the constrained system's joint-space results
are the tree's projected by G (the principle of virtual work: the followers' torques are
supplied by the constraint, a gear or linkage)::

    tau = G^T tau_tree,    M = G^T M_tree G,    C = G^T C_tree G,    Y = G^T Y_tree

Per-body results (poses, velocities, joint wrenches) are the tree's as they are.  Forward
dynamics solves ``G^T M_tree G qdd = tau - G^T b_tree`` (:mod:`nedyn.dynamics.forward`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nedyn.dynamics.inputs import as_joint_array
from nedyn.errors import ModelError

if TYPE_CHECKING:
    from nedyn.model.compiled import Reduction
    from nedyn.model.robot import Robot


def tree_states(reduction: Reduction, states: Sequence[ArrayLike], names: Sequence[str]) -> list[np.ndarray]:
    """The tree's joint values of each state ``(..., n)``: ``G x`` (plus the offsets for ``q``).

    ValueError naming the state when it is not ``(..., n)`` real numbers, n the coordinates."""
    matrix = reduction.matrix
    n = matrix.shape[1]
    out = []
    for x, name in zip(states, names, strict=True):
        arr = as_joint_array(x, name, n) @ matrix.T
        out.append(arr + reduction.offset if name == "q" else arr)
    return out


def reduced_outputs(reduction: Reduction, outs: Sequence[np.ndarray], shapes: Sequence[tuple[int, ...]],
                    joint_axes: Sequence[tuple[int, ...]]) -> list[np.ndarray]:
    """Each output with its joint axes (of one sample's ``shape``) contracted with G: ``tau -> G^T tau``,
    ``M -> G^T M G``; per-body axes kept."""
    matrix = reduction.matrix
    result = []
    for out, shape, axes in zip(outs, shapes, joint_axes, strict=True):
        for axis in axes:
            at = axis - len(shape)                 # counted from the end: the batch shape leads
            out = np.moveaxis(np.moveaxis(out, at, -1) @ matrix, -1, at)
        result.append(np.ascontiguousarray(out))
    return result


def joint_friction(robot: Robot, qd: ArrayLike) -> NDArray[np.float64]:
    """viscous * qd + coulomb * sign(qd) of every joint, as joint-space torques ``(..., n)`` (N m, N).

    With mimic joints, the followers' friction (at their own rates ``G qd``) is projected by G^T."""
    qd = np.asarray(qd, dtype=float)
    viscous = np.array([b.viscous for b in robot.bodies])
    coulomb = np.array([b.coulomb for b in robot.bodies])
    reduction = robot.compiled.reduction
    if reduction is None:
        return viscous * qd + coulomb * np.sign(qd)
    rates = qd @ reduction.matrix.T
    return (viscous * rates + coulomb * np.sign(rates)) @ reduction.matrix


def independent_only(robot: Robot, what: str) -> None:
    """ModelError for a robot with mimic joints where ``what`` works only on robots whose coordinates are
    the tree's joints (per-joint ratings, bearing loads, payload identification)."""
    if getattr(robot, "mimic", ()):
        joints = ", ".join(m.joint for m in robot.mimic)
        raise ModelError(f"{what}: robot '{robot.name}' is constrained (mimic joints {joints} follow others); "
                         f"{what} needs every joint as a coordinate of its own: load it with mimic='independent'")
