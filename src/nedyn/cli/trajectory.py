"""``nedyn trajectory``: a joint motion written as a CSV file that the other commands read.

A quintic motion is a cycle of rest-to-rest moves through the way points (``--via``, then ``--to``),
each taking its own time (``Q@T``: arrive at T s; ``Q@+D``: a move of D s) or an equal share of
``--duration``, with ``--dwell`` seconds at each stop; ``--cycle FILE.csv`` lists the points, move times
and dwells instead.  A spline passes through the way points without stopping.
"""

from __future__ import annotations

import numpy as np

from nedyn.cli.common import (
    DEGREES_HELP,
    PAYLOAD_HELP,
    ROBOT_HELP,
    CLIError,
    angle_scale,
    check_file_target,
    parse_vector,
    robot_from_args,
)

CYCLE_HELP = ("a cycle file (CSV): a header q1..qn (or q_<joint>), move, dwell; one row per point: the start (move "
              "0), then each point with the move's time to it (s) and the stop there (s); --degrees applies")


def register(sub):
    p = sub.add_parser(
        "trajectory", help="write a joint trajectory (moves and dwells, or a spline) as a CSV file",
        description="A motion from --from (default: zero) through --via points to --to, sampled at --rate: "
                    "rest-to-rest quintic moves (minimum jerk) with --dwell seconds at each stop, each move taking "
                    "its own time (Q@T: arrive at T s; Q@+D: a move of D s) or an equal share of --duration; or a "
                    "cycle file (--cycle); or a cubic spline through the points (--kind spline, clamped: at rest "
                    "at both ends). Writes t, q1..qn, qd1..qdn, qdd1..qddn (rad, rad/s, rad/s^2; m for prismatic "
                    "joints) and tau1..taun, the inverse dynamics of ROBOT along it (N m, N): the file nedyn loads, "
                    "nedyn size --trajectory, nedyn simulate --torque and nedyn calibrate --log read.")
    p.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)
    p.add_argument("--to", nargs="+", default=None, metavar="Q", help="goal joint positions, e.g. 1.0,-0.5[@T|@+D]")
    p.add_argument("--from", dest="q_start", nargs="+", default=None, metavar="Q",
                   help="start joint positions (default: zero)")
    p.add_argument("--via", action="append", default=[], metavar="Q",
                   help="a way point (comma separated)[@T arrival time or @+D move time, s]; repeat for several")
    p.add_argument("--duration", type=float, default=None, metavar="SECONDS",
                   help="the time of the moves without their own, shared equally")
    p.add_argument("--dwell", type=float, default=0.0, metavar="SECONDS",
                   help="stop at each way point and at the goal (s, default 0; --kind quintic)")
    p.add_argument("--cycle", default=None, metavar="FILE.csv", help=CYCLE_HELP)
    p.add_argument("--kind", choices=("quintic", "spline"), default="quintic")
    p.add_argument("--rate", type=float, default=100.0, metavar="HZ", help="samples per second (default 100)")
    p.add_argument("--payload", action="append", default=[], metavar="SPEC",
                   help=PAYLOAD_HELP + "; included in tau; repeat for several")
    p.add_argument("--degrees", action="store_true", help=DEGREES_HELP)
    p.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.set_defaults(func=run)


def _point(tokens, what, n, scale):
    """``Q[@T|@+D]`` -> (positions (n,), ("at", T) or ("move", D) or None)."""
    text = " ".join(tokens if isinstance(tokens, (list, tuple)) else [tokens])
    position, sep, when = text.partition("@")
    timing = None
    if sep:
        try:
            value = float(when.strip().lstrip("+"))
        except ValueError:
            raise CLIError(f"{what} {text}: after @ a time in s (@T: arrive at T; @+D: a move of D)") from None
        if not (np.isfinite(value) and value > 0):
            raise CLIError(f"{what} {text}: the time after @ must be positive and finite")
        timing = ("move" if when.strip().startswith("+") else "at", value)
    return parse_vector(position, what, n) * scale, timing


def _moves(timings, duration, dwell):
    """Each move's duration (s) from its own time or an equal share of ``duration``."""
    share = None if duration is None else duration / len(timings)
    if duration is not None and not (np.isfinite(duration) and duration > 0):
        raise CLIError(f"--duration: expected a positive number of seconds, got {duration}")
    moves, clock = [], 0.0
    for k, timing in enumerate(timings):
        if timing is None:
            if share is None:
                raise CLIError("--duration: needed for the moves without their own time (or give Q@T or Q@+D)")
            move = share
        elif timing[0] == "move":
            move = timing[1]
        else:
            move = timing[1] - clock
            if move <= 0:
                raise CLIError(f"way point {k + 1}: arrival at {timing[1]:g} s is not after the move starts "
                               f"({clock:g} s, dwells included)")
        moves.append(move)
        clock += move + dwell
    return np.array(moves)


