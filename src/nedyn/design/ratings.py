"""Ratings of a joint's gear, output bearing and motor, read from a dict or a TOML file and validated.

The file has one table per joint (by joint name) with up to three sub-tables::

    [shoulder_pan_joint.gear]        # strain-wave gear; torques at the output (N m), speeds at the input (rpm)
    ratio = 100
    rated_torque = 51                # T_N at rated_input_speed
    rated_input_speed = 2000
    rated_life_h = 7000              # L_n (CSF: L10 = 7,000 h)
    [shoulder_pan_joint.bearing]     # output cross-roller bearing
    dynamic_rating = 21800           # C (N)
    [shoulder_pan_joint.motor]       # at the motor shaft, through gear.ratio (and gear.efficiency)
    peak_torque = 3.8                # N m

Every key is optional; what is not given is not checked.  The keys, units, defaults and
the rules are listed in ``KEYS`` and in docs/design-loads.md.
"""

from __future__ import annotations

import os

import numpy as np

from nedyn.dynamics.components import MAX_OFFSET

POSITIVE, FRACTION, AT_LEAST_ONE, FINITE = "positive", "fraction", "at least one", "finite"
# The magnitudes a rating can have (N, N m, m, rpm, h or none): outside them a value is a typo or a unit
# slip, and the checks' products and quotients (torque / ratio, C0 d_p) would over- or underflow.
LOWEST, HIGHEST = 1e-6, 1e9
RANGES = {POSITIVE: (LOWEST, HIGHEST), FRACTION: (LOWEST, 1.0), AT_LEAST_ONE: (1.0, HIGHEST),
          FINITE: (-MAX_OFFSET, MAX_OFFSET)}

# group -> key -> (rule, unit, meaning)
KEYS = {
    "gear": {
        "ratio": (POSITIVE, "", "reduction ratio, input speed / output speed"),
        "efficiency": (FRACTION, "", "gear efficiency in (0, 1] for the motor torques (default 1)"),
        "rated_torque": (POSITIVE, "N m", "rated output torque T_N at the rated input speed"),
        "rated_input_speed": (POSITIVE, "rpm", "rated input speed n_N"),
        "rated_life_h": (POSITIVE, "h", "life L_n at rated torque and speed (CSF: L10 = 7,000 h)"),
        "repeated_peak_torque": (POSITIVE, "N m", "limit for the peak torque of the normal cycle"),
        "momentary_peak_torque": (POSITIVE, "N m", "limit for a momentary (emergency) peak torque"),
        "max_input_speed": (POSITIVE, "rpm", "maximum input speed"),
        "max_average_input_speed": (POSITIVE, "rpm", "limit for the average input speed"),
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
        "peak_torque": (POSITIVE, "N m", "peak torque"),
        "max_speed": (POSITIVE, "rpm", "maximum speed"),
    },
}
DEFAULTS = {"gear.efficiency": 1.0, "bearing.load_factor": 1.5, "bearing.min_static_safety": 1.5}
# a check -> the other ratings it cannot be done without
NEEDS = {
    "gear.max_input_speed": ("gear.ratio",),
    "gear.max_average_input_speed": ("gear.ratio",),
    "gear.required_life_h": ("gear.ratio", "gear.rated_torque", "gear.rated_input_speed", "gear.rated_life_h"),
    "bearing.static_rating": ("bearing.pitch_diameter",),
    "bearing.required_life_h": ("bearing.dynamic_rating", "bearing.pitch_diameter"),
}


def read_ratings(source):
    """``source`` (a dict, or the path of a TOML file) -> (dict, a label for messages)."""
    if isinstance(source, dict):
        return source, "ratings"
    if not isinstance(source, (str, os.PathLike)):
        raise ValueError(f"ratings: expected a dict or the path of a TOML file, got {type(source).__name__}")
    try:
        import tomllib
    except ModuleNotFoundError:          # Python 3.10
        import tomli as tomllib
    path = os.fspath(source)
    try:
        with open(path, "rb") as fh:
            return tomllib.loads(fh.read().decode("utf-8")), path
    except OSError as exc:
        raise ValueError(f"{path}: cannot read ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None


def _value(raw, rule, where):
    """A rating's value checked against its rule and the range a rating can have (RANGES)."""
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise ValueError(f"{where}: expected a number, got {raw!r}")
    value = float(raw)
    ok = {POSITIVE: value > 0, FRACTION: 0 < value <= 1, AT_LEAST_ONE: value >= 1, FINITE: True}[rule]
    if not np.isfinite(value) or not ok:
        rule_text = {POSITIVE: "positive", FRACTION: "in (0, 1]", AT_LEAST_ONE: "at least 1", FINITE: "finite"}[rule]
        raise ValueError(f"{where}: must be {rule_text}, got {raw!r}")
    low, high = RANGES[rule]
    if not low <= value <= high:
        raise ValueError(f"{where}: {raw!r} is outside {low:g} .. {high:g}, the range a rating can have "
                         "(a typo, or another unit?)")
    return value


def parse_ratings(robot, source):
    """Validated ratings: ``{joint index: {"gear.ratio": value, ...}}`` (flat dotted names).

    ValueError names the file, the joint and the key: a joint the robot lacks, an unknown
    group or key, a value that is not a positive number (or out of its range), a check
    without the ratings it needs, ratings on a prismatic joint.
    """
    doc, label = read_ratings(source)
    out = {}
    for joint, groups in doc.items():
        if joint not in robot.joint_names:
            raise ValueError(f"{label}: no joint named {joint!r} in robot '{robot.name}' "
                             f"(joints: {', '.join(robot.joint_names)})")
        index = robot.joint_names.index(joint)
        if robot.joints[index].joint_type != "revolute":
            raise ValueError(f"{label}: joint '{joint}' is prismatic; the gear, bearing and motor rules are for "
                             "rotary joints")
        if not isinstance(groups, dict):
            raise ValueError(f"{label}: joint '{joint}': expected tables gear, bearing, motor")
        flat = {}
        for group, values in groups.items():
            if group not in KEYS or not isinstance(values, dict):
                raise ValueError(f"{label}: joint '{joint}': unknown table {group!r} (expected gear, bearing, motor)")
            for key, raw in values.items():
                if key not in KEYS[group]:
                    raise ValueError(f"{label}: joint '{joint}': unknown key {group}.{key} "
                                     f"(known: {', '.join(KEYS[group])})")
                flat[f"{group}.{key}"] = _value(raw, KEYS[group][key][0], f"{label}: joint '{joint}': {group}.{key}")
        for check, needed in NEEDS.items():
            missing = [name for name in needed if check in flat and name not in flat]
            if missing:
                raise ValueError(f"{label}: joint '{joint}': {check} needs {', '.join(missing)}")
        out[index] = flat
    return out
