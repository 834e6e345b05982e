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
    from .urdf.kinematics import DeferredModel


class RobotBase:
    """The names, joints, links and limits of ``model`` (see :class:`kinfk.Robot`)."""

    def __init__(self, model: RobotModel, details: DeferredModel | None = None) -> None:
        # ``details``: the file's text, when ``model`` holds only its kinematics (links by name,
        # no findings; kinfk.urdf.kinematics): the full model is read from it when first asked for.
        self._tree = model  # what the poses are computed from: equal to the full model's joints and tree
        self._details = details
        self._model = model if details is None else None
        self._joint_by_name = {j.name: j for j in model.joints}
        self._joint_set = frozenset(model.joint_names)
        self._link_names = (model.root, *(j.child for j in model.joints))  # the solver's order: the tree's
        self._link_set = frozenset(self._link_names)

    @property
    def model(self) -> RobotModel:
        """The frozen :class:`~kinfk.RobotModel` the robot was built from: its links with their
        inertials, visuals and collisions, its materials and every finding. ``kinfk.load`` reads a
        plainly written file's kinematics first and the rest of the file here, the first time the
        model (or :attr:`findings`, or a :meth:`link`) is asked for."""
        model = self._model
        if model is None:
            assert self._details is not None
            model = self._model = self._details.read()
        return model

    # --- what the robot is -------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The ``<robot name>``."""
        return self._tree.name

    @property
    def findings(self) -> tuple[Finding, ...]:
        """What ``kinfk check`` reports from the file itself (none of it blocking: errors that leave
        the poses defined, warnings, infos), in file order. Mesh files are not looked at here."""
        return self.model.findings

    @property
    def root(self) -> str:
        """The root link: the frame every pose is expressed in."""
        return self._tree.root

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Independent 1-DoF joints (revolute, continuous, prismatic; no mimic followers), in file order.

        This is the order of ``q``.
        """
        return self._tree.joint_names

    @property
    def dof(self) -> int:
        """``len(joint_names)``."""
        return len(self._tree.joint_names)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every link, root first, then in topological (depth-first, file-order) order."""
        return self._link_names

    @property
    def joints(self) -> tuple[Joint, ...]:
        """Every joint, in topological order."""
        return self._tree.joints

    @cached_property
    def floating_joints(self) -> tuple[str, ...]:
        """Floating joints, set through ``fk(..., floating={name: T})``."""
        return tuple(j.name for j in self._tree.joints if j.type == "floating")

    @cached_property
    def planar_joints(self) -> tuple[str, ...]:
        """Planar joints, set through ``fk(..., planar={name: (u, v, angle_rad)})``."""
        return tuple(j.name for j in self._tree.joints if j.type == "planar")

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
        self._check_link(name)
        return self._link_by_name[name]

    def _check_link(self, name: str) -> None:
        """UnknownNameError (with close matches) unless the robot has a link ``name``; reads no
        more of the file than the kinematics (:attr:`model` may still be unread)."""
        if name not in self._link_set:
            raise UnknownNameError("link", name, self.link_names, self.name)

    @cached_property
    def _link_by_name(self) -> dict[str, Link]:
        return {link.name: link for link in self.model.links}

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
