"""Catalogue rules for strain-wave gears and cross-roller output bearings (see docs/design-loads.md).

Every function takes per-joint arrays and returns per-joint arrays (NumPy broadcasting);
speeds are in rpm, as the catalogues give them, torques in N m, forces in N, lengths in m.
A cycle is a sequence of samples with durations ``dt`` (s): piecewise-constant segments, or
the trapezoidal weights of a sampled motion (:func:`sample_durations`).
"""

from __future__ import annotations

import numpy as np

RPM_PER_RAD_S = 60.0 / (2.0 * np.pi)
ROLLER_EXPONENT = 10.0 / 3.0        # life exponent of roller bearings (ball bearings: 3)
STATIC_AXIAL_FACTOR = 0.44          # Y0 of a cross-roller bearing's static equivalent load
AXIAL_RATIO_LIMIT = 1.5             # F_a / (F_r + 2 M / d_p) at which the dynamic factors change
FACTORS_LOW_AXIAL = (1.0, 0.45)     # (x, y) up to that ratio
FACTORS_HIGH_AXIAL = (0.67, 0.67)   # (x, y) above it


def sample_durations(t):
    """Trapezoidal weights of sampled time stamps ``t`` (s): each sample stands for half of each neighbouring step."""
    t = np.asarray(t, dtype=float)
    step = np.diff(t)
    out = np.zeros_like(t)
    out[:-1] += step / 2
    out[1:] += step / 2
    return out


def weighted_power_mean(values, weights, exponent):
    """(sum w |v|^p / sum w)^(1/p) along axis 0; 0 where the weights sum to zero (nothing to average).

    ``values`` (samples, ...) and ``weights`` broadcastable to it.
    """
    values, weights = np.broadcast_arrays(np.abs(np.asarray(values, dtype=float)), np.asarray(weights, dtype=float))
    total = weights.sum(axis=0)
    scale = np.max(values, axis=0, initial=0.0)     # divides out before the power: no overflow at 10/3
    safe = np.where(scale > 0, scale, 1.0)
    mean = (weights * (values / safe) ** exponent).sum(axis=0) / np.where(total > 0, total, 1.0)
    return np.where(total > 0, safe * mean ** (1.0 / exponent), 0.0)


def average_torque(torque, speed, dt):
    """The gear catalogues' speed-weighted cubic mean T_av = (sum |n| dt |T|^3 / sum |n| dt)^(1/3).

    ``torque`` (N m) and ``speed`` (any unit: it cancels) are (samples, ...), ``dt`` (s) (samples,)
    or broadcastable.  A joint that never moves has T_av = 0 (its gear does not wear).
    """
    dt = np.asarray(dt, dtype=float)
    dt = dt.reshape(dt.shape + (1,) * (np.ndim(torque) - dt.ndim))
    return weighted_power_mean(torque, np.abs(speed) * dt, 3.0)


def average_speed(speed, dt):
    """Time-weighted mean of |speed| over the cycle (rests included), the unit of ``speed``."""
    dt = np.asarray(dt, dtype=float)
    dt = dt.reshape(dt.shape + (1,) * (np.ndim(speed) - dt.ndim))
    return weighted_power_mean(speed, dt, 1.0)


