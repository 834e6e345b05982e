"""What a loaded robot is: its names, joints, links and limits, read from its frozen model.

:class:`RobotBase` is the part of :class:`kinfk.Robot` that computes nothing (kinfk/robot.py adds
the solver settings and forward kinematics); users meet it only as ``Robot``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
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
        """``(lower, upper)``: two read-only float64 arrays of shape (dof,), in :attr:`joint_names`
        order (the order of ``q``, so ``np.clip(q, *robot.limits)`` works), in radians for revolute
        joints and metres for prismatic ones, ``lower[i] <= upper[i]``.

        A joint with no bounds gives ``-inf`` and ``inf``: a continuous joint, a revolute or prismatic
        joint without ``<limit>`` and one whose lower bound exceeds its upper (both reported in
        :attr:`findings`). A ``<limit>`` that leaves out ``lower`` or ``upper`` gives 0 there, as urdfdom
        reads it. Mimic, fixed, floating and planar joints are not in ``q`` and have no entry.
        """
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

    def configuration_from(self, q: ArrayLike, joint_names: Iterable[str]) -> Array:
        """``q`` given in another tool's joint order, in :attr:`joint_names` order.

        pinocchio, MuJoCo or a dataset may order the same joints otherwise (pinocchio orders
        Baxter's left arm before its right one, kinfk keeps the file's order): passing their ``q``
        straight to :meth:`fk` gives poses of the wrong configuration, without an error.

        >>> names = [n for n, j in zip(model.names[1:], model.joints[1:]) if j.nq == 1]  # pinocchio
        >>> robot.fk(robot.configuration_from(q_pinocchio, names))

        Args:
            q: joint values (radians; metres for prismatic joints), shape (k,) or (N, k), one
                column per name of ``joint_names``.
            joint_names: the order of ``q``'s columns: every joint of :attr:`joint_names`, each
                once, and no other (mimic followers, fixed, floating and planar joints are not
                in ``q``: leave their columns out).

        Returns:
            a new array, shape (dof,) or (N, dof), in :attr:`joint_names` order.

        Raises:
            UnknownNameError: ``joint_names`` names a joint the robot does not have; the message
                lists close matches.
            ConfigurationError: ``joint_names`` names a joint twice, names a joint that is not in
                :attr:`joint_names` (a mimic follower, a fixed, floating or planar joint) or
                misses one; or ``q`` is not numbers of shape (k,) or (N, k).
        """
        return configuration.reordered(q, joint_names, self.joint_names, self._joint_by_name, self.name)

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
