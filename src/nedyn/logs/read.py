"""Logs as robots write them, in one form: CSV/TSV tables, UR's RTDE recorder, ROS 2 bags -> :class:`Log`.

* Tables (:func:`nedyn.logs.tables.read_table`: delimiter detected, plain numbers only): a time column
  ``t`` (or ``time``, ``timestamp``) and per-joint columns ``q1..qn`` / ``q_<joint>`` for
  positions, ``qd``, ``qdd`` likewise, ``tau`` for torques; or any names through ``columns=``
  patterns, such as ``{"q": "actual_q_*", "tau": "target_moment_*"}``.  What ``*`` stands for
  is the joint: a number (0- or 1-based, in the robot's order) or a joint's name.
* ``format="ur-rtde"``: the space-separated file of UR's RTDE recorder (``record.py``): a
  header ``timestamp actual_q_0 .. actual_q_5 actual_qd_0 ..`` (vector fields get ``_0.._5``).
  Positions ``actual_q``, velocities ``actual_qd``, torques ``actual_current_as_torque``
  (measured, software 5.23 and later) or else ``target_moment`` (the controller's computed
  torque, see docs/load-data.md); ``actual_current`` is in amperes and not taken as a torque.
* ROS 2 bags (``.mcap``, ``.db3`` or their folder): ``sensor_msgs/msg/JointState`` on a topic,
  read with the ``rosbags`` library (:mod:`nedyn.logs.ros2`).

With ``robot`` the joints are matched to the robot's by name (or by number) and put in its
order; a joint the log lacks, or a joint column the robot does not have, is an error naming
it.  Time stamps must increase strictly, or ``resample=RATE`` sorts them and interpolates onto
a uniform grid, reporting how far it moved the stamps (:meth:`Log.resample`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from nedyn.errors import DataFileError
from nedyn.logs.columns import table_columns
from nedyn.logs.log import QUANTITIES, Log
from nedyn.logs.tables import read_table
from nedyn.renamed import refuses

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

FORMATS = ("csv", "ur-rtde", "ros2")
TIME_NAMES = ("t", "time", "timestamp")
RTDE = {"t": "timestamp", "q": "actual_q_*", "qd": "actual_qd_*"}
RTDE_TORQUES = ("actual_current_as_torque_*", "target_moment_*")


@refuses(angles="degrees")
def read_log(path: str | os.PathLike[str], robot: Robot | None = None, format: str | None = None,
             columns: Mapping[str, str | Sequence[str]] | None = None, degrees: bool = False, topic: str | None = None,
             resample: float | ArrayLike | None = None) -> Log:
    """Read a logged motion from a table, an RTDE recording or a ROS 2 bag.

    Parameters
    ----------
    path : str
        A CSV/TSV/whitespace table, an RTDE recorder file, or a ROS 2 bag (``.mcap``, ``.db3``
        or the bag's folder).
    robot : nedyn.Robot, optional
        Match the log's joints to this robot's (by name or number) and use its order.
    format : {"csv", "ur-rtde", "ros2"}, optional
        Default: ``ros2`` for a bag, ``ur-rtde`` for a table whose header has ``actual_q_0``,
        else ``csv``.
    columns : dict, optional
        Tables only: ``{"t": NAME, "q": PATTERN, "qd": ..., "qdd": ..., "tau": ...}``; a pattern
        has one ``*`` standing for the joint's number or name (``"actual_q_*"``), or is a list
        of column names in joint order.  Overrides the format's own names.
    degrees : bool
        True: the log's revolute joint positions, velocities and accelerations are in degrees
        (converted to rad; prismatic joints untouched; needs ``robot``).
    topic : str, optional
        ROS 2 bags: the ``sensor_msgs/msg/JointState`` topic (default ``/joint_states``).
    resample : float or (k,) array, optional
        Rate (Hz) of a uniform grid to interpolate onto (for jittery, uneven or unsorted
        stamps), or the stamps of a grid (another log's ``t``: an unloaded run onto the loaded
        one's); see :meth:`Log.resample`.

    Returns
    -------
    Log

    Raises
    ------
    nedyn.DataFileError
        Naming file, line and column (tables) or message (bags).
    """
    fmt = _format(path, format)
    if not isinstance(degrees, (bool, np.bool_)):
        raise ValueError(f"degrees: expected True or False, got {degrees!r}")
    if degrees and robot is None:
        raise ValueError("degrees=True: give the robot, so that only its revolute joints are converted")
    if fmt == "ros2":
        if columns is not None:
            raise ValueError("columns: applies to tables; a ROS 2 bag's JointState names its joints")
        from nedyn.logs.ros2 import read_joint_states

        log = read_joint_states(path, topic or "/joint_states", robot, sort=resample is not None)
    else:
        if topic is not None:
            raise ValueError(f"topic: applies to ROS 2 bags, not to a {fmt} table")
        log = _read_table_log(path, fmt, columns, robot, sort=resample is not None)
    if degrees:
        log = _degrees(log, robot)
    if resample is not None:
        log = log.resample(rate=resample) if np.ndim(resample) == 0 else log.resample(t=resample)
    return log


def _format(path, format):
    import os

    if format is not None:
        if format not in FORMATS:
            raise ValueError(f"format: expected one of {', '.join(FORMATS)}, got {format!r}")
        return format
    if os.path.isdir(path) or os.path.splitext(str(path))[1].lower() in (".mcap", ".db3"):
        return "ros2"
    try:
        with open(path, encoding="utf-8-sig", errors="replace") as fh:
            first = fh.readline()
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read ({exc.strerror})") from None
    return "ur-rtde" if re.search(r"(^|\s)actual_q_0(\s|$)", first) else "csv"


def _degrees(log, robot):
    revolute = np.array([b.joint_type == "revolute" for b in robot.bodies])
    scale = np.where(revolute, np.pi / 180.0, 1.0)
    changed = {k: getattr(log, k) * scale for k in ("q", "qd", "qdd") if getattr(log, k) is not None}
    which = ", ".join(j for j, r in zip(robot.joint_names, revolute, strict=True) if r)
    return replace(log, notes=log.notes + (f"revolute joints ({which}) converted from degrees",), **changed)


# --- tables ------------------------------------------------------------------------------------
def _read_table_log(path, fmt, columns, robot, sort):
    header, data, lines = read_table(path)
    spec = _spec(path, fmt, header, columns)
    tcol = _time_column(path, header, spec.get("t"))
    picked, names = {}, None
    for quantity in QUANTITIES:
        cols, found = table_columns(path, header, quantity, spec.get(quantity), robot,
                                    required=quantity in ("q", "tau"))
        if cols is None:
            picked[quantity] = None
            continue
        if names is not None and found != names:
            raise DataFileError(f"{path}:1: the {quantity} columns name other joints than the q columns")
        names = found if quantity == "q" else names
        picked[quantity] = data[:, cols]
    if picked["qdd"] is not None and picked["qd"] is None:
        raise DataFileError(f"{path}:1: qdd columns without qd columns; give both, or qd alone, or neither")
    t = data[:, tcol]
    if not sort:
        _check_increasing(path, t, lines, tcol, header[tcol])
    named = ", ".join(f"{k} '{v}'" for k, v in spec.items() if k != "t" and isinstance(v, str))
    note = f"read {path} ({fmt}; time column '{header[tcol]}'" + (f", {named}" if named else "") + ")"
    return Log(t=t, joint_names=None if names is None else tuple(names), source=str(path), notes=(note,), **picked)


def _spec(path, fmt, header, columns):
    spec = {}
    if fmt == "ur-rtde":
        spec = dict(RTDE)
        torque = next((p for p in RTDE_TORQUES if p.replace("*", "0") in header), None)
        if torque is None and not (columns and "tau" in columns):
            has_current = "actual_current_0" in header
            raise DataFileError(f"{path}:1: no joint torques (actual_current_as_torque_*, target_moment_*)"
                                + ("; actual_current_* are motor currents in A, not torques: record "
                                   "actual_current_as_torque (software 5.23+) or target_moment" if has_current else
                                   "; add them to the recorder's output recipe"))
        spec["tau"] = torque
    if columns:
        unknown = sorted(set(columns) - set(QUANTITIES) - {"t"})
        if unknown:
            raise ValueError(f"columns: unknown key {unknown[0]!r} (expected t, q, qd, qdd, tau)")
        spec.update(columns)
    return spec


def _time_column(path, header, name):
    candidates = [name] if name is not None else TIME_NAMES
    for candidate in candidates:
        if candidate in header:
            return header.index(candidate)
    raise DataFileError(f"{path}:1: missing column '{candidates[0]}' (time stamps in s"
                        + ("" if name is not None else "; or name it with columns={'t': NAME}, --columns t=NAME")
                        + ")")


def _check_increasing(path, t, lines, col, name):
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0])
        raise DataFileError(f"{path}:{lines[k + 1]}:{col + 1}: column '{name}': time stamp {t[k + 1]:.9g} does not "
                            f"follow {t[k]:.9g} (stamps must increase; resample=RATE / --resample RATE sorts "
                            "and resamples)")
