"""``nedyn codegen``: the robot's dynamics as C99 source for a controller to link (:func:`nedyn.codegen`).

Writes ``NAME.h`` and ``NAME.c`` into ``--out`` (created when missing), both or neither; existing
files are replaced only with ``--force``.  Exit 2 with one line for bad input.
"""

from __future__ import annotations

import os

from nedyn.cli.common import PAYLOAD_HELP, ROBOT_HELP, CLIError, check_folder, robot_from_args
from nedyn.cli.staging import staged
from nedyn.io import check_writable
from nedyn.literals import c_identifier
from nedyn.unrolled.c_names import check_prefix
from nedyn.unrolled.codegen import FUNCTIONS, LANGUAGES, codegen


def register(subparsers):
    p = subparsers.add_parser(
        "codegen", help="the robot's dynamics as C source for a controller",
        description="Generate the robot's own kernels (the recursion unrolled over its bodies, its numbers folded "
                    "in) as a C99 header NAME.h and source NAME.c: no allocation, fixed sizes, only <math.h>; SI "
                    "units, row-major arrays, world axes, the model's joint order (listed in the header).")
    p.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)
    p.add_argument("--lang", choices=LANGUAGES, default="c", help="the language (default c)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created when missing)")
    p.add_argument("--prefix", metavar="NAME", default=None,
                   help="the C prefix of the files, functions and NAME_DOF (default: the robot's name made a C "
                        "identifier)")
    p.add_argument("--functions", nargs="+", metavar="FUNCTION", default=None,
                   help=f"some of {', '.join(FUNCTIONS)} (default all)")
    p.add_argument("--payload", metavar="SPEC", help=PAYLOAD_HELP)
    p.add_argument("--snap", type=float, default=1e-12, metavar="TOL",
                   help="entries of fixed rotations within TOL of 0 or +-1 are taken as exact (default 1e-12)")
    p.add_argument("--force", action="store_true", help="overwrite existing files in DIR")
    p.set_defaults(func=run)


def run(args):
    functions = [name for item in args.functions for name in item.split(",") if name] if args.functions else None
    unknown = [name for name in functions or () if name not in FUNCTIONS]
    if unknown:
        raise CLIError(f"--functions: unknown {unknown[0]!r}; expected some of {', '.join(FUNCTIONS)}")
    if args.prefix is not None:
        try:
            check_prefix(args.prefix)
        except ValueError as exc:
            raise CLIError(f"--{exc}") from None
    check_folder(args.out)
    robot = robot_from_args(args)
    prefix = args.prefix or c_identifier(robot.name)
    check_writable([os.path.join(args.out, f"{prefix}{ext}") for ext in (".h", ".c")], args.force)
    try:
        files = codegen(robot, args.lang, prefix=prefix, functions=functions, snap=args.snap)
    except ValueError as exc:
        raise CLIError(f"--{exc}" if str(exc).startswith(("snap:", "functions:")) else str(exc)) from None
    with staged(args.out, args.force) as stage:
        for name, text in files.items():
            with open(os.path.join(stage, name), "w", encoding="utf-8") as handle:
                handle.write(text)
    lines = sum(text.count("\n") for text in files.values())
    print(f"nedyn codegen: {robot.name}, {robot.n} joints: {', '.join(files)} in {args.out} ({lines} lines; "
          f"functions {prefix}_{{{','.join(functions or FUNCTIONS)}}})")
    return 0
