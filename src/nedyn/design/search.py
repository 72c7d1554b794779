"""The worst case that converges: two sample streams, every kept candidate refined, more samples until they agree.

Each of two independent streams of one seed is sampled in chunks (:mod:`nedyn.design.envelope_search`);
per stream, quantity and joint the K best candidates over the chunks are kept, and every
candidate that was among them after some chunk is refined (:mod:`nedyn.design.refine`).  The
worst value of a stream is the largest of its samples and its climbs; when the two streams'
worst values differ by more than ``rtol`` somewhere, both streams get as many chunks again, up
to the budget.  Everything is a function of the number of chunks per stream alone (not of the
order in which chunks finish, nor of the steps taken to get there), and a run with more chunks
holds the samples and the starts of a run with fewer: more samples never lower a worst value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design.envelope_search import QUANTITIES, STREAMS, EnvelopeTask, Reduction, run_chunk
from nedyn.design.refine import climb

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import NDArray

GAP_FLOOR = 1e-9     # values below this fraction of a quantity's largest (over the joints) count as zero
TORQUE, DRIVE = QUANTITIES.index("torque"), QUANTITIES.index("drive_torque")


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

        run_on_cluster(client, task, chunks, reduction, step)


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
