"""``nedyn calibrate``: identify a payload from a logged motion, or run the whole experiment in simulation.

Its options, and the parsing of those that are small languages (columns, locks, constants), come
first; then the run: read the logs (or simulate them), identify, check and write the outputs.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from typing import Any

import numpy as np

from nedyn import checks
from nedyn.cli.common import PAYLOAD_HELP, ROBOT_HELP, CLIError, check_folder, option, robot_from_args
from nedyn.cli.staging import staged
from nedyn.errors import ModelError
from nedyn.io import atomic_write, check_writable, save_figure, write_csv
from nedyn.model.specs import parse_payload

OUTPUTS = ("report.md", "torques.png", "validation.png", "payload.json")
SIM_OUTPUTS = ("excitation.csv", "unloaded.csv", "tracking.png")
POOR_FIT = 3            # exit status of a fit that failed its check (without --accept-poor-fit)
VENDORS = ("kuka", "abb", "ur", "urdf", "nedyn")
EPILOG = """\
exit status: 0 done; 2 bad input (one line on stderr, nothing written): a model torque without
--torque-source model, motor currents without --torque-constant, torques beyond 3 x the effort
limits (N mm?), two runs that are not the same motion, a lock on a joint the model lacks, load
data that do not parse; 3 the fit failed its check: the model does not explain the log
(unmodelled friction, no unloaded run, wrong units) or the estimate is beyond the rated payload
or a body's bounds, so report.md, torques.png and payload.json are written to show why, the load
data are not; --accept-poor-fit writes them too and exits 0.

