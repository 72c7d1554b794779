"""Checking a duty cycle against gear, bearing, motor and brake ratings and the model's limits.

Each check compares one number of the cycle with one rating; its utilisation is value / limit,
so a check holds at utilisation <= 1.  The rules are those of :mod:`nedyn.design.gear`,
:mod:`nedyn.design.bearing`, :mod:`nedyn.design.drive` and :mod:`nedyn.design.catalogue`
(and docs/design-loads.md); the checks are listed in :data:`nedyn.design.ratings.CHECKS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design import bearing, drive, gear
from nedyn.design.ratings import CHECKS, DEFAULTS, offsets, parse_ratings

if TYPE_CHECKING:
    import os

    from numpy.typing import NDArray

    from nedyn.dynamics.components import BearingLoads

STILL_SPEED = 1e-6       # rad/s (m/s): a joint whose |qd| never exceeds this over the cycle does not move


@dataclass(frozen=True, eq=False)
class RatingCheck:
    """The result of ``DutyCycle.check(ratings)`` (or ``LoadEnvelope.check(ratings)``).

    Attributes
    ----------
    robot_name : str
    joint_names : list of str
    ratings : dict
        The validated ratings: joint index -> {dotted rating name: value}, in the units of
        ``docs/design-loads.md``.
    passed : bool
        Every check made holds.
    utilisation, values, limits : dict
        Check name (:data:`nedyn.design.ratings.CHECKS`) -> ``(n,)`` array (NaN where not checked), in
        the check's own unit (listed in the report); utilisation = value / limit, dimensionless.
    limiting : list
        Per joint, the most-used check (None where nothing is checked).
    gear_life_h, bearing_life_h : ndarray (n,)
        Rated lives (hours of the cycle repeated), NaN where the ratings needed are missing or the
        joint does not move.
    static_safety : ndarray (n,)
        Static safety factor of each bearing (dimensionless), NaN where the ratings needed are missing.
    notes : list of str
        What was not checked or assumed.
    loads : BearingLoads
        The loads along the cycle at the bearing centres used (None for an envelope).
    duty : DutyCycle
        The cycle checked, its bearing centres those of the ratings (None for an envelope).
    moving : ndarray (n,) of bool
        Whether the joint moves: max ``|qd|`` above ``STILL_SPEED`` (1e-6 rad/s, m/s) over the cycle.
    oscillation_angle_deg : ndarray (n,)
        Half-angle theta (deg) of a rated bearing's joint that swings within less than a turn, else NaN.
    impact_torque, allowed_impacts : ndarray (n,)
        The gear's impact torque (N m) and the impacts it allows at its momentary peak, NaN where not known.
    motor_torque : ndarray (N, n)
        The motor's torque along the cycle (N m, signed, at the motor shaft: the gear ratio, its
        efficiencies and the rotor inertia of the ratings), NaN for a joint without ratings.
    prismatic : tuple of bool
        Per joint (for the units of the model's limits).
    title : str
        What was checked ("duty cycle" or "envelope").
    """

    robot_name: str
    joint_names: list[str]
    ratings: dict[int, dict[str, Any]]
    utilisation: dict[str, NDArray[np.float64]]
    values: dict[str, NDArray[np.float64]]
    limits: dict[str, NDArray[np.float64]]
    limiting: list[str | None]
    gear_life_h: NDArray[np.float64]
    bearing_life_h: NDArray[np.float64]
    static_safety: NDArray[np.float64]
    notes: list[str]
    loads: BearingLoads | None = None
    duty: Any | None = None
    moving: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    oscillation_angle_deg: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    impact_torque: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    allowed_impacts: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    motor_torque: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0)))
    prismatic: tuple[bool, ...] = ()
    title: str = "duty cycle"

    @property
    def passed(self) -> bool:
        return not any(np.any(u > 1.0) for u in self.utilisation.values())

    def failures(self) -> list[tuple[str, str, float]]:
        """[(joint, check, utilisation)] of every check that does not hold."""
        return [(self.joint_names[j], name, float(u[j])) for name, u in self.utilisation.items()
                for j in np.flatnonzero(u > 1.0)]

    def checked(self, j: int) -> list[str]:
        """The checks made at joint j, in the order of :data:`~nedyn.design.ratings.CHECKS`."""
        return [name for name in CHECKS if np.isfinite(self.utilisation[name][j])]

    def report(self) -> str:
        """Markdown: the verdict, a summary table across joints, then per joint its checks, lives and notes."""
        from nedyn.design.report import check_report

        return check_report(self)


def assemble(names: list[str], ratings: dict[int, dict[str, Any]], found: dict[int, dict[str, tuple[float, float]]],
             lives: dict[str, Any], notes: list[str], **extra: Any) -> RatingCheck:
    """A :class:`RatingCheck` from ``found[j] = {check: (value, limit)}`` and per-joint extras."""
    n = len(names)
    values, limits = ({name: np.full(n, np.nan) for name in CHECKS} for _ in range(2))
    for j, checks in found.items():
        for name, (value, limit) in checks.items():
            values[name][j], limits[name][j] = value, limit
    with np.errstate(divide="ignore", invalid="ignore"):
        utilisation = {name: np.where(values[name] == 0, 0.0, values[name] / limits[name]) for name in CHECKS}
    table = np.array([utilisation[name] for name in CHECKS])
    limiting = [None if np.all(np.isnan(col)) else list(CHECKS)[int(np.nanargmax(col))] for col in table.T]
    return RatingCheck(joint_names=names, ratings=ratings, utilisation=utilisation, values=values, limits=limits,
                       limiting=limiting, notes=notes, **lives, **extra)


def _notes(duty, ratings, moving):
    notes = []
    robot = duty.robot
    for j, joint in enumerate(robot.joint_names):
        r = ratings.get(j)
        if not moving[j]:
            notes.append(f"joint {joint}: not moving (max |qd| = {duty.peak_speed[j]:.3g} <= {STILL_SPEED:g} rad/s "
                         "over the cycle): no lives, no average-torque check")
        if r is None:
            notes.append(f"joint {joint}: no ratings given, only the model's limits checked")
            continue
        notes += gear.gear_notes(joint, r, bool(moving[j])) + bearing.bearing_notes(duty, joint, j, r, bool(moving[j]))
        notes += drive.drive_notes(robot, joint, j, r, duty.joint_dynamics)
        missing = [name for name, (*_, keys) in CHECKS.items() if keys and not any(k in r for k in keys)]
        if missing:
            notes.append(f"joint {joint}: not checked (rating not given): {', '.join(missing)}")
        for key in ("bearing.load_factor", "bearing.min_static_safety", "gear.efficiency"):
            if key not in r and any(k.startswith(key.split(".")[0]) for k in r) \
                    and not (key == "gear.efficiency" and "gear.efficiency_forward" in r):
                notes.append(f"joint {joint}: {key} = {DEFAULTS[key]:g} (default)")
    return notes


def check_ratings(duty: Any, source: dict[str, Any] | str | os.PathLike[str]) -> RatingCheck:
    """Check ``duty`` (a :class:`DutyCycle`) against ratings (a dict or TOML path): a :class:`RatingCheck`.

    The cycle is first split at the ratings' bearing offsets (``bearing.offset``, else the cycle's
    own), so that every number reported and plotted is at the same bearing centre."""
    robot = duty.robot
    ratings = parse_ratings(robot, source)
    centres = offsets(robot, ratings)
    unrated = [j for j in range(robot.n) if "bearing.offset" not in ratings.get(j, {})]
    centres[unrated] = duty.loads.offset[unrated]
    duty = duty.at_offsets(centres)
    moving = duty.peak_speed > STILL_SPEED
    n = robot.n
    lives = {name: np.full(n, np.nan) for name in ("gear_life_h", "bearing_life_h", "static_safety")}
    extra = {name: np.full(n, np.nan) for name in ("oscillation_angle_deg", "impact_torque", "allowed_impacts")}
    holding = np.abs(drive.static_torque(duty)).max(axis=0) if any("brake.holding_torque" in r
                                                                     for r in ratings.values()) else np.zeros(n)
    found, motor = {}, np.full(duty.tau.shape, np.nan)
    for j in range(n):
        checks = drive.model_checks(robot, j, float(np.abs(duty.tau[:, j]).max()), float(duty.peak_speed[j]))
        r = ratings.get(j)
        if r is not None:
            gear_found, gear_extra = gear.gear_checks(duty, j, r, bool(moving[j]))
            bearing_found, bearing_extra = bearing.bearing_checks(duty, j, r, bool(moving[j]))
            checks.update({**gear_found, **bearing_found, **drive.motor_checks(duty, j, r),
                           **drive.brake_check(float(holding[j]), j, r)})
            motor[:, j] = drive.motor_torque(duty.tau[:, j], duty.qd[:, j], duty.qdd[:, j], r)
            for name, value in {**gear_extra, **bearing_extra}.items():
                (lives if name in lives else extra)[name][j] = value
        found[j] = checks
    return assemble(robot.joint_names, ratings, found, lives, _notes(duty, ratings, moving), robot_name=robot.name,
                    loads=duty.loads, duty=duty, moving=moving, motor_torque=motor,
                    prismatic=tuple(b.joint_type == "prismatic" for b in robot.bodies), **extra)
