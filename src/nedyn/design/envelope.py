"""The workspace envelope: the worst joint loads over every state in a box of positions, speeds and accelerations.

``load_envelope`` samples the box quasi-randomly in chunks (:mod:`nedyn.design.chunks`),
reduces each chunk as it finishes (memory does not grow with the number of samples), then
refines each worst value by a bounded local search (:mod:`nedyn.design.refine`).  With
``client=`` a ``distributed.Client`` runs the chunks as tasks (:mod:`nedyn.design.scaleout`);
the answer is the same as the local run's.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design.chunks import QUANTITIES, EnvelopeTask, Reduction, run_chunk
from nedyn.design.tables import as_table, markdown_table, number, write_table_csv
from nedyn.dynamics.components import joint_offsets
from nedyn.dynamics.reduction import independent_only
from nedyn.io import dataframe

if TYPE_CHECKING:
    import os
    from collections.abc import Callable, Mapping, Sequence

    import distributed
    import pandas
    from numpy.typing import ArrayLike, NDArray

    from nedyn.design.tables import Columns
    from nedyn.model.robot import Robot

    #: a payload as ``load_envelope`` takes it: (mass, com[, inertia[, frame]]), with_payload's keywords, or a spec
    PayloadSpec = Sequence[Any] | Mapping[str, Any] | str

CHUNK_SIZE = 2 ** 16     # the largest chunk: 65,536 states of a 6-joint arm take about 60 MB on the way
STARTS = 4               # local searches per worst value: from the best sample of each of the best chunks
MAX_SAMPLES = 10 ** 11   # states: most of a day on two cores (2.5 M states/s); more is a typo (1e15 for 1e5)


@dataclass(frozen=True, eq=False)
class LoadEnvelope:
    """Worst loads over the sampled box, per joint ``(n,)``: ``peak_torque``, ``_axial``, ``_radial``, ``_tilting``.

    Attributes
    ----------
    robot : Robot
        The robot sampled, payload included.
    peak_torque, peak_axial, peak_radial, peak_tilting : ndarray (n,)
        Worst magnitudes: joint torque (N m, or N for a prismatic joint), axial and radial force
        (N), tilting moment about the bearing centre (N m).
    sampled : dict
        Quantity (``"torque"``, ``"axial"``, ``"radial"``, ``"tilting"``) -> ``(n,)`` the worst of
        the samples alone, before refinement (units as above).
    states : ndarray (4, n, 3n)
        ``states[k, j]`` is the state ``[q, qd, qdd]`` (rad, rad/s, rad/s^2; m for prismatic
        joints) behind the worst value of quantity k (in the order above) at joint j.
    samples, seed, chunk_size : int
        How it was sampled.
    q_range : ndarray (n, 2)
        The position box (rad, m).
    qd_max, qdd_max : ndarray (n,)
        The speed (rad/s, m/s) and acceleration (rad/s^2, m/s^2) bounds.
    offset : ndarray (n,)
        Bearing centres along the joint axes from the joint origins (m).
    """

    robot: Robot
    peak_torque: NDArray[np.float64]
    peak_axial: NDArray[np.float64]
    peak_radial: NDArray[np.float64]
    peak_tilting: NDArray[np.float64]
    sampled: dict[str, NDArray[np.float64]]
    states: NDArray[np.float64]
    samples: int
    seed: int
    chunk_size: int
    q_range: NDArray[np.float64]
    qd_max: NDArray[np.float64]
    qdd_max: NDArray[np.float64]
    offset: NDArray[np.float64]

    def worst_state(self, quantity: str, joint: int | str
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(q, qd, qdd)`` behind the worst ``quantity`` ("torque", "axial", "radial", "tilting") of ``joint``.

        ``joint``: index, joint name or body name."""
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity: expected one of {', '.join(QUANTITIES)}, got {quantity!r}")
        j = self.robot.body_index(joint)
        n = self.robot.n
        x = self.states[QUANTITIES.index(quantity), j]
        return x[:n].copy(), x[n:2 * n].copy(), x[2 * n:].copy()

    def columns(self) -> Columns:
        """The table's columns (see :meth:`table`), the joints' names first."""
        out: dict[str, Any] = {"joint": self.robot.joint_names}
        out.update((f"peak_{name}", getattr(self, f"peak_{name}")) for name in QUANTITIES)
        return out

    def table(self) -> dict[str, NDArray[Any]]:
        """One row per joint: a dict of (n,) numpy arrays, ``joint`` (the names) and ``peak_*``."""
        return as_table(self.columns())

    def to_dataframe(self) -> pandas.DataFrame:
        """:meth:`table` as a pandas DataFrame (needs pandas, which nedyn does not install)."""
        return dataframe(self.columns(), "LoadEnvelope.to_dataframe")

    def to_csv(self, path: str | os.PathLike[str], force: bool = False) -> None:
        """Write :meth:`table` as CSV (whole or not at all; an existing file only with ``force``)."""
        write_table_csv(path, self.columns(), force)

    def worst_states_columns(self) -> Columns:
        """One row per (quantity, joint): the worst value and its state, columns q1.., qd1.., qdd1.."""
        n = self.robot.n
        rows = [(name, joint) for name in QUANTITIES for joint in self.robot.joint_names]
        out: dict[str, Any] = {"quantity": [r[0] for r in rows], "joint": [r[1] for r in rows],
               "value": [float(getattr(self, f"peak_{r[0]}")[j % n]) for j, r in enumerate(rows)]}
        flat = self.states.reshape(4 * n, 3 * n)
        for k, prefix in enumerate(("q", "qd", "qdd")):
            for i in range(n):
                out[f"{prefix}{i + 1}"] = flat[:, k * n + i]
        return out

    def report(self) -> str:
        """Markdown: the sampling, and per joint the box, the worst loads and the gain of the refinement."""
        rows = []
        for j, body in enumerate(self.robot.bodies):
            rot = body.joint_type == "revolute"
            unit, speed = ("N m", "rad") if rot else ("N", "m")
            cells = [body.joint, f"[{self.q_range[j, 0]:.4g}, {self.q_range[j, 1]:.4g}] {speed}",
                     f"{self.qd_max[j]:.4g} {speed}/s", f"{self.qdd_max[j]:.4g} {speed}/s²"]
            cells += [f"{number(float(getattr(self, f'peak_{name}')[j]))} {u}"
                      for name, u in zip(QUANTITIES, (unit, "N", "N", "N m"), strict=True)]
            rows.append(cells)
        with np.errstate(divide="ignore", invalid="ignore"):
            gains = [getattr(self, f"peak_{name}") / self.sampled[name] - 1 for name in QUANTITIES]
        gain = max((float(np.max(g[np.isfinite(g)])) for g in gains if np.isfinite(g).any()), default=0.0)
        return (f"# Load envelope of {self.robot.name}\n\n{self.samples} quasi-random states (scrambled Sobol, seed "
                f"{self.seed}, chunks of {self.chunk_size}) in the box below; each worst value then refined by a "
                f"bounded local search from the best samples (it raised a worst value by up to {100 * gain:.3g} %). "
                f"Bearing centres {', '.join(f'{d:g}' for d in self.offset)} m along the joint axes.\n\n"
                + markdown_table(["joint", "q range", "max abs qd", "max abs qdd"] + [f"peak {q}" for q in QUANTITIES],
                                 rows) + "\n")


