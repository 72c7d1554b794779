"""``nedyn simulate`` (the arm moving under gravity and given torques) and ``nedyn control`` (tracking a motion).

Both write a CSV of the run, figures and an animation into ``--out``; they check every
output path before computing anything and overwrite only with ``--force``.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from nedyn import checks
from nedyn.cli.common import (
    DEGREES_HELP,
    PAYLOAD_HELP,
    ROBOT_HELP,
    CLIError,
    angle_scale,
    check_folder,
    option,
    parse_vector,
    payload_arguments,
    robot_from_args,
)
from nedyn.cli.staging import staged
from nedyn.io import check_writable, save_figure
from nedyn.logs.columns import joint_columns
from nedyn.logs.tables import check_increasing, read_table
from nedyn.model.specs import load_robot, parse_payload


def _save(fig, path, force):
    """Write a figure whole (nedyn.io.save_figure) and free it: a command draws several."""
    import matplotlib.pyplot as plt

    try:
        save_figure(fig, path, force)
    finally:
        plt.close(fig)


def _outputs(out_dir, names, force, animation):
    check_folder(out_dir)
    paths = {name: os.path.join(out_dir, name) for name in names if animation or not name.endswith(".gif")}
    check_writable(list(paths.values()), force)
    return paths


def _common(p, duration_help):
    p.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)
    p.add_argument("--duration", type=float, required=True, metavar="SECONDS", help=duration_help)
    p.add_argument("--degrees", action="store_true", help=DEGREES_HELP)
    p.add_argument("--dt", type=float, default=None, metavar="SECONDS",
                   help="fixed-step mode: controller sampling period, torque held in between (default: adaptive)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--force", action="store_true", help="overwrite existing files in DIR")
    p.add_argument("--no-animation", action="store_true", help="skip the GIF animation (the slowest output)")


def register(sub):
    p = sub.add_parser("simulate", help="simulate the arm under gravity and optional joint torques",
                       description="Integrate the forward dynamics from q0, qd0: passively under gravity, or with "
                                   "joint torques from a CSV file (columns t, tau1..taun). Writes simulation.csv, "
                                   "motion.png, torques.png (energy.png for a passive run, whose torques are "
                                   "zero) and animation.gif into --out.")
    _common(p, "length of the run (s)")
    p.add_argument("--q0", nargs="+", required=True, metavar="Q",
                   help="initial joint positions, e.g. 0.5,0 (rad, m; degrees with --degrees)")
    p.add_argument("--qd0", nargs="+", default=None, metavar="QD",
                   help="initial joint velocities (rad/s, m/s; deg/s with --degrees; default: rest)")
    p.add_argument("--torque", metavar="FILE.csv", help="joint torques over time (t, tau1..taun), interpolated; "
                   "outside the file's time span its end values are held (with a warning)")
    p.add_argument("--payload", default=None, metavar="SPEC", help=PAYLOAD_HELP)
    p.set_defaults(func=run_simulate)

    p = sub.add_parser("control", help="track a motion to a goal with a model-based controller",
                       description="Move from --from (default: zero) to --to along a quintic with computed-torque "
                                   "(or PD + gravity) control. --payload adds a load to the simulated arm; "
                                   "--model-payload adds one to the controller's model. Writes control.csv, "
                                   "tracking.png, torques.png and animation.gif into --out and prints the peak "
                                   "tracking error. The run lasts --duration (the motion) plus --hold.")
    _common(p, "length of the motion from --from to --to (s)")
    p.add_argument("--to", nargs="+", required=True, metavar="Q_GOAL",
                   help="goal joint positions, e.g. 1.0,-0.5 (rad, m; degrees with --degrees)")
    p.add_argument("--from", dest="q_start", nargs="+", default=None, metavar="Q_START",
                   help="start joint positions (default: zero)")
    p.add_argument("--hold", type=float, default=0.0, metavar="SECONDS",
                   help="time simulated after the motion, holding the goal (s; default 0: the run is --duration long)")
    p.add_argument("--payload", default=None, metavar="SPEC", help="load on the real arm, " + PAYLOAD_HELP)
    p.add_argument("--model-payload", default=None, metavar="SPEC",
                   help="load the controller's model knows: a SPEC as --payload, or @FILE[,frame=NAME] holding any "
                        "controller's load data (KUKA LOAD_DATA, ABB loaddata/tooldata, UR set_target_payload, a "
                        "URDF <inertial>, nedyn's spec); frame= the frame the file is written in when it does not "
                        "say (default the last body)")
    p.add_argument("--controller", choices=("computed-torque", "pd-gravity"), default="computed-torque")
    p.add_argument("--kp", type=float, default=100.0, help="position gain (default 100)")
    p.add_argument("--kd", type=float, default=20.0, help="velocity gain (default 20)")
    p.set_defaults(func=run_control)


def _inside(stage, paths):
    """The same file names inside the staging folder."""
    return {name: os.path.join(stage, name) for name in paths}


def _check_duration(args, extra=0.0):
    """--duration and --dt positive, and the run (plus ``extra`` seconds) within simulate's sample cap."""
    from nedyn.simulation.simulate import MAX_SAMPLES

    option(checks.positive, args.duration, "--duration", unit="seconds")
    if args.dt is not None:
        option(checks.positive, args.dt, "--dt", unit="seconds (the sampling period)")
    flag, step, source = ("--dt", args.dt, "") if args.dt is not None else \
        ("--duration", 1e-3, " (the 1 ms output step)")
    samples = (args.duration + extra) / step
    if samples > MAX_SAMPLES:
        raise CLIError(f"{flag}: {args.duration + extra:g} s at {step:g} s{source} is {samples:.3g} samples, "
                       f"more than the {MAX_SAMPLES:,} a run records")


