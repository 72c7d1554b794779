"""``nedyn size`` (a duty cycle against gear, bearing and motor ratings), ``nedyn envelope`` (the worst loads anywhere).

Both check every input and output path before computing; ``size`` exits 1 when a given
rating fails, 2 for bad input; files are written whole, and replaced only with ``--force``.
"""

from __future__ import annotations

import logging
import os
import re
import threading

import numpy as np

from nedyn.cli.common import CLIError, parse_vector, read_motion
from nedyn.cli.staging import staged
from nedyn.errors import DataFileError, excerpt
from nedyn.io import atomic_write, check_writable, save_figure
from nedyn.model.specs import load_robot, parse_payload

SIZE_OUTPUTS = ("report.md", "duty.csv", "torque_speed.png", "bearing_loads.png")
ENVELOPE_OUTPUTS = ("envelope.csv", "envelope.md", "worst_states.csv")


def _robot(p):
    p.add_argument("robot", metavar="ROBOT", help="'2r' (the lecture's arm), a URDF file, or a DH table (.toml/.yaml)")
    p.add_argument("--payload", default=None, metavar="SPEC", help="load carried by the arm: m=5,com=0,0,0.1"
                   "[,inertia=Ixx,Iyy,Izz][,frame=NAME] (kg, m in that frame, e.g. frame=tool0)")
    p.add_argument("--offset", nargs="+", default=None, metavar="D",
                   help="bearing centre along each joint axis from the joint origin, m (one value, or one per joint)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--force", action="store_true", help="overwrite existing files in DIR")


def register(sub):
    p = sub.add_parser("size", help="check a duty cycle against gear, bearing and motor ratings",
                       description="Compute the joint loads along a trajectory (CSV: t, q1..qn; qd, qdd optional, "
                                   "else from q), their bearing components and the catalogue averages, and check "
                                   "the ratings of a TOML file. Writes report.md, duty.csv, torque_speed.png and "
                                   "bearing_loads.png into --out. Exit 0: every given rating holds; 1: one fails.")
    _robot(p)
    p.add_argument("--trajectory", required=True, metavar="FILE.csv", help="the cycle")
    p.add_argument("--ratings", default=None, metavar="FILE.toml", help="gear, bearing and motor ratings per joint")
    p.add_argument("--smoothing", type=float, default=0.1, metavar="SECONDS",
                   help="derivative filter window when qd, qdd come from q (default 0.1)")
    p.set_defaults(func=run_size)

    p = sub.add_parser("envelope", help="the worst joint loads anywhere in the workspace",
                       description="Sample positions, speeds and accelerations quasi-randomly within bounds, keep "
                                   "the worst torque, axial and radial force and tilting moment of every joint, "
                                   "refine them, and write envelope.csv, envelope.md and worst_states.csv into --out.")
    _robot(p)
    p.add_argument("--samples", default="1e6", metavar="N", help="number of sampled states (default 1e6, at most 1e11)")
    p.add_argument("--qdd-max", nargs="+", default=None, metavar="A",
                   help="|qdd| bound, rad/s^2 (one, or per joint); required")
    p.add_argument("--qd-max", nargs="+", default=None, metavar="V",
                   help="|qd| bound, rad/s (one, or per joint; default: the model's velocity limits)")
    p.add_argument("--q-range", nargs="+", default=None, metavar="LO,HI",
                   help="position range per joint, lo1,hi1 lo2,hi2 ... (default: the model's limits)")
    p.add_argument("--seed", type=int, default=0, help="seed of the quasi-random samples (default 0)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run on this Dask scheduler")
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="run on N local Dask worker processes (at most one per CPU, about 300 MB of memory each)")
    p.add_argument("--timeout", type=float, default=10.0, metavar="SECONDS",
                   help="how long to wait for the scheduler to answer (default 10)")
    p.set_defaults(func=run_envelope)


def _prepare(args, names):
    from nedyn.dynamics.components import joint_offsets  # here: the parser (nedyn --help) loads no numba

    robot = load_robot(args.robot)
    if args.payload is not None:      # an empty spec is an error, not "no payload"
        robot = robot.with_payload(**parse_payload(args.payload))
    offset = 0.0 if args.offset is None else joint_offsets(_per_joint(args.offset, "--offset", len(robot.bodies)),
                                                           len(robot.bodies), "--offset")
    paths = {name: os.path.join(args.out, name) for name in names}
    check_writable(list(paths.values()), args.force)
    return robot, offset, paths


def _per_joint(tokens, what, n):
    """One number for every joint or one per joint."""
    text = " ".join(tokens)
    if len(text.replace(",", " ").split()) == 1:
        return np.full(n, parse_vector(tokens, what, 1)[0])
    return parse_vector(tokens, what, n)


def _read_cycle(path, robot, smoothing):
    """(t, q, qd, qdd) of a duty cycle file: the trajectory reader every command shares, which estimates
    absent rates from q; the cycle's statistics need the time stamps."""
    t, q, qd, qdd = read_motion(path, robot, smoothing=smoothing)
    if t is None:
        raise DataFileError(f"{path}:1: missing column 't' (time stamps in s)")
    return t, q, qd, qdd


