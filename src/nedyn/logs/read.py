"""Logs as robots write them, in one form: CSV/TSV tables, UR's RTDE recorder, ROS 2 bags -> :class:`Log`.

* Tables (:func:`nedyn.logs.tables.read_table`: delimiter detected, plain numbers only): a time column
  ``t`` (or ``time``, ``timestamp``) and per-joint columns ``q1..qn`` / ``q_<joint>`` for
  positions, ``qd``, ``qdd`` likewise, ``tau`` for torques; or any names through ``columns=``
  patterns, such as ``{"q": "actual_q_*", "tau": "target_moment_*"}``.  What ``*`` stands for
  is the joint: a number (0- or 1-based, in the robot's order) or a joint's name.
* ``format="ur-rtde"``: the space-separated file of UR's RTDE recorder (``record.py``): a
  header ``timestamp actual_q_0 .. actual_q_5 actual_qd_0 ..`` (vector fields get ``_0.._5``);
  see :mod:`nedyn.logs.rtde` for which columns are taken.
* ROS 2 bags (``.mcap``, ``.db3`` or their folder): ``sensor_msgs/msg/JointState`` on a topic,
  read with the ``rosbags`` library (:mod:`nedyn.logs.ros2`).

Torques are taken only when they are a measurement (:mod:`nedyn.logs.torques`): a model torque
(RTDE ``target_moment``, any ``target_*`` column) is refused unless ``torque_source="model"``,
and motor currents (RTDE ``actual_current``, or ``torque_source="current"`` for a bag whose
``effort`` holds currents) become torques only with ``torque_constant=``.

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
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from nedyn.checks import did_you_mean
from nedyn.errors import DataFileError
from nedyn.logs import rtde
from nedyn.logs.columns import degree_scale, table_columns
from nedyn.logs.log import QUANTITIES, Log
from nedyn.logs.tables import check_increasing, read_table
from nedyn.logs.torques import kind_of, refusal, torque_constants

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

FORMATS = ("csv", "ur-rtde", "ros2")
TIME_NAMES = ("t", "time", "timestamp")


def read_log(path: str | os.PathLike[str], robot: Robot | None = None, format: str | None = None,
             columns: Mapping[str, str | Sequence[str]] | None = None, degrees: bool = False, topic: str | None = None,
             resample: float | ArrayLike | None = None, torque_source: str | None = None,
             torque_constant: float | Sequence[float] | Mapping[str, Any] | str | None = None,
             lock: Mapping[str, float] | None = None, wrench_topic: str | None = None) -> Log:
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
        (converted to rad; prismatic joints untouched; needs ``robot``), for a log whose names
        cannot say so.  A table's columns named in degrees (``q1_deg``, ``qd1_deg_s``,
        ``qdd1_deg_s2``) are read as degrees without it (and refuse it).
    topic : str, optional
        ROS 2 bags: the ``sensor_msgs/msg/JointState`` topic (default ``/joint_states``).
    resample : float or (k,) array, optional
        Rate (Hz) of a uniform grid to interpolate onto (for jittery, uneven or unsorted
        stamps), or the stamps of a grid (another log's ``t``: those within this log's span);
        see :meth:`Log.resample`.
    torque_source : {"measured", "current", "model", "none"}, optional
        What the torques must be (:mod:`nedyn.logs.torques`); default: a measured torque, or motor
        currents when ``torque_constant`` is given.  ``"model"`` accepts the controller's model
        torque (flagged in the notes and the report); ``"none"`` reads no torques (a wrist
        force/torque sensor's log).
    torque_constant : float, sequence, dict or str, optional
        Motor currents to joint torques: N m per A at the joint (one value, one per joint, a
        {joint: value} dict, or a TOML file of such a table; see
        :func:`nedyn.logs.torques.torque_constants`).
    lock : dict, optional
        Joints of ``robot`` fixed at values (:meth:`nedyn.Robot.locked`): the log need not have them.
    wrench_topic : str, optional
        ROS 2 bags: a ``geometry_msgs/msg/WrenchStamped`` topic, interpolated onto the joint states'
        stamps as :attr:`Log.wrench` (RTDE files: ``actual_TCP_force`` is read when recorded).

    Returns
    -------
    Log

    Raises
    ------
    nedyn.DataFileError
        Naming file, line and column (tables) or message (bags); a model torque or currents
        without torque constants, saying why.
    """
    fmt = _format(path, format)
    if not isinstance(degrees, (bool, np.bool_)):
        raise ValueError(f"degrees: expected True or False, got {degrees!r}")
    if (degrees or lock) and robot is None:
        raise ValueError(f"{'degrees=True' if degrees else 'lock'}: give the robot, so that "
                         + ("only its revolute joints are converted" if degrees else "its joints can be locked"))
    if lock and robot is not None:
        robot = robot.locked(lock)
    if fmt == "ros2":
        if columns is not None:
            raise ValueError("columns: applies to tables; a ROS 2 bag's JointState names its joints")
        from nedyn.logs.ros2 import read_joint_states

        log = read_joint_states(path, topic or "/joint_states", robot, sort=resample is not None,
                                wrench_topic=wrench_topic, torques=torque_source != "none")
        kind, what = "measured", f"{path}: the JointState efforts"
    else:
        for name, value in (("topic", topic), ("wrench_topic", wrench_topic)):
            if value is not None:
                raise ValueError(f"{name}: applies to ROS 2 bags, not to a {fmt} table")
        log, kind, what = _read_table_log(path, fmt, columns, robot, resample is not None, torque_source,
                                          torque_constant is not None, degrees)
    log = _torque_source(log, kind, what, torque_source, torque_constant)
    if lock:
        log = replace(log, notes=log.notes + ("read for the model with joints locked: "
                                              + ", ".join(f"{k} = {float(v):g}" for k, v in lock.items()),))
    if degrees:
        log = _degrees(log, robot)
    if resample is not None:
        log = log.resample(rate=resample) if np.ndim(resample) == 0 else log.resample(t=resample)
    return log


