"""``nedyn size`` (a duty cycle against gear, bearing, motor and brake ratings and the model's limits),
``nedyn envelope`` (the worst loads anywhere, optionally against the ratings a worst case can be checked against).

Both check every input and output path before computing; they exit 1 when a check fails, 2 for bad
input; files are written whole, and replaced only with ``--force``.  They share what they read
besides the robot (payloads, process wrenches, offsets) and the record of every input (files with
their sha256, options, nedyn's version) that the reports open with.
"""

from __future__ import annotations

import logging
import os
import re
import threading

import numpy as np

from nedyn.cli.common import PAYLOAD_HELP, CLIError, parse_vector, read_motion, robot_from_args
from nedyn.cli.staging import staged
from nedyn.errors import DataFileError, excerpt
from nedyn.io import atomic_write, check_writable, file_sha256, save_figure, write_table_csv
from nedyn.model.specs import key_fields

SIZE_OUTPUTS = ("report.md", "duty.csv", "torque_speed.png", "bearing_loads.png")
ENVELOPE_OUTPUTS = ("envelope.csv", "envelope.md", "worst_states.csv")
WRENCH_KEYS = ("force", "moment", "frame", "t")
WRENCH_HELP = ("a process wrench on the arm: force=FX,FY,FZ (N),moment=MX,MY,MZ (N m, about the frame's origin), "
               "both in the axes of frame=NAME (default: the last body), [t=START:END] (s, default the whole "
               "cycle); the environment's push on the tool, e.g. force=0,0,-40 for a tool pressing 40 N along its "
               "+z; repeat for several")


def register(sub):
    p = sub.add_parser("size", help="check a duty cycle against gear, bearing, motor and brake ratings",
                       description="Compute the joint loads along a trajectory (CSV: t, q1..qn; qd, qdd optional, "
                                   "else from q), their bearing components and the catalogue averages, and check "
                                   "the ratings of a TOML file and the model's own effort and velocity limits. "
                                   "Writes report.md, duty.csv, torque_speed.png and bearing_loads.png into --out. "
                                   "Exit 0: every check holds; 1: one fails.")
    add_common(p)
    p.add_argument("--trajectory", required=True, metavar="FILE.csv", help="the cycle")
    p.add_argument("--ratings", default=None, metavar="FILE.toml", help="gear, bearing, motor and brake ratings")
    p.add_argument("--wrench", action="append", default=[], metavar="SPEC", help=WRENCH_HELP)
    p.add_argument("--smoothing", type=float, default=0.1, metavar="SECONDS",
                   help="derivative filter window when qd, qdd come from q (default 0.1)")
    p.set_defaults(func=run_size)

    p = sub.add_parser("envelope", help="the worst joint loads anywhere in the workspace",
                       description="Sample positions, speeds and accelerations quasi-randomly within bounds in two "
                                   "independent streams, keep the K worst torque, axial and radial force, tilting "
                                   "moment and drive torque of every joint, refine them all, and sample more until "
                                   "the streams agree within --rtol; write envelope.csv, envelope.md and "
                                   "worst_states.csv into --out. With --ratings, check the worst values against the "
                                   "momentary peak torque, static safety, allowable tilting moment, brake and the "
                                   "model's limits (exit 1 when one fails).")
    add_common(p)
    p.add_argument("--samples", default="1e6", metavar="N", help="number of sampled states (default 1e6, at most 1e11)")
    p.add_argument("--qdd-max", nargs="+", default=None, metavar="A",
                   help="|qdd| bound, rad/s^2 (one, or per joint); required")
    p.add_argument("--qd-max", nargs="+", default=None, metavar="V",
                   help="|qd| bound, rad/s (one, or per joint; default: the model's velocity limits)")
    p.add_argument("--q-range", nargs="+", default=None, metavar="LO,HI",
                   help="position range per joint, lo1,hi1 lo2,hi2 ... (default: the model's limits)")
    p.add_argument("--seed", type=int, default=0, help="seed of the quasi-random samples (default 0)")
    p.add_argument("--rtol", type=float, default=0.01, help="the two streams' worst values agree within this "
                   "(relative, default 0.01)")
    p.add_argument("--max-samples", default=None, metavar="N", help="budget of states (default 4 x --samples)")
    p.add_argument("--ratings", default=None, metavar="FILE.toml", help="check the worst values against these")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run on this Dask scheduler")
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="run on N local Dask worker processes (at most one per CPU, about 300 MB of memory each)")
    p.add_argument("--timeout", type=float, default=10.0, metavar="SECONDS",
                   help="how long to wait for the scheduler to answer (default 10)")
    p.set_defaults(func=run_envelope)


