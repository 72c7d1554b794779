"""Writing UR RTDE recorder files in tests, as UR's record.py writes them with its default recipe.

The recipe is that of examples/record_configuration.xml in UR's RTDE_Python_Client_Library (the
fields the recorder takes when not given another): 118 columns, vector fields as name_0..name_5,
space separated, one header row, CRLF line ends (Python's csv.writer, which record.py uses).
"""

import numpy as np

# (field, size) of the default recipe, in its order
DEFAULT_RECIPE = (("timestamp", 1), ("target_q", 6), ("target_qd", 6), ("target_qdd", 6), ("target_current", 6),
                  ("target_moment", 6), ("actual_q", 6), ("actual_qd", 6), ("actual_current", 6),
                  ("joint_control_output", 6), ("actual_TCP_pose", 6), ("actual_TCP_speed", 6),
                  ("actual_TCP_force", 6), ("target_TCP_pose", 6), ("target_TCP_speed", 6),
                  ("actual_digital_input_bits", 1), ("joint_temperatures", 6), ("actual_execution_time", 1),
                  ("robot_mode", 1), ("joint_mode", 6), ("safety_mode", 1), ("actual_tool_accelerometer", 3),
                  ("speed_scaling", 1), ("target_speed_fraction", 1), ("actual_momentum", 1),
                  ("actual_main_voltage", 1), ("actual_robot_voltage", 1), ("actual_robot_current", 1),
                  ("actual_joint_voltage", 6), ("actual_digital_output_bits", 1), ("runtime_state", 1))
# what an idle controller reports in the fields a test does not set
TYPICAL = {"joint_temperatures": 31.5, "actual_execution_time": 0.5, "robot_mode": 7, "joint_mode": 253,
           "safety_mode": 1, "speed_scaling": 1, "target_speed_fraction": 1, "actual_main_voltage": 48.1,
           "actual_robot_voltage": 47.9, "actual_robot_current": 1.2, "actual_joint_voltage": 47.5,
           "runtime_state": 2, "actual_tool_accelerometer": 0.0}


def header(extra=()):
    """The column names of the default recipe (and of ``extra`` fields of 6 appended, as a custom recipe would)."""
    names = []
    for field, size in tuple(DEFAULT_RECIPE) + tuple((e, 6) for e in extra):
        names += [field] if size == 1 else [f"{field}_{k}" for k in range(size)]
    return names


def write_rtde(path, values, extra=()):
    """An RTDE recording at ``path``: ``values`` maps fields (``timestamp``, ``actual_q``, ...) to arrays (N,) or
    (N, size); other fields get an idle controller's values.  Numbers as Python's str() writes them."""
    names = header(extra)
    n = len(values["timestamp"])
    columns = []
    for field, size in tuple(DEFAULT_RECIPE) + tuple((e, 6) for e in extra):
        v = values.get(field, TYPICAL.get(field, 0.0))
        columns.append(np.broadcast_to(np.asarray(v, dtype=float).reshape(n, -1) if np.ndim(v) else v, (n, size)))
    data = np.hstack(columns)
    ints = {i for i, name in enumerate(names) if name.split("_")[0] in ("robot", "joint", "safety", "runtime")
            and "temperatures" not in name and "voltage" not in name} | {names.index("actual_digital_input_bits"),
                                                                         names.index("actual_digital_output_bits")}
    lines = [" ".join(names)]
    for row in data:
        lines.append(" ".join(str(int(x)) if i in ints else str(float(x)) for i, x in enumerate(row)))
    with open(path, "w", newline="") as fh:
        fh.write("\r\n".join(lines) + "\r\n")
    return str(path)
