"""``nedyn calibrate``: identify a payload from a logged motion, or run the whole experiment in simulation."""

from __future__ import annotations

import json
import os
import sys
import warnings

import numpy as np

from nedyn import checks
from nedyn.cli.calibrate_args import EPILOG, add_options, parse_columns, parse_lock, parse_torque_constant
from nedyn.cli.common import CLIError, check_folder, option, robot_from_args
from nedyn.cli.staging import staged
from nedyn.errors import ModelError
from nedyn.io import atomic_write, check_writable, save_figure, write_csv
from nedyn.model.specs import parse_payload

OUTPUTS = ("report.md", "torques.png", "validation.png", "payload.json")
SIM_OUTPUTS = ("excitation.csv", "unloaded.csv", "tracking.png")
POOR_FIT = 3            # exit status of a fit that failed its check (without --accept-poor-fit)


def register(sub):
    import argparse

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
