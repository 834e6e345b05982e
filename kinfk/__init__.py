"""kinfk: forward kinematics of URDF robots, the way the textbook teaches it.

``T_root_child = T_root_parent @ C_i @ M_i(phi_i)`` accumulated over the tree, batched.
"""

from .errors import (
    ArgumentError,
    ConfigurationError,
    Finding,
    InputFileError,
    InvalidRobotError,
    KinfkError,
    Location,
    OutputError,
    UnknownNameError,
    URDFSyntaxError,
    UsageError,
)
from .model import Joint, Limit, Link, Mimic, Motion, RobotModel
from .robot import Robot, load, load_string
from .urdf.names import find_robot

__version__ = "0.1.0"

__all__ = [
    "ArgumentError",
    "ConfigurationError",
    "Finding",
    "InputFileError",
    "InvalidRobotError",
    "Joint",
    "KinfkError",
    "Limit",
    "Link",
    "Location",
    "Mimic",
    "Motion",
    "OutputError",
    "Robot",
    "RobotModel",
    "URDFSyntaxError",
    "UnknownNameError",
    "UsageError",
    "find_robot",
    "load",
    "load_string",
]
