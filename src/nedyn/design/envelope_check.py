"""The workspace envelope's worst values against the ratings a worst case can be checked against.

A worst case has no time history, so only the limits for a single state apply: the gear's
momentary peak torque (the worst torque, and the impact torque when the ratings give one), the
bearing's static safety (the catalogue's static equivalent load of the separate maxima,
P0 = F_r,max + 2 M_max / d_p + 0.44 F_a,max) and its allowable tilting moment, the brake against
the quasi-static worst torque, and the model's effort limit (the worst drive torque) and
velocity limit (the speed bound sampled).  Lives, averages and speeds need a cycle (``nedyn size``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nedyn.design import catalogue, drive
from nedyn.design.check import assemble
from nedyn.design.ratings import CHECKS, DEFAULTS
from nedyn.errors import ModelError

ENVELOPE_CHECKS = ("gear.momentary_peak_torque", "bearing.static_rating", "bearing.allowable_tilting_moment",
                   "brake.holding_torque", "model.effort_limit", "model.velocity_limit")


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
