"""Simulation, trajectories and model-based control.

:func:`simulate` integrates the forward dynamics in time; :func:`quintic` and :func:`spline`
give reference motions; :class:`ComputedTorque` and :class:`PDGravity` close the loop with
a model of the arm that may differ from the simulated plant.
"""

from .controllers import ComputedTorque, PDGravity
from .result import LimitEvent, SimulationResult
from .simulate import simulate, torque_profile
from .trajectory import Quintic, Spline, Trajectory, constant, quintic, spline

__all__ = ["ComputedTorque", "PDGravity", "LimitEvent", "SimulationResult", "simulate", "torque_profile",
           "Quintic", "Spline", "Trajectory", "constant", "quintic", "spline"]
