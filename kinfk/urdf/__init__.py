"""URDF and xacro text -> :class:`~kinfk.model.RobotModel` and findings.

Safe XML (:mod:`.safexml`), the element readers (:mod:`.document`, :mod:`.joint`, :mod:`.link`,
:mod:`.vocabulary`), the tree (:mod:`.tree`), a plain file's kinematics read first (:mod:`.kinematics`), xacro expansion in a sandbox (:mod:`.xacro`),
package and mesh resolution (:mod:`.packages`, :mod:`.meshes`) and installed descriptions by name
(:mod:`.names`). Nothing here solves kinematics or draws.
"""

from .kinematics import read_plain as read_plain
from .names import find_robot as find_robot
from .reader import Analysis as Analysis
from .reader import analyse as analyse
from .reader import load as load
from .reader import parse as parse
from .reader import read_file as read_file
from .reader import read_robot_file as read_robot_file
