"""What ``--frames`` draws: an axis triad at every link frame and each joint's axis as a rod, sized
by the robot.

A fixed size drew rods longer than a small arm's links (0.15 m on an Interbotix px100, whose
reach is about 0.3 m): the markers are a fraction of the robot's extent, the largest side of the
bounding box of its link origins and drawn parts at the configuration ``Robot.fk`` is given
(the viewer gives q = 0, so the size does not change as the robot moves). The fractions keep the
sizes drawn before for a UR5 (extent 0.93 m: a 0.1 m triad, a 0.15 m rod).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import meshcat.geometry as mg
import numpy as np

from .. import transforms
from .scene import Part, lambert

TRIAD_FRACTION = 0.11  # of the robot's extent: a triad's arm length
AXIS_FRACTION = 0.16  # a joint axis rod's length
AXIS_RADIUS_FRACTION = 1 / 37.5  # of the rod's length
ONE_POINT_EXTENT = 1.0  # metres, for a robot whose frames and parts are all at one point
AXIS_RGBA = (0.9, 0.8, 0.1, 1.0)


def extent(Ts_root_link: Mapping[str, np.ndarray], corners: Mapping[str, Sequence[np.ndarray]]) -> float:
    """The largest side (metres) of the axis-aligned box around every link origin and every corner
    of its drawn parts (``corners``: link -> (8, 3) arrays in the link frame), posed at
    ``Ts_root_link`` (link -> (4, 4))."""
    points = [np.asarray(T, dtype=float)[:3, 3] for T in Ts_root_link.values()]
    for link, arrays in corners.items():
        T = np.asarray(Ts_root_link[link], dtype=float)
        points += [np.asarray(c, dtype=float).reshape(-1, 3) @ T[:3, :3].T + T[:3, 3] for c in arrays]
    stacked = np.vstack([np.reshape(p, (-1, 3)) for p in points])
    size = float(np.ptp(stacked, axis=0).max()) if len(stacked) else 0.0
    return size if np.isfinite(size) and size > 1e-9 else ONE_POINT_EXTENT


def triad(robot_extent: float) -> mg.LineSegments:
    """meshcat's RGB axis triad (x red, y green, z blue) for a robot of ``robot_extent``."""
    return mg.triad(TRIAD_FRACTION * robot_extent)


def axis_rod(axis: np.ndarray, robot_extent: float) -> Part:
    """A thin cylinder along the unit ``axis`` from the joint origin (the child frame at zero)."""
    length = AXIS_FRACTION * robot_extent
    y = np.array([0.0, 1.0, 0.0])
    v = np.cross(y, axis)
    s, c = np.linalg.norm(v), float(y @ axis)
    R = np.eye(3) if s < 1e-12 else transforms.rot_axis(v / s, np.arctan2(s, c))
    if s < 1e-12 and c < 0:
        R = transforms.rot_x(np.pi)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = R @ np.array([0.0, length / 2, 0.0])
    return Part("axis", mg.Cylinder(length, AXIS_RADIUS_FRACTION * length), lambert(AXIS_RGBA), T)
