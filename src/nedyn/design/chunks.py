"""One chunk of the workspace envelope: quasi-random states, their worst loads, and the running reduction.

A chunk is a pure function of (task, chunk index, count): its states come from a scrambled
Sobol sequence seeded from ``SeedSequence(seed, spawn_key=(index,))``, so any process
computes the same chunk, a lost chunk can be rerun, and the reduction does not depend on
the order chunks finish in (ties go to the lower sample index).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from nedyn.dynamics.batch import fail
from nedyn.dynamics.components import axis_bases, split_loads
from nedyn.dynamics.inputs import states_and_wrenches
from nedyn.kernels import rne_lanes as _lanes
from nedyn.kernels.rne import STATES, TORQUE_OVERFLOW
from nedyn.kernels.runner import watched_call

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

QUANTITIES = ("torque", "axial", "radial", "tilting")


@dataclass(frozen=True, eq=False)
class EnvelopeTask:
    """What every chunk needs: the robot (payload included), the sampling box and the load options.

    ``lower``, ``width`` are ``(3n,)``: q, then qd, then qdd bounds.
    """

    robot: Robot
    lower: NDArray[np.float64]
    width: NDArray[np.float64]
    offset: NDArray[np.float64]
    f_ext: NDArray[np.float64] | None
    f_ext_axes: str
    seed: int
    chunk_size: int


def sample_values(robot, q, qd, qdd, offset, f_ext=None, f_ext_axes="world"):
    """``(4, n, m)``: |torque|, |axial|, radial and tilting of every joint and sample (QUANTITIES' order)."""
    from nedyn.dynamics.loads import joint_loads

    loads = joint_loads(robot, q, qd, qdd, f_ext=f_ext, axes="local", f_ext_axes=f_ext_axes)
    values = split_loads(robot, loads.force, loads.moment, offset)     # torque, axial, radial, tilting
    np.abs(values[:2], out=values[:2])
    return values


def chunk_worst(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, offset: ArrayLike,
                f_ext: ArrayLike | None = None, f_ext_axes: str = "world"
                ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Per-joint maxima over a batch of states, and the sample index of each.

    Parameters
    ----------
    robot : Robot
    q, qd, qdd : ndarray (m, n)
        Joint positions (rad, m), velocities and accelerations of the batch.
    offset : ndarray (n,)
        Bearing centres along the joint axes, from the joint origins (m).
    f_ext, f_ext_axes :
        External wrenches, as :func:`nedyn.joint_loads` takes them (optional).

    Returns
    -------
    values : ndarray (4, n)
        The largest absolute torque (N m, N), absolute axial force (N), radial force (N) and tilting
        moment (N m) per joint.
    index : ndarray (4, n) of int64
        The (first) sample where each occurs.
    """
    if f_ext is None:       # the common case: reduced inside the compiled kernel, nothing per sample stored
        return worst_bearing_loads(robot, q, qd, qdd, axis_bases(robot), offset)
    values = sample_values(robot, q, qd, qdd, offset, f_ext, f_ext_axes)
    index = np.argmax(values, axis=2)
    return np.take_along_axis(values, index[..., None], axis=2)[..., 0], index.astype(np.int64)


def chunk_states(task, index, count):
    """``(count, 3n)`` states of chunk ``index``: scrambled Sobol points mapped into the box."""
    from scipy.stats import qmc

    seed = np.random.default_rng(np.random.SeedSequence(task.seed, spawn_key=(index,)))
    sampler = qmc.Sobol(task.lower.size, scramble=True, seed=seed)
    with warnings.catch_warnings():       # a last, shorter chunk is not a power of two: still well spread
        warnings.simplefilter("ignore", UserWarning)
        points = sampler.random(count)
    points *= task.width
    points += task.lower
    return points


def run_chunk(task, index, count):
    """Chunk ``index`` of ``count`` samples: (values (4, n), global sample index (4, n), states (4, n, 3n))."""
    x = chunk_states(task, index, count)
    n = task.robot.n
    values, where = chunk_worst(task.robot, x[:, :n], x[:, n:2 * n], x[:, 2 * n:], task.offset, task.f_ext,
                                task.f_ext_axes)
    return values, where + index * task.chunk_size, x[where]


class Reduction:
    """The ``keep`` best chunk winners per (quantity, joint), by value and then by lower sample index.

    Memory is ``O(keep * 4 * n * 3n)`` whatever the number of samples.
    """

    def __init__(self, n, dims, keep):
        self.values = np.full((4, n, 0), -np.inf)
        self.index = np.zeros((4, n, 0), dtype=np.int64)
        self.states = np.zeros((4, n, 0, dims))
        self.keep = keep

    def add(self, result):
        values, index, states = result
        values = np.concatenate([self.values, values[..., None]], axis=2)
        index = np.concatenate([self.index, index[..., None]], axis=2)
        states = np.concatenate([self.states, states[:, :, None, :]], axis=2)
        order = np.lexsort((index, -values), axis=2)[..., : self.keep]
        self.values = np.take_along_axis(values, order, axis=2)
        self.index = np.take_along_axis(index, order, axis=2)
        self.states = np.take_along_axis(states, order[..., None], axis=2)


def worst_bearing_loads(robot, q, qd, qdd, bases, offset):
    """The per-joint worst |torque|, |axial|, radial and tilting over a batch, and the first sample of each.

    What :func:`joint_loads` and the bearing split (:func:`nedyn.bearing_loads`) give, reduced
    inside the compiled kernel: nothing per sample is stored.  ``q, qd, qdd`` (m, n); ``bases``
    (n, 3, 3) each joint's rows (u, v, a) with a its axis; ``offset`` (n,) the bearing centres along
    the axes (m).  Returns ``(values (4, n), index (4, n))``; chunks run on the thread pool.
    """
    from nedyn.kernels.runner import map_chunks

    model = robot.compiled.array
    n = model.shape[0] - 1
    batch, flat, _ = states_and_wrenches((q, qd, qdd), STATES, n, None)
    bases, offset = np.ascontiguousarray(bases, dtype=float), np.ascontiguousarray(offset, dtype=float)
    count = flat[0].shape[0]
    # a specialised robot's generated block (nedyn.specialize) has the generic one's arguments
    block = _lanes.worst_lanes_block if robot.generated is None else robot.generated.block_for(_lanes.worst_lanes_block)

    def part(start, stop):
        best, where = np.full((4, n), -np.inf), np.zeros((4, n), dtype=np.int64)
        status, sample = watched_call(block, (model, *flat, bases, offset, best, where), start, stop)
        return status, sample, best, where

    parts = map_chunks(part, count)
    for status, sample, _, _ in parts:
        if status:
            fail(status, STATES, flat, sample, batch, TORQUE_OVERFLOW)
    values = np.stack([p[2] for p in parts])          # (parts, 4, n); parts are in sample order,
    first = np.argmax(values, axis=0)                  # so argmax's first maximum is the earliest sample
    best = np.take_along_axis(values, first[None], axis=0)[0]
    where = np.take_along_axis(np.stack([p[3] for p in parts]), first[None], axis=0)[0]
    return best, where
