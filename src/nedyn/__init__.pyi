# Generated from the name table of __init__.py by tests/test_stub.py: run `python tests/test_stub.py`
# after changing the table (tests/test_stub.py fails until then).  Types the lazily loaded names.

from . import cli as cli
from . import design as design
from . import dynamics as dynamics
from . import identification as identification
from . import kernels as kernels
from . import lecture as lecture
from . import logs as logs
from . import model as model
from . import plotting as plotting
from . import simulation as simulation
from . import symbolic as symbolic
from . import unrolled as unrolled
from .design import DutyCycle as DutyCycle
from .design import LoadEnvelope as LoadEnvelope
from .design import RatingCheck as RatingCheck
from .design import duty_cycle as duty_cycle
from .design import load_envelope as load_envelope
from .dynamics.components import BearingLoads as BearingLoads
from .dynamics.components import bearing_loads as bearing_loads
from .dynamics.derivatives import ForwardDynamicsDerivatives as ForwardDynamicsDerivatives
from .dynamics.derivatives import InverseDynamicsDerivatives as InverseDynamicsDerivatives
from .dynamics.derivatives import JointLoadsDerivatives as JointLoadsDerivatives
from .dynamics.derivatives import forward_dynamics_derivatives as forward_dynamics_derivatives
from .dynamics.derivatives import inverse_dynamics_derivatives as inverse_dynamics_derivatives
from .dynamics.derivatives import joint_loads_derivatives as joint_loads_derivatives
from .dynamics.forward import forward_dynamics as forward_dynamics
from .dynamics.inverse import inverse_dynamics as inverse_dynamics
from .dynamics.kinematics import LinkKinematics as LinkKinematics
from .dynamics.kinematics import body_poses as body_poses
from .dynamics.kinematics import external_wrench as external_wrench
from .dynamics.kinematics import frame_pose as frame_pose
from .dynamics.kinematics import link_kinematics as link_kinematics
from .dynamics.linearize import Linearization as Linearization
from .dynamics.linearize import linearize as linearize
from .dynamics.loads import JointLoads as JointLoads
from .dynamics.loads import joint_loads as joint_loads
from .dynamics.prepared import Prepared as Prepared
from .dynamics.prepared import prepare as prepare
from .dynamics.sensitivity import PayloadSensitivity as PayloadSensitivity
from .dynamics.sensitivity import payload_sensitivity as payload_sensitivity
from .dynamics.sensitivity import point_mass_direction as point_mass_direction
from .dynamics.split import TorqueTerms as TorqueTerms
from .dynamics.split import torque_terms as torque_terms
from .dynamics.terms import coriolis_matrix as coriolis_matrix
from .dynamics.terms import gravity_torques as gravity_torques
from .dynamics.terms import jacobian as jacobian
from .dynamics.terms import kinetic_energy as kinetic_energy
from .dynamics.terms import mass_matrix as mass_matrix
from .dynamics.terms import nonlinear_effects as nonlinear_effects
from .dynamics.terms import potential_energy as potential_energy
from .errors import CacheWarning as CacheWarning
from .errors import DataFileError as DataFileError
from .errors import ModelError as ModelError
from .errors import ModelWarning as ModelWarning
from .errors import OutputExistsError as OutputExistsError
from .identification import BaseParameters as BaseParameters
from .identification import FourierTrajectory as FourierTrajectory
from .identification import IdentificationWarning as IdentificationWarning
from .identification import LoadData as LoadData
from .identification import PayloadEstimate as PayloadEstimate
from .identification import StaticEstimate as StaticEstimate
from .identification import base_parameters as base_parameters
from .identification import excitation_trajectory as excitation_trajectory
from .identification import identify_payload as identify_payload
from .identification import identify_payload_ft as identify_payload_ft
from .identification import identify_payload_static as identify_payload_static
from .identification import inertial_parameters as inertial_parameters
from .identification import load_data_inertia as load_data_inertia
from .identification import parse_load_data as parse_load_data
from .identification import regressor as regressor
from .identification import static_poses as static_poses
from .kernels.runner import get_num_threads as get_num_threads
from .kernels.runner import set_num_threads as set_num_threads
from .logs.log import Log as Log
from .logs.read import read_log as read_log
from .model.body import Body as Body
from .model.body import Frame as Frame
from .model.body import Mimic as Mimic
from .model.builders import DHLink as DHLink
from .model.builders import from_dh as from_dh
from .model.builders import lecture_arm as lecture_arm
from .model.builders import planar_2r as planar_2r
from .model.dh_files import from_dh_file as from_dh_file
from .model.robot import Robot as Robot
from .model.specs import load_robot as load_robot
from .model.specs import parse_payload as parse_payload
from .model.urdf import from_urdf as from_urdf
from .simulation import ComputedTorque as ComputedTorque
from .simulation import LinearQuadratic as LinearQuadratic
from .simulation import PDGravity as PDGravity
from .simulation import SimulationResult as SimulationResult
from .simulation import quintic as quintic
from .simulation import simulate as simulate
from .simulation import spline as spline
from .simulation import torque_profile as torque_profile
from .unrolled.codegen import codegen as codegen
from .unrolled.generated import specialize as specialize

__version__: str

__all__ = [
    'BaseParameters',
    'BearingLoads',
    'Body',
    'CacheWarning',
    'ComputedTorque',
    'DHLink',
    'DataFileError',
    'DutyCycle',
    'ForwardDynamicsDerivatives',
    'FourierTrajectory',
    'Frame',
    'IdentificationWarning',
    'InverseDynamicsDerivatives',
    'JointLoads',
    'JointLoadsDerivatives',
    'LinearQuadratic',
    'Linearization',
    'LinkKinematics',
    'LoadData',
    'LoadEnvelope',
    'Log',
    'Mimic',
    'ModelError',
    'ModelWarning',
    'OutputExistsError',
    'PDGravity',
    'PayloadEstimate',
    'PayloadSensitivity',
    'Prepared',
    'RatingCheck',
    'Robot',
    'SimulationResult',
    'StaticEstimate',
    'TorqueTerms',
    'base_parameters',
    'bearing_loads',
    'body_poses',
    'codegen',
    'coriolis_matrix',
    'duty_cycle',
    'excitation_trajectory',
    'external_wrench',
    'forward_dynamics',
    'forward_dynamics_derivatives',
    'frame_pose',
    'from_dh',
    'from_dh_file',
    'from_urdf',
    'get_num_threads',
    'gravity_torques',
    'identify_payload',
    'identify_payload_ft',
    'identify_payload_static',
    'inertial_parameters',
    'inverse_dynamics',
    'inverse_dynamics_derivatives',
    'jacobian',
    'joint_loads',
    'joint_loads_derivatives',
    'kinetic_energy',
    'lecture_arm',
    'linearize',
    'link_kinematics',
    'load_data_inertia',
    'load_envelope',
    'load_robot',
    'mass_matrix',
    'nonlinear_effects',
    'parse_load_data',
    'parse_payload',
    'payload_sensitivity',
    'planar_2r',
    'point_mass_direction',
    'potential_energy',
    'prepare',
    'quintic',
    'read_log',
    'regressor',
    'set_num_threads',
    'simulate',
    'specialize',
    'spline',
    'static_poses',
    'torque_profile',
    'torque_terms',
]

def __dir__() -> list[str]: ...
