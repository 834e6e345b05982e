"""kinfk: forward kinematics of URDF robots, the way the textbook teaches it.

``T_root_child = T_root_parent @ C_i @ M_i(phi_i)`` accumulated over the tree, batched.

The public API is exactly what this module re-exports (``__all__``): :func:`load`,
:func:`load_string`, :func:`from_yourdfpy` and :func:`find_robot` to get a :class:`Robot`, its :class:`Poses`,
:class:`ReadOptions` (how a file is read, for the viewer and the scene), the
frozen model values it is made of (and the ``Literal`` types of their fields), :func:`check_file` and the errors. The browser view is the
subpackage :mod:`kinfk.view` (``kinfk.view.Viewer``), imported on first access, so ``import
kinfk`` never loads meshcat or trimesh; :func:`check_file` is imported on first use as well (the
report formats stay out of a plain ``load``).
"""

import importlib as _importlib
from typing import TYPE_CHECKING

from .errors import ArgumentError as ArgumentError
from .errors import ConfigurationError as ConfigurationError
from .errors import Finding as Finding
from .errors import InputFileError as InputFileError
from .errors import InvalidRobotError as InvalidRobotError
from .errors import KinfkError as KinfkError
from .errors import Location as Location
from .errors import OutputError as OutputError
from .errors import Severity as Severity
from .errors import UnknownNameError as UnknownNameError
from .errors import URDFSyntaxError as URDFSyntaxError
from .ik import IKResult as IKResult
from .ik import IKTarget as IKTarget
from .loading import from_yourdfpy as from_yourdfpy
from .loading import load as load
from .loading import load_string as load_string
from .model import Collision as Collision
from .model import Geometry as Geometry
from .model import GeometryKind as GeometryKind
from .model import Inertial as Inertial
from .model import Joint as Joint
from .model import JointType as JointType
from .model import Limit as Limit
from .model import Link as Link
from .model import Material as Material
from .model import Mimic as Mimic
from .model import Motion as Motion
from .model import RobotModel as RobotModel
from .model import Visual as Visual
from .poses import Poses as Poses
from .robot import Robot as Robot
from .urdf import find_robot as find_robot
from .urdf.read_options import ReadOptions as ReadOptions

if TYPE_CHECKING:  # what __getattr__ below provides, spelled out for type checkers
    from . import check as check
    from . import view as view
    from .check import check_file as check_file

__version__ = "0.1.0"

__all__ = [
    "ArgumentError",
    "Collision",
    "ConfigurationError",
    "Finding",
    "Geometry",
    "GeometryKind",
    "IKResult",
    "IKTarget",
    "Inertial",
    "InputFileError",
    "InvalidRobotError",
    "Joint",
    "JointType",
    "KinfkError",
    "Limit",
    "Link",
    "Location",
    "Material",
    "Mimic",
    "Motion",
    "OutputError",
    "Poses",
    "ReadOptions",
    "Robot",
    "RobotModel",
    "Severity",
    "URDFSyntaxError",
    "UnknownNameError",
    "Visual",
    "check_file",
    "find_robot",
    "from_yourdfpy",
    "load",
    "load_string",
]

_LAZY = ("check", "check_file", "view")  # attributes imported on first access


def _lazy(name: str) -> object:
    """The module's ``__getattr__`` (PEP 562): called only for names not yet in the module."""
    # Importing a subpackage binds it here, so each import runs once: `kinfk.view` loads meshcat
    # and trimesh, `kinfk.check` json and the report formats, neither of which a plain `load` or
    # `kinfk pose` needs. (`from . import view` would call this again through hasattr, for ever.)
    if name == "view":
        return _importlib.import_module(".view", __name__)
    if name == "check":
        return _importlib.import_module(".check", __name__)
    if name == "check_file":
        function = _importlib.import_module(".check", __name__).check_file
        globals()["check_file"] = function
        return function
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*(name for name in globals() if name != "TYPE_CHECKING"), *_LAZY})


if not TYPE_CHECKING:
    # Hidden from type checkers, which see the names above and the TYPE_CHECKING imports instead:
    # a visible module __getattr__ would make them accept any `kinfk.anything` (and type the
    # package's own `from . import name` of a module that is not there as its return value).
    __getattr__ = _lazy