# --- what both commands read besides the robot, and the record of the inputs ------------------------

def add_common(p):
    """ROBOT, --payload (repeatable), --offset, --joint-dynamics, --out, --force."""
    p.add_argument("robot", metavar="ROBOT", help="'2r' (the lecture's arm), a URDF file, or a DH table (.toml/.yaml)")
    p.add_argument("--payload", action="append", default=[], metavar="SPEC",
                   help=PAYLOAD_HELP + "; repeat for several loads on several frames")
    p.add_argument("--offset", nargs="+", default=None, metavar="D",
                   help="bearing centre along each joint axis from the joint origin, m (one value, or one per joint; "
                        "a ratings file's bearing.offset gives it per joint)")
    p.add_argument("--joint-dynamics", choices=("on", "off"), default="on",
                   help="on: the model's joint friction and armature, as loaded (default); off: none")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--force", action="store_true", help="overwrite existing files in DIR")


def per_joint(tokens, what, n):
    """One number for every joint or one per joint."""
    text = " ".join(tokens)
    if len(text.replace(",", " ").split()) == 1:
        return np.full(n, parse_vector(tokens, what, 1)[0])
    return parse_vector(tokens, what, n)


def _fields(text):
    """``force=0,0,-40,frame=tool0`` -> {"force": ["0", "0", "-40"], "frame": ["tool0"]}, keys checked."""
    return key_fields(text, WRENCH_KEYS, f"--wrench {text}", "force=0,0,-40,frame=tool0", CLIError)


def parse_wrench(text):
    """(force (3,), moment (3,), frame or None, (start, end) or None) of one ``--wrench`` spec."""
    fields = _fields(text)
    if "force" not in fields and "moment" not in fields:
        raise CLIError(f"--wrench {text}: give force=FX,FY,FZ and/or moment=MX,MY,MZ")
    vectors = [parse_vector(fields.get(k, ["0", "0", "0"]), f"--wrench {text}: {k}", 3) for k in ("force", "moment")]
    frame = None
    if "frame" in fields:
        if len(fields["frame"]) != 1:
            raise CLIError(f"--wrench {text}: frame takes one name or body index")
        frame = fields["frame"][0]
        frame = int(frame) if frame.lstrip("-").isdigit() else frame
    window = None
    if "t" in fields:
        start, sep, end = "".join(fields["t"]).partition(":")
        try:
            window = (float(start), float(end))
        except ValueError:
            raise CLIError(f"--wrench {text}: t=START:END expects two times in s, such as t=0.9:2.1") from None
        if not sep or not (np.isfinite(window).all() and window[0] < window[1]):
            raise CLIError(f"--wrench {text}: t=START:END expects two finite times in s, START < END")
    return vectors[0], vectors[1], frame, window


def wrench_array(robot, t, specs):
    """``f_ext`` (N, n, 6) in each body's axes about its origin for the ``--wrench`` specs along times ``t``,
    or None without any; a window outside the cycle is a CLIError."""
    if not specs:
        return None
    out = np.zeros((t.size, robot.n, 6))
    for text in specs:
        force, moment, frame, window = parse_wrench(text)
        index, pose = robot.attachment(frame)
        rot, origin = np.asarray(pose[:3, :3], dtype=float), np.asarray(pose[:3, 3], dtype=float)
        f_body = rot @ force
        wrench = np.concatenate([f_body, rot @ moment + np.cross(origin, f_body)])
        inside = np.ones(t.size, dtype=bool)
        if window is not None:
            if window[0] < t[0] or window[1] > t[-1]:
                raise CLIError(f"--wrench {text}: the window {window[0]:g}:{window[1]:g} s is outside the cycle "
                               f"({t[0]:g} to {t[-1]:g} s)")
            inside = (t >= window[0]) & (t <= window[1])
        out[inside, index] += wrench
    return out


def file_entry(path):
    """``name (sha256 ...)`` of an input file."""
    return f"{os.path.basename(path)} (sha256 {file_sha256(path)})"