Logs: CSV/TSV/whitespace tables (header t, q1..qn or q_<joint>, tau1..taun, optional qd, qdd;
other names with --columns q=pos_*,tau=eff_*), UR RTDE recordings (--format ur-rtde, recognised
by their header; actual_current_as_torque taken, target_moment only with --torque-source model,
actual_current with --torque-constant), ROS 2 bags (.mcap, .db3 or the bag folder;
sensor_msgs/msg/JointState on --topic).  An --unloaded run is aligned with the loaded one in
time (shift and common span estimated and reported)."""


def register(sub):
    p = sub.add_parser(
        "calibrate", help="identify a payload's mass, centre of mass and inertia from joint torques",
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
        description="Identify the load carried by a body or frame from joint positions and torques: from a log "
                    "(a table, an RTDE recording or a ROS 2 bag; velocities and accelerations estimated from q when "
                    "not logged), or, with --simulate, from a simulated experiment.  Writes report.md (a sign-off "
                    "report), torques.png and payload.json into --out, and with --vendor the load data a "
                    "controller takes.")
    add_options(p)
    p.set_defaults(func=run)


def _log_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--unloaded", metavar="FILE", help="the same motion logged without the payload")
    p.add_argument("--validate", metavar="FILE", help="a second loaded motion to validate the estimate on")
    p.add_argument("--validate-unloaded", metavar="FILE", help="that second motion without the payload")
    p.add_argument("--format", choices=("csv", "ur-rtde", "ros2"), help="log format (default: from the file)")
    p.add_argument("--columns", metavar="MAP", help="log columns by pattern, * the joint's number or name: "
                                                    "q=actual_q_*,tau=eff_*[,qd=..,qdd=..,t=NAME]")
    p.add_argument("--topic", help="ROS 2 bags: the sensor_msgs/msg/JointState topic (default /joint_states)")
    p.add_argument("--degrees", action="store_true",
                   help="the log's revolute joint positions and rates are in degrees (default rad)")
    p.add_argument("--resample", type=float, metavar="HZ",
                   help="interpolate jittery, uneven or unsorted stamps onto a uniform grid of HZ")
    p.add_argument("--torque-source", choices=("measured", "current", "model"),
                   help="what the log's torques must be (default: measured; currents with --torque-constant); "
                        "'model' accepts the controller's own model torque (RTDE target_moment), flagged in the "
                        "report: it holds the payload configured on the controller")
    p.add_argument("--torque-constant", metavar="K[,K..]|FILE.toml",
                   help="motor currents (A) to joint torques: N m per A at the joint, one value or one per joint, "
                        "or a TOML table [joint] torque_constant = .., gear_ratio = ..")
    p.add_argument("--lock", action="append", metavar="NAME=VALUE[,NAME=VALUE]",
                   help="fix joints that do not carry the load at a value (rad, m), their bodies merged into the "
                        "parent: a log without them fits (the Panda's fingers); repeatable")


def _fit_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--frame", metavar="NAME", help="body, joint or frame (name, or 0-based body index) carrying the "
                                                   "payload; the estimate is given in that frame (default the last "
                                                   "body)")
    p.add_argument("--friction", action="store_true", help="without --unloaded: identify friction corrections too")
    p.add_argument("--rated-payload", type=float, metavar="KG",
                   help="the robot's rated payload (default: the datasheet's for a model nedyn knows by name); a "
                        "heavier estimate is a failed check")
    p.add_argument("--payload-radius", type=float, default=1.0, metavar="M",
                   help="the payload lies within M of the frame's origin (default 1): a centre of mass beyond it, "
                        "or more inertia than such a body can have, is a failed check")
    p.add_argument("--static", action="store_true",
                   help="a quick mass and centre-of-mass check from static poses: the log's still segments (or "
                        "rows) averaged into poses (nedyn.identify_payload_static)")
    p.add_argument("--configured", metavar="@FILE[,frame=NAME]",
                   help="the load data on the controller now (KUKA, ABB, UR, URDF or nedyn text), shown beside the "
                        "estimate in report.md; frame= the frame it is written in when the file does not say")
    p.add_argument("--accept-poor-fit", action="store_true",
                   help="write the load data and exit 0 even when the fit fails its check")
    p.add_argument("--smoothing", type=float, default=0.1, help="derivative filter window in s (default 0.1)")


def _output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--vendor", choices=VENDORS, help="also write the load data a controller takes: KUKA LOAD_DATA, "
                                                     "ABB loaddata, UR set_target_payload, URDF <inertial>, or the "
                                                     "nedyn payload spec (nedyn control --model-payload @FILE)")
    p.add_argument("--load-data-frame", metavar="NAME", help="--vendor: frame of the carrying body to give the load "
                                                             "data in (e.g. tool0, a flange; default: the frame of "
                                                             "--frame)")
    p.add_argument("--fill", action="store_true",
                   help="--vendor: complete the quantities the motion does not determine with the constrained "
                        "solve's values (harmless where they do not act, e.g. a planar arm's out-of-plane inertia)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")


def add_options(p: argparse.ArgumentParser) -> None:
    """Every option of ``nedyn calibrate`` (the parser ``p`` exists)."""
    p.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)
    p.add_argument("--payload", metavar="SPEC", help="a load already mounted and known (a gripper), part of the "
                   "model; what is identified comes on top of it. " + PAYLOAD_HELP)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--log", metavar="FILE", help="motion logged with the payload (table, RTDE file or ROS 2 bag)")
    src.add_argument("--simulate", metavar="SPEC",
                     help='true payload to simulate, e.g. "m=3,com=0.01,-0.02,0.08,inertia=0.012,0.015,0.008" '
                          "(as nedyn control's --payload: inertia about the centre of mass, 3 principal "
                          "values or Ixx,Iyy,Izz,Ixy,Ixz,Iyz; optional frame=NAME)")
    _log_options(p)
    _fit_options(p)
    _output_options(p)
    p.add_argument("--noise", type=float, default=0.02,
                   help="--simulate: torque noise as a fraction of each joint's rms torque (default 0.02)")
    p.add_argument("--position-noise", type=float, default=1e-4,
                   help="--simulate: position noise in rad (default 1e-4)")
    p.add_argument("--duration", type=float, default=10.0, help="--simulate: excitation length in s (default 10)")
    p.add_argument("--rate", type=float, default=500.0, help="--simulate: sampling rate in Hz (default 500)")
    p.add_argument("--seed", type=int, default=0, help="--simulate: seed of the excitation and the noise")


def parse_columns(text: str | None) -> dict[str, str] | None:
    """``q=actual_q_*,tau=eff_*`` -> {"q": "actual_q_*", "tau": "eff_*"}; CLIError otherwise."""
    if text is None:
        return None
    out = {}
    for token in (t.strip() for t in text.split(",") if t.strip()):
        key, sep, value = (s.strip() for s in token.partition("="))
        if not sep or not value or key not in ("t", "q", "qd", "qdd", "tau"):
            raise CLIError(f"--columns: expected KEY=PATTERN pairs with keys t, q, qd, qdd, tau, got {token!r}")
        if key in out:
            raise CLIError(f"--columns: {key} given twice")
        if key != "t" and value.count("*") != 1:
            raise CLIError(f"--columns: the {key} pattern {value!r} needs one '*' standing for the joint")
        out[key] = value
    return out


def parse_lock(items: list[str] | None) -> dict[str, float] | None:
    """``["panda_finger_joint1=0.04,panda_finger_joint2=0.04"]`` -> {name: value}; CLIError otherwise."""
    if not items:
        return None
    out: dict[str, float] = {}
    for token in (t.strip() for item in items for t in item.split(",") if t.strip()):
        name, sep, value = (s.strip() for s in token.partition("="))
        try:
            number = float(value)
        except ValueError:
            number = None
        if not sep or not name or number is None:
            raise CLIError(f"--lock: expected NAME=VALUE (a joint and its value in rad or m), got {token!r}")
        if name in out:
            raise CLIError(f"--lock: joint {name} given twice")
        out[name] = number
    return out


def parse_torque_constant(text: str | None) -> Any:
    """``--torque-constant``: a TOML file's path, or one number or one per joint (comma separated)."""
    if text is None:
        return None
    if text.lower().endswith(".toml") or os.path.exists(text):
        return text
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise CLIError(f"--torque-constant: expected N m/A per joint (K or K1,K2,..) or a .toml file, "
                       f"got {text!r}") from None
    return values[0] if len(values) == 1 else values


