"""The workspace envelope: the worst joint loads over every state in a box of positions, speeds and accelerations.

``load_envelope`` checks the box it samples (position range, speed and acceleration bounds:
every error a ValueError naming the argument and the joint) and the payloads, samples the box
quasi-randomly in chunks in two independent streams, keeps the K best candidates of every
quantity and joint, refines every one of them and samples more until the two streams' worst
values agree within ``rtol`` (:mod:`nedyn.design.envelope_search`).  With ``client=`` a
``distributed.Client`` runs the chunks as tasks (:mod:`nedyn.design.envelope_dask`); the answer
is the same as the local run's.

Its record, :class:`LoadEnvelope`, checks the worst values against the ratings a worst case can
be checked against.  A worst case has no time history, so only the limits for a single state
apply: the gear's momentary peak torque (the worst torque, and the impact torque when the
ratings give one), the bearing's static safety (the catalogue's static equivalent load of the
separate maxima, P0 = F_r,max + 2 M_max / d_p + 0.44 F_a,max) and its allowable tilting moment,
the brake against the quasi-static worst torque, and the model's effort limit (the worst drive
torque) and velocity limit (the speed bound sampled).  Lives, averages and speeds need a cycle
(``nedyn size``).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design import catalogue, drive
from nedyn.design.check import assemble
from nedyn.design.duty import with_joint_dynamics
from nedyn.design.envelope_search import QUANTITIES, STREAMS, EnvelopeTask, search
from nedyn.design.ratings import CHECKS, DEFAULTS, parse_ratings
from nedyn.design.report import markdown_table, number
from nedyn.dynamics.components import joint_offsets
from nedyn.dynamics.reduction import independent_only
from nedyn.errors import ModelError
from nedyn.io import Tabular

if TYPE_CHECKING:
    import os
    from collections.abc import Callable

    import distributed
    from numpy.typing import ArrayLike, NDArray

    from nedyn.design.check import RatingCheck
    from nedyn.io import Columns
    from nedyn.model.robot import Robot

CHUNK_SIZE = 2 ** 16     # states per chunk, the same for every sample count (65,536 6-joint states: about 60 MB)
KEEP = 4                 # candidates kept per quantity and joint, in each stream
RTOL = 0.01              # the two streams' worst values agree within this, relatively
BUDGET = 4               # samples at most, as a multiple of those asked for
MAX_SAMPLES = 10 ** 11   # states: most of a day on two cores (2.5 M states/s); more is a typo (1e15 for 1e5)
STILL_SAMPLES = 2 ** 17  # samples of the quasi-static envelope (positions only) behind a brake check
ENVELOPE_CHECKS = ("gear.momentary_peak_torque", "bearing.static_rating", "bearing.allowable_tilting_moment",
                   "brake.holding_torque", "model.effort_limit", "model.velocity_limit")
UNITS = {"torque": ("N m", "N"), "axial": ("N", "N"), "radial": ("N", "N"), "tilting": ("N m", "N m"),
         "drive_torque": ("N m", "N")}


@dataclass(frozen=True, eq=False)
class LoadEnvelope(Tabular):
    """Worst loads over the sampled box, per joint ``(n,)``: ``peak_torque``, ``_axial``, ``_radial``,
    ``_tilting``, ``_drive_torque``.

    Attributes
    ----------
    robot : Robot
        The robot sampled, payload included (without joint friction and armature when
        ``joint_dynamics`` is False).
    peak_torque, peak_axial, peak_radial, peak_tilting, peak_drive_torque : ndarray (n,)
        Worst magnitudes: joint torque along the axis (the gear's output torque; N m, or N for a
        prismatic joint), axial and radial force (N), tilting moment about the bearing centre (N m),
        and the drive torque tau (N m, N: the torque plus the model's joint friction and armature).
    sampled : dict
        Quantity (``"torque"``, ``"axial"``, ``"radial"``, ``"tilting"``, ``"drive_torque"``) ->
        ``(n,)`` the worst of the samples alone, before refinement (units as above).
    gap : dict
        Quantity -> ``(n,)`` the relative difference of the two streams' worst values,
        ``|a - b| / max(a, b)`` (0 where both are negligible).
    converged : bool
        Every gap is at most ``rtol``.
    states : ndarray (5, n, 3n)
        ``states[k, j]`` is the state ``[q, qd, qdd]`` (rad, rad/s, rad/s^2; m for prismatic
        joints) behind the worst value of quantity k (in the order above) at joint j.
    samples, seed, chunk_size, keep, starts : int
        The states evaluated (both streams), the seed, states per chunk, candidates kept per
        quantity, joint and stream, and the local searches run.
    rtol : float
        The agreement asked for.
    q_range : ndarray (n, 2)
        The position box (rad, m).
    qd_max, qdd_max : ndarray (n,)
        The speed (rad/s, m/s) and acceleration (rad/s^2, m/s^2) bounds.
    offset : ndarray (n,)
        Bearing centres along the joint axes from the joint origins (m).
    joint_dynamics : bool
        Whether the model's joint friction and armature are in the drive torque.
    f_ext, f_ext_axes :
        The constant external wrench sampled with (None: none), and its axes.
    """

    robot: Robot
    peak_torque: NDArray[np.float64]
    peak_axial: NDArray[np.float64]
    peak_radial: NDArray[np.float64]
    peak_tilting: NDArray[np.float64]
    peak_drive_torque: NDArray[np.float64]
    sampled: dict[str, NDArray[np.float64]]
    gap: dict[str, NDArray[np.float64]]
    states: NDArray[np.float64]
    samples: int
    seed: int
    chunk_size: int
    keep: int
    starts: int
    rtol: float
    q_range: NDArray[np.float64]
    qd_max: NDArray[np.float64]
    qdd_max: NDArray[np.float64]
    offset: NDArray[np.float64]
    joint_dynamics: bool = True
    f_ext: NDArray[np.float64] | None = None
    f_ext_axes: str = "world"

    @property
    def converged(self) -> bool:
        return bool(all(np.all(g <= self.rtol) for g in self.gap.values()))

    def worst_state(self, quantity: str, joint: int | str
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(q, qd, qdd)`` behind the worst ``quantity`` (one of ``QUANTITIES``) of ``joint``.

        ``joint``: index, joint name or body name."""
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity: expected one of {', '.join(QUANTITIES)}, got {quantity!r}")
        j = self.robot.body_index(joint)
        n = self.robot.n
        x = self.states[QUANTITIES.index(quantity), j]
        return x[:n].copy(), x[n:2 * n].copy(), x[2 * n:].copy()

    def columns(self) -> Columns:
        """One row per joint: ``joint`` (the names), ``peak_*`` and ``gap_*``: what ``table()``, ``to_csv()`` and
        ``to_dataframe()`` give."""
        out: dict[str, Any] = {"joint": self.robot.joint_names}
        out.update((f"peak_{name}", getattr(self, f"peak_{name}")) for name in QUANTITIES)
        out.update((f"gap_{name}", self.gap[name]) for name in QUANTITIES)
        return out

    def worst_states_columns(self) -> Columns:
        """One row per (quantity, joint): the worst value and its state, columns q1.., qd1.., qdd1.."""
        n = self.robot.n
        rows = [(name, joint) for name in QUANTITIES for joint in self.robot.joint_names]
        out: dict[str, Any] = {"quantity": [r[0] for r in rows], "joint": [r[1] for r in rows],
                               "value": [float(getattr(self, f"peak_{r[0]}")[j % n]) for j, r in enumerate(rows)]}
        flat = self.states.reshape(len(QUANTITIES) * n, 3 * n)
        for k, prefix in enumerate(("q", "qd", "qdd")):
            for i in range(n):
                out[f"{prefix}{i + 1}"] = flat[:, k * n + i]
        return out

    def check(self, ratings: dict[str, Any] | str | os.PathLike[str]) -> RatingCheck:
        """The worst values against the ratings a worst case can be checked against (a :class:`RatingCheck`):
        the gear's momentary peak, the bearing's static safety and allowable tilting moment, the brake
        (against the quasi-static worst torque over the same positions, sampled and refined here), and
        the model's effort and velocity limits."""
        parsed = parse_ratings(self.robot, ratings)
        estop_covered(self.robot, self.qdd_max, parsed)
        holding = None
        if any("brake.holding_torque" in r for r in parsed.values()):
            still = load_envelope(self.robot, samples=STILL_SAMPLES, qd_max=0.0, qdd_max=0.0, q_range=self.q_range,
                                  offset=self.offset, seed=self.seed, f_ext=self.f_ext, f_ext_axes=self.f_ext_axes,
                                  chunk_size=min(self.chunk_size, STILL_SAMPLES // 2), progress=False)
            holding = still.peak_torque
        return check_envelope(self, parsed, holding)

    def report(self) -> str:
        """Markdown: the sampling and its convergence, and per joint the box, the worst loads with units, the gaps."""
        with np.errstate(divide="ignore", invalid="ignore"):
            gains = [getattr(self, f"peak_{name}") / self.sampled[name] - 1 for name in QUANTITIES]
        gain = max((float(np.max(g[np.isfinite(g)])) for g in gains if np.isfinite(g).any()), default=0.0)
        largest = max(float(np.max(g)) for g in self.gap.values())
        verdict = (f"converged: the two streams agree within {100 * largest:.3g} % (asked: {100 * self.rtol:g} %)"
                   if self.converged else f"**not converged**: the streams differ by up to {100 * largest:.3g} % "
                   f"(asked: {100 * self.rtol:g} %) when the budget was spent")
        dynamics = ("with the model's joint friction and armature" if self.joint_dynamics
                    else "without joint friction and armature (joint dynamics off)")
        gaps = [[body.joint] + [f"{100 * self.gap[name][j]:.3g} %" for name in QUANTITIES]
                for j, body in enumerate(self.robot.bodies)]
        return (f"# Load envelope of {self.robot.name}\n\n{self.samples} quasi-random states (scrambled Sobol, "
                f"seed {self.seed}, two independent streams, chunks of {self.chunk_size}) in the box below; the "
                f"{self.keep} best candidates of every quantity and joint kept per stream and {self.starts} of them "
                f"refined by a bounded local search (it raised a worst value by up to {100 * gain:.3g} %); "
                f"{verdict}. Bearing centres {', '.join(f'{d:g}' for d in self.offset)} m along the joint axes; "
                f"drive torque {dynamics}.\n\n"
                + envelope_table(self) + "\n\n## Gap between the two streams\n\n"
                + markdown_table(["joint"] + list(QUANTITIES), gaps) + "\n")


def _progress(progress, total):
    """(step(done, total), close()): tqdm at a terminal (or progress=True), a user's callable, or nothing."""
    if callable(progress):
        return progress, (lambda: None)
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return (lambda done, total: None), (lambda: None)
    from tqdm import tqdm

    bar = tqdm(total=total, unit="chunk", desc="envelope", file=sys.stderr)

    def step(done, total):
        bar.total = total
        bar.update(1)

    return step, bar.close


def _whole(value, name, minimum=1):
    if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= minimum):
        raise ValueError(f"{name}: expected an integer of at least {minimum}, got {value!r}")
    return int(value)


def _options(samples, max_samples, chunk_size, keep, seed, rtol):
    """(chunks per stream, budget in chunks per stream, chunk size, keep, seed, rtol), each checked."""
    chunk_size = CHUNK_SIZE if chunk_size is None else _whole(chunk_size, "chunk_size")
    if chunk_size & (chunk_size - 1):
        raise ValueError(f"chunk_size: expected a power of two, got {chunk_size!r}")
    count = sample_count(samples)
    budget = BUDGET * count if max_samples is None else sample_count(max_samples)
    if budget < count:
        raise ValueError(f"max_samples: {budget} is below samples {count}")
    per_chunk = STREAMS * chunk_size
    if not (isinstance(rtol, (int, float)) and not isinstance(rtol, bool) and np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol: expected a positive number, got {rtol!r}")
    return (-(-count // per_chunk), -(-budget // per_chunk), chunk_size, _whole(keep, "keep"), _whole(seed, "seed", 0),
            float(rtol))


def load_envelope(robot: Robot, samples: float = 10 ** 6, qd_max: ArrayLike | None = None,
                  qdd_max: ArrayLike | None = None, q_range: ArrayLike | None = None,
                  payload: Any = None, f_ext: ArrayLike | None = None, offset: ArrayLike = 0.0,
                  seed: int = 0, client: distributed.Client | None = None, chunk_size: int | None = None,
                  f_ext_axes: str = "world", progress: bool | Callable[[int, int], object] | None = None,
                  refine: bool = True, keep: int = KEEP, rtol: float = RTOL, max_samples: float | None = None,
                  joint_dynamics: bool | None = None) -> LoadEnvelope:
    """The worst joint loads over every state with q in range, ``|qd| <= qd_max`` and ``|qdd| <= qdd_max``.

    Parameters
    ----------
    robot : Robot
    samples : int
        Quasi-random states, split between two independent streams of ``seed`` and rounded up to
        whole chunks of ``chunk_size`` (a power of two, default 65,536 for every sample count, so that
        a run with more samples contains the samples and refinement starts of one with fewer).
    qd_max : float or (n,), optional
        Speed bound (rad/s, m/s); default the model's velocity limits; 0 allowed (quasi-static).
    qdd_max : float or (n,)
        Acceleration bound (rad/s^2, m/s^2); required.
    q_range : (n, 2), optional
        Position range; default the model's limits, one turn for an unlimited revolute joint
        (and at most one turn: the loads repeat every turn); an unlimited prismatic joint needs it.
    payload : one payload or a list of them
        Each a (mass, com[, inertia[, frame]]) tuple, a dict of ``Robot.with_payload``'s arguments,
        or a spec string as on the command line ("m=5,com=0,0,0.1,frame=tool0").
    f_ext : (n, 6), optional
        A constant external wrench on the bodies (axes ``f_ext_axes``), as for inverse dynamics.
    offset : float or (n,)
        Bearing centres along the joint axes from the joint origins (m).
    seed : int
        Same seed, same answer (stream s, chunk k draw from ``SeedSequence(seed, spawn_key=(s, k))``).
    client : distributed.Client, optional
        Run the chunks as tasks on a Dask cluster; the answer is the local run's.
    progress : None, bool or callable(done, total)
        A progress bar (default: only when standard error is a terminal), or a callback per chunk.
    refine : bool
        Refine every kept candidate by a bounded local search, and sample more until the two
        streams agree (default); False: the samples alone, once.
    keep : int
        Candidates kept per quantity, joint and stream (K); every one that is among the K best after
        some chunk is refined.
    rtol : float
        The two streams' worst values must agree within this (relative, default 1 %).
    max_samples : int, optional
        The budget: states at most (default 4 x ``samples``).
    joint_dynamics : None or False
        The drive torque with the model's joint friction and armature (None) or without (False).

    Returns
    -------
    LoadEnvelope
    """
    independent_only(robot, "load_envelope")
    chunks, budget, chunk_size, keep, seed, rtol = _options(samples, max_samples, chunk_size, keep, seed, rtol)
    robot = with_joint_dynamics(with_payloads(robot, payload), joint_dynamics)
    q_box, qd, qdd = sampling_box(robot, qd_max, qdd_max, q_range)
    offsets = joint_offsets(offset, robot.n)
    if f_ext is not None:
        f_ext = np.asarray(f_ext, dtype=float)
        if f_ext.shape != (robot.n, 6):
            raise ValueError(f"f_ext: expected shape ({robot.n}, 6) (one constant wrench per body), got {f_ext.shape}")
    lower = np.concatenate([q_box[:, 0], -qd, -qdd])
    width = np.concatenate([q_box[:, 1] - q_box[:, 0], 2 * qd, 2 * qdd])
    task = EnvelopeTask(robot=robot, lower=lower, width=width, offset=offsets, f_ext=f_ext, f_ext_axes=f_ext_axes,
                        seed=seed, chunk_size=chunk_size, keep=keep)
    step, close = _progress(progress, STREAMS * chunks)
    try:
        outcome = search(task, chunks, budget, rtol, bool(refine), client, step, not _has_joint_dynamics(robot))
    finally:
        close()
    return _result(task, outcome, q_box, qd, qdd, rtol, joint_dynamics is not False)


def _has_joint_dynamics(robot):
    compiled = robot.compiled
    return bool(np.any(compiled.viscous) or np.any(compiled.coulomb) or np.any(compiled.armature))


def _result(task, outcome, q_box, qd, qdd, rtol, joint_dynamics):
    best = np.argmax(np.stack(outcome.values), axis=0)          # the stream with the larger value (ties: stream 0)
    peaks = np.take_along_axis(np.stack(outcome.values), best[None], axis=0)[0]
    states = np.take_along_axis(np.stack(outcome.states), best[None, ..., None], axis=0)[0]
    raw = np.max(np.stack(outcome.raw), axis=0)
    return LoadEnvelope(robot=task.robot, **{f"peak_{name}": peaks[k] for k, name in enumerate(QUANTITIES)},
                        sampled={name: raw[k] for k, name in enumerate(QUANTITIES)},
                        gap={name: outcome.gap[k] for k, name in enumerate(QUANTITIES)}, states=states,
                        samples=STREAMS * outcome.chunks * task.chunk_size, seed=task.seed,
                        chunk_size=task.chunk_size, keep=task.keep, starts=outcome.starts, rtol=rtol, q_range=q_box,
                        qd_max=qd, qdd_max=qdd, offset=task.offset, joint_dynamics=joint_dynamics, f_ext=task.f_ext,
                        f_ext_axes=task.f_ext_axes)


# --- the box sampled: positions, speeds, accelerations, payloads --------------------------------------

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


def _one_payload(robot, payload):
    if isinstance(payload, str):
        from nedyn.model.specs import parse_payload

        return robot.with_payload(**parse_payload(payload, "payload"))
    if isinstance(payload, dict):
        return robot.with_payload(**payload)
    return robot.with_payload(*payload)


def with_payloads(robot: Robot, payload: Any) -> Robot:
    """``robot`` carrying ``payload``: None, one payload (a spec string, a dict of ``Robot.with_payload``'s
    arguments, or a (mass, com[, inertia[, frame]]) tuple), or a list of them (each fixed where it says)."""
    if payload is None:
        return robot
    single = isinstance(payload, (str, dict)) or (
        len(payload) > 0 and isinstance(payload[0], (int, float, np.integer, np.floating)))
    for one in [payload] if single else payload:
        robot = _one_payload(robot, one)
    return robot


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


# --- the worst values against the ratings -------------------------------------------------------------

def estop_covered(robot: Any, qdd_max: Any, ratings: dict[int, dict[str, Any]], bound: str = "qdd_max") -> None:
    """ModelError for an ``estop_deceleration`` beyond the acceleration bound ``qdd_max`` (n,) sampled (or to be
    sampled): the envelope would not hold the emergency stop's states.  ``bound`` names the bound in the message."""
    for j, r in ratings.items():
        a = r.get("gear.estop_deceleration")
        if a is not None and a > qdd_max[j]:
            raise ModelError(f"joint '{robot.joint_names[j]}': gear.estop_deceleration {a:g} rad/s^2 is beyond the "
                             f"envelope's {bound} {qdd_max[j]:g} rad/s^2, so the envelope does not hold the emergency "
                             f"stop: sample with {bound} >= {a:g} or give gear.estop_torque")


def _joint(env, j, r, holding):
    out = {}
    if "gear.momentary_peak_torque" in r:
        worst = max(float(env.peak_torque[j]), r.get("gear.estop_torque", 0.0))
        out["gear.momentary_peak_torque"] = (worst, r["gear.momentary_peak_torque"])
    safety = np.nan
    if "bearing.static_rating" in r:
        p0 = float(catalogue.static_equivalent_load(env.peak_axial[j], env.peak_radial[j], env.peak_tilting[j],
                                                    r["bearing.pitch_diameter"]))
        safety = float(catalogue.static_safety(r["bearing.static_rating"], p0))
        least = r.get("bearing.min_static_safety", DEFAULTS["bearing.min_static_safety"])
        out["bearing.static_rating"] = (least * p0, r["bearing.static_rating"])
    if "bearing.allowable_tilting_moment" in r:
        out["bearing.allowable_tilting_moment"] = (float(env.peak_tilting[j]), r["bearing.allowable_tilting_moment"])
    out.update(drive.brake_check(holding, j, r))
    return out, safety


def check_envelope(env: Any, ratings: dict[int, dict[str, Any]], holding: Any = None) -> Any:
    """The worst values of ``env`` (a :class:`~nedyn.design.envelope.LoadEnvelope`) against validated ``ratings``
    (:func:`~nedyn.design.ratings.parse_ratings`): a :class:`~nedyn.design.check.RatingCheck` titled "envelope".
    ``holding`` (n,) is the quasi-static worst torque for the brakes (N m, joint side), needed when a rating
    names a brake."""
    robot = env.robot
    estop_covered(robot, env.qdd_max, ratings)
    if holding is None and any("brake.holding_torque" in r for r in ratings.values()):
        raise ValueError("holding: the quasi-static worst torque is needed for brake.holding_torque")
    found, safety = {}, np.full(robot.n, np.nan)
    for j in range(robot.n):
        found[j] = drive.model_checks(robot, j, float(env.peak_drive_torque[j]), float(env.qd_max[j]))
        if j in ratings:
            checks, safety[j] = _joint(env, j, ratings[j], 0.0 if holding is None else float(holding[j]))
            found[j].update(checks)
    notes = [f"joint {robot.joint_names[j]}: a worst case checks only {', '.join(ENVELOPE_CHECKS)}; not checked: "
             f"{', '.join(k for k in CHECKS if k not in ENVELOPE_CHECKS and any(x in r for x in CHECKS[k][3]))}"
             for j, r in ratings.items() if any(k not in ENVELOPE_CHECKS and any(x in r for x in CHECKS[k][3])
                                               for k in CHECKS)]
    notes.append("the static safety uses the separate maxima of F_r, M and F_a (the catalogues' rule), which may "
                 "come from different states")
    nan = np.full(robot.n, np.nan)
    return assemble(robot.joint_names, ratings, found, {"gear_life_h": nan, "bearing_life_h": nan.copy(),
                                                        "static_safety": safety}, notes,
                    robot_name=robot.name, moving=np.ones(robot.n, dtype=bool),
                    prismatic=tuple(b.joint_type == "prismatic" for b in robot.bodies), title="envelope")


def report_rows(env: LoadEnvelope) -> list[list[str]]:
    """Per joint: name, box, and each worst value with its unit."""
    rows = []
    for j, body in enumerate(env.robot.bodies):
        rot = body.joint_type == "revolute"
        speed = "rad" if rot else "m"
        cells = [body.joint, f"[{env.q_range[j, 0]:.4g}, {env.q_range[j, 1]:.4g}] {speed}",
                 f"{env.qd_max[j]:.4g} {speed}/s", f"{env.qdd_max[j]:.4g} {speed}/s²"]
        cells += [f"{number(float(getattr(env, f'peak_{name}')[j]))} {UNITS[name][0 if rot else 1]}"
                  for name in QUANTITIES]
        rows.append(cells)
    return rows


def envelope_table(env: LoadEnvelope) -> str:
    """The Markdown table of :func:`report_rows`."""
    return markdown_table(["joint", "q range", "max abs qd", "max abs qdd"] + [f"peak {q}" for q in QUANTITIES],
                          report_rows(env))
