"""One chunk of the workspace envelope: quasi-random states, their K worst loads, and the running reduction.

A chunk is a pure function of (task, stream, chunk index, count): its states come from a
scrambled Sobol sequence seeded from ``SeedSequence(seed, spawn_key=(stream, index))``, so any
process computes the same chunk, a lost chunk can be rerun, and the reduction does not depend
on the order chunks finish in (it merges them in chunk order; ties go to the lower sample index).
A shorter chunk is a prefix of the full one, so a run with more samples contains a smaller run's.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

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

#: the envelope's quantities: the torque along the axis (the gear's output torque), axial and radial
#: force, tilting moment about the bearing centre, and the drive torque tau (friction and armature in)
QUANTITIES = ("torque", "axial", "radial", "tilting", "drive_torque")
STREAMS = 2          # independent sample streams of one seed, whose refined worst values must agree


@dataclass(frozen=True, eq=False)
class EnvelopeTask:
    """What every chunk needs: the robot (payload included), the sampling box and the load options.

    ``lower``, ``width`` are ``(3n,)``: q, then qd, then qdd bounds; ``keep`` the candidates kept
    per quantity and joint.
    """

    robot: Robot
    lower: NDArray[np.float64]
    width: NDArray[np.float64]
    offset: NDArray[np.float64]
    f_ext: NDArray[np.float64] | None
    f_ext_axes: str
    seed: int
    chunk_size: int
    keep: int = 1


def sample_values(robot, q, qd, qdd, offset, f_ext=None, f_ext_axes="world"):
    """``(5, n, m)``: |torque|, |axial|, radial, tilting and |drive torque| of every joint and sample."""
    from nedyn.dynamics.loads import joint_loads

    loads = joint_loads(robot, q, qd, qdd, f_ext=f_ext, axes="local", f_ext_axes=f_ext_axes)
    values = np.empty((len(QUANTITIES), robot.n) + loads.tau.shape[:-1])
    values[:4] = split_loads(robot, loads.force, loads.moment, offset)     # torque, axial, radial, tilting
    values[4] = np.moveaxis(loads.tau, -1, 0)
    np.abs(values[:2], out=values[:2])
    np.abs(values[4], out=values[4])
    return values


def _top(values, index, keep):
    """The ``keep`` largest along the last axis, by value and then by lower index: (values, index)."""
    order = np.lexsort((index, -values), axis=-1)[..., :keep]
    return np.take_along_axis(values, order, axis=-1), np.take_along_axis(index, order, axis=-1)


def chunk_top(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, offset: ArrayLike, keep: int = 1,
              f_ext: ArrayLike | None = None, f_ext_axes: str = "world"
              ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The ``keep`` largest of each quantity per joint over a batch: values (5, n, keep) descending, and their
    sample indices (5, n, keep); fewer samples than ``keep`` leave -inf and -1 at the end."""
    if f_ext is None:       # the common case: reduced inside the compiled kernel, nothing per sample stored
        return worst_bearing_loads(robot, q, qd, qdd, axis_bases(robot), np.asarray(offset, dtype=float), keep)
    values = sample_values(robot, q, qd, qdd, np.asarray(offset, dtype=float), f_ext, f_ext_axes)
    index = np.broadcast_to(np.arange(values.shape[-1]), values.shape)
    best, where = _top(values, index, keep)
    pad = keep - best.shape[-1]
    if pad > 0:
        best = np.concatenate([best, np.full(best.shape[:-1] + (pad,), -np.inf)], axis=-1)
        where = np.concatenate([where, np.full(where.shape[:-1] + (pad,), -1)], axis=-1)
    return best, where.astype(np.int64)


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
    values : ndarray (5, n)
        The largest absolute torque along the axis (N m, N), absolute axial force (N), radial force (N),
        tilting moment (N m) and absolute drive torque tau (N m, N: friction and armature included) per joint.
    index : ndarray (5, n) of int64
        The (first) sample where each occurs.
    """
    values, index = chunk_top(robot, q, qd, qdd, offset, 1, f_ext, f_ext_axes)
    return values[..., 0], index[..., 0]


def chunk_states(task, stream, index, count):
    """``(count, 3n)`` states of chunk ``index`` of ``stream``: scrambled Sobol points mapped into the box."""
    from scipy.stats import qmc

    seed = np.random.default_rng(np.random.SeedSequence(task.seed, spawn_key=(stream, index)))
    sampler = qmc.Sobol(task.lower.size, scramble=True, seed=seed)
    with warnings.catch_warnings():       # a last, shorter chunk is not a power of two: still well spread
        warnings.simplefilter("ignore", UserWarning)
        points = sampler.random(count)
    points *= task.width
    points += task.lower
    return points


def run_chunk(task, stream, index, count):
    """Chunk ``index`` of ``stream``: (values (5, n, K), sample index in the stream (5, n, K), states (5, n, K, 3n))."""
    x = chunk_states(task, stream, index, count)
    n = task.robot.n
    values, where = chunk_top(task.robot, x[:, :n], x[:, n:2 * n], x[:, 2 * n:], task.offset, task.keep,
                              task.f_ext, task.f_ext_axes)
    states = x[np.maximum(where, 0)]
    return values, np.where(where >= 0, where + index * task.chunk_size, -1), states


class Reduction:
    """Per stream, the K best candidates over the chunks merged in chunk order, and every candidate that
    was among them after some chunk: the refinement's starts.

    Chunks arriving out of order wait until those before them are in, so the starts after m chunks
    are the same whatever the order, and those of m + 1 chunks contain them.  Memory is
    ``O(K * 5 * n * 3n)`` per stream, and the starts grow like K log(chunks).
    """

    def __init__(self, n: int, dims: int, keep: int) -> None:
        self.keep = keep
        shape = (len(QUANTITIES), n)
        self.values = [np.full(shape + (0,), -np.inf) for _ in range(STREAMS)]
        self.index = [np.zeros(shape + (0,), dtype=np.int64) for _ in range(STREAMS)]
        self.states = [np.zeros(shape + (0, dims)) for _ in range(STREAMS)]
        self.merged = [0] * STREAMS
        self.waiting: list[dict[int, Any]] = [{} for _ in range(STREAMS)]
        #: stream -> (quantity, joint) -> {sample index: (value, state)}
        self.starts: list[dict[tuple[int, int], dict[int, tuple[float, NDArray[np.float64]]]]] = [
            {(k, j): {} for k in range(shape[0]) for j in range(n)} for _ in range(STREAMS)]

    def add(self, stream: int, chunk: int, result: Any) -> None:
        self.waiting[stream][chunk] = result
        while self.merged[stream] in self.waiting[stream]:
            self._merge(stream, self.waiting[stream].pop(self.merged[stream]))
            self.merged[stream] += 1

    def _merge(self, s, result):
        values, index, states = result
        values = np.concatenate([self.values[s], values], axis=2)
        index = np.concatenate([self.index[s], index], axis=2)
        states = np.concatenate([self.states[s], states], axis=2)
        order = np.lexsort((index, -values), axis=2)[..., : self.keep]
        self.values[s] = np.take_along_axis(values, order, axis=2)
        self.index[s] = np.take_along_axis(index, order, axis=2)
        self.states[s] = np.take_along_axis(states, order[..., None], axis=2)
        for (k, j), kept in self.starts[s].items():
            for c in range(self.values[s].shape[2]):
                sample = int(self.index[s][k, j, c])
                if sample >= 0 and sample not in kept:
                    kept[sample] = (float(self.values[s][k, j, c]), self.states[s][k, j, c].copy())

    def best(self, stream: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(values (5, n), states (5, n, 3n)): the best sample of each quantity and joint so far."""
        return self.values[stream][..., 0].copy(), self.states[stream][:, :, 0].copy()


