"""The box the workspace envelope samples: position range, speed and acceleration bounds, checked; payloads.

Every error is a ValueError naming the argument and the joint.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from nedyn.model.robot import Robot

MAX_SAMPLES = 10 ** 11   # states: most of a day on two cores (2.5 M states/s); more is a typo (1e15 for 1e5)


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