def _write_common(robot, result, paths, force, animate_name):
    from nedyn.plotting.animation import animate_result
    from nedyn.plotting.core import plot_torques

    if "torques.png" in paths:
        _save(plot_torques(robot, result.t, result.tau), paths["torques.png"], force)
    if animate_name in paths and len(result.t) >= 2:
        animate_result(robot, result, paths[animate_name], force=force)


def _status_lines(result):
    lines = [f"{len(result.t)} samples over {result.t[-1] if len(result.t) else 0:.3f} s"]
    lines += [f"joint limit: {event}" for event in result.limit_events]
    if not result.success:
        lines.append(f"simulation FAILED at t={result.failure_time:.4g} s: {result.message}")
    return lines


def _shown(robot, values, degrees, rate=""):
    """Joint values for printing: ``[0.5 rad, 0.1 m]`` style, revolute ones in degrees with --degrees."""
    scale = angle_scale(robot, degrees)
    units = [("deg" if degrees else "rad") + rate if b.joint_type == "revolute" else "m" + rate for b in robot.bodies]
    return "[" + ", ".join(f"{v / k:.4g} {u}" for v, k, u in zip(values, scale, units, strict=True)) + "]"


def _torque_file(path, robot, duration):
    """The torque function of a file (t, tau1..taun); a warning when the run goes past the file's last stamp
    (or starts before its first), where the end values are held."""
    from nedyn.simulation import torque_profile

    header, data, lines = read_table(path)
    if "t" not in header:
        raise CLIError(f"{path}:1: missing column 't' (time, s)")
    (tau,) = joint_columns(path, header, data, robot, prefixes=("tau",))
    t = check_increasing(path, data[:, header.index("t")], lines, header.index("t"), "t")
    held = [f"its first torques until t={t[0]:.6g} s"] if t[0] > 0 else []
    if duration > t[-1]:
        held.append(f"its last torques from t={t[-1]:.6g} s to the end of the run ({duration:.6g} s)")
    if held:
        print(f"nedyn: warning: --torque {path}: holding {' and '.join(held)}", file=sys.stderr)
    try:
        return torque_profile(t, tau)
    except ValueError as exc:
        raise CLIError(f"{path}: {exc}") from None


