"""The derivation for ``nedyn lecture``: the lecture's two-link arm from the per-link balances
to the closed form, Newton-Euler against Lagrange-Euler, and the slide's two misprints checked."""

from __future__ import annotations

from nedyn.symbolic import algebra, derive
from nedyn.symbolic.forms import normal_form
from nedyn.symbolic.printing import matrix_form_text

# The slide's printed terms (NPTEL lecture 39, "Terms of Generalized Inertia Matrix"), and the
# corrected ones (Asada, Introduction to Robotics, ch. 7; Spong, Robot Modeling and Control):
# (term, label, printed, corrected, what is wrong)
SLIDE_TERMS = (
    ("M[0,0]", "I11", "m1*lc1**2 + I1 + m2*(l1**2 + l2**2 + 2*l1*l2*cos(theta2)) + I2",
     "m1*lc1**2 + I1 + m2*(l1**2 + lc2**2 + 2*l1*lc2*cos(theta2)) + I2", "l2 printed where lc2 belongs"),
    ("M[0,1]", "I12", "m2*(lc2**2 + l2*lc2*cos(theta2)) + I2",
     "m2*(lc2**2 + l1*lc2*cos(theta2)) + I2", "l2*lc2 printed where l1*lc2 belongs"),
)


def lecture_section() -> str:
    """The text block of the symbolic derivation for the lecture's planar 2R arm."""
    import nedyn

    robot = nedyn.planar_2r(symbolic=True)
    ne = derive(robot, "newton-euler")
    le = derive(robot, "lagrange")
    steps = ne.link_equations
    out = ["Symbolic equations of motion of the two-link arm (nedyn.symbolic)",
           "==================================================================", "",
           steps.text(), "", "Closed form (Newton-Euler, reaction forces eliminated):",
           "  " + matrix_form_text(ne)]
    for _, label, _, expr in ne.entries():
        out.append(f"  {label} = {algebra.text(expr)}")
    out += ["", "Newton-Euler against Lagrange-Euler (from each link's kinetic and potential energy),",
            "compared exactly in the trigonometric normal form, term by term:"]
    j = ne.joints
    same = []
    for name, label, index, _ in ne.entries():
        ok = normal_form(ne.exact[name][index] - le.exact[name][index], j) == 0
        same.append(ok)
        out.append(f"  {label}: {'equal' if ok else 'DIFFERENT'}")
    out.append(f"  the two methods agree: {ne.equals(le) and all(same)}")
    out += ["", "The slide's inertia terms, checked with `nedyn check` (derived - given):"]
    for term, label, printed, corrected, why in SLIDE_TERMS:
        bad, good = ne.check(term, printed), ne.check(term, corrected)
        out.append(f"  {label} as printed: {algebra.text(bad.given)}")
        out.append(f"    -> {'match' if bad.ok else 'WRONG'}; difference {algebra.text(bad.difference)} ({why})")
        out.append(f"  {label} corrected:  {algebra.text(good.given)}")
        out.append(f"    -> {'match' if good.ok else 'still wrong: ' + algebra.text(good.difference)}")
    return "\n".join(out) + "\n"