def worst_bearing_loads(robot, q, qd, qdd, bases, offset, keep=1):
    """The per-joint ``keep`` worst of each quantity over a batch, and the samples, reduced in the compiled kernel.

    What :func:`joint_loads` and the bearing split (:func:`nedyn.bearing_loads`) give, reduced
    inside the compiled kernel: nothing per sample is stored.  ``q, qd, qdd`` (m, n); ``bases``
    (n, 3, 3) each joint's rows (u, v, a) with a its axis; ``offset`` (n,) the bearing centres along
    the axes (m).  Returns ``(values (5, n, keep), index (5, n, keep))``; chunks run on the thread pool.
    """
    from nedyn.kernels.runner import map_chunks

    model = robot.compiled.array
    n = model.shape[0] - 1
    batch, flat, _ = states_and_wrenches((q, qd, qdd), STATES, n, None)
    bases, offset = np.ascontiguousarray(bases, dtype=float), np.ascontiguousarray(offset, dtype=float)
    count = flat[0].shape[0]
    shape = (len(QUANTITIES), n, keep)
    # a specialised robot's generated block (nedyn.specialize) has the generic one's arguments
    block = _lanes.worst_lanes_block if robot.generated is None else robot.generated.block_for(_lanes.worst_lanes_block)

    def part(start, stop):
        best, where = np.full(shape, -np.inf), np.full(shape, -1, dtype=np.int64)
        status, sample = watched_call(block, (model, *flat, bases, offset, best, where), start, stop)
        return status, sample, best, where

    parts = map_chunks(part, count)
    for status, sample, _, _ in parts:
        if status:
            fail(status, STATES, flat, sample, batch, TORQUE_OVERFLOW)
    values = np.concatenate([p[2] for p in parts], axis=2)
    index = np.concatenate([p[3] for p in parts], axis=2)
    index = np.where(index >= 0, index, np.iinfo(np.int64).max)      # empty slots sort last
    best, where = _top(values, index, keep)
    return best, np.where(np.isfinite(best), where, -1)