def _bound(value, name, n):
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] != n):
        raise ValueError(f"{name}: expected one value or {n} values (one per joint), got shape {arr.shape}")
    arr = np.broadcast_to(arr, (n,)).astype(float)
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name}: must be finite and non-negative, got {np.array2string(arr, precision=4)}")
    return arr


def _positions(robot, q_range):
    if q_range is not None:
        box = np.asarray(q_range, dtype=float)
        if box.shape != (robot.n, 2):
            raise ValueError(f"q_range: expected shape ({robot.n}, 2) (lower, upper per joint), got {box.shape}")
        if not np.all(np.isfinite(box)):
            raise ValueError("q_range: must be finite")
        lower, upper = box[:, 0].copy(), box[:, 1].copy()
    else:
        lower, upper = robot.lower.copy(), robot.upper.copy()
    for j, body in enumerate(robot.bodies):
        if not (np.isfinite(lower[j]) and np.isfinite(upper[j])):
            if body.joint_type == "prismatic":
                raise ValueError(f"q_range: joint '{body.joint}' is prismatic without position limits; give q_range")
            lower[j], upper[j] = (-np.pi, np.pi) if not np.isfinite(lower[j]) else (lower[j], lower[j] + 2 * np.pi)
        if lower[j] >= upper[j]:
            raise ValueError(f"q_range: joint '{body.joint}': lower {lower[j]:g} >= upper {upper[j]:g} leaves no "
                             "position to sample")
        if body.joint_type == "revolute" and upper[j] - lower[j] > 2 * np.pi:
            middle = (lower[j] + upper[j]) / 2      # the loads repeat every turn: one turn covers them
            lower[j], upper[j] = middle - np.pi, middle + np.pi
    return np.stack([lower, upper], axis=1)


