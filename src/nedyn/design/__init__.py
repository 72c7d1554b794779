"""Design loads: bearing, gear and motor checks from the joint reaction forces.

- :func:`nedyn.bearing_loads` / ``JointLoads.components`` (the dynamics layer): axial, radial,
  tilting and torque per joint.
- :func:`duty_cycle` -> :class:`DutyCycle`: peaks, rms, catalogue averages along a motion;
  ``duty.check(ratings)`` -> :class:`RatingCheck`: gear, bearing and motor ratings, lives.
- :func:`load_envelope` -> :class:`LoadEnvelope`: the worst loads anywhere in the workspace,
  sampled quasi-randomly and refined, locally or on a Dask cluster.

Formulas, units and conventions: ``docs/design-loads.md``.
"""

from nedyn.design.check import RatingCheck
from nedyn.design.duty import DutyCycle, duty_cycle
from nedyn.design.envelope import LoadEnvelope, load_envelope
from nedyn.design.envelope_search import chunk_worst

__all__ = ["DutyCycle", "LoadEnvelope", "RatingCheck", "chunk_worst", "duty_cycle", "load_envelope"]
