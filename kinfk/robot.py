"""The public robot object: a validated model plus its compiled solver.

>>> robot = kinfk.load("robots/planar_2r.urdf")
>>> robot.joint_names
('shoulder', 'elbow')
>>> robot.fk([0.3, -0.2])["tool"]            # (4, 4) T_root_tool
>>> robot.fk(np.zeros((1000, 2)))["tool"]    # (1000, 4, 4)
>>> robot.with_settings(kernel="numpy", threads=1)  # the same robot on another kernel, one thread
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import cached_property
from typing import TYPE_CHECKING, Literal

import numpy as np

from . import configuration, transforms
from .errors import ConfigurationError
from .poses import Poses
from .robot_compiled import CompiledRobot
from .solver import free_columns
from .solver.run import run, run_jacobian, run_select

if TYPE_CHECKING:
    import trimesh
    from numpy.typing import ArrayLike

    from .ik import IKResult, IKTarget
    from .typing import Array, Configuration, FreeValues
    from .urdf.read_options import ReadOptions


_ORIGIN = np.zeros(3)  # jacobian's default point: the link's origin
_ORIGIN.setflags(write=False)


class Robot(CompiledRobot):
    """A robot ready for forward kinematics. Poses are ``T_root_link``: link frame -> root frame.

    ``Robot(model)`` compiles a validated model into the solver's program once. ``q`` is the joint
    vector in :attr:`joint_names` order (radians; metres for prismatic joints), or a mapping
    joint name -> value. ``model`` is the frozen :class:`~kinfk.RobotModel` it was built from.

    ``kernel`` and ``threads`` are this robot's own solver settings (:attr:`kernel`,
    :attr:`threads`; :meth:`with_settings` gives a copy with others); None means the default:
    the kernel ``KINFK_KERNEL`` names, else the compiled one where it was built, else NumPy, and
    this machine's cores, at most 8 (:mod:`kinfk.solver.choice`). A pickled robot keeps the
    settings it was given; a default is chosen again where it is unpickled.

    A fresh batch result of at least 1 MB (of ``fk``, ``pose`` and ``jacobian`` without ``out``)
    is written into memory an earlier result of this robot has released, when one is free: the
    first write to memory never touched faults page by page, which on some machines costs more
    than the kinematics. A result keeps its memory while anything views it (an array, a
    :class:`~kinfk.Poses`, a memoryview: ``.base`` is a flat block the robot keeps), and no later
    call writes there. The robot keeps at most 4 blocks, 2 GiB together (fk's, pose's and the
    Jacobian's results in turn, or two of one size while a loop's ``Ts = robot.fk(Q)`` still
    holds the last as the next is computed): only blocks its own recent results used, until
    results of other sizes replace them or the robot is freed (:mod:`kinfk.solver.recycle`).
    Robots from :meth:`with_settings` on the same kernel share them.

    ``details`` (for :func:`kinfk.load`): the text of the file ``model`` holds only the kinematics
    of (:mod:`kinfk.urdf.kinematics`), read in full when :attr:`model`, :attr:`findings` or a
    :meth:`link` is first asked for.

    Raises:
        ArgumentError: ``kernel`` is not 'compiled', 'numpy' or None (or names a compiled
            kernel this install lacks), or ``threads`` is not a positive integer or None.
        ConfigurationError: ``kernel`` is None and ``KINFK_KERNEL`` is set to an unusable value.
    """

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
            # The common single-configuration call, kept lean: checks, allocation and the Poses in
            # the kernel; None for anything else (a batch, a mapping, NaN), which the general path handles.
            poses = self._fk_lean(q)
            if poses is not None:
                return poses
        if links is None:
            q_batch, free, single = self._inputs(self._program, q, floating, planar, out)
            Ts = run(self._program, q_batch, self._threads, free, out, self._results)
            return Poses(Ts[0] if single else Ts, self.link_names, self._position)
        if out is not None:
            raise ConfigurationError("out= applies to fk of every link (links=None)")
        program, wanted, positions, index = self._selection(links if isinstance(links, tuple) else tuple(links))
        lean = self._lean(q) if floating is None and planar is None else None
        if lean is not None and (program.reads_every_joint or np.isfinite(lean).all()):
            return Poses(run_select(program, lean[None], positions, 1)[0], wanted, index)
        q_batch, free, single = self._inputs(program, q, floating, planar)
        # only the links asked for: the rest stay in the kernel
        Ts = run_select(program, q_batch, positions, self._threads, free, self._results)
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
            T = self._link_kernel(link).pose_lean(q, self._dof)  # one configuration, kept lean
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
        out: Array | None = None,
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
            out: a preallocated C-contiguous float64 array of shape (N, 6, columns) to write into
                (N 1 for a single ``q``; columns ``dof``, or with ``free_joints`` as below):
                repeated batches then allocate no result. It must not share memory with ``q``,
                ``point``, ``floating`` or ``planar``.

        Returns:
            ``J``, (6, dof), or (N, 6, dof) for a batch: rows vx, vy, vz (m/s per joint unit),
            wx, wy, wz (rad/s per joint unit); columns in :attr:`joint_names` order. With
            ``free_joints``, (6, dof + 6 F + 3 P): then 6 per floating joint (linear x y z, angular
            x y z in its child frame's axes), then 3 per planar joint (along e1, e2 and about its
            axis, in its child frame), named by :attr:`free_column_names`. With ``out``, a view of
            it (``out[0]`` for a single ``q``).

        Raises:
            ArgumentError: ``frame`` is not "world" or "local", or ``point`` is not 3 finite numbers.
            UnknownNameError, ConfigurationError: as for :meth:`fk` (``out`` not as described too).
        """
        if free_joints:
            return self._free_jacobian(link, q, frame, point, floating, planar, out)
        if point is None and floating is None and planar is None and out is None and (frame == "world" or frame == "local"):
            J = self._link_kernel(link).jacobian_lean(q, self._dof, _ORIGIN, frame == "local")  # one configuration, kept lean
            if J is not None:
                return J
        program = self._selection((link,))[0]
        offset = configuration.jacobian_point(frame, point, link)
        q_batch, free, single = self._inputs(program, q, floating, planar, out, (6, self._dof), offset)
        J = run_jacobian(program, q_batch, offset, frame == "local", self._threads, free, out, False, self._results)[0]
        return J[0] if single else J

    @property
    def free_column_names(self) -> tuple[str, ...]:
        """The names of ``jacobian(..., free_joints=True)``'s columns after the dof ones:
        ``JOINT.vx JOINT.vy JOINT.vz JOINT.wx JOINT.wy JOINT.wz`` per floating joint, then
        ``JOINT.v1 JOINT.v2 JOINT.w`` per planar joint, each kind in the file's order."""
        return free_columns.column_names(self._tree)

    def _free_jacobian(
        self,
        link: str,
        q: Configuration,
        frame: str,
        point: ArrayLike | None,
        floating: FreeValues,
        planar: FreeValues,
        out: Array | None,
    ) -> Array:
        """jacobian(..., free_joints=True): the dof columns, then the free joints' (free_columns)."""
        offset = configuration.jacobian_point(frame, point, link)
        program = self._selection((link,))[0]
        tail = (6, self._dof + len(self.free_column_names))
        q_batch, free, single = self._inputs(program, q, floating, planar, out, tail, offset)
        J_dof = run_jacobian(program, q_batch, offset, frame == "local", self._threads, free, None, False, self._results)[0]
        joints = free_columns.free_joints(self._tree)
        poses = self.fk(q, links=(link, *(j.child for j in joints)), floating=floating, planar=planar)
        Ts = {name: T.reshape(-1, 4, 4) for name, T in poses.items()}  # (N, 4, 4) each
        T_child = {j.name: Ts[j.child] for j in joints}
        J_free = free_columns.columns(self._tree, link, Ts[link], T_child, offset, frame == "local")
        J = np.concatenate([J_dof, J_free], axis=2, out=out)
        return J[0] if single else J

    # --- inverse kinematics ------------------------------------------------------------------
    def ik(
        self,
        link: str | Mapping[str, ArrayLike | IKTarget],
        target: ArrayLike | None = None,
        q0: Configuration | None = None,
        *,
        position_only: bool = False,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
        free_base: bool = False,
        position_tolerance: float = 1e-5,
        rotation_tolerance: float = 1e-5,
        max_iterations: int = 8,
        restarts: int = 100,
        posture_gain: float = 0.0,
        seed: int = 0,
    ) -> IKResult:
        """The ``q`` that puts ``link`` at ``target`` (``T_root_link``), or several links at theirs.

        >>> robot.ik("tool0", T).q                                    # (dof,)
        >>> robot.ik("tool0", Ts).success                             # (N,) for (N, 4, 4) targets
        >>> robot.ik({"left_hand": T1, "right_hand": IKTarget(T2, position_only=True)})

        Damped least squares with restarts (docs/ik.md). Bounded joints never leave their limits
        (a mimic follower's limits bound its leader); followers follow; floating and planar joints
        stay at ``floating``/``planar`` unless ``free_base``. An unreachable target is no error:
        ``success`` False and the closest ``q`` met. Deterministic for a given ``seed``.

        Args:
            link: a link name with ``target`` (4, 4) or (N, 4, 4); or a mapping link -> pose or
                :class:`~kinfk.IKTarget` (weights, position only), ``target`` then None.
            q0: the seed, (dof,) or (N, dof) or a mapping naming every joint, within the limits;
                default mid-limit. Also the posture ``posture_gain`` pulls redundant robots to.
            position_only: ignore every link's orientation.
            floating, planar: the free joints' values, as for :meth:`fk`.
            free_base: also move the floating and planar joints (their solved values in the result).
            position_tolerance, rotation_tolerance: success, metres and radians, per link.
            max_iterations: steps per attempt; restarts: attempts after the first, from random
                configurations within the limits drawn from ``seed``.
            posture_gain: 0 to 1, the null-space pull toward ``q0`` (0: none).

        Returns:
            an :class:`~kinfk.IKResult`: ``q``, ``success``, ``position_error``, ``rotation_error``,
            ``iterations`` (scalars for one target, (N,) arrays for a batch), ``floating``, ``planar``.

        Raises:
            UnknownNameError: a link or joint the robot lacks.
            ConfigurationError: a target that is not a finite rigid transform; a seed outside the
                limits, of the wrong shape or not finite; batch sizes that differ.
            ArgumentError: an option out of its range.
        """
        from .ik import levenberg  # the IK machinery loads on the first call, not with kinfk
        from .ik.solve import ik as _ik

        settings = levenberg.Settings(position_tolerance, rotation_tolerance, max_iterations, restarts, posture_gain)
        return _ik(self, self._link_pass, link, target, q0, position_only=position_only, floating=floating,
                   planar=planar, free_base=free_base, settings=settings, seed=seed)  # fmt: skip

    @cached_property
    def ik_limits(self) -> tuple[Array, Array]:
        """``(lower, upper)`` that :meth:`ik` keeps ``q`` in: :attr:`limits` narrowed by each mimic
        follower's own limits mapped onto its leader (read-only (dof,) arrays; a seed for
        :meth:`ik` lies within them: ``np.clip(q0, *robot.ik_limits)``)."""
        from .ik import bounds

        lower, upper = bounds.box(self)
        lower.setflags(write=False)
        upper.setflags(write=False)
        return lower, upper

    def _link_pass(self, link: str, q: Array, free: Mapping[str, Array], free_joints: bool) -> tuple[Array, Array]:
        """(J (n, 6, columns) in root axes, T_root_link (n, 4, 4)) for IK, from one kernel pass."""
        J, T = run_jacobian(self._selection((link,))[0], q, _ORIGIN, False, self._threads, free)
        assert T is not None  # asked for (pose=True)
        if not free_joints:
            return J, T
        joints = free_columns.free_joints(self._tree)
        kinds = {kind: {j.name: free[j.name] for j in joints if j.type == kind} for kind in ("floating", "planar")}
        poses = self.fk(q, links=tuple(j.child for j in joints), floating=kinds["floating"], planar=kinds["planar"])
        J_free = free_columns.columns(self._tree, link, T, {j.name: poses[j.child] for j in joints}, _ORIGIN, False)
        return np.concatenate([J, J_free], axis=2), T

    def _poses(self, links: list[str], q: Configuration, floating: FreeValues, planar: FreeValues) -> list[Array]:
        poses = self.fk(q, links=tuple(links), floating=floating, planar=planar)
        return [poses[link] for link in links]
