"""Ratings of a joint's gear, output bearing, motor and brake, read from a dict or a TOML file and validated.

The file has one table per joint (by joint name) with up to four sub-tables::

    [shoulder_pan_joint.gear]        # strain-wave gear; torques at the output (N m), speeds at the input (rpm)
    ratio = 100
    average_torque_limit = 49        # T_A, the catalogue's limit for average torque
    rated_torque = 33                # T_N at rated_input_speed: used in the life only
    rated_input_speed = 2000
    rated_life_h = 7000              # L_n (CSF: L10 = 7,000 h)
    [shoulder_pan_joint.bearing]     # output cross-roller bearing
    dynamic_rating = 21800           # C (N)
    [shoulder_pan_joint.motor]       # at the motor shaft, through gear.ratio (and the gear's efficiency)
    peak_torque = 3.8                # N m
    [shoulder_pan_joint.brake]       # on the motor shaft
    holding_torque = 2.5             # N m

Every key is optional; what is not given is not checked.  The keys, units, defaults and
the rules are listed in ``KEYS`` and in docs/design-loads.md.  Every error is a
:class:`nedyn.ModelError` naming the file, the joint and the key.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

from nedyn.checks import did_you_mean
from nedyn.dynamics.components import MAX_OFFSET
from nedyn.errors import ModelError

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

POSITIVE, NON_NEGATIVE, FRACTION, AT_LEAST_ONE, FINITE, CURVE = (
    "positive", "non-negative", "fraction", "at least one", "finite", "curve")
RULE_TEXT = {POSITIVE: "positive", NON_NEGATIVE: "zero or more", FRACTION: "in (0, 1]", AT_LEAST_ONE: "at least 1",
             FINITE: "finite"}
# The magnitudes a rating can have (N, N m, m, rpm, h or none): outside them a value is a typo or a unit
# slip, and the checks' products and quotients (torque / ratio, C0 d_p) would over- or underflow.
LOWEST, HIGHEST = 1e-6, 1e9
RANGES = {POSITIVE: (LOWEST, HIGHEST), NON_NEGATIVE: (0.0, HIGHEST), FRACTION: (LOWEST, 1.0),
          AT_LEAST_ONE: (1.0, HIGHEST), FINITE: (-MAX_OFFSET, MAX_OFFSET)}

# group -> key -> (rule, unit, meaning)
KEYS: dict[str, dict[str, tuple[str, str, str]]] = {
    "gear": {
        "ratio": (POSITIVE, "", "reduction ratio, input speed / output speed"),
        "efficiency": (FRACTION, "", "efficiency in (0, 1], driving and back-driven alike (default 1)"),
        "efficiency_forward": (FRACTION, "", "efficiency when the motor drives the load"),
        "efficiency_backward": (FRACTION, "", "efficiency when the load drives the motor (braking, lowering)"),
        "average_torque_limit": (POSITIVE, "N m", "limit for average torque T_A (against T_av)"),
        "repeated_peak_torque": (POSITIVE, "N m", "limit for repeated peak torque T_R (the cycle's peak)"),
        "momentary_peak_torque": (POSITIVE, "N m", "limit for momentary peak torque T_M (the impact torque)"),
        "estop_torque": (POSITIVE, "N m", "the impact torque of an emergency stop or collision"),
        "estop_deceleration": (POSITIVE, "rad/s^2", "joint deceleration of an emergency stop"),
        "estop_duration": (POSITIVE, "s", "duration of one impact"),
        "expected_impacts": (NON_NEGATIVE, "", "impacts expected over the gear's life"),
        "max_input_speed": (POSITIVE, "rpm", "maximum input speed"),
        "max_average_input_speed": (POSITIVE, "rpm", "limit for average input speed"),
        "rated_torque": (POSITIVE, "N m", "rated torque T_N at the rated input speed (the life only)"),
        "rated_input_speed": (POSITIVE, "rpm", "rated input speed n_N"),
        "rated_life_h": (POSITIVE, "h", "life L_n at rated torque and speed (CSF: L10 = 7,000 h)"),
        "required_life_h": (POSITIVE, "h", "life the gear must reach on this cycle"),
    },
    "bearing": {
        "dynamic_rating": (POSITIVE, "N", "basic dynamic load rating C"),
        "static_rating": (POSITIVE, "N", "basic static load rating C0"),
        "pitch_diameter": (POSITIVE, "m", "pitch circle diameter of the rollers d_p"),
        "offset": (FINITE, "m", "bearing centre along the joint axis from the joint origin"),
        "allowable_tilting_moment": (POSITIVE, "N m", "allowable tilting moment"),
        "load_factor": (AT_LEAST_ONE, "", "load factor f_w of the life formula (default 1.5)"),
        "min_static_safety": (POSITIVE, "", "the least static safety factor accepted (default 1.5)"),
        "required_life_h": (POSITIVE, "h", "L10 life the bearing must reach on this cycle"),
    },
    "motor": {
        "rated_torque": (POSITIVE, "N m", "continuous torque, against the rms motor torque"),
        "rated_speed": (POSITIVE, "rpm", "speed of the continuous zone, against the average motor speed"),
        "peak_torque": (POSITIVE, "N m", "peak torque"),
        "max_speed": (POSITIVE, "rpm", "maximum speed"),
        "corner_speed": (POSITIVE, "rpm", "speed up to which peak_torque is available (then falling to 0 at "
                                          "max_speed)"),
        "torque_speed": (CURVE, "rpm, N m", "peak torque against speed as points [[rpm, N m], ...]"),
        "rotor_inertia": (NON_NEGATIVE, "kg m^2", "rotor inertia J_m (motor side, brake and encoder included)"),
        "thermal_time_constant": (POSITIVE, "s", "thermal time constant of the winding (first-order check)"),
    },
    "brake": {
        "holding_torque": (POSITIVE, "N m", "static holding torque at the motor shaft"),
        "safety_factor": (AT_LEAST_ONE, "", "holding torque / the quasi-static torque to hold (default 1.5)"),
    },
}
DEFAULTS = {"gear.efficiency": 1.0, "bearing.load_factor": 1.5, "bearing.min_static_safety": 1.5,
            "brake.safety_factor": 1.5}
# a rating -> the other ratings it cannot be used without
NEEDS = {
    "gear.max_input_speed": ("gear.ratio",),
    "gear.max_average_input_speed": ("gear.ratio",),
    "gear.required_life_h": ("gear.ratio", "gear.rated_torque", "gear.rated_input_speed", "gear.rated_life_h"),
    "gear.expected_impacts": ("gear.ratio", "gear.estop_duration"),
    "bearing.static_rating": ("bearing.pitch_diameter",),
    "bearing.required_life_h": ("bearing.dynamic_rating", "bearing.pitch_diameter"),
    "motor.corner_speed": ("motor.peak_torque", "motor.max_speed"),
    "motor.thermal_time_constant": ("motor.rated_torque",),
}
# pairs that say one thing twice
EXCLUSIVE = (("gear.estop_torque", "gear.estop_deceleration"), ("gear.efficiency", "gear.efficiency_forward"),
             ("gear.efficiency", "gear.efficiency_backward"), ("motor.corner_speed", "motor.torque_speed"))


def read_ratings(source: dict[str, Any] | str | os.PathLike[str]) -> tuple[dict[str, Any], str]:
    """``source`` (a dict, or the path of a TOML file) -> (dict, a label for messages)."""
    if isinstance(source, dict):
        return source, "ratings"
    if not isinstance(source, (str, os.PathLike)):
        raise ModelError(f"ratings: expected a dict or the path of a TOML file, got {type(source).__name__}")
    import tomllib
    path = os.fspath(source)
    try:
        with open(path, "rb") as fh:
            return tomllib.loads(fh.read().decode("utf-8")), path
    except OSError as exc:
        raise ModelError(f"{path}: cannot read ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ModelError(f"{path}: not valid TOML ({exc})") from None


def _curve(raw: Any, where: str) -> tuple[tuple[float, float], ...]:
    """``[[rpm, N m], ...]``: at least two points, speeds from 0 up strictly increasing, torques finite, >= 0."""
    try:
        points = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        points = np.zeros((0, 0))
    if isinstance(raw, (str, bytes)) or points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 2:
        raise ModelError(f"{where}: expected at least two [speed rpm, torque N m] pairs, got {raw!r}")
    if not np.all(np.isfinite(points)) or points[0, 0] < 0 or np.any(np.diff(points[:, 0]) <= 0) \
            or np.any(points[:, 1] < 0):
        raise ModelError(f"{where}: speeds must start at 0 or more and increase, torques be finite and not negative, "
                         f"got {raw!r}")
    return tuple((float(a), float(b)) for a, b in points)


def _value(raw: Any, rule: str, where: str) -> Any:
    if rule == CURVE:
        return _curve(raw, where)
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise ModelError(f"{where}: expected a number, got {raw!r}")
    try:
        value = float(raw)
    except OverflowError:       # an integer beyond any float (TOML integers are unbounded)
        raise ModelError(f"{where}: {str(raw)[:20]}... is too large for a number") from None
    ok = {POSITIVE: value > 0, NON_NEGATIVE: value >= 0, FRACTION: 0 < value <= 1, AT_LEAST_ONE: value >= 1,
          FINITE: True}[rule]
    if not np.isfinite(value) or not ok:
        raise ModelError(f"{where}: must be {RULE_TEXT[rule]}, got {raw!r}")
    low, high = RANGES[rule]
    if not low <= value <= high:
        raise ModelError(f"{where}: {raw!r} is outside {low:g} .. {high:g}, the range a rating can have "
                         "(a typo, or another unit?)")
    return value


def _unknown(label: str, joint: str, group: str, key: str) -> ModelError:
    hint = did_you_mean(key, KEYS[group], prefix=f"{group}.")
    return ModelError(f"{label}: joint '{joint}': unknown key {group}.{key} ({hint}known: {', '.join(KEYS[group])})")


def _joint_ratings(label: str, joint: str, groups: Any) -> dict[str, Any]:
    """One joint's tables as ``{"gear.ratio": value, ...}``, each key known and each value within its rule."""
    if not isinstance(groups, dict):
        raise ModelError(f"{label}: joint '{joint}': expected tables {', '.join(KEYS)}")
    flat = {}
    for group, values in groups.items():
        if group not in KEYS or not isinstance(values, dict):
            hint = "" if group in KEYS else did_you_mean(str(group), KEYS)      # a known table given a value, not keys
            raise ModelError(f"{label}: joint '{joint}': unknown table {group!r} ({hint}expected {', '.join(KEYS)})")
        for key, raw in values.items():
            if key not in KEYS[group]:
                raise _unknown(label, joint, group, key)
            flat[f"{group}.{key}"] = _value(raw, KEYS[group][key][0], f"{label}: joint '{joint}': {group}.{key}")
    for rating, needed in NEEDS.items():
        missing = [name for name in needed if rating in flat and name not in flat]
        if missing:
            raise ModelError(f"{label}: joint '{joint}': {rating} needs {', '.join(missing)}")
    for first, second in EXCLUSIVE:
        if first in flat and second in flat:
            raise ModelError(f"{label}: joint '{joint}': give {first} or {second}, not both")
    return flat