def _from_file(args, robot, scale):
    """(waypoints, moves, dwells, first dwell) of a ``--cycle`` file."""
    from nedyn.logs.columns import joint_columns
    from nedyn.logs.tables import read_csv

    header, data = read_csv(args.cycle)
    (q,) = joint_columns(args.cycle, header, data, robot, ("q",))
    for name in ("move", "dwell"):
        if name not in header:
            raise CLIError(f"{args.cycle}:1: missing column {name!r} (s)")
    move, dwell = data[:, header.index("move")], data[:, header.index("dwell")]
    if q.shape[0] < 2 or move[0] != 0 or np.any(move[1:] <= 0) or np.any(dwell < 0):
        raise CLIError(f"{args.cycle}: expected a start row with move 0, then rows with positive moves (s); "
                       "dwells zero or more")
    return q * scale, move[1:], dwell[1:], float(dwell[0])


def _motion(args, robot):
    from nedyn.simulation import cycle, spline

    scale = angle_scale(robot, args.degrees)
    if not (np.isfinite(args.dwell) and args.dwell >= 0):
        raise CLIError(f"--dwell: expected zero or more seconds, got {args.dwell}")
    if args.cycle is not None:
        if args.to or args.via or args.q_start or args.duration is not None or args.kind == "spline":
            raise CLIError("--cycle: the file gives the points and times; leave out --to, --via, --from, "
                           "--duration and --kind spline")
        return cycle(*_from_file(args, robot, scale))
    if args.to is None:
        raise CLIError("--to: required (or --cycle FILE.csv)")
    start = parse_vector(args.q_start, "--from", robot.n) * scale if args.q_start else np.zeros(robot.n)
    points = [_point(v, "--via", robot.n, scale) for v in args.via] + [_point(args.to, "--to", robot.n, scale)]
    if args.kind == "spline" and args.dwell > 0:
        raise CLIError("--dwell: a spline does not stop at its way points; use --kind quintic")
    moves = _moves([timing for _, timing in points], args.duration, args.dwell if args.kind == "quintic" else 0.0)
    waypoints = np.array([start] + [p for p, _ in points])
    if args.kind == "quintic":
        return cycle(waypoints, moves, args.dwell)
    return spline(np.concatenate([[0.0], np.cumsum(moves)]), waypoints)


def run(args):
    from nedyn.dynamics.inverse import inverse_dynamics
    from nedyn.io import check_writable, write_csv

    robot = robot_from_args(args)
    traj = _motion(args, robot)
    check_file_target(args.out)
    check_writable([args.out], args.force)
    if not (np.isfinite(args.rate) and args.rate > 0):
        raise CLIError(f"--rate: expected a positive number of samples per second, got {args.rate}")
    count = int(np.floor(traj.duration * args.rate + 1e-9)) + 1
    if count < 2 or count > 10_000_000:
        raise CLIError(f"--rate: {count} samples over {traj.duration:g} s; expected 2 to 10,000,000")
    t = np.linspace(0.0, (count - 1) / args.rate, count)
    q, qd, qdd = traj(t)
    tau = inverse_dynamics(robot, q, qd, qdd)
    n = robot.n
    header = ["t"] + [f"{p}{i}" for p in ("q", "qd", "qdd", "tau") for i in range(1, n + 1)]
    write_csv(args.out, header, np.column_stack([t, q, qd, qdd, tau]), force=args.force)
    units = ["N m" if b.joint_type == "revolute" else "N" for b in robot.bodies]
    peak = np.max(np.abs(tau), axis=0)
    kind = "cycle file" if args.cycle else args.kind
    print(f"wrote {args.out}: {count} samples over {t[-1]:g} s, {kind}, {robot.name}"
          + (f" with payload {'; '.join(args.payload)}" if args.payload else ""))
    print("  peak |tau|: " + ", ".join(f"{name} {v:.4g} {u}"
                                       for name, v, u in zip(robot.joint_names, peak, units, strict=True)))
    outside = [name for name, lo, hi, a, b in zip(robot.joint_names, robot.lower, robot.upper, q.min(0), q.max(0),
                                                  strict=True)
               if a < lo or b > hi]
    if outside:
        print(f"  warning: the motion leaves the joint limits of {', '.join(outside)}")
    return 0
