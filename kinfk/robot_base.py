"""What a loaded robot is: its names, joints, links and limits, read from its frozen model.

:class:`RobotBase` is the part of :class:`kinfk.Robot` that computes nothing (kinfk/robot.py adds
the solver settings and forward kinematics); users meet it only as ``Robot``.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from . import configuration
from .errors import Finding, UnknownNameError
from .model import Joint, Link, RobotModel

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .typing import Array


class RobotBase:
    """The names, joints, links and limits of ``model`` (see :class:`kinfk.Robot`)."""

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        self._joint_by_name = {j.name: j for j in model.joints}
        self._joint_set = frozenset(model.joint_names)
        self._link_by_name = {link.name: link for link in model.links}
        self._link_names = (model.root, *(j.child for j in model.joints))  # the solver's order: the tree's

    # --- what the robot is -------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The ``<robot name>``."""
        return self.model.name

    @property
    def findings(self) -> tuple[Finding, ...]:
        """What ``kinfk check`` reports from the file itself (none of it blocking: errors that leave
        the poses defined, warnings, infos), in file order. Mesh files are not looked at here."""
        return self.model.findings

    @property
    def root(self) -> str:
        """The root link: the frame every pose is expressed in."""
        return self.model.root

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Independent 1-DoF joints (revolute, continuous, prismatic; no mimic followers), in file order.

        This is the order of ``q``.
        """
        return self.model.joint_names

    @property
    def dof(self) -> int:
        """``len(joint_names)``."""
        return len(self.model.joint_names)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every link, root first, then in topological (depth-first, file-order) order."""
        return self._link_names

    @property
    def joints(self) -> tuple[Joint, ...]:
        """Every joint, in topological order."""
        return self.model.joints

    @cached_property
    def floating_joints(self) -> tuple[str, ...]:
        """Floating joints, set through ``fk(..., floating={name: T})``."""
        return tuple(j.name for j in self.model.joints if j.type == "floating")

    @cached_property
    def planar_joints(self) -> tuple[str, ...]:
        """Planar joints, set through ``fk(..., planar={name: (u, v, angle_rad)})``."""
        return tuple(j.name for j in self.model.joints if j.type == "planar")

    @cached_property
    def limits(self) -> tuple[Array, Array]:
        """``(lower, upper)`` read-only arrays in ``joint_names`` order; -inf/inf for continuous joints."""
        lower = np.array([self._bound(n, 0) for n in self.joint_names], dtype=float)
        upper = np.array([self._bound(n, 1) for n in self.joint_names], dtype=float)
        lower.setflags(write=False)  # cached and shared by every caller: writing would change the robot
        upper.setflags(write=False)
        return lower, upper

    def _bound(self, name: str, which: int) -> float:
        limit = self._joint_by_name[name].limit
        value = None if limit is None else (limit.lower, limit.upper)[which]
        return (-np.inf, np.inf)[which] if value is None else value

    def joint(self, name: str) -> Joint:
        """The joint called ``name`` (its C_i as ``.origin``, ``.axis``, ``.motion``, ``.limit``).

        Args:
            name: any joint, fixed, mimic, floating and planar ones included.

        Returns:
            the frozen :class:`~kinfk.Joint` (``origin`` (4, 4) T_parent_jointframe, ``axis`` (3,) unit).

        Raises:
            UnknownNameError: the robot has no joint ``name``; the message lists close matches.
        """
        if name not in self._joint_by_name:
            raise UnknownNameError("joint", name, self._joint_by_name, self.name)
        return self._joint_by_name[name]

    def link(self, name: str) -> Link:
        """The link called ``name``.

        Args:
            name: one of :attr:`link_names`.

        Returns:
            the frozen :class:`~kinfk.Link` (its inertial, visuals and collisions).

        Raises:
            UnknownNameError: the robot has no link ``name``; the message lists close matches.
        """
        if name not in self._link_by_name:
            raise UnknownNameError("link", name, self.link_names, self.name)
        return self._link_by_name[name]

    def configuration(self, values: Mapping[str, ArrayLike] | None = None, default: float = 0.0) -> Array:
        """``q`` in :attr:`joint_names` order from a mapping that may leave joints out.

        The bridge between names and :meth:`fk`'s vector, doing what ``kinfk pose -q`` does with the
        joints not given; ``fk`` itself refuses a mapping that misses a joint, so a forgotten joint
        is never a silent zero there.

        >>> q = robot.configuration({"elbow_joint": 0.5})   # (dof,), every other joint at 0
        >>> robot.fk(q)["tool0"]

        Args:
            values: joint name -> value (radians; metres for prismatic joints), each a number or a
                shape (N,) array; None names none.
            default: the value of every joint of :attr:`joint_names` that ``values`` leaves out.

        Returns:
            a new array, shape (dof,), or (N, dof) when a value is an (N,) array (numbers repeat).

        Raises:
            UnknownNameError: ``values`` names a joint that is not in :attr:`joint_names` (fixed,
                mimic, floating and planar joints included); the message lists close matches.
            ConfigurationError: a value or ``default`` is not finite numbers, a value is not a
                number or (N,) array, or the arrays' lengths differ.
        """
        return configuration.partial(values, default, self.joint_names, self._joint_set, self.name)
