"""Plausibility: logged torques against the model's effort limits before any fit, and an estimate against the
robot's rated payload and against what a body of that mass and size can be.

* **Torques beyond the effort limits** (an error, before the fit): a log whose peak torque on
  some joint exceeds :data:`EFFORT_FACTOR` times that joint's effort limit cannot be in N m; the
  message names the joint, the value, the limit and the likely unit (N mm, per-mille of the
  rated torque, motor currents in A).  Joints without a limit (infinite) are not checked.
* **The rated payload** (``rated_payload=``, ``--rated-payload KG``; else :data:`RATED_PAYLOADS`
  by the model's name): an estimated mass more than three standard deviations above it is a
  flagged fit.
* **Physical bounds** for a payload lying within ``payload_radius`` R (m) of the frame's origin
  (the flange): its centre of mass c is within R of it, and its inertia about c obeys
  ``tr(I_c) / 2 = integral |r - c|^2 dm <= m (R^2 - |c|^2)`` (the mass lies in the ball of radius R);
  an estimate outside either is a flagged fit (three standard deviations allowed).

A flagged fit has ``fit_ok`` False and a warning naming the quantity, the value and the bound
(``nedyn calibrate`` exits 3 unless ``--accept-poor-fit``): nothing passes with ``fit_ok`` True and
a warning the user does not see.
"""

from __future__ import annotations

from typing import Any

import numpy as np

EFFORT_FACTOR = 3.0         # logged torque / effort limit beyond which a log cannot be in N m
PAYLOAD_RADIUS = 1.0        # m: default radius around the frame's origin within which a payload lies
SIGMAS = 3.0                # standard deviations an estimate may pass a bound by before it is flagged
# rated payloads (kg) by model name, from the makers' datasheets (docs/load-data.md gives the sources)
RATED_PAYLOADS = {"ur3": 3.0, "ur5": 5.0, "ur10": 10.0, "ur3e": 3.0, "ur5e": 5.0, "ur10e": 12.5, "ur16e": 16.0,
                  "panda": 3.0, "fr3": 3.0}


def likely_unit(peaks: np.ndarray, ratios: np.ndarray) -> str:
    """What a log whose torques overshoot the effort limits by ``ratios`` (peaks in the log's unit) is likely in."""
    over = ratios[ratios > EFFORT_FACTOR]
    if over.size and 100.0 <= float(np.median(over)) <= 20_000.0:
        return "N mm (1000 x N m)"
    if np.all(peaks <= 1200.0) and float(np.max(peaks)) >= 100.0:
        return "per-mille of the rated torque (1000 = rated)"
    return "motor currents in A (or another unit)"


def check_effort(robot: Any, tau: np.ndarray, name: str) -> None:
    """ValueError when ``tau`` (N, n) exceeds ``EFFORT_FACTOR`` x some joint's effort limit (module docstring)."""
    limits = np.asarray(robot.effort_limit, dtype=float)
    peaks = np.max(np.abs(tau), axis=0)
    known = np.isfinite(limits) & (limits > 0)
    ratios = np.where(known, peaks / np.where(known, limits, 1.0), 0.0)
    if not np.any(ratios > EFFORT_FACTOR):
        return
    j = int(np.argmax(ratios))
    raise ValueError(f"{name}: joint {j + 1} '{robot.joint_names[j]}' reads {peaks[j]:.4g} at its peak, "
                     f"{ratios[j]:.3g} x its effort limit of {limits[j]:g} N m (at most {EFFORT_FACTOR:g} x is "
                     f"plausible): the torques are likely in {likely_unit(peaks[known], ratios[known])}, not N m; "
                     "convert them (motor currents: --torque-constant / torque_constant=)")


def rated_payload_of(robot: Any, rated_payload: float | None) -> tuple[float | None, str]:
    """(rated payload kg or None, where it comes from): the argument, else the model's name in RATED_PAYLOADS."""
    if rated_payload is not None:
        value = float(rated_payload)
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"rated_payload: expected a positive number of kg, got {rated_payload!r}")
        return value, "given"
    name = str(getattr(robot, "name", "")).lower()
    if name in RATED_PAYLOADS:
        return RATED_PAYLOADS[name], f"the {name.upper()} datasheet, by the model's name '{robot.name}'"
    return None, ""


def bound_violations(mass: float, com: np.ndarray, inertia: np.ndarray, std: dict[str, float],
                     rated: float | None, radius: float) -> list[str]:
    """Warnings for an estimate beyond the rated payload or a body's bounds (module docstring); empty when none."""
    out = []
    mass_std = std.get("mass", 0.0) if np.isfinite(std.get("mass", np.nan)) else 0.0
    if rated is not None and mass - SIGMAS * mass_std > rated:
        out.append(f"implausible payload: the mass {mass:.4g} kg (std {mass_std:.2g}) exceeds the robot's rated "
                   f"payload of {rated:g} kg")
    c = np.where(np.isfinite(com), com, 0.0)
    distance = float(np.linalg.norm(c))
    com_std = float(np.sqrt(sum(std.get(k, 0.0) ** 2 for k in ("com_x", "com_y", "com_z")
                                if np.isfinite(std.get(k, np.nan)))))
    if distance - SIGMAS * com_std > radius:
        out.append(f"implausible payload: the centre of mass lies {1e3 * distance:.4g} mm from the frame's origin "
                   f"(std {1e3 * com_std:.2g} mm), beyond the stated payload radius of {1e3 * radius:g} mm "
                   "(payload_radius= / --payload-radius)")
    if np.all(np.isfinite(inertia)) and mass > 0:
        half_trace = 0.5 * float(np.trace(inertia))
        bound = mass * max(radius ** 2 - min(distance, radius) ** 2, 0.0)
        spread = SIGMAS * 0.5 * float(np.sqrt(sum(std.get(k, 0.0) ** 2 for k in ("ixx", "iyy", "izz")
                                                   if np.isfinite(std.get(k, np.nan)))))
        if half_trace - spread > bound:
            out.append(f"implausible payload: its inertia (half the trace {half_trace:.4g} kg m^2) is more than a "
                       f"body of {mass:.4g} kg within {1e3 * radius:g} mm of the frame's origin can have "
                       f"(m (R^2 - |c|^2) = {bound:.4g} kg m^2)")
    return out
