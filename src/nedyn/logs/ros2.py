"""ROS 2 bags: ``sensor_msgs/msg/JointState`` messages of a topic -> :class:`nedyn.Log`.

Read with the ``rosbags`` library (pure Python, no ROS installation; ``pip install 'nedyn[ros]'``),
``.mcap`` and ``.db3`` storage, a bag folder (with ``metadata.yaml``) or one storage file.

* Time: each message's ``header.stamp`` (when the state was measured); a message stamped zero
  (publishers that leave the header empty) falls back to the time the bag recorded it.
  ``Log.t`` counts seconds from the first message.
* Joints: matched by ``name`` in every message, whatever their order there; with a robot its
  joints are taken and other joints (a gripper's) are left out; messages lacking one of the
  wanted joints (a gripper's own state on the same topic) are skipped and counted.
* ``position``, ``velocity``, ``effort`` -> q, qd, tau; ``velocity`` is used only when every
  message carries it; a log without ``effort`` has no torques and is refused.  ``effort`` is taken
  as a measured torque; UR's drivers publish motor currents there (``torque_source="current"``).
* ``geometry_msgs/msg/WrenchStamped`` on ``wrench_topic`` (or the bag's only such topic): a wrist
  force/torque sensor, its ``force`` and ``torque`` interpolated onto the joint states' stamps.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from nedyn.errors import DataFileError
from nedyn.logs.columns import name_order
from nedyn.logs.log import Log

JOINT_STATE = "sensor_msgs/msg/JointState"
WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"


def _open(path):
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise DataFileError(f"{path}: reading ROS 2 bags needs the rosbags package "
                            "(pip install 'nedyn[ros]')") from None
    bag = Path(path)
    if bag.is_file() and (bag.parent / "metadata.yaml").exists():
        bag = bag.parent            # one storage file of a bag folder: read the folder (its metadata)
    if not bag.exists():
        raise DataFileError(f"{path}: no such file or folder")
    store = get_typestore(getattr(Stores, "LATEST", Stores.ROS2_HUMBLE))
    return AnyReader([bag], default_typestore=store)


def _stamp(msg, recorded):
    stamp = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
    return stamp if stamp > 0 else int(recorded)


def _connections(path, reader, topic, msgtype):
    conns = [c for c in reader.connections if c.topic == topic]
    if not conns:
        topics = ", ".join(sorted(f"{c.topic} ({c.msgtype})" for c in reader.connections)) or "none"
        raise DataFileError(f"{path}: no topic {topic!r} in the bag (topics: {topics})")
    wrong = [c.msgtype for c in conns if c.msgtype != msgtype]
    if wrong:
        raise DataFileError(f"{path}: topic {topic!r} carries {wrong[0]}, not {msgtype}")
    return conns


def _messages(path, topic, wrench_topic=None):
    """(stamps ns, [names], [position], [velocity], [effort]) of every JointState on ``topic``, and the
    wrench topic's (stamps ns, (M, 6) force and moment, frame id, topic) or None (see :func:`read_joint_states`)."""
    stamps, names, pos, vel, eff, wrench = [], [], [], [], [], None
    try:
        with _open(path) as reader:
            conns = _connections(path, reader, topic, JOINT_STATE)
            if wrench_topic is None:        # the bag's only WrenchStamped topic, when it has one
                found = sorted({c.topic for c in reader.connections if c.msgtype == WRENCH_STAMPED})
                wrench_topic = found[0] if len(found) == 1 else None
            wconns = _connections(path, reader, wrench_topic, WRENCH_STAMPED) if wrench_topic else []
            w_stamps, w_values, frame = [], [], None
            for conn, recorded, raw in reader.messages(connections=conns + wconns):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.msgtype == WRENCH_STAMPED:
                    w_stamps.append(_stamp(msg, recorded))
                    f, m = msg.wrench.force, msg.wrench.torque
                    w_values.append([f.x, f.y, f.z, m.x, m.y, m.z])
                    frame = frame or str(msg.header.frame_id) or None
                    continue
                stamps.append(_stamp(msg, recorded))
                names.append(list(msg.name))
                pos.append(np.asarray(msg.position, dtype=float))
                vel.append(np.asarray(msg.velocity, dtype=float))
                eff.append(np.asarray(msg.effort, dtype=float))
            if wconns:
                if not w_stamps:
                    raise DataFileError(f"{path}: topic {wrench_topic!r} has no messages")
                wrench = (np.array(w_stamps, dtype=np.int64), np.array(w_values, dtype=float), frame, wrench_topic)
    except DataFileError:
        raise
    except Exception as exc:        # rosbags' own errors: a damaged or foreign file
        raise DataFileError(f"{path}: cannot read as a ROS 2 bag ({type(exc).__name__}: {exc})") from None
    if not stamps:
        raise DataFileError(f"{path}: topic {topic!r} has no messages")
    return np.array(stamps, dtype=np.int64), names, pos, vel, eff, wrench