def gear_life_h(rated_life_h, rated_input_speed, average_input_speed, rated_torque, average_torque):
    """Strain-wave gear life L = L_n (n_N / n_av) (T_N / T_av)^3 (h); infinite when it does not turn or carries nothing.

    ``rated_life_h`` L_n (h, e.g. L10 = 7,000 h for CSF), ``rated_input_speed`` n_N (rpm, often 2,000),
    ``average_input_speed`` n_av (rpm), ``rated_torque`` T_N (N m, at n_N), ``average_torque`` T_av (N m).
    """
    n_av, t_av = np.asarray(average_input_speed, dtype=float), np.asarray(average_torque, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        life = rated_life_h * (rated_input_speed / n_av) * (rated_torque / t_av) ** 3
    return np.where((n_av > 0) & (t_av > 0), life, np.inf)


def dynamic_factors(axial, radial, tilting, pitch_diameter):
    """Catalogue factors (x, y) of the dynamic equivalent load from the ratio F_a / (F_r + 2 M / d_p)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.abs(axial) / (radial + 2.0 * tilting / pitch_diameter)
    low = ~(ratio > AXIAL_RATIO_LIMIT)        # a zero load (0/0) counts as low: the load is then 0 anyway
    x = np.where(low, FACTORS_LOW_AXIAL[0], FACTORS_HIGH_AXIAL[0])
    y = np.where(low, FACTORS_LOW_AXIAL[1], FACTORS_HIGH_AXIAL[1])
    return x, y


def dynamic_equivalent_load(axial, radial, tilting, pitch_diameter):
    """P_c = x (F_r + 2 M / d_p) + y |F_a| (N), from the average loads of the cycle."""
    x, y = dynamic_factors(axial, radial, tilting, pitch_diameter)
    return x * (radial + 2.0 * tilting / pitch_diameter) + y * np.abs(axial)


def bearing_life_h(dynamic_rating, load_factor, equivalent_load, average_speed_rpm):
    """Cross-roller bearing L10 = 10^6 / (60 n_av) (C / (f_w P_c))^(10/3) (h); infinite when still or unloaded."""
    n_av, p_c = np.asarray(average_speed_rpm, dtype=float), np.asarray(equivalent_load, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        life = 1e6 / (60.0 * n_av) * (dynamic_rating / (load_factor * p_c)) ** ROLLER_EXPONENT
    return np.where((n_av > 0) & (p_c > 0), life, np.inf)


def static_equivalent_load(axial, radial, tilting, pitch_diameter):
    """P0 = F_r + 2 M / d_p + 0.44 |F_a| (N) of simultaneous loads (apply to each sample, then take the maximum)."""
    return radial + 2.0 * tilting / pitch_diameter + STATIC_AXIAL_FACTOR * np.abs(axial)


def static_safety(static_rating, static_load):
    """f_s = C0 / P0; infinite for an unloaded bearing."""
    p0 = np.asarray(static_load, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(p0 > 0, static_rating / np.where(p0 > 0, p0, 1.0), np.inf)


FLEXINGS_AT_MOMENTARY_PEAK = 1.0e4      # flexspline flexings allowed at the momentary peak torque (HD: 10^4)


def allowed_impacts(output_speed_rpm, ratio, duration):
    """Impacts a strain-wave gear allows at its momentary peak torque: N = 10^4 / (2 n i t / 60), at most 10^4.

    ``output_speed_rpm`` n (the output speed at the impact, rpm), ``ratio`` i, ``duration`` t (s) of one
    impact: (n i / 60) t wave-generator turns per impact, each flexing the flexspline twice, against the
    10^4 flexings the catalogue allows; a still gear (n = 0) gets the bound 10^4.
    """
    turns = 2.0 * np.asarray(output_speed_rpm, dtype=float) * ratio * duration / 60.0
    with np.errstate(divide="ignore"):
        return np.minimum(FLEXINGS_AT_MOMENTARY_PEAK / turns, FLEXINGS_AT_MOMENTARY_PEAK)


def oscillating_life_h(dynamic_rating, load_factor, equivalent_load, oscillations_per_minute, half_angle_deg):
    """Cross-roller bearing life in oscillating motion L_oc = 10^6 / (60 n_1) (90 / theta) (C / (f_w P_c))^(10/3) (h).

    ``oscillations_per_minute`` n_1 (cpm, one oscillation = there and back), ``half_angle_deg`` theta (deg,
    the amplitude: the swing is 2 theta).  It is :func:`bearing_life_h` at n_1 theta / 90 rpm, the
    revolutions an oscillation of amplitude theta turns per minute.
    """
    n_1, theta = np.asarray(oscillations_per_minute, dtype=float), np.asarray(half_angle_deg, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        life = 1e6 / (60.0 * n_1) * (90.0 / theta) * (dynamic_rating / (load_factor * equivalent_load)) \
            ** ROLLER_EXPONENT
    return np.where((n_1 > 0) & (theta > 0) & (np.asarray(equivalent_load) > 0), life, np.inf)


def thermal_peak(load, dt, time_constant):
    """The largest winding temperature rise over a cycle repeated for ever, as a fraction of the allowed rise.

    First-order model tau dtheta/dt = u - theta, u = (T / T_rated)^2 held over each sample's ``dt``
    (s): theta <- u + (theta - u) exp(-dt / tau) exactly per sample.  The cycle map is affine,
    theta_end = a theta_start + b, so the periodic state starts at b / (1 - a); the cycle is then
    run from there and its largest theta returned.  ``load`` u is (samples, ...) and ``dt`` (samples,).
    tau -> infinity gives (T_rms / T_rated)^2, tau -> 0 (T_peak / T_rated)^2.
    """
    u = np.asarray(load, dtype=float)
    dt = np.asarray(dt, dtype=float)
    rise = -np.expm1(-dt / time_constant)            # 1 - exp(-dt / tau), exact also for dt << tau
    rise = rise.reshape(rise.shape + (1,) * (u.ndim - 1))
    b = np.zeros(u.shape[1:])
    for k in range(u.shape[0]):                      # theta <- theta + (u - theta) (1 - exp(-dt / tau)), from 0
        b = b + (u[k] - b) * rise[k]
    a_complement = -np.expm1(-np.sum(dt) / time_constant)      # 1 - a, a = exp(-cycle / tau)
    theta = b / a_complement if a_complement > 0 else u[0] * np.ones(u.shape[1:])
    peak = theta.copy()
    for k in range(u.shape[0]):
        theta = theta + (u[k] - theta) * rise[k]
        peak = np.maximum(peak, theta)
    return peak


def available_torque(speed_rpm, points):
    """Torque available at each |speed| from a torque-speed curve ``points`` ((rpm, N m), ...): linear between
    points, the first point's torque below it, none (0) beyond the last point."""
    speeds, torques = (np.array(p, dtype=float) for p in zip(*points, strict=True))
    speed = np.abs(np.asarray(speed_rpm, dtype=float))
    return np.where(speed <= speeds[-1], np.interp(speed, speeds, torques), 0.0)