def run_size(args):
    from nedyn.design import duty_cycle
    from nedyn.design.ratings import parse_ratings

    robot, offset, paths = _prepare(args, SIZE_OUTPUTS)
    if args.ratings:
        parse_ratings(robot, args.ratings)            # bad ratings: an error before any work
    t, q, qd, qdd = _read_cycle(args.trajectory, robot, args.smoothing)
    try:
        duty = duty_cycle(robot, t, q, qd, qdd, offset=offset, smoothing=args.smoothing)
    except ValueError as exc:
        raise CLIError(f"{args.trajectory}: {exc}") from None
    check = duty.check(args.ratings) if args.ratings else None
    report = duty.report() + ("\n" + check.report() if check else "\nNo ratings given (--ratings): nothing checked.\n")
    with staged(args.out, args.force) as stage:      # the four files appear together, or none of them
        _write_size(stage, duty, check, report)
    verdict = "no ratings given" if check is None else ("every given rating holds" if check.passed else "FAILED: " + (
        "; ".join(f"{joint} {name} at {u:.3g}x" for joint, name, u in check.failures())))
    print(f"nedyn size: {robot.name}, {t.size} samples over {t[-1] - t[0]:.4g} s: {verdict}")
    print(f"wrote {', '.join(sorted(paths.values()))}")
    return 0 if check is None or check.passed else 1


def _write_size(stage, duty, check, report):
    from nedyn.plotting.core import pyplot
    from nedyn.plotting.design import plot_bearing_loads, plot_torque_speed

    atomic_write(os.path.join(stage, "report.md"), report)
    duty.to_csv(os.path.join(stage, "duty.csv"))
    for plot, name in ((plot_torque_speed, "torque_speed.png"), (plot_bearing_loads, "bearing_loads.png")):
        figure = plot(duty, check)
        try:
            save_figure(figure, os.path.join(stage, name))
        finally:
            pyplot().close(figure)


def _q_range(tokens, n):
    if tokens is None:
        return None
    values = parse_vector(tokens, "--q-range", 2 * n)
    return values.reshape(n, 2)


def _samples(text):
    from nedyn.design.envelope import sample_count

    try:
        return sample_count(float(text), "--samples")
    except ValueError as exc:
        if "--samples" in str(exc):
            raise CLIError(str(exc)) from None
        raise CLIError(f"--samples: expected a number such as 1e6, got {excerpt(text)}") from None


def _check_workers(workers):
    """--workers: at least 1, and no more than the CPUs and the memory here hold (a LocalCluster of them)."""
    from nedyn.design.scaleout import largest_local_cluster

    if workers < 1:
        raise CLIError(f"--workers: expected at least 1, got {workers}")
    fit, why = largest_local_cluster()
    if workers > fit:
        most = f"at most {fit}" if fit else "not even one fits"
        raise CLIError(f"--workers: {workers} local workers do not fit here: {most} ({why})")


def run_envelope(args):
    from nedyn.design import load_envelope
    from nedyn.design.envelope import sampling_box

    if args.qdd_max is None:
        raise CLIError("--qdd-max: required, the bound on |qdd| (rad/s^2; one value, or one per joint)")
    robot, offset, paths = _prepare(args, ENVELOPE_OUTPUTS)
    qdd = _per_joint(args.qdd_max, "--qdd-max", robot.n)
    qd = None if args.qd_max is None else _per_joint(args.qd_max, "--qd-max", robot.n)
    q_range = _q_range(args.q_range, robot.n)
    try:
        sampling_box(robot, qd, qdd, q_range)         # bad bounds: an error before a cluster starts
    except ValueError as exc:
        name, _, rest = str(exc).partition(":")
        raise CLIError(f"--{name.replace('_', '-')}:{rest}") from None
    samples = _samples(args.samples)
    if args.workers is not None:
        _check_workers(args.workers)
    if args.scheduler is not None:
        check_address(args.scheduler)
    client, cluster = _connect(args)
    try:
        env = load_envelope(robot, samples=samples, qd_max=qd, qdd_max=qdd, q_range=q_range, offset=offset,
                            seed=args.seed, client=client)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    from nedyn.design.tables import write_table_csv

    with staged(args.out, args.force) as stage:      # the three files appear together, or none of them
        env.to_csv(os.path.join(stage, "envelope.csv"))
        write_table_csv(os.path.join(stage, "worst_states.csv"), env.worst_states_columns())
        atomic_write(os.path.join(stage, "envelope.md"), env.report())
    print(f"nedyn envelope: {robot.name}, {env.samples} states" + (f" on {args.scheduler}" if args.scheduler else "")
          + (f" on {args.workers} local workers" if args.workers else ""))
    for j, joint in enumerate(robot.joint_names):
        print(f"  {joint}: torque {env.peak_torque[j]:.4g}, axial {env.peak_axial[j]:.4g} N, radial "
              f"{env.peak_radial[j]:.4g} N, tilting {env.peak_tilting[j]:.4g} N m")
    print(f"wrote {', '.join(sorted(paths.values()))}")
    return 0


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
            return _client(distributed, args.scheduler, args.timeout), None
        threads = max(1, (os.cpu_count() or 1) // args.workers)
        cluster = distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address=None,
                                           env={"NUMBA_NUM_THREADS": str(threads)})
        return distributed.Client(cluster), cluster
    finally:
        quiet.setLevel(level)


# tcp://HOST:PORT (the scheme may be left out: tcp), HOST a name, an IPv4 address or an [IPv6] one
_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})")


def check_address(address: str) -> None:
    """CLIError at once for text that is no scheduler address (rather than a wait and "no scheduler answered")."""
    match = _ADDRESS.fullmatch(address)
    if match is None or not 0 < int(match.group(1)) < 65536:
        raise CLIError(f"--scheduler {excerpt(address)}: not a scheduler address; expected tcp://HOST:PORT "
                       "(tls://, ws://, wss:// or ucx:// likewise; without a scheme, tcp)")


def _client(distributed, address, timeout):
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
