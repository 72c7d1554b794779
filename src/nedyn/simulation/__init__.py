"""Simulation, trajectories and model-based control.

:func:`simulate` integrates the forward dynamics in time; :func:`quintic`, :func:`spline`
and :func:`cycle` (moves and dwells) give reference motions; :class:`ComputedTorque` and
:class:`PDGravity` close the loop with a model of the arm that may differ from the simulated plant,
:class:`LinearQuadratic` holds an equilibrium (an LQR gain on the model's linearisation).
"""

from nedyn.simulation.controllers import ComputedTorque, LinearQuadratic, PDGravity
from nedyn.simulation.result import LimitEvent, SimulationResult
from nedyn.simulation.simulate import simulate, torque_profile
from nedyn.simulation.trajectory import Cycle, Quintic, Spline, Trajectory, constant, cycle, quintic, spline

__all__ = ["ComputedTorque", "Cycle", "LimitEvent", "LinearQuadratic", "PDGravity", "Quintic", "SimulationResult",
           "Spline", "Trajectory", "constant", "cycle", "quintic", "simulate", "spline", "torque_profile"]
