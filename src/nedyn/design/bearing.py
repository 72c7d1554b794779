"""The output cross-roller bearing: static safety, allowable tilting moment, rating life and oscillating motion.

The rating life is L10 = 10^6 / (60 n_av) (C / (f_w P_c))^(10/3) at the cycle's average |speed|
n_av, the revolutions the bearing actually turns.  For a joint that swings back and forth
within less than a turn the catalogues write the same life as L_oc = 10^6 / (60 n_1) (90 / theta)
(C / (f_w P_c))^(10/3), n_1 oscillations per minute of half-angle theta: an oscillation of
amplitude theta turns theta / 90 revolutions, so n_1 theta / 90 is the average speed and the two
are one number (docs/design-loads.md).  Multiplying L10 at the average speed by 90 / theta would
count the swing twice.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nedyn.design import catalogue
from nedyn.design.ratings import DEFAULTS

FRETTING_SWING_DEG = 5.0      # a swing (end to end, 2 theta) below this: fretting may occur (Harmonic Drive)


def oscillation(duty: Any, j: int) -> tuple[float, float]:
    """(theta deg, n_1 cpm) of joint j when it swings within less than a turn, else (NaN, NaN).

    theta is half the range of q over the cycle, n_1 = n_av 90 / theta the oscillations per minute
    of that amplitude that turn the bearing as far as the cycle does."""
    swing = float(np.ptp(duty.q[:, j]))
    if not 0.0 < swing < 2.0 * np.pi:
        return float("nan"), float("nan")
    theta = np.degrees(swing) / 2.0
    return theta, float(duty.average_speed[j] * catalogue.RPM_PER_RAD_S * 90.0 / theta)


def bearing_checks(duty: Any, j: int, r: dict[str, Any], moving: bool
                   ) -> tuple[dict[str, tuple[float, float]], dict[str, float]]:
    """({check: (value, limit)}, {"bearing_life_h", "static_safety", "oscillation_angle_deg"}) of joint j."""
    axial, radial, tilting = (x[:, j] for x in (duty.loads.axial, duty.loads.radial, duty.loads.tilting))
    out: dict[str, tuple[float, float]] = {}
    extra = {"bearing_life_h": float("nan"), "static_safety": float("nan"), "oscillation_angle_deg": float("nan")}
    if "bearing.allowable_tilting_moment" in r:
        out["bearing.allowable_tilting_moment"] = (float(tilting.max()), r["bearing.allowable_tilting_moment"])
    if "bearing.pitch_diameter" not in r:
        return out, extra
    d_p = r["bearing.pitch_diameter"]
    if "bearing.static_rating" in r:
        p0 = float(catalogue.static_equivalent_load(axial, radial, tilting, d_p).max())
        extra["static_safety"] = float(catalogue.static_safety(r["bearing.static_rating"], p0))
        least = r.get("bearing.min_static_safety", DEFAULTS["bearing.min_static_safety"])
        out["bearing.static_rating"] = (least * p0, r["bearing.static_rating"])
    if "bearing.dynamic_rating" in r and moving:
        weights = np.abs(duty.qd[:, j]) * duty.durations
        axial_av, radial_av, tilting_av = (catalogue.weighted_power_mean(x, weights, catalogue.ROLLER_EXPONENT)
                                           for x in (axial, radial, tilting))
        p_c = catalogue.dynamic_equivalent_load(axial_av, radial_av, tilting_av, d_p)
        life = float(catalogue.bearing_life_h(r["bearing.dynamic_rating"],
                                              r.get("bearing.load_factor", DEFAULTS["bearing.load_factor"]), p_c,
                                              duty.average_speed[j] * catalogue.RPM_PER_RAD_S))
        extra["bearing_life_h"] = life
        extra["oscillation_angle_deg"] = oscillation(duty, j)[0]
        if "bearing.required_life_h" in r:
            out["bearing.required_life_h"] = (r["bearing.required_life_h"], life)
    return out, extra


def bearing_notes(duty: Any, joint: str, j: int, r: dict[str, Any], moving: bool) -> list[str]:
    """The oscillating motion's reading of the life and its validity, and what a still joint does not get."""
    if "bearing.dynamic_rating" not in r or "bearing.pitch_diameter" not in r:
        return []
    if not moving:
        return [f"joint {joint}: not moving: no rating life for its bearing"]
    theta, n_1 = oscillation(duty, j)
    if not np.isfinite(theta):
        return []
    notes = [f"joint {joint}: oscillating motion (half-angle theta = {theta:.4g} deg, {n_1:.4g} oscillations per "
             "minute of that amplitude): its L10 at the average speed is the catalogue's L_oc"]
    if 2.0 * theta < FRETTING_SWING_DEG:
        notes.append(f"joint {joint}: the swing 2 theta = {2 * theta:.3g} deg is below {FRETTING_SWING_DEG:g} deg, "
                     "where fretting may occur and the life formula does not hold: ask the bearing's maker")
    return notes
