"""The public robot object: a validated model plus its compiled solver.

>>> robot = kinfk.load("robots/planar_2r.urdf")
>>> robot.joint_names
('shoulder', 'elbow')
>>> robot.fk([0.3, -0.2])["tool"]            # (4, 4) T_root_tool
>>> robot.fk(np.zeros((1000, 2)))["tool"]    # (1000, 4, 4)
"""

from __future__ import annotations

import os
from collections.abc import Collection, Iterable, Mapping
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from . import configuration, transforms, urdf
from .errors import ConfigurationError, Finding, UnknownNameError
from .fk import Program, compile_program, run
from .model import Joint, Link, RobotModel
from .poses import Poses
from .urdf.packages import PackageSearch

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    Array = NDArray[np.float64]
    Configuration = ArrayLike | Mapping[str, ArrayLike]


def load(
    path: str | os.PathLike[str],
    *,
    xacro_args: Mapping[str, str] | None = None,
    packages: Mapping[str, str] | None = None,
    package_dirs: Iterable[str | os.PathLike[str]] = (),
    strict: bool = False,
    xacro: bool | None = None,
    trust_xacro: bool = False,
    xacro_env: Collection[str] = (),
) -> Robot:
    """Load the robot file at ``path``: URDF, or ``.xacro`` expanded with the xacro package.

    Lenient by default: a file loads when its kinematics is defined, and every finding about the
    rest (inertials, geometry, limits, ...) is kept in ``robot.findings``. xacro runs without code
    execution, reading files only below the file's folder (or package) and the package folders
    (README, Safety); messages about its output name it ``PATH#expanded``.

    Args:
        path: the URDF or xacro file (an installed robot's: ``find_robot("panda")``).
        xacro_args: ``<xacro:arg>`` values, name -> value.
        packages: package name -> folder for ``$(find pkg)`` and ``package://``, looked at before
            ``package_dirs``, the package above the file, ``ROS_PACKAGE_PATH``,
            ``AMENT_PREFIX_PATH`` and installed description packages (:mod:`kinfk.urdf.packages`).
        package_dirs: folders to crawl for packages, as ROS_PACKAGE_PATH is (a package is found by
            its package.xml ``<name>`` or its folder's name), like pinocchio's ``package_dirs``.
        strict: refuse the file on any error, not only on a blocking one.
        xacro: True expands a file of any name, False reads even a ``.xacro`` file as URDF, None
            expands the files whose name ends in ``.xacro``.
        trust_xacro: xacro's full behaviour (any Python, file or variable), for a file you trust.
        xacro_env: the environment variables a sandboxed file may read with ``$(env NAME)``.

    Returns:
        the :class:`Robot`.

    Raises:
        InvalidRobotError: a blocking error leaves the poses undefined (with ``strict``: any
            error); every error found is in ``.findings``. :class:`~kinfk.URDFSyntaxError`, a
            subclass, when the file is not well-formed, safe XML or a xacro file cannot be expanded.
        InputFileError: the file is missing, a folder, not a regular file or not readable.
        ArgumentError: ``xacro_args`` names an argument the file does not declare, or a
            ``package_dirs`` entry is not a folder.
    """
    search = PackageSearch(packages, package_dirs)  # one crawl for every $(find) of the expansion
    return Robot(urdf.load(path, xacro_args, search, strict, xacro, trust_xacro=trust_xacro, xacro_env=xacro_env))


def load_string(text: str | bytes, file: str = "<string>", *, strict: bool = False) -> Robot:
    """Load a robot from URDF text (not xacro: expand it first, or :func:`load` the file).

    Args:
        text: the URDF document, str or bytes.
        file: the name used in error messages and findings.
        strict: refuse the text on any error, not only on a blocking one.

    Returns:
        the :class:`Robot`.

    Raises:
        InvalidRobotError: as for :func:`load` (:class:`~kinfk.URDFSyntaxError`: not well-formed, safe XML).
    """
    return Robot(urdf.parse(text, file, strict))