def common_inputs(args, robot, offsets):
    """The rows every design report records: version, model, payloads, offsets, joint dynamics."""
    from nedyn import __version__

    model = file_entry(args.robot) if os.path.isfile(args.robot) else f"{args.robot} (built in)"
    has = [b.joint for b in robot.bodies if b.viscous or b.coulomb or b.armature]
    dynamics = ("on: the model's joint friction and armature" + ("" if has else " (the model has none)")
                if args.joint_dynamics == "on" else "off: no joint friction or armature (--joint-dynamics off)")
    rows = [("nedyn", __version__), ("model", model)]
    rows += [("payload", spec) for spec in args.payload] or [("payload", "none")]
    rows += [("bearing centres (m)", ", ".join(f"{name} {d:g}" for name, d in zip(robot.joint_names, offsets,
                                                                                     strict=True))),
             ("joint dynamics", dynamics)]
    return rows


def _prepare(args, names):
    """(robot as loaded with its payloads, ratings, offsets (n,), paths): everything checked before any work."""
    from nedyn.design.ratings import offsets, parse_ratings

    robot = robot_from_args(args)
    ratings = parse_ratings(robot, args.ratings) if args.ratings else {}
    given = None if args.offset is None else per_joint(args.offset, "--offset", robot.n)
    centres = offsets(robot, ratings, given, "--offset")
    paths = {name: os.path.join(args.out, name) for name in names}
    check_writable(list(paths.values()), args.force)
    return robot, ratings, centres, paths


# --- nedyn size --------------------------------------------------------------------------------------

def _read_cycle(path, robot, smoothing):
    """(t, q, qd, qdd) of a duty cycle file: the trajectory reader every command shares, which estimates
    absent rates from q; the cycle's statistics need the time stamps."""
    t, q, qd, qdd = read_motion(path, robot, smoothing=smoothing)
    if t is None:
        raise DataFileError(f"{path}:1: missing column 't' (time stamps in s)")
    return t, q, qd, qdd


def _size_inputs(args, robot, centres):
    rows = common_inputs(args, robot, centres)
    rows += [("trajectory", file_entry(args.trajectory)),
             ("ratings", file_entry(args.ratings) if args.ratings else "none (only the model's limits checked)")]
    rows += [("process wrench", spec) for spec in args.wrench] or [("process wrench", "none")]
    rows.append(("rates from q", f"Savitzky-Golay window {args.smoothing:g} s, where the file has no qd, qdd"))
    return rows


def run_size(args):
    from nedyn.design import duty_cycle
    from nedyn.design.report import sizing_report

    robot, _, centres, paths = _prepare(args, SIZE_OUTPUTS)
    t, q, qd, qdd = _read_cycle(args.trajectory, robot, args.smoothing)
    f_ext = wrench_array(robot, t, args.wrench)
    try:
        duty = duty_cycle(robot, t, q, qd, qdd, f_ext=f_ext, offset=centres, f_ext_axes="local",
                          smoothing=args.smoothing, joint_dynamics=None if args.joint_dynamics == "on" else False)
    except ValueError as exc:
        raise CLIError(f"{args.trajectory}: {exc}") from None
    check = duty.check(args.ratings or {})
    report = sizing_report(check, check.duty.report(), _size_inputs(args, robot, centres))
    with staged(args.out, args.force) as stage:      # the four files appear together, or none of them
        _write_size(stage, check, report)
    verdict = ("every check holds" if check.passed else "FAILED: " + "; ".join(
        f"{joint} {name} at {u:.3g}x" for joint, name, u in check.failures()))
    print(f"nedyn size: {robot.name}, {t.size} samples over {t[-1] - t[0]:.4g} s: {verdict}")
    print(f"wrote {', '.join(sorted(paths.values()))}")
    return 0 if check.passed else 1


def _write_size(stage, check, report):
    from nedyn.plotting.core import pyplot
    from nedyn.plotting.design import plot_bearing_loads, plot_torque_speed

    atomic_write(os.path.join(stage, "report.md"), report)
    check.duty.to_csv(os.path.join(stage, "duty.csv"))
    for plot, name in ((plot_torque_speed, "torque_speed.png"), (plot_bearing_loads, "bearing_loads.png")):
        figure = plot(check.duty, check)
        try:
            save_figure(figure, os.path.join(stage, name))
        finally:
            pyplot().close(figure)


# --- nedyn envelope ----------------------------------------------------------------------------------

