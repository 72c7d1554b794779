"""Writing ROS 2 bags of sensor_msgs/msg/JointState in tests, with the rosbags library."""

import numpy as np
import pytest


def write_joint_states(path, stamps_ns, names, position, velocity=None, effort=None, storage="mcap",
                       topic="/joint_states", extra=None, recorded_ns=None, wrench=None):
    """A bag folder at ``path`` with one JointState per header stamp; ``names`` may differ per message (list of lists).

    ``recorded_ns``: the times the bag records the messages at (default the header stamps).

    ``extra``: (name, value) of a joint appended to every message (a gripper's finger).

    ``wrench``: (topic, frame_id, stamps_ns, values (M, 6)) of geometry_msgs/msg/WrenchStamped messages (a wrist
    force/torque sensor's force then moment) written to the same bag.
    """
    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    JointState = store.types["sensor_msgs/msg/JointState"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection(topic, JointState.__msgtype__, typestore=store)
        for k, stamp in enumerate(stamps_ns):
            msg_names = list(names[k])
            pos, vel, eff = (list(np.asarray(x[k], dtype=float)) if x is not None else []
                             for x in (position, velocity, effort))
            if extra is not None:
                msg_names.append(extra[0])
                pos.append(extra[1]), vel.append(0.0) if vel else None, eff.append(0.0) if eff else None
            stamp_msg = Time(sec=int(stamp // 1_000_000_000), nanosec=int(stamp % 1_000_000_000))
            msg = JointState(header=Header(stamp=stamp_msg, frame_id=""),
                             name=msg_names, position=np.array(pos), velocity=np.array(vel), effort=np.array(eff))
            writer.write(conn, int(stamp if recorded_ns is None else recorded_ns[k]),
                         store.serialize_cdr(msg, JointState.__msgtype__))
        if wrench is not None:
            _write_wrenches(writer, store, *wrench)
    return path


def _write_wrenches(writer, store, topic, frame_id, stamps_ns, values):
    names = ("geometry_msgs/msg/WrenchStamped", "geometry_msgs/msg/Wrench", "geometry_msgs/msg/Vector3",
             "std_msgs/msg/Header", "builtin_interfaces/msg/Time")
    WrenchStamped, Wrench, Vector3, Header, Time = (store.types[n] for n in names)
    conn = writer.add_connection(topic, WrenchStamped.__msgtype__, typestore=store)
    for stamp, (fx, fy, fz, nx, ny, nz) in zip(stamps_ns, np.asarray(values, dtype=float), strict=True):
        header = Header(stamp=Time(sec=int(stamp // 1_000_000_000), nanosec=int(stamp % 1_000_000_000)),
                        frame_id=frame_id)
        msg = WrenchStamped(header=header, wrench=Wrench(force=Vector3(x=fx, y=fy, z=fz),
                                                         torque=Vector3(x=nx, y=ny, z=nz)))
        writer.write(conn, int(stamp), store.serialize_cdr(msg, WrenchStamped.__msgtype__))
