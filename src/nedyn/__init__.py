"""nedyn: dynamics of robot manipulators around the recursive Newton-Euler formulation.

Models: :class:`Robot` from :func:`planar_2r`, :func:`from_dh` or :func:`from_urdf`.
Dynamics: :func:`inverse_dynamics`, :func:`joint_loads` (reaction forces at every joint),
:func:`link_kinematics`.  Arrays in, arrays out: ``(n,)`` or ``(..., n)``.
"""

from .errors import ModelError
from .model import Body, Frame, Robot
from .builders import DHLink, from_dh, planar_2r
from .urdf import from_urdf
from .dynamics import (JointLoads, LinkKinematics, body_poses, external_wrench, frame_pose, inverse_dynamics,
                       joint_loads, link_kinematics)

__version__ = "0.1.0"

__all__ = [
    "ModelError", "Body", "Frame", "Robot", "DHLink", "from_dh", "planar_2r", "from_urdf",
    "JointLoads", "LinkKinematics", "body_poses", "external_wrench", "frame_pose", "inverse_dynamics",
    "joint_loads", "link_kinematics",
]