def _read(args, path, robot):
    """A log read with the command's options (an unloaded run is aligned with its loaded one by the fit)."""
    from nedyn.logs.read import read_log

    return read_log(path, robot=robot, format=args.format, columns=parse_columns(args.columns),
                    degrees=args.degrees, topic=args.topic, resample=args.resample, torque_source=args.torque_source,
                    torque_constant=parse_torque_constant(args.torque_constant), lock=parse_lock(args.lock))


def _finite_or_none(values):
    """{name: value} with NaN and infinities as None (JSON has no NaN)."""
    return {k: (None if not np.isfinite(v) else v) for k, v in values.items()}


def _payload_json(est):
    return json.dumps(dict(body=est.body_name, frame=est.frame, values=_finite_or_none(est.values),
                           std=_finite_or_none(est.std),
                           identifiable=list(est.identifiable), condition=est.condition,
                           fit_ok=est.fit_ok, warnings=list(est.warnings),
                           systematic_residual=est.diagnostics.get("systematic"),
                           parameters=est.parameters.tolist()), indent=2) + "\n"


MAX_LOG_SAMPLES = 2_000_000     # --simulate: samples of one simulated log (about 100 MB for six joints)


def _check_options(args):
    """Every float option finite and in range, before anything is read or computed."""
    option(checks.positive, args.smoothing, "--smoothing", unit="seconds")
    option(checks.positive, args.payload_radius, "--payload-radius", unit="m")
    if args.rated_payload is not None:
        option(checks.positive, args.rated_payload, "--rated-payload", unit="kg")
    if args.simulate:
        option(checks.non_negative, args.noise, "--noise")
        option(checks.non_negative, args.position_noise, "--position-noise", unit="rad")
        option(checks.positive, args.duration, "--duration", unit="seconds")
        option(checks.positive, args.rate, "--rate", unit="Hz")
        if args.duration * args.rate > MAX_LOG_SAMPLES:
            raise CLIError(f"--duration, --rate: {args.duration:g} s at {args.rate:g} Hz is "
                           f"{args.duration * args.rate:.3g} samples, more than {MAX_LOG_SAMPLES:,}")
        if args.seed < 0:
            raise CLIError(f"--seed: expected a non-negative integer, got {args.seed}")


