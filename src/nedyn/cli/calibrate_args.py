"""``nedyn calibrate``'s options, and the parsing of those that are small languages (columns, locks, constants)."""

from __future__ import annotations

import argparse
import os
from typing import Any

from nedyn.cli.common import PAYLOAD_HELP, ROBOT_HELP, CLIError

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