def _q_range(tokens, n):
    if tokens is None:
        return None
    values = parse_vector(tokens, "--q-range", 2 * n)
    return values.reshape(n, 2)


def _count(text, what):
    """A number of states from the command line: whole, at least 1, at most MAX_SAMPLES."""
    from nedyn.design.envelope import sample_count

    try:
        return sample_count(float(text), what)
    except ValueError as exc:
        if what in str(exc):
            raise CLIError(str(exc)) from None
        raise CLIError(f"{what}: expected a number such as 1e6, got {excerpt(text)}") from None


def _bounds(args, robot, ratings):
    """(qd, qdd, q_range) of the command line, checked (and the e-stops the ratings need) before a cluster starts."""
    from nedyn.design.envelope import sampling_box

    if args.qdd_max is None:
        raise CLIError("--qdd-max: required, the bound on |qdd| (rad/s^2; one value, or one per joint)")
    qdd = per_joint(args.qdd_max, "--qdd-max", robot.n)
    qd = None if args.qd_max is None else per_joint(args.qd_max, "--qd-max", robot.n)
    q_range = _q_range(args.q_range, robot.n)
    try:
        sampling_box(robot, qd, qdd, q_range)
    except ValueError as exc:
        name, _, rest = str(exc).partition(":")
        raise CLIError(f"--{name.replace('_', '-')}:{rest}") from None
    from nedyn.design.envelope import estop_covered

    estop_covered(robot, qdd, ratings, "--qdd-max")
    return qd, qdd, q_range


def _envelope_inputs(args, robot, env):
    rows = common_inputs(args, robot, env.offset)
    rows += [("samples", f"{_count(args.samples, '--samples'):g} asked, {env.samples} evaluated (seed {env.seed}, "
                         f"two streams)"),
             ("qdd_max (rad/s², m/s²)", ", ".join(f"{v:g}" for v in env.qdd_max)),
             ("qd_max (rad/s, m/s)", ", ".join(f"{v:g}" for v in env.qd_max)),
             ("q range (rad, m)", ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in env.q_range)),
             ("rtol", f"{env.rtol:g}"),
             ("ratings", file_entry(args.ratings) if args.ratings else "none")]
    return rows


def _envelope_text(env, check, inputs):
    from nedyn.design.report import inputs_section

    if check is None:               # the envelope's title and numbers first, then what they were computed from
        return env.report() + "\n" + inputs_section(inputs)
    return check.report() + "\n" + inputs_section(inputs) + "\n" + env.report().replace("# ", "## ", 1)


def _summary(env):
    for j, body in enumerate(env.robot.bodies):
        torque = "N m" if body.joint_type == "revolute" else "N"
        gap = max(float(env.gap[name][j]) for name in env.gap)
        print(f"  {body.joint}: torque {env.peak_torque[j]:.4g} {torque}, axial {env.peak_axial[j]:.4g} N, radial "
              f"{env.peak_radial[j]:.4g} N, tilting {env.peak_tilting[j]:.4g} N m, drive torque "
              f"{env.peak_drive_torque[j]:.4g} {torque}; streams within {100 * gap:.2g} %")


def run_envelope(args):
    from nedyn.design import load_envelope

    robot, ratings, centres, paths = _prepare(args, ENVELOPE_OUTPUTS)
    qd, qdd, q_range = _bounds(args, robot, ratings)
    samples = _count(args.samples, "--samples")
    max_samples = None if args.max_samples is None else _count(args.max_samples, "--max-samples")
    if not (np.isfinite(args.rtol) and args.rtol > 0):
        raise CLIError(f"--rtol: expected a positive number, got {args.rtol}")
    if args.workers is not None:
        check_workers(args.workers)
    if args.scheduler is not None:
        check_address(args.scheduler)
    dask, cluster = _connect(args)
    try:
        env = load_envelope(robot, samples=samples, qd_max=qd, qdd_max=qdd, q_range=q_range, offset=centres,
                            seed=args.seed, client=dask, rtol=args.rtol, max_samples=max_samples,
                            joint_dynamics=None if args.joint_dynamics == "on" else False)
    finally:
        if dask is not None:
            dask.close()
        if cluster is not None:
            cluster.close()
    check = env.check(args.ratings) if args.ratings else None
    text = _envelope_text(env, check, _envelope_inputs(args, robot, env))
    with staged(args.out, args.force) as stage:      # the three files appear together, or none of them
        env.to_csv(os.path.join(stage, "envelope.csv"))
        write_table_csv(os.path.join(stage, "worst_states.csv"), env.worst_states_columns())
        atomic_write(os.path.join(stage, "envelope.md"), text)
    print(f"nedyn envelope: {robot.name}, {env.samples} states" + (f" on {args.scheduler}" if args.scheduler else "")
          + (f" on {args.workers} local workers" if args.workers else "")
          + (", converged" if env.converged else f", NOT converged within the budget (rtol {env.rtol:g})"))
    _summary(env)
    if check is not None:
        print("  ratings: " + ("every check holds" if check.passed else "FAILED: " + "; ".join(
            f"{joint} {name} at {u:.3g}x" for joint, name, u in check.failures())))
    print(f"wrote {', '.join(sorted(paths.values()))}")
    return 1 if check is not None and not check.passed else 0


