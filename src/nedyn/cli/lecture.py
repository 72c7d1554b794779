"""``nedyn lecture``: the lecture's two-link arm end to end, on its own parameters or the student's."""

from __future__ import annotations

import os

from nedyn.cli.common import PAYLOAD_HELP, check_folder
from nedyn.model.specs import parse_payload

# What the lecture compiles on a fresh install (benchmarks/bench_cold_start.py), for the notice.
LECTURE_COMPILE_SECONDS = 15


def register(sub):
    p = sub.add_parser(
        "lecture", help="run the lecture's two-link arm end to end (summary, CSV, plots)",
        description="The NPTEL lecture 39 two-link planar arm (m1 = 2 kg, m2 = 1 kg, l1 = 1 m, l2 = 0.8 m, slender "
                    "bars; the CLI's 2r): joint torques, their split into inertial, centripetal, Coriolis and "
                    "gravity terms, and the reaction forces at both joints along a default motion, checked "
                    "against the closed form; the symbolic derivation; computed-torque control with and without "
                    "a payload. CSV and PNG files are written to --out. --param and --payload rerun it all "
                    "for your own arm, e.g. --param m2=1.5 --payload m=3,frame=tool.")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="change a parameter of the arm: m1 m2 (kg) l1 l2 lc1 lc2 (m) I1 I2 (kg m^2, about the "
                        "centre of mass) g (m/s^2); repeat it or separate with commas")
    p.add_argument("--payload", metavar="SPEC", help=PAYLOAD_HELP + "; the arm carries it throughout and the "
                   "control section's model does not know it (default there: 1 kg at the tool)")
    p.add_argument("--out", default="nedyn-out", metavar="DIR", help="output folder (default: ./nedyn-out)")
    p.add_argument("--force", action="store_true", help="overwrite existing files in DIR")
    p.set_defaults(func=run)


def run(args):
    from nedyn.cli.staging import staged
    from nedyn.io import check_writable
    from nedyn.kernels import notice
    from nedyn.lecture import control as control_lecture
    from nedyn.lecture.run import FILES, run_lecture
    from nedyn.model.specs import arm_parameters

    params = arm_parameters(",".join(args.param), "--param") if args.param else None
    payload = parse_payload(args.payload) if args.payload is not None else None
    check_folder(args.out)
    check_writable([os.path.join(args.out, name) for name in FILES + control_lecture.FILES], args.force)
    with notice.enabled(seconds=LECTURE_COMPILE_SECONDS), staged(args.out, args.force) as stage:
        text = run_lecture(stage, force=True, params=params, payload=payload)
    # the text names the files where they were written; they now lie in --out
    print(text.replace(stage, args.out.rstrip(os.sep) or os.sep))
