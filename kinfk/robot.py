"""The public robot object: a validated model plus its compiled solver.

>>> robot = kinfk.load("robots/planar_2r.urdf")
>>> robot.joint_names
('shoulder', 'elbow')
>>> robot.fk([0.3, -0.2])["tool"]            # (4, 4) T_root_tool
>>> robot.fk(np.zeros((1000, 2)))["tool"]    # (1000, 4, 4)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import cached_property
from typing import TYPE_CHECKING, Literal

import numpy as np

from . import configuration, transforms
from .errors import ConfigurationError, Finding, UnknownNameError
from .fk import Program, compile_program, run, run_jacobian, run_select
from .model import Joint, Link, RobotModel
from .poses import Poses

if TYPE_CHECKING:
    import trimesh
    from numpy.typing import ArrayLike, NDArray

    Array = NDArray[np.float64]
    Configuration = ArrayLike | Mapping[str, ArrayLike]
    Free = Mapping[str, ArrayLike] | None  # floating= and planar= values


_ORIGIN = np.zeros(3)  # jacobian's default point: the link's origin
_ORIGIN.setflags(write=False)


class Robot:
    """A robot ready for forward kinematics. Poses are ``T_root_link``: link frame -> root frame.

    ``Robot(model)`` compiles a validated model into the solver's program once. ``q`` is the joint
    vector in :attr:`joint_names` order (radians; metres for prismatic joints), or a mapping
    joint name -> value. ``model`` is the frozen :class:`~kinfk.RobotModel` it was built from.
    """

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        self._program = compile_program(model)
        # fk's lean path
        self._kernel, self._dof, self._link_names = self._program.kernel, len(model.joint_names), self._program.link_names
        self._paths: dict[frozenset[str], Program] = {}
        self._selections: dict[tuple[str, ...], tuple[Program, tuple[str, ...], NDArray[np.intp], dict[str, int]]] = {}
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
            (N, 4, 4) for a batch, viewing one array (``.array``: (L, 4, 4) or (N, L, 4, 4), L the links returned).

        Raises:
            ConfigurationError: ``q`` or a free joint's value has the wrong shape, is not finite
                numbers, a mapping misses a joint, a floating value is not rigid or names a joint
                of another type, batch sizes differ, or ``out`` is not as described.
            UnknownNameError: ``links``, ``q``, ``floating`` or ``planar`` names a link or joint
                the robot does not have.
        """
        if links is None and floating is None and planar is None and out is None:
            # The common single-configuration call, kept lean: checks and allocation in the kernel;
            # None for anything else (a batch, a mapping, NaN), which the general path handles.
            poses = self._kernel.solve_lean(q, self._dof, self._link_names, self._position)
            if poses is not None:
                return poses
        if links is None:
            q_batch, free, single = self._inputs(self._program, q, floating, planar, out)
            Ts = run(self._program, q_batch, free, out)
            return Poses(Ts[0] if single else Ts, self.link_names, self._position)
        if out is not None:
            raise ConfigurationError("out= applies to fk of every link (links=None)")
        program, wanted, positions, index = self._selection(links if isinstance(links, tuple) else tuple(links))
        lean = self._lean(q) if floating is None and planar is None else None
        if lean is not None and (program.reads_every_joint or np.isfinite(lean).all()):
            return Poses(run_select(program, lean[None], positions)[0], wanted, index)
        q_batch, free, single = self._inputs(program, q, floating, planar)
        Ts = run_select(program, q_batch, positions, free)  # only the links asked for: the rest stay in the kernel
        return Poses(Ts[0] if single else Ts, wanted, index)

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
        if floating is None and planar is None:
            T = self._selection((link,))[0].kernel.pose_lean(q, self._dof)  # one configuration, kept lean
            if T is not None:
                return T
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

    def scene(self, q: Configuration, collision: bool = False, *, floating: Free = None, planar: Free = None) -> trimesh.Scene:
        """The robot posed at ``q`` as a ``trimesh.Scene``: one node per visual (``LINK/visual/0``,
        ...; ``collision``: per collision, ``LINK/collision/0``) at ``T_root_link @ T_link_visual``,
        root frame, metres, with the URDF's colours (a mesh file's own vertex colours kept).

        Args:
            q: one configuration, (dof,) or a mapping, as for :meth:`fk`; ``floating`` and ``planar`` too.
            collision: the collision geometry instead of the visual.

        Returns:
            the scene (``scene.export("posed.glb")`` writes it; see :func:`kinfk.view.export.posed_scene`).

        Raises:
            ConfigurationError, UnknownNameError: as for :meth:`fk` (a batch is refused). A mesh
                that cannot be read is a warning naming it, the rest is in the scene.
        """
        from .view.export import posed_scene  # lazily, as kinfk/__init__ does: the view loads trimesh and meshcat

        return posed_scene(self, q, collision, floating=floating, planar=planar)

    def _lean(self, q: Configuration) -> Array | None:
        """``q`` when it is one C-contiguous float64 configuration (the call kept lean), else None."""
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (self.dof,) and q.flags.c_contiguous:
            return q
        return None

    def jacobian(
        self,
        link: str,
        q: Configuration,
        *,
        frame: Literal["world", "local"] = "world",
        point: ArrayLike | None = None,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> Array:
        """The geometric Jacobian of ``link`` (or of a point fixed to it): ``(v; omega) = J @ q_dot``.

        ``v`` is the velocity of the link origin (or of ``point``), ``omega`` the link's angular
        velocity, both in the root frame's axes for ``frame="world"`` (pinocchio's
        LOCAL_WORLD_ALIGNED) or in the link's own axes for ``"local"`` (pinocchio's LOCAL). Column
        i is joint ``joint_names[i]``'s: ``[a × (p - o); a]`` for a revolute joint and ``[a; 0]``
        for a prismatic one, ``a`` its axis and ``o`` its origin in the root frame, ``p`` the point;
        a mimic follower adds ``multiplier ×`` its own column to its leader's; joints off the path
        to ``link`` give zero columns. Floating and planar joints have no columns: their values
        place the chain, their motion is not differentiated. Computed with the pose in one pass of
        the kernel, along the path to ``link`` only.

        Args:
            link: one of :attr:`link_names`.
            q: (dof,) or (N, dof), or a mapping; ``floating`` and ``planar`` as for :meth:`fk`.
            frame: ``"world"`` (root axes) or ``"local"`` (the link's axes).
            point: an offset (3,) in the link's frame, metres (a tool tip); default its origin.

        Returns:
            ``J``, (6, dof), or (N, 6, dof) for a batch: rows vx, vy, vz (m/s per joint unit),
            wx, wy, wz (rad/s per joint unit); columns in :attr:`joint_names` order.

        Raises:
            ArgumentError: ``frame`` is not "world" or "local", or ``point`` is not 3 finite numbers.
            UnknownNameError, ConfigurationError: as for :meth:`fk`.
        """
        program = self._selection((link,))[0]
        if point is None and floating is None and planar is None and (frame == "world" or frame == "local"):
            J = program.kernel.jacobian_lean(q, self._dof, _ORIGIN, frame == "local")  # one configuration, kept lean
            if J is not None:
                return J
        offset = configuration.jacobian_point(frame, point, link)
        q_batch, free, single = self._inputs(program, q, floating, planar)
        J = run_jacobian(program, q_batch, offset, frame == "local", free)[0]
        return J[0] if single else J

    def _selection(self, links: tuple[str, ...]) -> tuple[Program, tuple[str, ...], NDArray[np.intp], dict[str, int]]:
        """(program of the paths to ``links``, the links without repeats, their positions in the
        program (intp), link -> index in those), cached."""
        if links not in self._selections:
            wanted = tuple(dict.fromkeys(links))
            for link in wanted:
                self.link(link)  # raises UnknownNameError with close matches
            key = frozenset(wanted)
            if key not in self._paths:
                self._paths[key] = compile_program(self.model, wanted)
            program = self._paths[key]
            position = {name: k for k, name in enumerate(program.link_names)}
            positions = np.array([position[link] for link in wanted], dtype=np.intp)
            positions.setflags(write=False)
            self._selections[links] = (program, wanted, positions, {link: i for i, link in enumerate(wanted)})
        return self._selections[links]

    def _poses(self, links: list[str], q: Configuration, floating: Free, planar: Free) -> list[Array]:
        poses = self.fk(q, links=tuple(links), floating=floating, planar=planar)
        return [poses[link] for link in links]

    def _inputs(
        self, program: Program, q: Configuration, floating: Free, planar: Free, out: Array | None = None
    ) -> tuple[Array, dict[str, Array], bool]:
        q_batch, single = configuration.batch(q, self.joint_names, self._joint_set, self.name)
        return configuration.checked(program, q_batch, single, self.joint, floating, planar, out)