def _torque_source(log, kind, what, source, constants):
    """The log's torques checked against the declared source (model torques refused, currents converted)."""
    if source == "none" or log.tau is None:
        return replace(log, tau=None, torque_source="none")
    why = refusal(what, kind, source, constants is not None)
    if why:
        raise DataFileError(why)
    if kind != "current" and source != "current":
        if constants is not None:
            raise ValueError(f"torque_constant: applies to motor currents (torque_source='current'); {what} are "
                             f"{kind} torques")
        note = (f"torques: {what.split(': ', 1)[-1]} -- the controller's MODEL torque (torque_source='model'): it "
                "holds the payload configured on the controller" if "model" in (kind, source) else None)
        return replace(log, torque_source=source or kind, notes=log.notes + ((note,) if note else ()))
    names = log.joint_names or tuple(str(j + 1) for j in range(log.n))
    k = torque_constants(constants, names)
    note = (f"torques: {what.split(': ', 1)[-1]} (motor currents, A) x torque constants "
            + ", ".join(f"{x:.4g}" for x in k) + " N m/A (the drives' friction is in them)")
    return replace(log, tau=log.tau * k, torque_source="current", notes=log.notes + (note,))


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
    revolute = np.array([b.joint_type == "revolute" for b in robot.joints])     # the columns are the coordinates
    scale = np.where(revolute, np.pi / 180.0, 1.0)
    changed = {k: getattr(log, k) * scale for k in ("q", "qd", "qdd") if getattr(log, k) is not None}
    which = ", ".join(j for j, r in zip(robot.joint_names, revolute, strict=True) if r)
    return replace(log, notes=log.notes + (f"revolute joints ({which}) converted from degrees",), **changed)


# --- tables ------------------------------------------------------------------------------------
def _read_table_log(path, fmt, columns, robot, sort, source, has_constants, degrees_too=False):
    """(Log, the torque columns' kind, how to name them) of a table or RTDE file."""
    header, data, lines = read_table(path)
    spec = _spec(path, fmt, header, columns, source, has_constants)
    tcol = _time_column(path, header, spec.get("t"))
    picked, names, tau_name = {}, None, None
    for quantity in QUANTITIES:
        if quantity == "tau" and source == "none" and not (columns and "tau" in columns):
            picked["tau"] = None
            continue
        cols, found = table_columns(path, header, quantity, spec.get(quantity), robot,
                                    required=quantity in ("q", "tau"))
        if cols is None:
            picked[quantity] = None
            continue
        if names is not None and found != names:
            raise DataFileError(f"{path}:1: the {quantity} columns name other joints than the q columns")
        names = found if quantity == "q" else names
        scale = degree_scale(path, header, quantity, cols, robot)     # q1_deg: a column in degrees says so
        if degrees_too and (scale != 1).any():
            raise ValueError(f"degrees=True: {path}'s {quantity} columns are named in degrees already "
                             f"('{header[cols[int(np.argmax(scale != 1))]]}'); leave degrees out")
        picked[quantity] = data[:, cols] * scale
        tau_name = header[cols[0]] if quantity == "tau" else tau_name
    if picked["qdd"] is not None and picked["qd"] is None:
        raise DataFileError(f"{path}:1: qdd columns without qd columns; give both, or qd alone, or neither")
    t = data[:, tcol]
    if not sort:
        check_increasing(path, t, lines, tcol, header[tcol], "; resample=RATE / --resample RATE sorts and resamples")
    named = ", ".join(f"{k} '{v}'" for k, v in spec.items() if k != "t" and isinstance(v, str))
    note = f"read {path} ({fmt}; time column '{header[tcol]}'" + (f", {named}" if named else "") + ")"
    wrench = None
    if fmt == "ur-rtde" and rtde.WRENCH.replace("*", "0") in header:
        wrench = data[:, [header.index(rtde.WRENCH.replace("*", str(k))) for k in range(6)]]
    log = Log(t=t, joint_names=None if names is None else tuple(names), source=str(path), notes=(note,),
              wrench=wrench, wrench_axes="world", wrench_frame="TCP" if wrench is not None else None, **picked)
    pattern = spec.get("tau")
    return log, kind_of(tau_name or ""), f"{path}: {pattern if isinstance(pattern, str) else tau_name}"


def _spec(path, fmt, header, columns, source, has_constants):
    spec: dict[str, Any] = {}
    if fmt == "ur-rtde":
        spec = dict(rtde.COLUMNS)
        if not (columns and "tau" in columns):
            spec["tau"] = rtde.torque_pattern(path, header, source, has_constants)[0]
    if columns:
        unknown = sorted(set(columns) - set(QUANTITIES) - {"t"})
        if unknown:
            known = ("t", *QUANTITIES)
            raise ValueError(f"columns: unknown key {unknown[0]!r} ({did_you_mean(unknown[0], known)}"
                             f"expected {', '.join(known)})")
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
