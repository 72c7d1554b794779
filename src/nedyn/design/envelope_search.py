"""The envelope's search: chunks of quasi-random states, the K best kept, every kept candidate refined, rounds
until two streams agree.

A chunk is a pure function of (task, stream, chunk index, count): its states come from a
scrambled Sobol sequence seeded from ``SeedSequence(seed, spawn_key=(stream, index))``, so any
process computes the same chunk, a lost chunk can be rerun, and the reduction does not depend
on the order chunks finish in (it merges them in chunk order; ties go to the lower sample index).
A shorter chunk is a prefix of the full one, so a run with more samples contains a smaller run's.

Per stream, quantity and joint the K best candidates over the chunks are kept, and every
candidate that was among them after some chunk is refined.  The worst load of a joint sits on
the boundary of the sampling box (the largest acceleration, often the largest speed), where
quasi-random samples come close but never land: from each candidate a projected quasi-Newton
ascent (BFGS on the coordinates no bound stops, a backtracking line search) climbs its quantity
inside the box, in coordinates scaled to the unit cube.  Every candidate climbs in the same
batch of states, so one batched call of the loads serves them all; a climb from a candidate
depends on that candidate alone.  The gradient comes from one function, :func:`gradient`
(central differences now): analytic derivatives of the joint loads can replace it without
touching the search.

The worst value of a stream is the largest of its samples and its climbs; when the two streams'
worst values differ by more than ``rtol`` somewhere, both streams get as many chunks again, up
to the budget.  Everything is a function of the number of chunks per stream alone (not of the
order in which chunks finish, nor of the steps taken to get there), and a run with more chunks
holds the samples and the starts of a run with fewer: more samples never lower a worst value.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.dynamics.components import axis_bases, split_loads
from nedyn.dynamics.worst_loads import QUANTITIES, best_order, keep_best, worst_bearing_loads

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

STREAMS = 2          # independent sample streams of one seed, whose refined worst values must agree
STEP = 1e-6            # central-difference step, in units of each coordinate's range
LONGEST_STEP = 0.5     # the longest step in any coordinate, in units of its range
SMALLEST_STEP = 1e-6   # a climb ends when its step is cut below this fraction of the quasi-Newton step
MAX_ITERATIONS = 300
TOLERANCE = 1e-10      # a climb ends when a step raises the value by less than this, relatively
GAP_FLOOR = 1e-9     # values below this fraction of a quantity's largest (over the joints) count as zero
TORQUE, DRIVE = QUANTITIES.index("torque"), QUANTITIES.index("drive_torque")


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


def chunk_top(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, offset: ArrayLike, keep: int = 1,
              f_ext: ArrayLike | None = None, f_ext_axes: str = "world"
              ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The ``keep`` largest of each quantity per joint over a batch: values (5, n, keep) descending, and their
    sample indices (5, n, keep); fewer samples than ``keep`` leave -inf and -1 at the end."""
    if f_ext is None:       # the common case: reduced inside the compiled kernel, nothing per sample stored
        return worst_bearing_loads(robot, q, qd, qdd, axis_bases(robot), np.asarray(offset, dtype=float), keep)
    values = sample_values(robot, q, qd, qdd, np.asarray(offset, dtype=float), f_ext, f_ext_axes)
    index = np.broadcast_to(np.arange(values.shape[-1]), values.shape)
    best, where = keep_best(values, index, keep)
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
        order = best_order(values, index, self.keep)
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


# --- refinement: the bounded climb from every kept candidate ----------------------------------------

