"""``nedyn eom`` (the symbolic equations of motion) and ``nedyn check`` (a hand-derived term against them)."""

from __future__ import annotations

from . import CLIError

_ROBOT_HELP = "2r (the lecture's arm, symbolic parameters), a .urdf file or a DH table (.toml, .yaml)"


def register(subparsers):
    p = subparsers.add_parser(
        "eom", help="symbolic equations of motion (Newton-Euler or Lagrange-Euler)",
        description="Print the closed-form equations of motion tau = H(theta) thetaddot + centripetal + Coriolis "
                    "+ gravity, derived symbolically.")
    _common(p)
    p.add_argument("--format", choices=("text", "latex", "markdown"), default="text")
    p.add_argument("--steps", action="store_true",
                   help="also print the per-link balances and the eliminations (Newton-Euler)")
    p.set_defaults(func=run_eom)

    c = subparsers.add_parser(
        "check", help="check a hand-derived term of the equations of motion",
        description="Compare a term (M[0,0], centripetal[0,1], coriolis[0,0], gravity[1], tau[0], C[1,0]; "
                    "indices from 0) with the derived one.  Exit 0 on a match, 1 with the difference otherwise.")
    _common(c)
    c.add_argument("--term", required=True, help='e.g. "M[0,0]"')
    c.add_argument("--expr", required=True,
                   help='e.g. "m1*lc1**2 + I1 + m2*(l1**2 + lc2**2 + 2*l1*lc2*cos(theta2)) + I2"; '
                        "joints as theta1/q1, thetadot1/qd1, thetaddot1/qdd1")
    c.set_defaults(func=run_check)


def _common(parser):
    parser.add_argument("--robot", default="2r", help=_ROBOT_HELP + " (default 2r)")
    parser.add_argument("--method", choices=("newton-euler", "lagrange"), default="newton-euler")


def _robot(spec):
    import nedyn
    from nedyn.robot_io import load_robot

    if spec in ("2r", "planar_2r", "lecture"):
        return nedyn.planar_2r(symbolic=True)
    return load_robot(spec)


def run_eom(args):
    from nedyn.symbolic import derive

    if args.steps and args.method != "newton-euler":
        raise CLIError("--steps: the per-link balances belong to --method newton-euler")
    eom = derive(_robot(args.robot), method=args.method)
    if args.format == "text":
        print(eom.text(steps=args.steps))
    elif args.format == "markdown":
        print(eom.markdown(steps=args.steps), end="")
    else:
        print(eom.latex(steps=args.steps))
    return 0


def run_check(args):
    from nedyn.symbolic import derive

    eom = derive(_robot(args.robot), method=args.method)
    result = eom.check(args.term, args.expr)
    print(result)
    return 0 if result.ok else 1