def sampling_box(robot: Robot, qd_max: ArrayLike | None, qdd_max: ArrayLike | None, q_range: ArrayLike | None
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(q_range (n, 2), qd_max (n,), qdd_max (n,)) checked; ValueError naming the argument and joint."""
    if qdd_max is None:
        raise ValueError("qdd_max: required, the bound on |qdd| (rad/s^2 or m/s^2; one value or one per joint): "
                         "the worst loads grow with it, and models carry no acceleration limits")
    qdd = _bound(qdd_max, "qdd_max", robot.n)
    if qd_max is None:
        qd = robot.velocity_limit
        unlimited = [b.joint for b, v in zip(robot.bodies, qd, strict=True) if not np.isfinite(v)]
        if unlimited:
            raise ValueError(f"qd_max: joint '{unlimited[0]}' has no velocity limit in the model; give qd_max")
    else:
        qd = _bound(qd_max, "qd_max", robot.n)
    return _positions(robot, q_range), qd, qdd


def _with_payload(robot, payload):
    if payload is None:
        return robot
    if isinstance(payload, str):
        from nedyn.model.specs import parse_payload

        return robot.with_payload(**parse_payload(payload, "payload"))
    if isinstance(payload, dict):
        return robot.with_payload(**payload)
    return robot.with_payload(*payload)


def sample_count(samples: float, name: str = "samples") -> int:
    """``samples`` as a whole number from 1 to MAX_SAMPLES; ValueError naming ``name`` otherwise."""
    value = float(samples) if not isinstance(samples, (int, np.integer)) else samples
    if isinstance(value, float) and not (np.isfinite(value) and value == int(value)):
        raise ValueError(f"{name}: expected a whole number, got {samples!r}")
    if int(value) < 1:
        raise ValueError(f"{name}: expected at least 1, got {samples!r}")
    if int(value) > MAX_SAMPLES:
        raise ValueError(f"{name}: {float(value):.3g} states are more than the {MAX_SAMPLES:.0e} an envelope samples "
                         "(10^7 take seconds, 10^11 most of a day on two cores)")
    return int(value)


def _progress(progress, total):
    """(step(done), close()): tqdm at a terminal (or progress=True), a user's callable, or nothing."""
    if callable(progress):
        return (lambda done: progress(done, total)), (lambda: None)
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return (lambda done: None), (lambda: None)
    from tqdm import tqdm

    bar = tqdm(total=total, unit="chunk", desc="envelope", file=sys.stderr)
    return (lambda done: bar.update(1)), bar.close


def load_envelope(robot: Robot, samples: float = 10 ** 6, qd_max: ArrayLike | None = None,
                  qdd_max: ArrayLike | None = None, q_range: ArrayLike | None = None,
                  payload: PayloadSpec | None = None, f_ext: ArrayLike | None = None, offset: ArrayLike = 0.0,
                  seed: int = 0, client: distributed.Client | None = None, chunk_size: int | None = None,
                  f_ext_axes: str = "world", progress: bool | Callable[[int, int], object] | None = None,
                  refine: bool = True, starts: int = STARTS) -> LoadEnvelope:
    """The worst joint loads over every state with q in range, ``|qd| <= qd_max`` and ``|qdd| <= qdd_max``.

    Parameters
    ----------
    robot : Robot
    samples : int
        Quasi-random states (scrambled Sobol, in chunks of ``chunk_size``, a power of two; by
        default samples / 16 rounded down to a power of two, within 256 and 65,536).
    qd_max : float or (n,), optional
        Speed bound (rad/s, m/s); default the model's velocity limits; 0 allowed (quasi-static).
    qdd_max : float or (n,)
        Acceleration bound (rad/s^2, m/s^2); required.
    q_range : (n, 2), optional
        Position range; default the model's limits, one turn for an unlimited revolute joint
        (and at most one turn: the loads repeat every turn); an unlimited prismatic joint needs it.
    payload : (mass, com[, inertia[, frame]]) tuple, dict of ``Robot.with_payload``'s arguments, or
        a spec string as on the command line ("m=5,com=0,0,0.1,frame=tool0").
    f_ext : (n, 6), optional
        A constant external wrench on the bodies (axes ``f_ext_axes``), as for inverse dynamics.
    offset : float or (n,)
        Bearing centres along the joint axes from the joint origins (m).
    seed : int
        Same seed, same answer (chunk k draws from ``SeedSequence(seed, spawn_key=(k,))``).
    client : distributed.Client, optional
        Run the chunks as tasks on a Dask cluster; the answer is the local run's.
    progress : None, bool or callable(done, total)
        A progress bar (default: only when standard error is a terminal), or a callback per chunk.
    refine : bool
        Refine each worst value by bounded local searches (default).
    starts : int
        Local searches per worst value, from the best sample of each of the best ``starts`` chunks.

    Returns
    -------
    LoadEnvelope
    """
    independent_only(robot, "load_envelope")
    samples = sample_count(samples)
    if chunk_size is None:
        chunk_size = int(min(CHUNK_SIZE, max(2 ** 8, 2 ** int(np.floor(np.log2(max(samples / 16, 1)))))))
    if not (isinstance(starts, (int, np.integer)) and starts >= 1):
        raise ValueError(f"starts: expected a positive integer, got {starts!r}")
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1 and chunk_size & (chunk_size - 1) == 0):
        raise ValueError(f"chunk_size: expected a power of two, got {chunk_size!r}")
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    robot = _with_payload(robot, payload)
    q_box, qd, qdd = sampling_box(robot, qd_max, qdd_max, q_range)
    offsets = joint_offsets(offset, robot.n)
    if f_ext is not None:
        f_ext = np.asarray(f_ext, dtype=float)
        if f_ext.shape != (robot.n, 6):
            raise ValueError(f"f_ext: expected shape ({robot.n}, 6) (one constant wrench per body), got {f_ext.shape}")
    lower = np.concatenate([q_box[:, 0], -qd, -qdd])
    width = np.concatenate([q_box[:, 1] - q_box[:, 0], 2 * qd, 2 * qdd])
    task = EnvelopeTask(robot=robot, lower=lower, width=width, offset=offsets, f_ext=f_ext, f_ext_axes=f_ext_axes,
                        seed=int(seed), chunk_size=int(chunk_size))
    count = -(-samples // chunk_size)
    chunks = ((k, min(chunk_size, samples - k * chunk_size)) for k in range(count))    # made as they are run
    reduction = Reduction(robot.n, lower.size, int(starts))
    step, close = _progress(progress, count)
    try:
        if client is None:
            for done, (k, count) in enumerate(chunks, start=1):
                reduction.add(run_chunk(task, k, count))
                step(done)
        else:
            from nedyn.design.scaleout import run_on_cluster

            run_on_cluster(client, task, chunks, reduction, step)
    finally:
        close()
    return _finish(task, reduction, samples, q_box, qd, qdd, refine)


def _finish(task, reduction, samples, q_box, qd, qdd, refine):
    from nedyn.design.refine import refine as local_search

    n = task.robot.n
    peaks = reduction.values[..., 0].copy()
    states = reduction.states[:, :, 0].copy()
    if refine:
        for k in range(len(QUANTITIES)):
            for j in range(n):
                value, state = local_search(task, k, j, reduction.states[k, j])
                if value > peaks[k, j]:
                    peaks[k, j], states[k, j] = value, state
    return LoadEnvelope(robot=task.robot, **{f"peak_{name}": peaks[k] for k, name in enumerate(QUANTITIES)},
                        sampled={name: reduction.values[k, :, 0].copy() for k, name in enumerate(QUANTITIES)},
                        states=states, samples=samples, seed=task.seed, chunk_size=task.chunk_size, q_range=q_box,
                        qd_max=qd, qdd_max=qdd, offset=task.offset)
