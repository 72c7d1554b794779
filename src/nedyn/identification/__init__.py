"""Identification of inertial parameters: the regressor, identifiability, excitation, payload calibration.

* :func:`regressor`, :func:`inertial_parameters`: the dynamics in linear form tau = Y pi.
* :func:`base_parameters`: which combinations of pi the joint torques determine.
* :func:`excitation_trajectory`: a periodic motion that excites a payload well.
* :func:`identify_payload`: a load's mass, centre of mass and inertia from logged q and tau.
* :func:`identify_payload_static`, :func:`static_poses`: a quick mass check from a few static poses.
* :func:`identify_payload_ft`: the same ten parameters from a wrist force/torque sensor.
* :func:`load_data`, :meth:`PayloadEstimate.to_load_data`, :func:`load_data_inertia`: a payload as
  KUKA, ABB, UR, URDF or nedyn load data, and back; :func:`parse_load_data`: a controller's text read in.
"""

from nedyn.identification.base_parameters import BaseParameters, base_parameters
from nedyn.identification.estimate import PayloadEstimate
from nedyn.identification.excitation import FourierTrajectory, excitation_trajectory
from nedyn.identification.ft import identify_payload_ft
from nedyn.identification.load_data import LoadData, load_data, load_data_inertia, parse_load_data
from nedyn.identification.payload import IdentificationWarning, identify_payload
from nedyn.identification.regressor import inertial_parameters, parameter_names, regressor
from nedyn.identification.static import StaticEstimate, identify_payload_static, static_poses

__all__ = ["BaseParameters", "FourierTrajectory", "IdentificationWarning", "LoadData", "PayloadEstimate",
           "StaticEstimate", "base_parameters", "excitation_trajectory", "identify_payload", "identify_payload_ft",
           "identify_payload_static", "inertial_parameters", "load_data", "load_data_inertia", "parameter_names",
           "parse_load_data", "regressor", "static_poses"]