def _locked(robot, lock):
    """The model with ``--lock``'s joints fixed (the robot itself without a lock); a bad lock names ``--lock``."""
    if not lock:
        return robot
    try:
        return robot.locked(lock)
    except ModelError as exc:
        raise CLIError("--lock: " + str(exc).removeprefix("lock: ")) from None


def _frame(robot, text):
    if text is None:
        return None
    frame = int(text) if text.lstrip("-").isdigit() else text
    robot.attachment(frame)          # an unknown name is an error before anything runs
    return frame


def _outputs(args):
    names = list(OUTPUTS) + (list(SIM_OUTPUTS) if args.simulate else [])
    if args.vendor:
        names.append(f"load_data_{args.vendor}.txt")
    return [os.path.join(args.out, name) for name in names]


def run(args):
    from nedyn.identification import identify_payload
    from nedyn.plotting.identification import write_report

    _check_options(args)
    robot = robot_from_args(args)
    check_folder(args.out)
    arm = _locked(robot, parse_lock(args.lock))
    frame = _frame(arm, args.frame)
    if (args.load_data_frame is not None or args.fill) and args.vendor is None:
        raise CLIError(f"{'--load-data-frame' if args.load_data_frame is not None else '--fill'}: applies to "
                       "--vendor's load data; add --vendor")
    check_writable(_outputs(args), args.force)
    configured = _configured(args, arm)
    if args.simulate:
        return _run_simulated(args, robot, frame)
    if args.static:
        return _run_static(args, robot, frame, configured)
    log = _read(args, args.log, robot)
    unloaded = _read(args, args.unloaded, robot) if args.unloaded else None
    est = _identify(identify_payload, robot, log, unloaded, frame, args)
    if args.validate:
        other = _read(args, args.validate, robot)
        other_unloaded = _read(args, args.validate_unloaded, robot) if args.validate_unloaded else None
        est = est.validate(robot, other, tau_unloaded=other_unloaded, configured=configured)
    with staged(args.out, args.force) as stage:
        written = _write(stage, args, est, write_report, configured=configured)
    return _summary(args, est, *written)


def _configured(args, robot):
    """The load data on the controller now (``--configured @FILE[,frame=NAME]``), in a frame of the model."""
    import dataclasses

    from nedyn.cli.common import load_data_file

    if args.configured is None:
        return None
    ld, _ = load_data_file(args.configured, "--configured")
    if ld.frame in (None, "") and args.load_data_frame is not None:
        ld = dataclasses.replace(ld, frame=args.load_data_frame)
    if ld.frame not in (None, ""):
        robot.attachment(ld.frame)              # a frame the model lacks: an error before anything runs
    return ld


def _inputs(args):
    """The files the run read (for the report's sha256 table)."""
    constants = parse_torque_constant(args.torque_constant)
    paths = [args.robot, args.log, args.unloaded, args.validate, args.validate_unloaded,
             args.configured[1:].split(",frame=")[0] if args.configured else None,
             constants if isinstance(constants, str) else None]
    return [p for p in paths if p and os.path.exists(p)]


def _run_static(args, robot, frame, configured):
    """``--static``: the log's still segments as poses, mass and centre of mass, report.md and payload.json."""
    from nedyn.identification.report import static_markdown
    from nedyn.identification.static import identify_payload_static, still_poses

    if args.vendor:
        raise CLIError("--vendor: the static check estimates no inertia; identify from a motion for load data")
    log = _read(args, args.log, robot)
    q, tau, spans = still_poses(log.t, log.q, log.tau)
    tau0 = None
    if args.unloaded:
        other = _read(args, args.unloaded, robot)
        q0, tau0, _ = still_poses(other.t, other.q, other.tau)
        if q0.shape != q.shape or np.abs(q0 - q).max() > 0.01:
            raise CLIError(f"--unloaded: its {len(q0)} still poses are not the loaded run's {len(q)} (within 0.01 rad)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        est = identify_payload_static(robot, q, tau, tau_unloaded=tau0, frame=frame, lock=parse_lock(args.lock),
                                      rated_payload=args.rated_payload, payload_radius=args.payload_radius)
    for w in caught:
        print(f"nedyn: warning: {w.message}", file=sys.stderr)
    result = dict(frame=est.frame, values=_finite_or_none(est.values), std=_finite_or_none(est.std),
                  condition=est.condition, poses=len(q), fit_ok=est.fit_ok, warnings=list(est.warnings))
    with staged(args.out, args.force) as stage:
        atomic_write(os.path.join(stage, "report.md"), static_markdown(est, configured, _inputs(args), spans))
        atomic_write(os.path.join(stage, "payload.json"), json.dumps(result, indent=2) + "\n")
    return _summary(args, est, ["report.md", "payload.json"], None, not est.fit_ok and not args.accept_poor_fit)


