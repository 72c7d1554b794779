"""``nedyn loads``: joint torques and reaction forces along a trajectory from a CSV file."""

from __future__ import annotations

import numpy as np

from nedyn.cli.common import DEGREES_HELP, PAYLOAD_HELP, ROBOT_HELP, check_file_target, read_motion, robot_from_args
from nedyn.io import check_writable, write_csv


def load_columns(robot):
    """Output column names: tau<i>, then f<i>_x.. and n<i>_x.. for every joint i (1-based)."""
    names = [f"tau{i}" for i in range(1, robot.n + 1)]
    for i in range(1, robot.n + 1):
        names += [f"f{i}_{c}" for c in "xyz"] + [f"n{i}_{c}" for c in "xyz"]
    return names


def loads_table(robot, loads):
    """(samples, n + 6 n) array matching :func:`load_columns`."""
    wrench = loads.wrench.reshape(loads.tau.shape[0], -1)
    return np.hstack([loads.tau, wrench])


def register(sub):
    p = sub.add_parser(
        "loads", help="joint torques and joint reaction forces along a trajectory",
        description="Read a trajectory CSV (header t,q1..qn[,qd1..qdn,qdd1..qddn], or q_<joint> style names; rad, "
                    "rad/s, rad/s^2 or m for prismatic joints, or degrees where the name says so: q1_deg, "
                    "qd1_deg_s, qdd1_deg_s2; qd and qdd estimated from q by a Savitzky-Golay "
                    "filter when absent) and write q, qd, qdd, the joint torques and the reaction force and "
                    "moment at every joint, per sample.")
    p.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)
    p.add_argument("--payload", action="append", default=[], metavar="SPEC",
                   help=PAYLOAD_HELP + "; repeat for several")
    p.add_argument("--joint-dynamics", choices=("on", "off"), default="on",
                   help="on: the model's joint friction and armature in tau, as loaded (default); off: none")
    p.add_argument("--trajectory", required=True, metavar="FILE.csv", help="input trajectory")
    p.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV (use '-' for standard output)")
    p.add_argument("--axes", choices=("world", "local"), default="world",
                   help="axes of the reaction loads: base coordinates or each joint's frame (default: world)")
    p.add_argument("--degrees", action="store_true", help=DEGREES_HELP)
    p.add_argument("--plot", metavar="FILE.png", help="also draw each joint's torque split (inertial, centripetal, "
                   "Coriolis, gravity, friction) against time; needs a t column")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.set_defaults(func=run)


def run(args):
    from nedyn.dynamics.loads import joint_loads

    robot = robot_from_args(args)
    if args.joint_dynamics == "off":
        robot = robot.with_joint_params(viscous=0.0, coulomb=0.0, armature=0.0)
    targets = [(path, what) for path, what in ((args.out, "--out"), (args.plot, "--plot")) if path and path != "-"]
    for path, what in targets:
        check_file_target(path, what)
    check_writable([path for path, _ in targets], args.force)
    if args.degrees:           # it once read the file in degrees: say what it does now (issue 16, item 41)
        import sys

        print(f"nedyn: note: --degrees does not change how {args.trajectory} is read: its columns are read by "
              "their names (q1 in rad, q1_deg in degrees)", file=sys.stderr)
    t, q, qd, qdd = read_motion(args.trajectory, robot)
    loads = joint_loads(robot, q, qd, qdd, axes=args.axes)
    columns = [f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, robot.n + 1)] + load_columns(robot)
    table = np.hstack([q, qd, qdd, loads_table(robot, loads)])
    if t is not None:
        columns = ["t"] + columns
        table = np.hstack([t[:, None], table])
    if args.plot:
        _plot(args, robot, t, q, qd, qdd)
    if args.out == "-":
        import sys

        from nedyn.io import csv_text

        sys.stdout.write(csv_text(columns, table))
    else:
        write_csv(args.out, columns, table, force=args.force)
        print(f"wrote {args.out}: {table.shape[0]} samples, {robot.n} joints ({args.axes} axes)")
    if args.plot:
        import sys

        print(f"wrote {args.plot}: the torque split of every joint", file=sys.stderr if args.out == "-" else sys.stdout)


def _plot(args, robot, t, q, qd, qdd):
    from nedyn.cli.common import CLIError
    from nedyn.dynamics.split import torque_terms
    from nedyn.io import save_figure
    from nedyn.plotting.split import plot_torque_split

    if t is None:
        raise CLIError(f"--plot: {args.trajectory} has no 't' column to plot against")
    fig = plot_torque_split(robot, t, torque_terms(robot, q, qd, qdd), f"{robot.name}: joint torque split")
    save_figure(fig, args.plot, force=args.force, dpi=110)