class Robot:
    """A robot ready for forward kinematics. Poses are ``T_root_link``: link frame -> root frame.

    ``Robot(model)`` compiles a validated model into the solver's program once. ``q`` is the joint
    vector in :attr:`joint_names` order (radians; metres for prismatic joints), or a mapping
    joint name -> value. ``model`` is the frozen :class:`~kinfk.RobotModel` it was built from.
    """

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        self._program = compile_program(model)
        self._paths: dict[frozenset[str], Program] = {}
        self._selections: dict[tuple[str, ...], tuple[Program, tuple[str, ...], dict[str, int]]] = {}
        self._joint_by_name = {j.name: j for j in model.joints}
        self._joint_set = frozenset(model.joint_names)
        self._position = {name: k for k, name in enumerate(self._program.link_names)}
        self._link_by_name = {link.name: link for link in model.links}

    def __reduce__(self) -> tuple[type[Robot], tuple[RobotModel]]:
        # Pickled as its model (frozen values), the compiled kernel rebuilt on loading: the kernel
        # holds typed views Cython cannot pickle, and what it holds follows from the model anyway.
        return type(self), (self.model,)

    def __repr__(self) -> str:
        return f"<kinfk.Robot '{self.name}': {len(self.link_names)} links, {self.dof} dof, root '{self.root}'>"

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

    @cached_property
    def link_names(self) -> tuple[str, ...]:
        """Every link, root first, then in topological (depth-first, file-order) order."""
        return self._program.link_names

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

    # --- forward kinematics ------------------------------------------------------------------
    def fk(
        self,
        q: Configuration,
        *,
        links: Iterable[str] | None = None,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
        out: Array | None = None,
    ) -> Poses:
        """Every link's pose ``T_root_link`` (or only those in ``links``, computing only their paths).

        Args:
            q: joint values (radians, metres) in ``joint_names`` order, shape (dof,) or (N, dof);
                or a mapping naming every joint in ``joint_names`` (scalars or shape (N,) arrays).
            links: the links to return (default: all, in ``link_names`` order).
            floating: floating joint name -> ``T_parent_child`` motion, shape (4, 4) or (N, 4, 4);
                floating joints not named sit at identity.
            planar: planar joint name -> ``(u, v, angle_rad)``, shape (3,) or (N, 3): a translation
                ``u e1 + v e2`` in the plane normal to the axis then a rotation about it
                (for axis z, e1 = x and e2 = y). Planar joints not named sit at identity.
            out: a preallocated C-contiguous float64 array of shape (N, len(link_names), 4, 4) to
                write into (only with ``links`` None): repeated batches then allocate nothing. It
                must not share memory with ``q``, ``floating`` or ``planar``.

        Returns:
            a read-only :class:`~kinfk.Poses` mapping link name -> ``T_root_link``, (4, 4), or
            (N, 4, 4) for a batch, viewing one array (``.array``: (L, 4, 4) or (N, L, 4, 4)).

        Raises:
            ConfigurationError: ``q`` or a free joint's value has the wrong shape, is not finite
                numbers, a mapping misses a joint, a floating value is not rigid or names a joint
                of another type, batch sizes differ, or ``out`` is not as described.
            UnknownNameError: ``links``, ``q``, ``floating`` or ``planar`` names a link or joint
                the robot does not have.
        """
        program, wanted, index = self._program, None, self._position
        if links is not None:
            program, wanted, index = self._selection(links if isinstance(links, tuple) else tuple(links))
        if (
            floating is None and planar is None and out is None and type(q) is np.ndarray
            and q.dtype == np.float64 and q.shape == (self.dof,) and q.flags.c_contiguous
        ):  # fmt: skip
            # The common single-configuration call, kept lean: the kernel checks the values it reads.
            T = np.empty((len(program.link_names), 4, 4))
            if program.kernel.solve_one(q, T) or not (program.reads_every_joint or np.isfinite(q).all()):
                raise ConfigurationError("q holds NaN or infinite values")
            return Poses(T, program.link_names if wanted is None else wanted, index)
        if wanted is not None and out is not None:
            raise ConfigurationError("out= applies to fk of every link (links=None)")
        Ts, single = self._solve(program, q, floating, planar, out)
        return Poses(Ts[0] if single else Ts, program.link_names if wanted is None else wanted, index)

    def pose(
        self,
        link: str,
        q: Configuration,
        *,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> Array:
        """``T_root_link`` of one link, computing only the joints on its path.

        Args:
            link: one of :attr:`link_names`.
            q: (dof,) or (N, dof), or a mapping; ``floating`` and ``planar`` too as for :meth:`fk`.

        Returns:
            ``T_root_link``, (4, 4) or (N, 4, 4) for a batch.

        Raises:
            UnknownNameError, ConfigurationError: as for :meth:`fk`.
        """
        return self._poses([link], q, floating, planar)[0]

    def transform(
        self,
        frame_a: str,
        frame_b: str,
        q: Configuration,
        *,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> Array:
        """``T_a_b``, the pose of link ``frame_b`` in link ``frame_a`` (``p_a = T_a_b @ p_b``).

        Only the joints on the two paths from the root are computed. The argument order is tf2's
        ``lookup_transform(target_frame=a, source_frame=b)`` and the reverse of yourdfpy's
        ``get_transform(frame_to=b, frame_from=a)``: all three give this matrix (tested on the Panda).

        Args:
            frame_a: the link whose frame the result is expressed in.
            frame_b: the link whose pose is returned.
            q: (dof,) or (N, dof), or a mapping; ``floating`` and ``planar`` too as for :meth:`fk`.

        Returns:
            ``T_a_b = inverse(T_root_a) @ T_root_b``, (4, 4) or (N, 4, 4) for a batch.

        Raises:
            UnknownNameError, ConfigurationError: as for :meth:`fk`.
        """
        T_root_a, T_root_b = self._poses([frame_a, frame_b], q, floating, planar)
        return transforms.inverse(T_root_a) @ T_root_b

    def _selection(self, links: tuple[str, ...]) -> tuple[Program, tuple[str, ...], dict[str, int]]:
        """(program of the paths to ``links``, the links without repeats, link -> index), cached."""
        if links not in self._selections:
            wanted = tuple(dict.fromkeys(links))
            for link in wanted:
                self.link(link)  # raises UnknownNameError with close matches
            key = frozenset(wanted)
            if key not in self._paths:
                self._paths[key] = compile_program(self.model, wanted)
            program = self._paths[key]
            position = {name: k for k, name in enumerate(program.link_names)}
            self._selections[links] = (program, wanted, {link: position[link] for link in wanted})
        return self._selections[links]

    def _poses(
        self,
        links: list[str],
        q: Configuration,
        floating: Mapping[str, ArrayLike] | None,
        planar: Mapping[str, ArrayLike] | None,
    ) -> list[Array]:
        poses = self.fk(q, links=tuple(links), floating=floating, planar=planar)
        return [poses[link] for link in links]

    def _solve(
        self,
        program: Program,
        q: Configuration,
        floating: Mapping[str, ArrayLike] | None,
        planar: Mapping[str, ArrayLike] | None,
        out: Array | None = None,
    ) -> tuple[Array, bool]:
        q_batch, single = configuration.batch(q, self.joint_names, self._joint_set, self.name)
        q_batch, free, single = configuration.checked(program, q_batch, single, self.joint, floating, planar, out)
        return run(program, q_batch, free, out), single