def _identify(identify_payload, robot, log, unloaded, frame, args, **arrays):
    options = dict(frame=frame, friction=args.friction, smoothing=args.smoothing, rated_payload=args.rated_payload,
                   payload_radius=args.payload_radius, lock=parse_lock(args.lock))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if arrays:
            est = identify_payload(robot, **options, **arrays)
        else:
            est = identify_payload(robot, log, tau_unloaded=unloaded, **options)
    for w in caught:
        print(f"nedyn: warning: {w.message}", file=sys.stderr)
    return est


def _write(stage, args, est, write_report, extra_lines=(), configured=None):
    """The report, its figures, payload.json and, for a fit that passed its check (or --accept-poor-fit), the
    vendor's load data, into ``stage`` (the staging folder).  Returns (file names, load data or None, poor fit)."""
    load = (est.to_load_data(args.vendor, frame=args.load_data_frame, fill=args.fill)     # fails first
            if args.vendor else None)
    names = [os.path.basename(p) for p in write_report(est, stage, extra_lines=extra_lines, load_data=load,
                                                       configured=configured, inputs=_inputs(args))]
    atomic_write(os.path.join(stage, "payload.json"), _payload_json(est))
    names.append("payload.json")
    poor = not est.fit_ok and not args.accept_poor_fit
    if load is not None and not poor:
        name = f"load_data_{args.vendor}.txt"
        atomic_write(os.path.join(stage, name), load.text())
        names.append(name)
    return names, load, poor


def _summary(args, est, names, load, poor):
    """What the run found and wrote (the files already in --out); the exit status."""
    v, s = est.values, est.std
    shown = ", ".join(f"{k} {v[k]:.5g} ± {s[k]:.2g}" for k in getattr(est, "identifiable", v))
    print(f"payload on {est.frame}: {shown}")
    if getattr(est, "not_identifiable", ()):
        print("not identifiable from this motion: " + ", ".join(est.not_identifiable))
    written = ", ".join(os.path.join(args.out, n) for n in names)
    if not est.fit_ok:
        for w in est.warnings:
            print(f"nedyn: warning: {w}", file=sys.stderr)
        if poor:
            print(f"wrote {written}")
            print(f"nedyn: the fit failed its check; {'the load data were not written; ' if load else ''}"
                  "see report.md (--accept-poor-fit to use the estimate anyway)", file=sys.stderr)
            return POOR_FIT
    if load is not None:
        print(load.text().rstrip())
    print(f"wrote {written}")
    return 0