def parse_ratings(robot: Robot, source: dict[str, Any] | str | os.PathLike[str]) -> dict[int, dict[str, Any]]:
    """Validated ratings: ``{joint index: {"gear.ratio": value, ...}}`` (flat dotted names).

    :class:`nedyn.ModelError` names the file, the joint and the key: a joint the robot lacks, an
    unknown table or key (the nearest known one suggested), a value that is not a number or out
    of its range (limits are positive), a rating without the ratings it needs, two ratings that
    say one thing, ratings on a prismatic joint.
    """
    doc, label = read_ratings(source)
    out = {}
    for joint, groups in doc.items():
        if joint not in robot.joint_names:
            raise ModelError(f"{label}: no joint named {joint!r} in robot '{robot.name}' "
                             f"(joints: {', '.join(robot.joint_names)})")
        index = robot.joint_names.index(joint)
        if robot.joints[index].joint_type != "revolute":
            raise ModelError(f"{label}: joint '{joint}' is prismatic; the gear, bearing, motor and brake rules are "
                             "for rotary joints")
        out[index] = _joint_ratings(label, joint, groups)
    return out


def offsets(robot: Robot, ratings: dict[int, dict[str, Any]], offset: Any = None, name: str = "offset") -> np.ndarray:
    """(n,) bearing centres (m): each rated joint's ``bearing.offset``, else ``offset`` (one value or one per joint,
    default 0).  ``offset`` given (not None) for a joint whose ``bearing.offset`` differs is a ModelError: one
    offset per joint."""
    from nedyn.dynamics.components import joint_offsets

    out = joint_offsets(0.0 if offset is None else offset, robot.n, name).copy()
    for j, r in ratings.items():
        if "bearing.offset" in r:
            if offset is not None and out[j] != r["bearing.offset"]:
                raise ModelError(f"joint '{robot.joint_names[j]}': bearing.offset {r['bearing.offset']:g} m of the "
                                 f"ratings differs from the offset given ({out[j]:g} m); give one")
            out[j] = r["bearing.offset"]
    return out


