"""Argument parsing shared by the commands: joint vectors, the payload spec, the robot and output folders."""

from __future__ import annotations

import os
import re

import numpy as np

from nedyn.model.specs import parse_payload


class CLIError(Exception):
    """A user error the CLI reports in one line (exit status 2)."""


ROBOT_HELP = ("'2r' (the lecture's arm: m1=2, m2=1 kg, l1=1, l2=0.8 m), '2r:m2=1.5,l2=0.9' (any of m1 m2 l1 l2 "
              "lc1 lc2 I1 I2 g changed), a URDF file, or a DH table (.toml/.yaml)")
PAYLOAD_HELP = ("a load fixed to a body or frame: m=KG[,com=X,Y,Z (m, in that frame)][,inertia=Ixx,Iyy,Izz"
                "[,Ixy,Ixz,Iyz] (kg m^2, about its centre of mass)][,rpy=R,P,Y (rad: the axes of inertia turned "
                "from the frame's, fixed-axis roll-pitch-yaw as in URDF)][,frame=NAME (a body, a frame such as "
                "tool0, or a body index; default: the last body)]")

DEGREES_HELP = ("revolute joint angles in degrees (deg, deg/s, deg/s^2): the values given on the command line "
                "and what is printed; never how a file is read or written: files are SI (q1 in rad), and a "
                "column in degrees says so in its name (q1_deg, qd1_deg_s, qdd1_deg_s2)")


def angle_scale(robot, degrees):
    """(n,) factors from the user's units to SI: pi/180 for revolute joints when ``degrees``, else 1."""
    revolute = np.array([b.joint_type == "revolute" for b in robot.bodies])
    return np.where(revolute & bool(degrees), np.pi / 180.0, 1.0)


def robot_from_args(args, spec=None):
    """The robot named by ``args.robot`` (or ``spec``), carrying ``args.payload`` when given (one spec, or a list
    of them from a repeatable option)."""
    from nedyn.model.specs import load_robot

    robot = load_robot(args.robot if spec is None else spec)
    payload = getattr(args, "payload", None)
    for one in [payload] if isinstance(payload, str) else payload or []:
        robot = robot.with_payload(**parse_payload(one))
    return robot


def check_file_target(path, what="--out"):
    """CLIError when the output file ``path`` is an existing folder or lies under something that is not one."""
    if os.path.isdir(path):
        raise CLIError(f"{what}: {path} is a folder; give a file name")
    check_folder(os.path.dirname(path) or ".", what)


def check_folder(path, what="--out"):
    """CLIError when ``path``, or a folder above it, exists as something other than a folder."""
    probe = os.path.abspath(path)
    while True:
        if os.path.exists(probe) and not os.path.isdir(probe):
            where = "" if probe == os.path.abspath(path) else f" ({probe} is not a folder)"
            raise CLIError(f"{what}: {path} is not a folder{where}; give a folder (it is created when missing)")
        parent = os.path.dirname(probe)
        if parent == probe:
            return
        probe = parent


_NUMBER_LIST = re.compile(r"^[+-]?\.?\d[\d.eE+-]*(,([+-]?\.?\d[\d.eE+-]*)?)*$")      # 0.5,0  -90  1e-3,-2
_PLAIN_NEGATIVE = re.compile(r"^-\d+$|^-\d*\.\d+$")          # what argparse itself takes for a negative number


def joined_negative_vectors(argv):
    """``--q-range -1,1 -1,1`` -> ``--q-range=-1,1 -1,1``: argparse takes a token starting with a minus for an
    option unless it is a plain negative number (``-90``), so an option's run of number lists (``-90,0``,
    ``-1e-3``) becomes its one value when any of them would be taken for an option (the commands split it
    on commas and spaces, :func:`parse_vector`)."""
    out, i = [], 0
    while i < len(argv):
        token, j = argv[i], i + 1
        if token.startswith("--") and "=" not in token:
            while j < len(argv) and _NUMBER_LIST.match(argv[j]):
                j += 1
        run = argv[i + 1:j]
        if any(t.startswith("-") and not _PLAIN_NEGATIVE.match(t) for t in run):
            out.append(f"{token}={' '.join(run)}")
            i = j
        else:
            out.append(token)
            i += 1
    return out


def option(check, value, flag, **kw):
    """``check(value, flag, **kw)`` from :mod:`nedyn.checks`, its ValueError as a CLIError naming the flag."""
    try:
        return check(value, flag, **kw)
    except ValueError as exc:
        raise CLIError(str(exc)) from None


