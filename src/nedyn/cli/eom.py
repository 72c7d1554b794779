"""``nedyn eom`` (the symbolic equations of motion) and ``nedyn check`` (a hand-derived term against them)."""

from __future__ import annotations

from nedyn.cli.common import PAYLOAD_HELP, CLIError
from nedyn.model.specs import parse_payload

_ROBOT_HELP = ("2r (the lecture's arm in symbols m1 m2 l1 l2 lc1 lc2 I1 I2 g), 2r:g=9.81,l2=0.8 (those values "
               "put in, the rest symbols), a .urdf file or a DH table (.toml, .yaml; its values may name symbols, "
               "e.g. a = \"l1\")")
_CHECK_EXAMPLE = ('example: nedyn check --term H11 "m1*lc1**2 + I1 + m2*(l1**2 + lc2**2 + 2*l1*lc2*cos(theta2)) + I2"'
                  '; nedyn check --term c11 --expr="-2*m2*l1*lc2*sin(theta2)"')


def register(subparsers):
    p = subparsers.add_parser(
        "eom", help="symbolic equations of motion (Newton-Euler or Lagrange-Euler)",
        description="Print the closed-form equations of motion tau = H(theta) thetaddot + centripetal + Coriolis "
                    "+ gravity, derived symbolically: the matrix form, each torque by its terms, every term.")
    _common(p)
    p.add_argument("--format", choices=("text", "latex", "markdown"), default="text")
    p.add_argument("--steps", action="store_true",
                   help="also print the steps: the per-link balances, the kinematics of every link and the "
                        "eliminations (Newton-Euler); T, V, dL/dthetadot, d/dt dL/dthetadot and dL/dtheta per joint "
                        "(--method lagrange)")
    p.add_argument("--standalone", action="store_true",
                   help="--format latex: a complete LaTeX document (pdflatex and lualatex compile it) instead of a "
                        "fragment")
    p.set_defaults(func=run_eom)

    c = subparsers.add_parser(
        "check", help="check a hand-derived term of the equations of motion",
        description="Compare a term with the derived one; exit 0 on a match, 1 with the difference otherwise. "
                    "Terms by the names printed by nedyn eom, counted from 1: H11..Hnn (inertia), h12 or h122 "
                    "(centripetal: the coefficient of thetadot2^2 in tau1), c11 or h112 (Coriolis: the "
                    "coefficient of thetadot1*thetadot2 in tau1), G1 or gamma1 (gravity), tau1; or numpy-style "
                    "M[0,0], centripetal[0,1], coriolis[0,0], gravity[1], tau[0], C[1,0] (from 0).",
        epilog=_CHECK_EXAMPLE)
    _common(c)
    c.add_argument("--term", required=True, help='e.g. "H11", "h122", "c11", "G2" or "M[0,0]"')
    c.add_argument("expression", nargs="?", default=None, metavar="EXPR",
                   help="the hand-derived expression (or give it as --expr=...)")
    c.add_argument("--expr", default=None, metavar="EXPR",
                   help='e.g. "m1*lc1**2 + I1 + m2*(l1**2 + lc2**2 + 2*l1*lc2*cos(theta2)) + I2"; '
                        "joints as theta1/q1, thetadot1/qd1, thetaddot1/qdd1; a leading minus works: "
                        '--expr "-2*m2*l1*lc2*sin(theta2)"')
    c.set_defaults(func=run_check)


def prepare_argv(argv):
    """Let an expression start with a minus: ``--expr -2*x`` and a positional ``-2*x`` become ``--expr=-2*x``
    (argparse would take them for options)."""
    if not argv or argv[0] != "check":
        return argv
    out, i = [], 0
    while i < len(argv):
        token = argv[i]
        if token == "--expr" and i + 1 < len(argv) and argv[i + 1].startswith("-") and argv[i + 1] != "--":
            out.append("--expr=" + argv[i + 1])
            i += 2
            continue
        if token.startswith("-") and not token.startswith("--") and token not in ("-h",):
            token = "--expr=" + token
        out.append(token)
        i += 1
    return out


def _common(parser):
    parser.add_argument("--robot", default="2r", help=_ROBOT_HELP + " (default 2r)")
    parser.add_argument("--payload", metavar="SPEC", help=PAYLOAD_HELP + "; e.g. m=3,frame=tool: a point mass at "
                        "the 2r's tip adds 3*l2**2 to H22")
    parser.add_argument("--method", choices=("newton-euler", "lagrange"), default="newton-euler")


def _robot(args):
    import nedyn
    from nedyn.model.specs import load_robot, split_arm_spec

    params = split_arm_spec(args.robot)
    robot = nedyn.planar_2r(symbolic=True, **params) if params is not None else load_robot(args.robot)
    return robot.with_payload(**parse_payload(args.payload)) if args.payload is not None else robot


def run_eom(args):
    from nedyn.symbolic import derive

    if args.standalone and args.format != "latex":
        raise CLIError("--standalone: a complete document is made for --format latex")
    eom = derive(_robot(args), method=args.method)
    if args.format == "text":
        print(eom.text(steps=args.steps))
    elif args.format == "markdown":
        print(eom.markdown(steps=args.steps), end="")
    else:
        print(eom.latex(steps=args.steps, standalone=args.standalone), end="" if args.standalone else "\n")
    return 0


def run_check(args):
    from nedyn.symbolic import derive

    if (args.expression is None) == (args.expr is None):
        raise CLIError("check: give the expression once, as EXPR or --expr=EXPR; " + _CHECK_EXAMPLE)
    eom = derive(_robot(args), method=args.method)
    result = eom.check(args.term, args.expr if args.expr is not None else args.expression)
    print(result)
    return 0 if result.ok else 1