def _wrench_on(path, wrench, t_ns):
    """The wrench interpolated linearly onto the joint states' stamps, and the mask of stamps it covers."""
    w_ns, values, _, topic = wrench
    order = np.argsort(w_ns, kind="stable")
    w_ns, values = w_ns[order], values[order]
    inside = (t_ns >= w_ns[0]) & (t_ns <= w_ns[-1])
    if inside.sum() < 2:
        raise DataFileError(f"{path}: the {topic} wrenches do not cover the joint states' stamps")
    rel = (t_ns - w_ns[0]) * 1e-9
    grid = (w_ns - w_ns[0]) * 1e-9
    return np.column_stack([np.interp(rel, grid, values[:, k]) for k in range(6)]), inside


def _check_lengths(path, topic, k, names, arrays):
    for field, values in arrays.items():
        if values.size not in ((0, len(names)) if field != "position" else (len(names),)):
            raise DataFileError(f"{path}: {topic} message {k}: {values.size} {field} values for "
                                f"{len(names)} joint names")


def _rows(path, topic, names, pos, vel, eff, wanted, robot):
    """[(message index, [the wanted joints' indices in it])] of the messages holding every wanted joint, and
    how many were skipped; DataFileError naming the missing joint when none holds them all."""
    rows, skipped = [], 0
    for k, msg_names in enumerate(names):
        _check_lengths(path, topic, k, msg_names, dict(position=pos[k], velocity=vel[k], effort=eff[k]))
        if not set(wanted) <= set(msg_names):
            skipped += 1
            continue
        rows.append((k, [msg_names.index(j) for j in wanted]))
    if not rows:
        name_order(names[0], robot, f"{path}: {topic} message 0", extra_ok=True)     # names the missing joint
        raise DataFileError(f"{path}: no {topic} message has all of robot '{robot.name}''s joints")
    return rows, skipped


def read_joint_states(path, topic="/joint_states", robot=None, sort=False, wrench_topic=None, torques=True):
    """A :class:`nedyn.Log` of the JointState messages on ``topic`` (see the module docstring).

    ``sort=True`` leaves stamps out of order for :meth:`Log.resample` to sort; otherwise a
    stamp that does not follow its predecessor is an error naming the message.  ``torques=False``
    reads no efforts.  ``wrench_topic`` (default: the bag's only ``geometry_msgs/msg/WrenchStamped``
    topic, if it has one): a wrist sensor's wrenches, interpolated linearly onto the joint states'
    stamps (those outside the wrenches' span dropped) as ``Log.wrench``, in the sensor's axes.
    """
    stamps, names, pos, vel, eff, wrench = _messages(path, topic, wrench_topic)
    wanted = list(robot.joint_names) if robot is not None else names[0]
    rows, skipped = _rows(path, topic, names, pos, vel, eff, wanted, robot)
    keep = np.array([k for k, _ in rows])
    q = np.array([pos[k][idx] for k, idx in rows])
    tau = np.array([eff[k][idx] if eff[k].size else np.full(len(idx), np.nan) for k, idx in rows]) if torques else None
    if tau is not None and np.isnan(tau).any():
        k = int(keep[np.argwhere(np.isnan(tau))[0][0]])
        raise DataFileError(f"{path}: {topic} message {k} has no effort values (joint torques are needed)")
    qd = np.array([vel[k][idx] for k, idx in rows]) if all(vel[k].size for k, _ in rows) else None
    t_ns = stamps[keep]
    bad = np.flatnonzero(np.diff(t_ns) <= 0)
    if bad.size and not sort:
        k = int(keep[bad[0] + 1])
        raise DataFileError(f"{path}: {topic} message {k}: stamp {t_ns[bad[0] + 1] * 1e-9:.9f} s does not follow "
                            f"{t_ns[bad[0]] * 1e-9:.9f} s (stamps must increase; resample=RATE / --resample RATE "
                            "sorts and resamples)")
    for name, x in (("position", q), ("velocity", qd), ("effort", tau)):
        if x is not None and not np.all(np.isfinite(x)):
            i, j = np.argwhere(~np.isfinite(x))[0]
            raise DataFileError(f"{path}: {topic} message {int(keep[i])}: {name} of joint '{wanted[j]}' is not finite")
    t0 = int(t_ns.min())
    extra = sorted(set(names[rows[0][0]]) - set(wanted))
    note = (f"read {os.fspath(path)} (ROS 2 bag, {topic}: {len(rows)} JointState messages"
            + (f", {skipped} without all the joints skipped" if skipped else "")
            + (f", joints left out: {', '.join(extra)}" if extra else "")
            + f"; t from the first stamp, {t0 * 1e-9:.9f} s"
            + ("" if qd is not None else "; no velocities") + ")")
    log = Log(t=(t_ns - t0) * 1e-9, q=q, qd=qd, tau=tau, joint_names=tuple(wanted), source=os.fspath(path),
              notes=(note,))
    return log if wrench is None else _with_wrench(path, log, wrench, t_ns)


def _with_wrench(path, log, wrench, t_ns):
    values, inside = _wrench_on(path, wrench, t_ns)
    log = replace(log.take(inside), wrench=values[inside], wrench_axes="sensor", wrench_frame=wrench[2])
    note = (f"wrench from {wrench[3]} ({wrench[1].shape[0]} WrenchStamped messages, frame_id "
            f"'{wrench[2] or ''}'), interpolated linearly onto the joint states' stamps"
            + (f"; {int((~inside).sum())} joint states outside its span dropped" if not inside.all() else ""))
    return replace(log, notes=log.notes + (note,))