def run_simulate(args):
    from nedyn.plotting.tracking import plot_energy, plot_motion
    from nedyn.simulation import simulate

    _check_duration(args)
    robot = robot_from_args(args)
    scale = angle_scale(robot, args.degrees)
    q0 = parse_vector(args.q0, "--q0", robot.n) * scale
    qd0 = parse_vector(args.qd0, "--qd0", robot.n) * scale if args.qd0 else None
    torque = _torque_file(args.torque, robot, args.duration) if args.torque else None
    # a passive run has zero torques: its energy is the picture worth drawing
    names = ("simulation.csv", "motion.png", "torques.png" if torque else "energy.png", "animation.gif")
    paths = _outputs(args.out, names, args.force, not args.no_animation)
    result = simulate(robot, q0, qd0, args.duration, torque=torque, dt=args.dt, progress=sys.stderr.isatty())
    with staged(args.out, args.force) as stage:
        inside = _inside(stage, paths)
        result.to_csv(inside["simulation.csv"])
        _save(plot_motion(result, f"{robot.name}: simulated motion", robot, degrees=args.degrees),
              inside["motion.png"], False)
        if "energy.png" in inside:
            _save(plot_energy(robot, result, f"{robot.name}: energy of the passive motion"), inside["energy.png"],
                  False)
        _write_common(robot, result, inside, False, "animation.gif")
    print(f"nedyn simulate: {robot.name}, {robot.n} joints, " + ("torques from " + args.torque if args.torque
                                                                 else "passive under gravity")
          + (f", payload {args.payload}" if args.payload else ""))
    for line in _status_lines(result):
        print("  " + line)
    print(f"  final q = {_shown(robot, result.q[-1], args.degrees)}")
    print(f"wrote {', '.join(sorted(paths.values()))}")
    return 0 if result.success else 1


def run_control(args):
    from nedyn.plotting.tracking import plot_tracking
    from nedyn.simulation import ComputedTorque, PDGravity, quintic, simulate

    option(checks.non_negative, args.hold, "--hold", unit="seconds")
    _check_duration(args, args.hold)
    option(checks.non_negative, args.kp, "--kp")
    option(checks.non_negative, args.kd, "--kd")
    robot = load_robot(args.robot)        # the payloads go to the plant and the model apart
    scale = angle_scale(robot, args.degrees)
    goal = parse_vector(args.to, "--to", robot.n) * scale
    start = parse_vector(args.q_start, "--from", robot.n) * scale if args.q_start else np.zeros(robot.n)
    plant = robot.with_payload(**parse_payload(args.payload)) if args.payload is not None else robot
    model = (robot.with_payload(**payload_arguments(args.model_payload, "--model-payload"))
             if args.model_payload is not None else robot)
    kind = ComputedTorque if args.controller == "computed-torque" else PDGravity
    controller = kind(model, args.kp, args.kd)
    paths = _outputs(args.out, ("control.csv", "tracking.png", "torques.png", "animation.gif"), args.force,
                     not args.no_animation)
    result = simulate(plant, start, None, args.duration + args.hold, controller=controller,
                      progress=sys.stderr.isatty(),
                      reference=quintic(start, goal, args.duration), dt=args.dt)
    with staged(args.out, args.force) as stage:
        inside = _inside(stage, paths)
        result.to_csv(inside["control.csv"])
        _save(plot_tracking(result, robot, f"{robot.name}: {args.controller}", degrees=args.degrees),
              inside["tracking.png"], False)
        _write_common(plant, result, inside, False, "animation.gif")
    print(f"nedyn control: {robot.name}, {args.controller} (kp={args.kp:g}, kd={args.kd:g})"
          + (f", payload {args.payload}" if args.payload else "")
          + (f", model payload {args.model_payload}" if args.model_payload else ""))
    print(f"  motion: quintic from {_shown(robot, start, args.degrees)} to {_shown(robot, goal, args.degrees)} "
          f"in {args.duration:g} s, then {args.hold:g} s held at the goal (--hold)")
    for line in _status_lines(result):
        print("  " + line)
    peak = result.peak_error() / scale
    units = [("deg" if args.degrees else "rad") if b.joint_type == "revolute" else "m" for b in robot.bodies]
    print("  peak tracking error: " + ", ".join(f"{name} {e:.3g} {u}" for name, e, u in
                                                zip(robot.joint_names, peak, units, strict=True))
          + f" (max {peak.max():.3g})")
    print(f"wrote {', '.join(sorted(paths.values()))}")
    return 0 if result.success else 1
