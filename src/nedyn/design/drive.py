"""The drive train: the motor behind the gear, its thermal state, the brake, and the model's own limits.

The motor gives T_m = tau / (N eta_f) + J_m N qdd at its shaft while it drives the load (tau qd >= 0)
and T_m = tau eta_b / N + J_m N qdd while the load drives it (braking, lowering): tau the joint
torque the drive supplies, N the gear ratio, J_m the rotor inertia (the rotor turns N qdd, so
the joint sees J_m N^2 qdd more).  Speeds at the motor are N |qd|.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.design import catalogue
from nedyn.design.ratings import DEFAULTS

if TYPE_CHECKING:
    from numpy.typing import NDArray


def efficiencies(r: dict[str, Any]) -> tuple[float, float]:
    """(eta forward, eta backward) of a gear: ``efficiency_forward`` / ``_backward``, else ``efficiency``, else 1."""
    both = r.get("gear.efficiency", DEFAULTS["gear.efficiency"])
    return r.get("gear.efficiency_forward", both), r.get("gear.efficiency_backward", both)


def motor_torque(tau: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64], r: dict[str, Any]
                 ) -> NDArray[np.float64]:
    """The motor's torque (N m, signed) along one joint's cycle: ``tau`` (N m) through the gear, plus the rotor's."""
    ratio = r.get("gear.ratio", 1.0)
    forward, backward = efficiencies(r)
    through = np.where(tau * qd >= 0.0, tau / (ratio * forward), tau * backward / ratio)
    return through + r.get("motor.rotor_inertia", 0.0) * ratio * qdd


def torque_speed_curve(r: dict[str, Any]) -> tuple[tuple[float, float], ...] | None:
    """The motor's peak torque against speed as points (rpm, N m): given, or from ``corner_speed``, or None."""
    if "motor.torque_speed" in r:
        return tuple(r["motor.torque_speed"])
    if "motor.corner_speed" in r:
        peak, corner, top = r["motor.peak_torque"], r["motor.corner_speed"], r["motor.max_speed"]
        return ((0.0, peak), (corner, peak), (top, 0.0)) if corner < top else ((0.0, peak), (top, peak))
    return None


def motor_checks(duty: Any, j: int, r: dict[str, Any]) -> dict[str, tuple[float, float]]:
    """{check: (value, limit)} of joint j's motor ratings."""
    ratio, dt = r.get("gear.ratio", 1.0), duty.durations
    torque = np.abs(motor_torque(duty.tau[:, j], duty.qd[:, j], duty.qdd[:, j], r))
    speed = ratio * np.abs(duty.qd[:, j]) * catalogue.RPM_PER_RAD_S
    rms = float(np.sqrt(np.sum(dt * torque ** 2) / np.sum(dt)))
    cycle = {"motor.rated_torque": rms, "motor.rated_speed": float(np.sum(dt * speed) / np.sum(dt)),
             "motor.peak_torque": float(torque.max()), "motor.max_speed": float(speed.max())}
    out = {name: (value, r[name]) for name, value in cycle.items() if name in r}
    curve = torque_speed_curve(r)
    if curve is not None:
        available = catalogue.available_torque(speed, curve)
        with np.errstate(divide="ignore", invalid="ignore"):
            used = np.where(torque > 0, torque / available, 0.0)
        k = int(np.argmax(used))
        out["motor.torque_speed"] = (float(torque[k]), float(available[k]))
    if "motor.thermal_time_constant" in r:
        load = (torque / r["motor.rated_torque"]) ** 2
        out["motor.thermal_time_constant"] = (float(catalogue.thermal_peak(load, dt, r["motor.thermal_time_constant"])),
                                              1.0)
    return out


def static_torque(duty: Any) -> NDArray[np.float64]:
    """(N, n) the torque that holds each state of the cycle still: gravity and the external wrenches, no friction."""
    from nedyn.dynamics.inverse import inverse_dynamics

    still = duty.robot.with_joint_params(viscous=0.0, coulomb=0.0, armature=0.0)
    zeros = np.zeros_like(duty.q)
    return inverse_dynamics(still, duty.q, zeros, zeros, f_ext=duty.f_ext, f_ext_axes=duty.f_ext_axes)


def brake_check(holding: float, j: int, r: dict[str, Any]) -> dict[str, tuple[float, float]]:
    """{"brake.holding_torque": (safety factor x the largest |static torque| / N, holding torque)}; ``holding`` is
    the largest |torque| (N m, joint side) that must be held still."""
    if "brake.holding_torque" not in r:
        return {}
    factor = r.get("brake.safety_factor", DEFAULTS["brake.safety_factor"])
    return {"brake.holding_torque": (factor * holding / r.get("gear.ratio", 1.0), r["brake.holding_torque"])}


def model_checks(robot: Any, j: int, drive_torque: float, speed: float) -> dict[str, tuple[float, float]]:
    """{check: (value, limit)} against the model's own effort and velocity limits of joint j, where finite."""
    body = robot.bodies[j]
    out = {}
    if np.isfinite(body.effort_limit):
        out["model.effort_limit"] = (drive_torque, float(body.effort_limit))
    if np.isfinite(body.velocity_limit):
        out["model.velocity_limit"] = (speed, float(body.velocity_limit))
    return out


def drive_notes(robot: Any, joint: str, j: int, r: dict[str, Any], joint_dynamics: bool) -> list[str]:
    """The drive train's assumptions worth a line: defaults taken, a rotor counted twice."""
    notes = []
    if any(k.startswith(("motor.", "brake.")) for k in r) and "gear.ratio" not in r:
        notes.append(f"joint {joint}: no gear.ratio: the motor and brake are taken as direct drive (ratio 1)")
    armature = float(robot.bodies[j].armature)
    if r.get("motor.rotor_inertia", 0.0) > 0 and armature > 0 and joint_dynamics:
        notes.append(f"joint {joint}: the model's armature ({armature:g} kg m^2 at the joint) and motor.rotor_inertia "
                     "are both counted: if the armature is the rotor, use --joint-dynamics off (joint_dynamics=False)")
    if "brake.holding_torque" in r and "brake.safety_factor" not in r:
        notes.append(f"joint {joint}: brake.safety_factor = {DEFAULTS['brake.safety_factor']:g} (default)")
    return notes
