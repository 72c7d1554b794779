"""The K worst bearing loads and torques of a batch, reduced in the compiled kernel: nothing per sample is stored.

The entry the workspace envelope (:mod:`nedyn.design.envelope_search`) samples through: it checks and
broadcasts the states, runs the reduction (:data:`nedyn.kernels.worst_loads.WORST`; a specialised
robot's generated block, :func:`nedyn.specialize`) in chunks on the thread pool, names a failure as
every batched function does (:func:`nedyn.dynamics.batch.fail`), and merges the chunks' K best by
:func:`keep_best`, the rule the kernel keeps them by: the larger value first, ties to the lower
sample index.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nedyn.checks import count as _count
from nedyn.dynamics.batch import compiled_model, fail
from nedyn.dynamics.inputs import real_array, states_and_wrenches
from nedyn.kernels.runner import map_chunks, watched_call
from nedyn.kernels.worst_loads import QUANTITIES, WORST

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

__all__ = ["QUANTITIES", "best_order", "keep_best", "worst_bearing_loads"]


def best_order(values: NDArray[np.float64], index: NDArray[np.int64], keep: int) -> NDArray[np.int64]:
    """``(..., min(keep, m))``: the positions along the last axis of the ``keep`` largest values, the larger
    value first and of equal values the lower index (the rule of :func:`nedyn.kernels.worst_loads.enter_best`)."""
    return np.lexsort((index, -values), axis=-1)[..., :keep]


def keep_best(values: NDArray[np.float64], index: NDArray[np.int64], keep: int
              ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """``(values, index)`` of the ``keep`` largest along the last axis, in :func:`best_order`."""
    order = best_order(values, index, keep)
    return np.take_along_axis(values, order, axis=-1), np.take_along_axis(index, order, axis=-1)


def worst_bearing_loads(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, bases: ArrayLike,
                        offset: ArrayLike, keep: int = 1) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Per joint the ``keep`` largest of each of :data:`QUANTITIES` over a batch, and the samples they occur at.

    What :func:`nedyn.joint_loads` and the bearing split (:func:`nedyn.bearing_loads`) give, with
    |torque|, |axial| and |tau|, reduced inside the compiled kernel.

    Parameters
    ----------
    robot : Robot
        A specialised robot (:func:`nedyn.specialize`) runs its generated reduction.
    q, qd, qdd : array_like (..., n)
        Joint positions (rad, m), velocities and accelerations; broadcast together, the samples
        numbered in C order of the broadcast batch.
    bases : array_like (n, 3, 3)
        Each joint's basis rows (u, v, a), a its axis (:func:`nedyn.dynamics.components.axis_bases`).
    offset : array_like (n,)
        The bearing centres along the axes, from the joint origins (m).
    keep : int
        How many of the largest to keep, at least 1.

    Returns
    -------
    values : ndarray (5, n, keep)
        Descending per quantity (torque, axial, radial, tilting, drive torque) and joint; fewer
        samples than ``keep`` leave -inf at the end.
    index : ndarray (5, n, keep) of int64
        The sample of each value (of equal values, the lower index first); -1 with -inf.

    Raises
    ------
    ValueError
        A state of the wrong shape or not finite, ``bases`` or ``offset`` of the wrong shape,
        ``keep`` below 1.
    nedyn.ModelError
        The kind of failure every batched function names (:func:`nedyn.dynamics.batch.fail`).
    """
    keep = _count(keep, "keep", minimum=1)
    model = compiled_model(robot).array     # a ValueError naming robot when it is none
    n = model.shape[0] - 1
    batch, flat, _ = states_and_wrenches((q, qd, qdd), WORST.states, n, None)
    bases, offset = real_array(bases, "bases"), real_array(offset, "offset")
    for name, arr, shape in (("bases", bases, (n, 3, 3)), ("offset", offset, (n,))):
        if arr.shape != shape:
            raise ValueError(f"{name}: expected shape {shape}, got {arr.shape}")
    bases, offset = np.ascontiguousarray(bases), np.ascontiguousarray(offset)
    shape = (len(WORST.quantities), n, keep)
    block = WORST.block if robot.generated is None else robot.generated.block_for(WORST.block)

    def part(start: int, stop: int) -> tuple[int, int, NDArray[np.float64], NDArray[np.int64]]:
        best, where = np.full(shape, -np.inf), np.full(shape, -1, dtype=np.int64)
        status, sample = watched_call(block, (model, *flat, bases, offset, best, where), start, stop)
        return status, sample, best, where

    parts = map_chunks(part, flat[0].shape[0])
    for status, sample, _, _ in parts:
        if status:
            fail(status, WORST.states, flat, sample, batch, WORST.overflow)
    values = np.concatenate([p[2] for p in parts], axis=2)
    index = np.concatenate([p[3] for p in parts], axis=2)
    index = np.where(index >= 0, index, np.iinfo(np.int64).max)      # empty slots sort last
    best, where = keep_best(values, index, keep)
    return best, np.where(np.isfinite(best), where, -1)
