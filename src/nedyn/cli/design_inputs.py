"""What ``nedyn size`` and ``nedyn envelope`` read besides the robot: payloads, process wrenches, offsets, and
the record of every input (files with their sha256, options, nedyn's version) that the reports open with."""

from __future__ import annotations

import hashlib
import os

import numpy as np

from nedyn.checks import did_you_mean
from nedyn.cli.common import PAYLOAD_HELP, CLIError, parse_vector

WRENCH_KEYS = ("force", "moment", "frame", "t")
WRENCH_HELP = ("a process wrench on the arm: force=FX,FY,FZ (N),moment=MX,MY,MZ (N m, about the frame's origin), "
               "both in the axes of frame=NAME (default: the last body), [t=START:END] (s, default the whole "
               "cycle); the environment's push on the tool, e.g. force=0,0,-40 for a tool pressing 40 N along its "
               "+z; repeat for several")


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
    fields, key = {}, None
    for token in (t.strip() for t in text.split(",")):
        if "=" in token:
            key, token = (s.strip() for s in token.split("=", 1))
            if key not in WRENCH_KEYS:
                raise CLIError(f"--wrench {text}: unknown key {key!r} ({did_you_mean(key, WRENCH_KEYS)}"
                               f"expected {', '.join(WRENCH_KEYS)})")
            if key in fields:
                raise CLIError(f"--wrench {text}: {key} given twice")
            fields[key] = []
        if key is None:
            raise CLIError(f"--wrench {text}: expected key=value pairs such as force=0,0,-40,frame=tool0")
        if token:
            fields[key].append(token)
    return fields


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


def sha256(path):
    """The sha256 of a file's bytes (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_entry(path):
    """``name (sha256 ...)`` of an input file."""
    return f"{os.path.basename(path)} (sha256 {sha256(path)})"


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