# check -> (what the cycle gives, unit (revolute joint), unit (prismatic joint), the ratings that make it);
# value / limit is the utilisation.  A life check's value is the life required, its limit the life computed.
CHECKS: dict[str, tuple[str, str, str, tuple[str, ...]]] = {
    "gear.average_torque_limit": ("average output torque T_av (cubic mean) against T_A", "N m", "N",
                                  ("gear.average_torque_limit",)),
    "gear.repeated_peak_torque": ("peak output torque of the cycle against T_R", "N m", "N",
                                  ("gear.repeated_peak_torque",)),
    "gear.momentary_peak_torque": ("impact torque (emergency stop) against T_M", "N m", "N",
                                   ("gear.momentary_peak_torque",)),
    "gear.expected_impacts": ("impacts expected against those allowed at T_M", "", "", ("gear.expected_impacts",)),
    "gear.max_input_speed": ("peak input speed", "rpm", "rpm", ("gear.max_input_speed",)),
    "gear.max_average_input_speed": ("average input speed", "rpm", "rpm", ("gear.max_average_input_speed",)),
    "gear.required_life_h": ("required life against the gear's life", "h", "h", ("gear.required_life_h",)),
    "bearing.static_rating": ("min_static_safety x P0 against C0", "N", "N", ("bearing.static_rating",)),
    "bearing.allowable_tilting_moment": ("peak tilting moment", "N m", "N m", ("bearing.allowable_tilting_moment",)),
    "bearing.required_life_h": ("required life against the bearing's L10", "h", "h", ("bearing.required_life_h",)),
    "motor.rated_torque": ("rms motor torque", "N m", "N m", ("motor.rated_torque",)),
    "motor.rated_speed": ("average motor speed", "rpm", "rpm", ("motor.rated_speed",)),
    "motor.peak_torque": ("peak motor torque", "N m", "N m", ("motor.peak_torque",)),
    "motor.max_speed": ("peak motor speed", "rpm", "rpm", ("motor.max_speed",)),
    "motor.torque_speed": ("motor torque against the torque-speed curve (the worst sample)", "N m", "N m",
                           ("motor.torque_speed", "motor.corner_speed")),
    "motor.thermal_time_constant": ("peak winding temperature rise / allowed rise (cycle repeated)", "", "",
                                    ("motor.thermal_time_constant",)),
    "brake.holding_torque": ("safety factor x quasi-static torque at the brake", "N m", "N m",
                             ("brake.holding_torque",)),
    "model.effort_limit": ("peak drive torque against the model's effort limit", "N m", "N", ()),
    "model.velocity_limit": ("peak speed against the model's velocity limit", "rad/s", "m/s", ()),
}
