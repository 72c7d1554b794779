"""Symbolic equations of motion: Newton-Euler with the reaction forces eliminated, Lagrange-Euler,
the closed form, checks of hand-derived terms, and code from the result.

Importing :mod:`nedyn` does not import SymPy; this package does.

>>> import nedyn
>>> from nedyn.symbolic import derive
>>> eom = derive(nedyn.planar_2r(symbolic=True))
>>> eom.check("M[1,1]", "m2*lc2**2 + I2").ok
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from nedyn.symbolic.eom import EquationsOfMotion, TermCheck

if TYPE_CHECKING:
    from collections.abc import Callable

    from nedyn.model.robot import Robot
    from nedyn.symbolic.balances import LinkEquations
    from nedyn.symbolic.lagrange import LagrangeSteps

METHODS = ("newton-euler", "lagrange")


def derive(robot: Robot, method: str = "newton-euler", simplify: bool | None = None) -> EquationsOfMotion:
    """Equations of motion of ``robot`` in closed form.

    Parameters
    ----------
    robot : nedyn.Robot
        Symbolic (SymPy parameters, e.g. ``nedyn.planar_2r(symbolic=True)``) or numeric.
    method : {"newton-euler", "lagrange"}
        Newton-Euler: the recursion of :mod:`nedyn.kernels.rne` over SymPy objects, with
        :attr:`EquationsOfMotion.link_equations`.  Lagrange: from each body's kinetic and
        potential energy.
    simplify : bool, optional
        Expand every torque into its unique trigonometric normal form and simplify each entry.
        Default: for robots of up to 3 joints; larger ones keep the recursion's nested
        expressions (fast, compact after CSE, the right input for :meth:`EquationsOfMotion.code`).
        ``True`` is refused beyond 5 joints (ValueError), where it would run for minutes.

    Returns
    -------
    EquationsOfMotion
    """
    from nedyn.dynamics.reduction import independent_only
    from nedyn.model.robot import Robot
    from nedyn.symbolic import algebra, lagrange, newton_euler

    if not isinstance(robot, Robot):
        raise ValueError(f"robot: expected a nedyn.Robot, got {type(robot).__name__}")
    independent_only(robot, "derive")
    if method not in METHODS:
        raise ValueError(f"method: expected 'newton-euler' or 'lagrange', got {method!r}")
    key = method
    bodies, gravity = algebra.body_params(robot)
    joints = algebra.Joints.make([b.revolute for b in bodies])
    simplified = joints.n <= algebra.SIMPLIFY_UP_TO if simplify is None else bool(simplify)
    if simplified and joints.n > algebra.EXPAND_AT_MOST:
        raise ValueError(f"simplify=True: expanding the torques of a {joints.n}-joint robot into normal form takes "
                         f"minutes and gives pages per entry (allowed up to {algebra.EXPAND_AT_MOST} joints; measured "
                         "2 s for 4 and 7 s for 5 Puma joints); use simplify=False and .code()")
    steps: Callable[[], LinkEquations | LagrangeSteps]
    if key == "newton-euler":
        from nedyn.symbolic.balances import link_equations

        tau = newton_euler.torques(bodies, gravity, joints)

        def steps() -> LinkEquations:        # built on first use
            return link_equations(bodies, gravity, joints, robot, simplified)
    else:
        derivation = lagrange.steps(bodies, gravity, joints, simplify=simplified)
        tau = derivation.torques

        def steps() -> LagrangeSteps:         # the energies and derivatives the torques came from
            return derivation
    return EquationsOfMotion(robot, key, joints, bodies, tau, simplified, steps)


__all__ = ["EquationsOfMotion", "TermCheck", "derive"]