def evaluate(task: EnvelopeTask, states: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(5, n, m)``: every quantity of every joint at ``states`` (m, 3n) (:func:`sample_values`)."""
    n = task.robot.n
    return sample_values(task.robot, states[:, :n], states[:, n:2 * n], states[:, 2 * n:], task.offset, task.f_ext,
                         task.f_ext_axes)


def gradient(task: EnvelopeTask, states: NDArray[np.float64], quantity: NDArray[np.int64],
             joint: NDArray[np.int64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Values (m,) and gradients (m, 3n) of quantity ``quantity[i]`` of joint ``joint[i]`` at ``states[i]``.

    Central differences over the coordinates the box lets vary (step ``STEP`` times each range),
    every state and probe in one batch; the gradient is zero along a coordinate of zero range.
    """
    free = np.flatnonzero(task.width > 0)
    m, d = states.shape[0], free.size
    h = STEP * task.width[free]
    probes = np.repeat(states[:, None, :], 2 * d + 1, axis=1)
    steps = np.arange(d)
    probes[:, 1 + steps, free] += h
    probes[:, 1 + d + steps, free] -= h
    values = evaluate(task, probes.reshape(-1, states.shape[1])).reshape(-1, task.robot.n, m, 2 * d + 1)
    picked = values[quantity, joint, np.arange(m)]
    grad = np.zeros(states.shape)
    grad[:, free] = (picked[:, 1:d + 1] - picked[:, d + 1:]) / (2.0 * h)
    return picked[:, 0], grad


def _free(z, gz):
    """(m, d) True where a coordinate may move: not at a bound that the gradient pushes it out of."""
    return ~(((z <= 0.0) & (gz < 0.0)) | ((z >= 1.0) & (gz > 0.0)))


def _bfgs_update(h, s, y, first):
    """The BFGS update of inverse-Hessian approximations h (m, d, d) of -f by steps s and gradient changes y
    (of -f), each (m, d); left as it is where the curvature s.y is not positive.  Where ``first``, h is
    first scaled to the curvature seen, (s.y / y.y) I (Nocedal and Wright, eq. 6.20)."""
    sy = np.einsum("md,md->m", s, y)
    ok = sy > 1e-12 * np.linalg.norm(s, axis=1) * np.linalg.norm(y, axis=1)
    yy = np.einsum("md,md->m", y, y)
    scale = first & ok
    h[scale] = (sy[scale] / yy[scale])[:, None, None] * np.eye(h.shape[1])
    rho = np.where(ok, 1.0 / np.where(ok, sy, 1.0), 0.0)
    hy = np.einsum("mij,mj->mi", h, y)
    yhy = np.einsum("mi,mi->m", y, hy)
    h += ((1.0 + rho * yhy) * rho)[:, None, None] * np.einsum("mi,mj->mij", s, s)
    h -= rho[:, None, None] * (np.einsum("mi,mj->mij", hy, s) + np.einsum("mi,mj->mij", s, hy))


def climb(task: EnvelopeTask, starts: NDArray[np.float64], quantity: NDArray[np.int64], joint: NDArray[np.int64]
          ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(values (m,), states (m, 3n))``: a projected quasi-Newton ascent of quantity[i], joint[i] from starts[i].

    In the unit cube of the free coordinates: the direction is H g on the coordinates a bound does
    not stop (H the BFGS approximation of the inverse of minus the Hessian), the step the longest
    of 1, 1/4, 1/16, ... that raises the value (Armijo), never longer than ``LONGEST_STEP`` in any
    coordinate.  Each value is at least the start's: a step is taken only when it raises the value.
    """
    free = task.width > 0
    x = np.array(starts, dtype=float)
    f, g = gradient(task, x, quantity, joint)
    m, d = x.shape[0], int(free.sum())
    if d == 0 or m == 0:
        return f, x
    lower, width = task.lower[free], task.width[free]
    z = np.clip((x[:, free] - lower) / width, 0.0, 1.0)
    gz = g[:, free] * width
    h = np.broadcast_to(np.eye(d), (m, d, d)).copy()
    step, fresh = np.ones(m), np.ones(m, dtype=bool)
    for _ in range(MAX_ITERATIONS):
        active = np.flatnonzero(step >= SMALLEST_STEP)
        if active.size == 0:
            break
        za, ga = z[active], gz[active]
        mask = _free(za, ga)
        direction = np.einsum("mij,mj->mi", h[active] * (mask[:, :, None] & mask[:, None, :]), np.where(mask, ga, 0.0))
        rise = np.einsum("mi,mi->m", direction, ga)
        direction[rise <= 0] = np.where(mask, ga, 0.0)[rise <= 0]      # not an ascent direction: the gradient
        longest = np.abs(direction).max(axis=1, initial=0.0)
        scale = step[active] * np.minimum(1.0, LONGEST_STEP / np.where(longest > 0, longest, 1.0))
        z_try = np.clip(za + scale[:, None] * direction, 0.0, 1.0)
        x_try = x[active].copy()
        x_try[:, free] = lower + z_try * width
        f_try, g_try = gradient(task, x_try, quantity[active], joint[active])
        up = (f_try > f[active] + 1e-4 * np.einsum("mi,mi->m", z_try - za, ga)) & (f_try > f[active])
        done = (longest <= 0) | (up & (f_try - f[active] <= TOLERANCE * np.abs(f[active])))
        better = active[up]
        g_new = g_try[up][:, free] * width
        moved = z_try[up] - za[up]
        hb = h[better]
        _bfgs_update(hb, moved, np.where(moved != 0.0, ga[up] - g_new, 0.0), fresh[better])
        h[better] = hb
        fresh[better] = False
        z[better], x[better], f[better], gz[better] = z_try[up], x_try[up], f_try[up], g_new
        step[better] = 1.0
        step[active[~up]] *= 0.25
        step[active[done]] = 0.0
    return f, x


# --- the rounds: sample, refine, until the streams agree ---------------------------------------------

@dataclass
class Outcome:
    """What a search found: per stream the worst values (5, n) and states (5, n, 3n), the raw ones, the gap."""

    values: list[NDArray[np.float64]]
    states: list[NDArray[np.float64]]
    raw: list[NDArray[np.float64]]
    gap: NDArray[np.float64]
    chunks: int
    starts: int


def gap_between(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """|a - b| / max(a, b) per entry of (5, n) values; 0 where both are negligible for their quantity."""
    scale = np.maximum(np.max(np.maximum(a, b), axis=1, keepdims=True) * GAP_FLOOR, 1e-300)
    return np.abs(a - b) / np.maximum(np.maximum(a, b), scale)


def _run(task, chunks, reduction, client, step):
    if client is None:
        for stream, index in chunks:
            reduction.add(stream, index, run_chunk(task, stream, index, task.chunk_size))
            step()
    else:
        from nedyn.design.envelope_dask import run_on_cluster

        run_on_cluster(client, run_chunk, task, chunks, reduction, step)


def _refine_new(task, reduction, climbed, drive_is_torque):
    """Climb from every start not climbed yet; ``climbed[(stream, k, j, sample)] = (value, state)``."""
    todo = [(s, k, j, sample, state) for s in range(STREAMS) for (k, j), kept in reduction.starts[s].items()
            if not (drive_is_torque and k == DRIVE)
            for sample, (_, state) in kept.items() if (s, k, j, sample) not in climbed]
    if not todo:
        return
    quantity = np.array([t[1] for t in todo], dtype=np.int64)
    joint = np.array([t[2] for t in todo], dtype=np.int64)
    values, states = climb(task, np.stack([t[4] for t in todo]), quantity, joint)
    for (s, k, j, sample, _), value, state in zip(todo, values, states, strict=True):
        climbed[(s, k, j, sample)] = (float(value), state)


def _stream_worst(reduction, climbed, stream, drive_is_torque):
    """(values (5, n), states (5, n, 3n)) of a stream: the best of its samples and of its climbs."""
    values, states = reduction.best(stream)
    for (s, k, j, _), (value, state) in climbed.items():
        if s == stream and value > values[k, j]:
            values[k, j], states[k, j] = value, state
    if drive_is_torque:              # tau is the torque along the axis when the joints have no dynamics of their own
        values[DRIVE], states[DRIVE] = values[TORQUE], states[TORQUE]
    return values, states


def search(task: EnvelopeTask, chunks: int, budget: int, rtol: float, refine: bool, client: Any,
           step: Callable[[int, int], object], drive_is_torque: bool) -> Outcome:
    """Sample ``chunks`` chunks per stream, refine, and double them until the streams agree within ``rtol``
    (or ``budget`` chunks per stream are spent); without ``refine``, the samples of ``chunks`` alone."""
    n = task.robot.n
    reduction = Reduction(n, task.lower.size, task.keep)
    climbed: dict[tuple[int, int, int, int], tuple[float, NDArray[np.float64]]] = {}
    done, target, finished = 0, chunks, [0]

    def tick():
        finished[0] += 1
        step(finished[0], STREAMS * target)

    while True:
        _run(task, ((s, k) for k in range(done, target) for s in range(STREAMS)), reduction, client, tick)
        done = target
        if refine:
            _refine_new(task, reduction, climbed, drive_is_torque)
        worst = [_stream_worst(reduction, climbed, s, drive_is_torque) for s in range(STREAMS)]
        gap = gap_between(worst[0][0], worst[1][0])
        if not refine or np.all(gap <= rtol) or done >= budget:
            break
        target = min(2 * done, budget)
    raw = [reduction.best(s)[0] for s in range(STREAMS)]
    if drive_is_torque:
        for r in raw:
            r[DRIVE] = r[TORQUE]
    return Outcome(values=[w[0] for w in worst], states=[w[1] for w in worst], raw=raw, gap=gap, chunks=done,
                   starts=len(climbed))
