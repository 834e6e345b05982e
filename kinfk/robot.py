"""The public robot object: a validated model plus its compiled solver.

>>> robot = kinfk.load("robots/planar_2r.urdf")
>>> robot.joint_names
('shoulder', 'elbow')
>>> robot.fk([0.3, -0.2])["tool"]            # (4, 4) T_root_tool
>>> robot.fk(np.zeros((1000, 2)))["tool"]    # (1000, 4, 4)
>>> robot.with_settings(kernel="numpy", threads=1)  # the same robot on another kernel, one thread
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Literal

import numpy as np

from . import configuration, transforms
from .errors import ConfigurationError
from .model import RobotModel
from .poses import Poses
from .robot_base import RobotBase
from .solver import choice, free_columns
from .solver.program import Program, compile_program
from .solver.run import run, run_jacobian, run_select

if TYPE_CHECKING:
    import trimesh
    from numpy.typing import ArrayLike, NDArray

    from .typing import Array, Configuration, FreeValues
    from .urdf.read_options import ReadOptions


_ORIGIN = np.zeros(3)  # jacobian's default point: the link's origin
_ORIGIN.setflags(write=False)


class Robot(RobotBase):
    """A robot ready for forward kinematics. Poses are ``T_root_link``: link frame -> root frame.

    ``Robot(model)`` compiles a validated model into the solver's program once. ``q`` is the joint
    vector in :attr:`joint_names` order (radians; metres for prismatic joints), or a mapping
    joint name -> value. ``model`` is the frozen :class:`~kinfk.RobotModel` it was built from.

    ``kernel`` and ``threads`` are this robot's own solver settings (:attr:`kernel`,
    :attr:`threads`; :meth:`with_settings` gives a copy with others); None means the default:
    the kernel ``KINFK_KERNEL`` names, else the compiled one where it was built, else NumPy, and
    this machine's cores, at most 8 (:mod:`kinfk.solver.choice`). A pickled robot keeps the
    settings it was given; a default is chosen again where it is unpickled.

    Raises:
        ArgumentError: ``kernel`` is not 'compiled', 'numpy' or None (or names a compiled
            kernel this install lacks), or ``threads`` is not a positive integer or None.
        ConfigurationError: ``kernel`` is None and ``KINFK_KERNEL`` is set to an unusable value.
    """

    def __init__(self, model: RobotModel, *, kernel: str | None = None, threads: int | None = None) -> None:
        super().__init__(model)
        self._asked = (kernel, threads)  # as given: what pickling keeps
        self._kernel_name, self._threads = choice.kernel(kernel), choice.threads(threads)
        self._program = compile_program(model, kernel=self._kernel_name)
        self._solve_lean = self._program.kernel.solve_lean  # fk's lean path, with the next two
        self._dof = len(model.joint_names)
        self._paths: dict[frozenset[str], Program] = {}
        self._selections: dict[tuple[str, ...], tuple[Program, tuple[str, ...], NDArray[np.intp], dict[str, int]]] = {}
        self._position = {name: k for k, name in enumerate(self._program.link_names)}

    def __reduce__(self) -> tuple[Callable[..., Robot], tuple[type[Robot], RobotModel, str | None, int | None]]:
        # Pickled as its model (frozen values) and its settings as given, the compiled kernel
        # rebuilt on loading: the kernel holds typed views Cython cannot pickle, and what it holds
        # follows from the model anyway.
        return _unpickle, (type(self), self.model, *self._asked)

    @property
    def kernel(self) -> str:
        """The kernel this robot's poses run on: ``"compiled"`` or ``"numpy"``."""
        return self._kernel_name

    @property
    def threads(self) -> int:
        """The threads a batch of at least ``kinfk.solver.run.THREADED_FROM`` configurations may
        run on (the compiled kernel with OpenMP; smaller batches run on one)."""
        return self._threads

    def with_settings(self, *, kernel: str | None = None, threads: int | None = None) -> Robot:
        """This robot with other solver settings, a new object (this one is not changed).

        Args:
            kernel: ``"compiled"`` or ``"numpy"``; None keeps this robot's.
            threads: a positive integer; None keeps this robot's.

        Returns:
            a :class:`Robot` of the same model; with the same kernel it shares this robot's
            compiled programs (cheap enough to call once per task).

        Raises:
            ArgumentError: as for :class:`Robot`.
        """
        asked = (self._asked[0] if kernel is None else kernel, self._asked[1] if threads is None else threads)
        if kernel is not None and choice.kernel(kernel) != self._kernel_name:
            return type(self)(self.model, kernel=kernel, threads=asked[1])
        robot = object.__new__(type(self))  # not copy.copy, which would go through __reduce__ and recompile
        robot.__dict__.update(self.__dict__)  # the programs and caches shared: they follow from the model and kernel
        robot._asked, robot._threads = asked, choice.threads(asked[1])
        return robot

    def __repr__(self) -> str:
        return f"<kinfk.Robot '{self.name}': {len(self.link_names)} links, {self.dof} dof, root '{self.root}'>"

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
                or a mapping naming every joint in ``joint_names`` (scalars or shape (N,) arrays;
                :meth:`configuration` fills in the joints a mapping leaves out, and
                :meth:`configuration_from` reorders a ``q`` in another tool's joint order).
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
                numbers, a mapping misses a joint (the message names ``robot.configuration(mapping)``,
                which fills in the rest), a floating value is not rigid or names a joint of another
                type, batch sizes differ, or ``out`` is not as described.
            UnknownNameError: ``links``, ``q``, ``floating`` or ``planar`` names a link or joint
                the robot does not have.
        """
        if links is None and floating is None and planar is None and out is None:
            # The common single-configuration call, kept lean: checks and allocation in the kernel;
            # None for anything else (a batch, a mapping, NaN), which the general path handles.
            array = self._solve_lean(q, self._dof)
            if array is not None:
                return Poses(array, self._link_names, self._position)
        if links is None:
            q_batch, free, single = self._inputs(self._program, q, floating, planar, out)
            Ts = run(self._program, q_batch, self._threads, free, out)
            return Poses(Ts[0] if single else Ts, self.link_names, self._position)
        if out is not None:
            raise ConfigurationError("out= applies to fk of every link (links=None)")
        program, wanted, positions, index = self._selection(links if isinstance(links, tuple) else tuple(links))
        lean = self._lean(q) if floating is None and planar is None else None
        if lean is not None and (program.reads_every_joint or np.isfinite(lean).all()):
            return Poses(run_select(program, lean[None], positions, 1)[0], wanted, index)
        q_batch, free, single = self._inputs(program, q, floating, planar)
        Ts = run_select(program, q_batch, positions, self._threads, free)  # only the links asked for: the rest stay in the kernel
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

    def scene(
        self,
        q: Configuration,
        collision: bool = False,
        *,
        floating: FreeValues = None,
        planar: FreeValues = None,
        options: ReadOptions | None = None,
    ) -> trimesh.Scene:
        """The robot posed at ``q`` as a ``trimesh.Scene``: one node per visual (``LINK/visual/0``,
        ...; ``collision``: per collision, ``LINK/collision/0``) at ``T_root_link @ T_link_visual``,
        root frame, metres, with the URDF's colours (a mesh file's own vertex colours kept).

        Args:
            q: one configuration, (dof,) or a mapping, as for :meth:`fk`; ``floating`` and ``planar`` too.
            collision: the collision geometry instead of the visual.
            options: where mesh files are looked for and may be read from (the packages,
                package_dirs, mesh_dirs and trust_meshes of a :class:`~kinfk.ReadOptions`; None:
                the robot's own tree and its packages' folders only).

        Returns:
            the scene (``scene.export("posed.glb")`` writes it; see :func:`kinfk.parts.export.posed_scene`).

        Raises:
            ConfigurationError, UnknownNameError: as for :meth:`fk` (a batch is refused). A mesh
                that cannot be read is a warning naming it, the rest is in the scene.
        """
        from .parts.export import posed_scene  # lazily: it loads trimesh (not meshcat: no view)

        return posed_scene(self, q, collision, floating=floating, planar=planar, options=options)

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
        free_joints: bool = False,
    ) -> Array:
        """The geometric Jacobian of ``link`` (or of a point fixed to it): ``(v; omega) = J @ q_dot``.

        ``v`` is the velocity of the link origin (or of ``point``), ``omega`` the link's angular
        velocity, both in the root frame's axes for ``frame="world"`` (pinocchio's
        LOCAL_WORLD_ALIGNED) or in the link's own axes for ``"local"`` (pinocchio's LOCAL). Column
        i is joint ``joint_names[i]``'s: ``[a × (p - o); a]`` for a revolute joint and ``[a; 0]``
        for a prismatic one, ``a`` its axis and ``o`` its origin in the root frame, ``p`` the point;
        a mimic follower adds ``multiplier ×`` its own column to its leader's; joints off the path
        to ``link`` give zero columns. Floating and planar joints have columns only with
        ``free_joints``: each adds its child frame's body-frame velocity (pinocchio's free-flyer and
        planar joint columns), ``[R e; 0]`` per linear unit e and ``[(R e) × (p − o); R e]`` per
        angular one, R and o that frame's rotation and origin. Computed with the pose in one pass
        of the kernel, along the path to ``link`` only (the free columns from the poses, in NumPy).

        Args:
            link: one of :attr:`link_names`.
            q: (dof,) or (N, dof), or a mapping; ``floating`` and ``planar`` as for :meth:`fk`.
            frame: ``"world"`` (root axes) or ``"local"`` (the link's axes).
            point: an offset (3,) in the link's frame, metres (a tool tip); default its origin.
            free_joints: also the floating and planar joints' columns, after the dof ones.

        Returns:
            ``J``, (6, dof), or (N, 6, dof) for a batch: rows vx, vy, vz (m/s per joint unit),
            wx, wy, wz (rad/s per joint unit); columns in :attr:`joint_names` order. With
            ``free_joints``, (6, dof + 6 F + 3 P): then 6 per floating joint (linear x y z, angular
            x y z in its child frame's axes), then 3 per planar joint (along e1, e2 and about its
            axis, in its child frame), named by :attr:`free_column_names`.

        Raises:
            ArgumentError: ``frame`` is not "world" or "local", or ``point`` is not 3 finite numbers.
            UnknownNameError, ConfigurationError: as for :meth:`fk`.
        """
        program = self._selection((link,))[0]
        if free_joints:
            return self._free_jacobian(link, q, frame, point, floating, planar)
        if point is None and floating is None and planar is None and (frame == "world" or frame == "local"):
            J = program.kernel.jacobian_lean(q, self._dof, _ORIGIN, frame == "local")  # one configuration, kept lean
            if J is not None:
                return J
        offset = configuration.jacobian_point(frame, point, link)
        q_batch, free, single = self._inputs(program, q, floating, planar)
        J = run_jacobian(program, q_batch, offset, frame == "local", self._threads, free)[0]
        return J[0] if single else J

    @property
    def free_column_names(self) -> tuple[str, ...]:
        """The names of ``jacobian(..., free_joints=True)``'s columns after the dof ones:
        ``JOINT.vx JOINT.vy JOINT.vz JOINT.wx JOINT.wy JOINT.wz`` per floating joint, then
        ``JOINT.v1 JOINT.v2 JOINT.w`` per planar joint, each kind in the file's order."""
        return free_columns.column_names(self.model)

    def _free_jacobian(
        self, link: str, q: Configuration, frame: str, point: ArrayLike | None, floating: FreeValues, planar: FreeValues
    ) -> Array:
        """jacobian(..., free_joints=True): the dof columns, then the free joints' (free_columns)."""
        offset = configuration.jacobian_point(frame, point, link)
        program = self._selection((link,))[0]
        q_batch, free, single = self._inputs(program, q, floating, planar)
        J_dof = run_jacobian(program, q_batch, offset, frame == "local", self._threads, free)[0]
        joints = free_columns.free_joints(self.model)
        poses = self.fk(q, links=(link, *(j.child for j in joints)), floating=floating, planar=planar)
        Ts = {name: T.reshape(-1, 4, 4) for name, T in poses.items()}  # (N, 4, 4) each
        T_child = {j.name: Ts[j.child] for j in joints}
        J_free = free_columns.columns(self.model, link, Ts[link], T_child, offset, frame == "local")
        J = np.concatenate([J_dof, J_free], axis=2)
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
                self._paths[key] = compile_program(self.model, wanted, kernel=self._kernel_name)
            program = self._paths[key]
            position = {name: k for k, name in enumerate(program.link_names)}
            positions = np.array([position[link] for link in wanted], dtype=np.intp)
            positions.setflags(write=False)
            self._selections[links] = (program, wanted, positions, {link: i for i, link in enumerate(wanted)})
        return self._selections[links]

    def _poses(self, links: list[str], q: Configuration, floating: FreeValues, planar: FreeValues) -> list[Array]:
        poses = self.fk(q, links=tuple(links), floating=floating, planar=planar)
        return [poses[link] for link in links]

    def _inputs(
        self, program: Program, q: Configuration, floating: FreeValues, planar: FreeValues, out: Array | None = None
    ) -> tuple[Array, dict[str, Array], bool]:
        q_batch, single = configuration.batch(q, self.joint_names, self._joint_set, self.name)
        return configuration.checked(program, q_batch, single, self.joint, floating, planar, out)


def _unpickle(cls: type[Robot], model: RobotModel, kernel: str | None, threads: int | None) -> Robot:
    """A pickled robot, rebuilt from its model and the settings it was given (Robot.__reduce__)."""
    return cls(model, kernel=kernel, threads=threads)