def _run_simulated(args, robot, frame):
    """Excitation, noisy measurements with and without the load, identification, validation, tracking."""
    from nedyn.identification import excitation_trajectory, experiment, identify_payload
    from nedyn.plotting.identification import write_report

    spec = parse_payload(args.simulate, "--simulate")     # the same payload language as nedyn control
    if "frame" in spec:
        frame = spec.pop("frame")
        robot.attachment(frame)
    mass, com = spec["mass"], spec["com"]
    inertia = spec.get("inertia", np.zeros((3, 3)))
    truth = robot.with_payload(mass, com, inertia, frame=frame)
    rng = np.random.default_rng(args.seed)

    def measure(traj):
        logs = []
        for plant in (truth, robot):
            t, q, _, _, tau = experiment.measure(plant, traj, args.rate, args.noise, args.position_noise, rng)
            logs.append((q, tau))
        return t, logs

    excitation = excitation_trajectory(robot, args.duration, seed=args.seed, frame=frame)
    t, ((q, tau), (q_u, tau_u)) = measure(excitation)
    est = _identify(identify_payload, robot, None, None, frame, args, t=t, q=q, tau=tau, tau_unloaded=tau_u)
    other = excitation_trajectory(robot, min(args.duration, 5.0), seed=args.seed + 1, frame=frame, iterations=5)
    vt, ((vq, vtau), (_, vtau_u)) = measure(other)
    est = est.validate(robot, vt, vq, vtau, tau_unloaded=vtau_u)
    iv = np.asarray(inertia, dtype=float)
    true_vals = dict(zip(("mass", "com_x", "com_y", "com_z", "ixx", "ixy", "iyy", "ixz", "iyz", "izz"),
                         [mass, *com, iv[0, 0], iv[0, 1], iv[1, 1], iv[0, 2], iv[1, 2], iv[2, 2]], strict=True))
    extra = ["## Simulated experiment", "",
             f"True payload: mass {mass:.6g} kg, com {np.array2string(com, precision=5)} m, "
             f"inertia about the com {np.array2string(inertia.ravel(), precision=5)} kg m^2.",
             "Errors: " + ", ".join(f"{k} {est.values[k] - v:+.3g}" for k, v in true_vals.items()
                                     if k in est.identifiable) + ".",
             f"Torque noise {args.noise:g} of each joint's rms, position noise {args.position_noise:g} rad, "
             f"{args.duration:g} s at {args.rate:g} Hz, seed {args.seed}."]
    lines, figure = _tracking(args, robot, truth, est, other)
    extra += lines
    # everything is computed; only now write, into a staging folder moved into place whole
    n = robot.n
    header = ["t"] + [f"q{i}" for i in range(1, n + 1)] + [f"tau{i}" for i in range(1, n + 1)]
    with staged(args.out, args.force) as stage:
        write_csv(os.path.join(stage, "excitation.csv"), header, np.column_stack([t, q, tau]))
        write_csv(os.path.join(stage, "unloaded.csv"), header, np.column_stack([t, q_u, tau_u]))
        if figure is not None:
            save_figure(figure, os.path.join(stage, "tracking.png"), dpi=100)
        written = _write(stage, args, est, write_report, extra)
    return _summary(args, est, *written)


def _tracking(args, robot, truth, est, reference):
    """Computed-torque tracking of the validation motion by the loaded arm, model before and after calibration."""
    try:
        from nedyn import ComputedTorque, simulate
        from nedyn.plotting.tracking import plot_tracking_errors
    except ImportError:  # pragma: no cover - simulation is part of nedyn
        return ["(tracking comparison skipped: nedyn.simulate is not available)"], None

    runs, lines = {}, ["", "## Controller tracking (computed torque at 256 Hz, kp = 100, kd = 20, validation motion)",
                       "", "| controller model | rms error [rad] | peak error [rad] |", "|---|---|---|"]
    q0 = reference(0.0)[0]
    for label, model in (("before calibration (no payload)", robot), ("after calibration", est.to_robot(robot))):
        # controller at 256 Hz: a period that is exact in binary keeps the sample instants exact
        res = simulate(truth, q0, None, reference.duration, controller=ComputedTorque(model, kp=100.0, kd=20.0),
                       reference=reference, dt=2.0 ** -8, method="RK45", rtol=1e-6, atol=1e-8)
        if not res.success:
            lines.append(f"| {label} | simulation failed: {res.message} | |")
            continue
        runs[label] = res
        lines.append(f"| {label} | {np.sqrt(np.mean(res.error ** 2)):.3g} | {np.max(np.abs(res.error)):.3g} |")
    fig = None
    if runs:
        fig = plot_tracking_errors(runs, title="Tracking error of the loaded arm")
        lines += ["", "![tracking.png](tracking.png)"]
    return lines, fig
