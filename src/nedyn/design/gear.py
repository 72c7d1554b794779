"""The strain-wave gear makers' selection procedure: each number of the cycle against its own catalogue value.

Harmonic Drive's procedure (docs/design-loads.md has the sources): the cubic-mean torque T_av
against the limit for average torque T_A; the cycle's peak torque against the limit for
repeated peak torque T_R; the impact torque of an emergency stop against the limit for momentary
peak torque T_M, and the impacts expected against those the gear allows; the average and the
peak input speed against their limits; and the life L = L_n (n_N / n_in,av) (T_N / T_av)^3
against the life required -- the rated torque T_N appears only there.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nedyn.design import catalogue

LIFE_KEYS = ("gear.ratio", "gear.rated_torque", "gear.rated_input_speed", "gear.rated_life_h")


def impact_torque(duty: Any, j: int, r: dict[str, Any]) -> float:
    """Joint j's impact torque (N m): ``gear.estop_torque``, or with ``gear.estop_deceleration`` a the largest
    |T| over the cycle's states with joint j's acceleration replaced by +a and by -a; NaN when neither is given."""
    if "gear.estop_torque" in r:
        return float(r["gear.estop_torque"])
    if "gear.estop_deceleration" not in r:
        return float("nan")
    from nedyn.dynamics.components import local_components
    from nedyn.dynamics.loads import joint_loads

    worst = 0.0
    for sign in (1.0, -1.0):
        qdd = duty.qdd.copy()
        qdd[:, j] = sign * r["gear.estop_deceleration"]
        loads = joint_loads(duty.robot, duty.q, duty.qd, qdd, f_ext=duty.f_ext, axes="local",
                            f_ext_axes=duty.f_ext_axes)
        torque = local_components(duty.robot, loads.force, loads.moment, duty.loads.offset)[3]
        worst = max(worst, float(np.abs(torque[:, j]).max()))
    return worst


def gear_checks(duty: Any, j: int, r: dict[str, Any], moving: bool
                ) -> tuple[dict[str, tuple[float, float]], dict[str, float]]:
    """({check: (value, limit)}, {"gear_life_h", "impact_torque", "allowed_impacts"}) of joint j's gear ratings.

    A joint that does not move gets no average-torque or life check (their averages weigh by speed)."""
    rpm = catalogue.RPM_PER_RAD_S
    ratio = r.get("gear.ratio", 1.0)
    average_input, peak_output = ratio * duty.average_speed[j] * rpm, duty.peak_speed[j] * rpm
    out: dict[str, tuple[float, float]] = {}
    if moving and "gear.average_torque_limit" in r:
        out["gear.average_torque_limit"] = (float(duty.average_torque[j]), r["gear.average_torque_limit"])
    if "gear.repeated_peak_torque" in r:
        out["gear.repeated_peak_torque"] = (float(duty.peak_torque[j]), r["gear.repeated_peak_torque"])
    impact = impact_torque(duty, j, r)
    if "gear.momentary_peak_torque" in r and np.isfinite(impact):
        out["gear.momentary_peak_torque"] = (impact, r["gear.momentary_peak_torque"])
    allowed = float("nan")
    if "gear.expected_impacts" in r:        # the impact at the cycle's peak speed: the most flexings per impact
        allowed = float(catalogue.allowed_impacts(peak_output, ratio, r["gear.estop_duration"]))
        out["gear.expected_impacts"] = (r["gear.expected_impacts"], allowed)
    if "gear.max_input_speed" in r:
        out["gear.max_input_speed"] = (ratio * peak_output, r["gear.max_input_speed"])
    if "gear.max_average_input_speed" in r:
        out["gear.max_average_input_speed"] = (float(average_input), r["gear.max_average_input_speed"])
    life = float("nan")
    if moving and all(k in r for k in LIFE_KEYS):
        life = float(catalogue.gear_life_h(r["gear.rated_life_h"], r["gear.rated_input_speed"], average_input,
                                           r["gear.rated_torque"], duty.average_torque[j]))
        if "gear.required_life_h" in r:
            out["gear.required_life_h"] = (r["gear.required_life_h"], life)
    return out, {"gear_life_h": life, "impact_torque": impact, "allowed_impacts": allowed}


def gear_notes(joint: str, r: dict[str, Any], moving: bool) -> list[str]:
    """What the procedure could not check for this gear, and why."""
    notes = []
    if "gear.rated_torque" in r and "gear.average_torque_limit" not in r:
        notes.append(f"joint {joint}: gear.rated_torque is T_N of the life formula only; T_av is checked against "
                     "gear.average_torque_limit (the catalogue's limit for average torque), not given")
    if "gear.rated_torque" in r and not all(k in r for k in LIFE_KEYS):
        missing = ", ".join(k for k in LIFE_KEYS if k not in r)
        notes.append(f"joint {joint}: no gear life: it needs {missing}")
    if "gear.momentary_peak_torque" in r and not ("gear.estop_torque" in r or "gear.estop_deceleration" in r):
        notes.append(f"joint {joint}: gear.momentary_peak_torque not checked: it is for the impact torque of an "
                     "emergency stop; give gear.estop_torque or gear.estop_deceleration")
    if "gear.estop_duration" in r and "gear.expected_impacts" not in r:
        notes.append(f"joint {joint}: gear.estop_duration given without gear.expected_impacts: the impacts "
                     "allowed are not checked")
    if "gear.expected_impacts" in r:
        notes.append(f"joint {joint}: the impacts allowed assume the impact at the cycle's peak output speed")
    if not moving and any(k in r for k in ("gear.average_torque_limit", "gear.required_life_h")):
        notes.append(f"joint {joint}: not moving: no average torque or life check for its gear")
    return notes
