"""nedyn: dynamics of robot manipulators around the recursive Newton-Euler formulation.

Models: :class:`Robot` from :func:`planar_2r`, :func:`from_dh` or :func:`from_urdf`.
Dynamics: :func:`inverse_dynamics`, :func:`joint_loads` (reaction forces at every joint),
:func:`link_kinematics`, the terms of the equation of motion, forward dynamics, simulation,
control and payload identification.  Arrays in, arrays out: ``(n,)`` or ``(..., n)``.

Importing nedyn loads only the names' table below: each public name is imported from its
module on first use, so ``import nedyn`` takes milliseconds and numba, SciPy's heavy parts,
SymPy and matplotlib load only when a function needs them.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False             # not typing.TYPE_CHECKING: `import nedyn` does not load typing (3 ms)
if TYPE_CHECKING:
    from typing import Any

__version__ = "0.1.0"

# public name -> module (relative to the package) that defines it
_EXPORTS = {
    ".errors": ("CacheWarning", "DataFileError", "ModelError", "ModelWarning", "OutputExistsError"),
    ".model.body": ("Body", "Frame", "Mimic"),
    ".model.robot": ("Robot",),
    ".model.builders": ("DHLink", "from_dh", "lecture_arm", "planar_2r"),
    ".model.urdf": ("from_urdf",),
    ".model.dh_files": ("from_dh_file",),
    ".model.specs": ("load_robot", "parse_payload"),
    ".dynamics.inverse": ("inverse_dynamics",),
    ".dynamics.loads": ("JointLoads", "joint_loads"),
    ".dynamics.components": ("BearingLoads", "bearing_loads"),
    ".dynamics.kinematics": ("LinkKinematics", "body_poses", "external_wrench", "frame_pose", "link_kinematics"),
    ".dynamics.terms": ("coriolis_matrix", "gravity_torques", "jacobian", "kinetic_energy", "mass_matrix",
                        "nonlinear_effects", "potential_energy"),
    ".dynamics.forward": ("forward_dynamics",),
    ".dynamics.prepared": ("Prepared", "prepare"),
    ".dynamics.derivatives": ("ForwardDynamicsDerivatives", "InverseDynamicsDerivatives", "JointLoadsDerivatives",
                              "forward_dynamics_derivatives", "inverse_dynamics_derivatives",
                              "joint_loads_derivatives"),
    ".dynamics.sensitivity": ("PayloadSensitivity", "payload_sensitivity", "point_mass_direction"),
    ".dynamics.linearize": ("Linearization", "linearize"),
    ".dynamics.split": ("TorqueTerms", "torque_terms"),
    ".design": ("DutyCycle", "LoadEnvelope", "RatingCheck", "duty_cycle", "load_envelope"),
    ".logs.log": ("Log",),
    ".logs.read": ("read_log",),
    ".kernels.runner": ("get_num_threads", "set_num_threads"),
    ".unrolled.generated": ("specialize",),
    ".simulation": ("ComputedTorque", "LinearQuadratic", "PDGravity", "SimulationResult", "quintic", "simulate",
                    "spline", "torque_profile"),
    ".identification": ("BaseParameters", "FourierTrajectory", "IdentificationWarning", "LoadData", "PayloadEstimate",
                        "StaticEstimate", "base_parameters", "excitation_trajectory", "identify_payload",
                        "identify_payload_ft", "identify_payload_static", "inertial_parameters", "load_data_inertia",
                        "parse_load_data", "regressor", "static_poses"),
    ".unrolled.codegen": ("codegen",),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}
_SUBPACKAGES = ("model", "kernels", "unrolled", "dynamics", "logs", "design", "identification", "simulation",
                "symbolic", "plotting", "lecture", "cli")

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module, __name__), name)
        globals()[name] = value          # later lookups skip this function
        return value
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'nedyn' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE) | set(_SUBPACKAGES))