def parse_vector(tokens, what, n):
    """Numbers given as ``0.5,0`` or ``0.5 0`` (or both mixed) -> (n,) array; CLIError otherwise."""
    text = " ".join(tokens if isinstance(tokens, (list, tuple)) else [tokens])
    parts = [p for p in text.replace(",", " ").split() if p]
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        raise CLIError(f"{what}: expected {n} numbers separated by commas, got {text!r}") from None
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise CLIError(f"{what}: expected {n} finite numbers (one per joint), got {text!r}")
    return values


def has_joint_columns(header, robot, prefix, path=""):
    """True when the header names any per-joint column ``<prefix><i>`` or ``<prefix>_<joint>`` (in degrees too:
    ``qd1_deg_s``)."""
    from nedyn.logs.columns import unit_stripped

    names = {f"{prefix}{i}" for i in range(1, robot.n + 1)} | {f"{prefix}_{j}" for j in robot.joint_names}
    return any(name in names for name in unit_stripped(path, header, prefix))


def read_motion(path, robot, smoothing=0.1):
    """(t or None, q, qd, qdd) in SI units from a trajectory CSV; qd and qdd, when absent, from q.

    The rates are estimated by the identification's zero-phase Savitzky-Golay differentiation
    (:func:`nedyn.logs.signals.derivatives`, window ``smoothing`` s), which needs a
    ``t`` column of evenly spaced time stamps.  Columns are SI unless named in degrees (``q1_deg``,
    ``qd1_deg_s``, ``qdd1_deg_s2``: :mod:`nedyn.logs.columns`); no option changes that.
    """
    from nedyn.logs.columns import joint_columns
    from nedyn.logs.tables import check_increasing, read_table

    header, data, lines = read_table(path)
    t = check_increasing(path, data[:, header.index("t")], lines, header.index("t"), "t") if "t" in header else None
    (q,) = joint_columns(path, header, data, robot, ("q",))
    qd, qdd = (joint_columns(path, header, data, robot, (p,))[0] if has_joint_columns(header, robot, p, path)
               else None for p in ("qd", "qdd"))
    if qd is None or qdd is None:
        if t is None:
            raise CLIError(f"{path}:1: no {'qd' if qd is None else 'qdd'} columns and no 't' column to estimate "
                           "them from q; add t (s) or the rates")
        from nedyn.logs.signals import derivatives

        try:
            _, qd_est, qdd_est = derivatives(t, q, smoothing=smoothing, qd=qd)
        except ValueError as exc:
            raise CLIError(f"{path}: estimating the rates from q: {exc}") from None
        qd, qdd = (qd_est if qd is None else qd), (qdd_est if qdd is None else qdd)
    return t, q, qd, qdd


def load_data_file(text: str, what: str):
    """(LoadData, path) of ``@FILE`` or ``@FILE,frame=NAME``: a file of any controller's load data (KUKA
    ``LOAD_DATA``, ABB ``loaddata``/``tooldata``, UR ``set_target_payload``, a URDF ``<inertial>``, nedyn's
    spec), read by :func:`nedyn.parse_load_data`; ``frame=`` names the frame it is written in when the file
    does not (nedyn's own files say it in their comment line).  CLIError for anything else."""
    import dataclasses

    from nedyn.identification.load_data import parse_load_data

    if not text.startswith("@"):
        raise CLIError(f"{what}: expected @FILE (the load data as a controller shows them), got {text!r}")
    path, sep, frame = text[1:].partition(",frame=")
    try:
        with open(path, encoding="utf-8-sig") as fh:
            content = fh.read()
    except OSError as exc:
        raise CLIError(f"{what}: {path}: cannot read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise CLIError(f"{what}: {path}: not a text file") from None
    ld = parse_load_data(content, source=path)
    if sep:
        ld = dataclasses.replace(ld, frame=int(frame) if frame.lstrip("-").isdigit() else frame)
    return ld, path


def payload_arguments(text: str, what: str) -> dict:
    """``Robot.with_payload``'s arguments from a payload spec (``m=..,com=..``, :func:`nedyn.parse_payload`) or
    from ``@FILE[,frame=NAME]`` holding any controller's load data (:func:`load_data_file`)."""
    from nedyn.identification.load_data import load_data_inertia

    if not text.startswith("@"):
        return parse_payload(text, what)
    ld, _ = load_data_file(text, what)
    mass, com, inertia = load_data_inertia(ld)
    return dict(mass=mass, com=com, inertia=inertia, frame=ld.frame)
