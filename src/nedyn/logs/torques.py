"""Which torque a log holds: measured, motor currents, or the controller's own model torque.

A payload is identified from the torque the joints *really* carried.  Controllers log several
torque-like signals, and only some are measurements:

* **measured** -- a joint torque measured or computed from the measured motor currents by the
  controller: UR RTDE ``actual_current_as_torque`` (software 5.23 and later),
  ``actual_joint_torques``, Franka's ``tau_J``, a ROS ``JointState``'s ``effort`` from a
  driver that publishes torques, a table's ``tau`` columns.
* **current** -- motor currents in A (RTDE ``actual_current``; the UR ROS drivers publish them as
  ``effort``): a torque only through each joint's torque constant and gear ratio
  (``torque_constant=``, :func:`torque_constants`); the drives' friction and the rotors' inertia
  are in them, so friction matters more (an unloaded run or ``friction=True``).
* **model** -- what the controller's model computes or commands: RTDE ``target_moment`` and
  ``target_current``, any ``target_*``, ``*_desired``, ``*command*``, Franka's ``tau_J_d``.  It
  is computed with the payload configured on the controller, so a fit to it echoes that
  configured payload (an unloaded run of a robot configured with nothing gives a payload of
  nothing, confidently); it is refused unless ``torque_source="model"``, and the report flags it.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from nedyn.checks import did_you_mean
from nedyn.errors import DataFileError

TORQUE_SOURCES = ("measured", "current", "model")
# RTDE fields holding joint torques or currents, in the order they are preferred, and what each is
RTDE_FIELDS = (("actual_current_as_torque_*", "measured"), ("actual_joint_torques_*", "measured"),
               ("actual_current_*", "current"), ("target_moment_*", "model"), ("target_current_*", "model"))
_MODEL = re.compile(r"(^target_|desired|command|_cmd|^cmd_|^tau_j_d)", re.I)
_CURRENT = re.compile(r"(^actual_current(?!_as_torque)|current|^i_)", re.I)
WHY_MODEL = ("is the controller's model torque, computed with the payload configured on the controller: a fit "
             "to it echoes that configured payload, not the load")


def kind_of(name: str) -> str:
    """"model", "current" or "measured" for a torque column's name (see the module docstring)."""
    if _MODEL.search(name):
        return "model"
    if _CURRENT.search(name) and "as_torque" not in name:
        return "current"
    return "measured"


def refusal(what: str, kind: str, source: str | None, has_constants: bool) -> str | None:
    """Why a torque signal of ``kind`` may not be used with the declared ``source`` (None: it may)."""
    if source is not None and source not in TORQUE_SOURCES:
        raise ValueError(f"torque_source: expected one of {', '.join(TORQUE_SOURCES)}, got {source!r}")
    if kind == "model" and source != "model":
        return (f"{what} {WHY_MODEL}; record a measured torque (UR: actual_current_as_torque, software 5.23+; or "
                "actual_current with torque constants), or use it knowingly with torque_source='model' "
                "(--torque-source model), which the report flags")
    if kind == "current" and source not in ("current", None):
        return f"{what} are motor currents (A), not {source} torques; give torque_source='current' and torque_constant="
    if (kind == "current" or source == "current") and not has_constants:
        return (f"{what} are motor currents in A: give each joint's torque constant and gear ratio "
                "(torque_constant= / --torque-constant, a value per joint or a TOML table) to make them torques")
    return None


def _table(path: str) -> dict[str, Any]:
    import tomllib

    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(f"{path}: not valid TOML ({exc})") from None


def _joint_value(value: Any, where: str) -> float:
    """N m per A at the joint: a number, or a table {torque_constant (N m/A at the motor), gear_ratio}."""
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - {"torque_constant", "gear_ratio"})
        if unknown or "torque_constant" not in value:
            guess = did_you_mean(str(unknown[0]), ("torque_constant", "gear_ratio")) if unknown else ""
            raise DataFileError(f"{where}: {guess}expected torque_constant = N m/A (and gear_ratio = ...), got "
                                f"{', '.join(map(str, value)) or 'nothing'}")
        return _joint_value(value["torque_constant"], where) * _joint_value(value.get("gear_ratio", 1.0), where)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DataFileError(f"{where}: expected a positive number, got {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise DataFileError(f"{where}: expected a positive number, got {value!r}")
    return float(value)


def torque_constants(spec: float | Sequence[float] | Mapping[str, Any] | str | os.PathLike[str],
                     joint_names: Sequence[str]) -> np.ndarray:
    """(n,) joint torque per motor ampere (N m/A, the gear included) from ``torque_constant=``.

    ``spec``: one number for every joint; one per joint (in ``joint_names``' order); a mapping
    {joint: value}; or the path of a TOML file of such a mapping, a value being N m/A at the
    joint or a table ``{torque_constant = N m/A at the motor, gear_ratio = ...}``::

        [shoulder_pan_joint]
        torque_constant = 0.125
        gear_ratio = 101
        elbow_joint = 12.6        # (at the top level: N m/A at the joint)
    """
    names = list(joint_names)
    if isinstance(spec, (str, os.PathLike)):
        path = os.fspath(spec)
        return _from_mapping(_table(path), names, path)
    if isinstance(spec, Mapping):
        return _from_mapping(spec, names, "torque_constant")
    values = np.atleast_1d(np.asarray(spec, dtype=object))
    if values.size == 1:
        values = np.repeat(values, len(names))
    if values.shape != (len(names),):
        raise ValueError(f"torque_constant: expected one value or one per joint ({len(names)}), got {values.size}")
    return np.array([_joint_value(v, f"torque_constant[{j}]") for j, v in enumerate(values)])


def _from_mapping(table: Mapping[str, Any], names: list[str], where: str) -> np.ndarray:
    unknown = sorted(set(table) - set(names))
    if unknown:
        raise DataFileError(f"{where}: no joint {unknown[0]!r} in the log ({did_you_mean(unknown[0], names)}"
                            f"joints: {', '.join(names)})")
    missing = [n for n in names if n not in table]
    if missing:
        raise DataFileError(f"{where}: no torque constant for joint {missing[0]!r}")
    return np.array([_joint_value(table[n], f"{where}: {n}") for n in names])