# --- the Dask side of nedyn envelope ------------------------------------------------------------------
# A scheduler address checked at once, a client bounded by --timeout whatever answers, and no more local
# workers than this machine holds.

def _connect(args):
    """(client, cluster or None) for --scheduler / --workers; (None, None) for a local run."""
    if args.scheduler is None and args.workers is None:
        return None, None
    try:
        import distributed
    except ImportError:
        raise CLIError("--scheduler/--workers need dask's distributed: pip install 'nedyn[distributed]'") from None
    if not (np.isfinite(args.timeout) and args.timeout > 0):
        raise CLIError(f"--timeout: expected a positive number of seconds, got {args.timeout}")
    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)         # the one-line error below says it all
    try:
        if args.scheduler is not None:
            return client(distributed, args.scheduler, args.timeout), None
        threads = max(1, (os.cpu_count() or 1) // args.workers)
        cluster = distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address=None,
                                           env={"NUMBA_NUM_THREADS": str(threads)})
        return distributed.Client(cluster), cluster
    finally:
        quiet.setLevel(level)


def check_workers(workers: int) -> None:
    """--workers: at least 1, and no more than the CPUs and the memory here hold (a LocalCluster of them)."""
    from nedyn.design.envelope_dask import largest_local_cluster

    if workers < 1:
        raise CLIError(f"--workers: expected at least 1, got {workers}")
    fit, why = largest_local_cluster()
    if workers > fit:
        most = f"at most {fit}" if fit else "not even one fits"
        raise CLIError(f"--workers: {workers} local workers do not fit here: {most} ({why})")


# tcp://HOST:PORT (the scheme may be left out: tcp), HOST a name, an IPv4 address or an [IPv6] one
_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})")


def check_address(address: str) -> None:
    """CLIError at once for text that is no scheduler address (rather than a wait and "no scheduler answered")."""
    match = _ADDRESS.fullmatch(address)
    if match is None or not 0 < int(match.group(1)) < 65536:
        raise CLIError(f"--scheduler {excerpt(address)}: not a scheduler address; expected tcp://HOST:PORT "
                       "(tls://, ws://, wss:// or ucx:// likewise; without a scheme, tcp)")


def client(distributed, address, timeout):
    """A distributed.Client of the scheduler at ``address``, or a CLIError within ``timeout`` s, whatever answers.

    distributed waits without end on a server that accepts and never replies, and fails with any exception
    on one that replies with something else (an HTTP server: a MemoryError for a 3 EiB frame; a bad frame
    header: struct.error); the client is made in a thread that is abandoned when it does not finish."""
    box = {}

    def connect():
        try:
            box["client"] = distributed.Client(address, timeout=timeout)
        except BaseException as exc:       # reported below, in the command's thread
            box["error"] = exc

    thread = threading.Thread(target=connect, name="nedyn-connect", daemon=True)
    thread.start()
    thread.join(timeout + 1.0)             # distributed's own timeout, then a second for its error to arrive
    if "client" in box:
        return box["client"]
    exc = box.get("error")
    if exc is None or isinstance(exc, OSError):     # refused, timed out, closed: nothing answered
        raise CLIError(f"--scheduler {address}: no Dask scheduler answered within {timeout:g} s"
                       + (f" ({type(exc).__name__})" if exc is not None else ""))
    detail = (str(exc).splitlines() or [""])[0]
    raise CLIError(f"--scheduler {address}: something answered, but not as a Dask scheduler does "
                   f"({type(exc).__name__}: {detail[:80]}{'...' if len(detail) > 80 else ''})")
