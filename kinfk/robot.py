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

from . import transforms, urdf
from .errors import ConfigurationError, Finding, UnknownNameError
from .fk import Program, compile_program, run
from .model import Joint, Link, RobotModel
from .poses import Poses

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    Array = NDArray[np.float64]
    Configuration = ArrayLike | Mapping[str, ArrayLike]


def load(
    path: str | os.PathLike[str],
    *,
    xacro_args: Mapping[str, str] | None = None,
    packages: Mapping[str, str] | None = None,
    strict: bool = False,
    xacro: bool | None = None,
    trust_xacro: bool = False,
    xacro_env: Collection[str] = (),
) -> Robot:
    """Load the robot file at ``path``: URDF, or ``.xacro`` (expanded with the xacro package,
    ``xacro_args`` giving ``<xacro:arg>`` values, ``$(find pkg)`` and ``package://`` resolved
    with ``packages`` (name -> folder) and kinfk's resolver); ``xacro=True`` expands a file of any
    name, ``xacro=False`` reads even a ``.xacro`` file as URDF. xacro runs without code execution,
    reading files only below the file's folder (or package) and the package folders, and
    ``$(env NAME)`` only for the names in ``xacro_env``; ``trust_xacro=True`` gives xacro's full
    behaviour for a file you trust (README, Safety).

    Lenient by default: a file loads when its kinematics is defined, and every finding about the
    rest (inertials, geometry, limits, ...) is kept in ``robot.findings``. Raises
    :class:`~kinfk.InvalidRobotError` (every error in ``.findings``) when a blocking error leaves
    the poses undefined, or with ``strict=True`` on any error; other
    :class:`~kinfk.KinfkError` subclasses for files that cannot be read."""
    return Robot(urdf.load(path, xacro_args, packages, strict, xacro, trust_xacro=trust_xacro, xacro_env=xacro_env))


def load_string(text: str | bytes, file: str = "<string>", *, strict: bool = False) -> Robot:
    """Load a robot from URDF text; ``file`` is the name used in error messages. ``strict`` as in :func:`load`."""
    return Robot(urdf.parse(text, file, strict))


class Robot:
    """A robot ready for forward kinematics. Poses are ``T_root_link``: link frame -> root frame."""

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
        """The joint called ``name`` (its C_i as ``.origin``, ``.axis``, ``.motion``, ``.limit``)."""
        if name not in self._joint_by_name:
            raise UnknownNameError("joint", name, self._joint_by_name, self.name)
        return self._joint_by_name[name]

    def link(self, name: str) -> Link:
        """The link called ``name``."""
        if name not in self._link_by_name:
            raise UnknownNameError("link", name, self.link_names, self.name)
        return self._link_by_name[name]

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
            a read-only mapping link name -> (4, 4) array, or (N, 4, 4) for a batch, viewing one
            array (``.array``).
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
        """``T_root_link`` of one link, computing only the joints on its path. (4, 4) or (N, 4, 4).

        Arguments as for :meth:`fk`.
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

        Arguments as for :meth:`fk`; only the joints on the two paths are computed.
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

    # --- input checking ----------------------------------------------------------------------
    def _solve(
        self,
        program: Program,
        q: Configuration,
        floating: Mapping[str, ArrayLike] | None,
        planar: Mapping[str, ArrayLike] | None,
        out: Array | None = None,
    ) -> tuple[Array, bool]:
        q_batch, single = self._batch(q)
        q_given = q_batch  # a view of the caller's q when it was a float64 array already
        free: dict[str, Array] = {}
        for kind, values, tail in (("floating", floating, (4, 4)), ("planar", planar, (3,))):
            for name, value in (values or {}).items():
                joint = self.joint(name)
                if joint.type != kind:
                    raise ConfigurationError(f"joint '{name}' is {joint.type}, not {kind}")
                array = _numbers(value, f"{kind} joint '{name}'")
                if array.shape == tail:
                    array = array[None]
                else:
                    single = False
                if array.ndim != len(tail) + 1 or array.shape[1:] != tail or not np.all(np.isfinite(array)):
                    dims = ", ".join(map(str, tail))
                    raise ConfigurationError(
                        f"{kind} joint '{name}' has shape {np.shape(value)}; expected finite ({dims}) or (N, {dims})"
                    )
                if kind == "floating" and not _rigid(array):
                    raise ConfigurationError(
                        f"floating joint '{name}' is not a rigid transform; expected [R p; 0 0 0 1] with R a rotation"
                    )
                free[name] = array
        sizes = {a.shape[0] for a in free.values()} | {q_batch.shape[0]}
        n = max(sizes)
        if sizes - {1, n}:
            raise ConfigurationError(f"batch sizes {sorted(sizes)} of q and free joints do not match")
        q_batch = np.ascontiguousarray(np.broadcast_to(q_batch, (n, q_batch.shape[1])))
        free = {name: np.broadcast_to(a, (n, *a.shape[1:])) for name, a in free.items()}
        if not program.reads_every_joint and not np.isfinite(q_batch).all():  # else the kernel checks
            raise ConfigurationError("q holds NaN or infinite values")
        shape = (n, len(program.link_names), 4, 4)
        if out is not None and (
            not isinstance(out, np.ndarray) or out.shape != shape or out.dtype != np.float64
            or not out.flags.c_contiguous or not out.flags.writeable
        ):  # fmt: skip
            raise ConfigurationError(f"out must be a writeable C-contiguous float64 array of shape {shape}")
        if out is not None:
            _apart(out, {"q": q_given} | {f"{self.joint(name).type} joint '{name}'": a for name, a in free.items()})
        return run(program, q_batch, free, out), single

    def _batch(self, q: Configuration) -> tuple[Array, bool]:
        """q as an (N, dof) float array, and whether it was a single configuration."""
        if isinstance(q, Mapping):
            unknown = [name for name in q if name not in self._joint_set]  # a set: 10^5 joints stay linear
            if unknown:
                raise UnknownNameError("joint", str(unknown[0]), self.joint_names, self.name)
            missing = [name for name in self.joint_names if name not in q]
            if missing:
                shown = ", ".join(repr(m) for m in missing[:10]) + (f" and {len(missing) - 10} more" if len(missing) > 10 else "")
                raise ConfigurationError(
                    f"q has no value for joint{'s' if len(missing) > 1 else ''} {shown}; a mapping must name every joint in joint_names"
                )
            columns = [_numbers(q[name], f"q['{name}']") for name in self.joint_names]
            if any(c.ndim > 1 for c in columns):
                raise ConfigurationError("q mapping values must be numbers or 1-D arrays")
            try:
                array = np.stack(np.broadcast_arrays(*columns), axis=-1) if columns else np.zeros(0)
            except ValueError:
                raise ConfigurationError("q mapping values have different lengths") from None
        else:
            array = _numbers(q, "q")
        single = array.ndim <= 1
        if array.ndim == 0 or array.ndim > 2 or array.shape[-1] != self.dof:
            raise ConfigurationError(
                f"q has shape {array.shape}; expected ({self.dof},) or (N, {self.dof}) in joint_names order {self.joint_names}"
            )
        return np.atleast_2d(array), single


def _numbers(value: object, what: str) -> Array:
    """``value`` as a float array, or a ConfigurationError naming ``what``."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{what} is not numbers: {value!r:.60}; expected numbers or arrays of numbers") from None


def _apart(out: Array, inputs: Mapping[str, Array]) -> None:
    """Raise unless ``out`` shares no memory with any of ``inputs`` (name -> array fk reads).

    The kernel writes row n of ``out`` while later rows of ``q`` are still to be read, so an ``out``
    over q's buffer gives wrong poses without an error; the rule covers the free joints too.
    """
    for what, array in inputs.items():
        if np.shares_memory(out, array):
            raise ConfigurationError(f"out shares memory with {what}; out must be an array of its own, not a view of the input")


def _rigid(Ts: Array, tol: float = 1e-9) -> bool:
    """Whether every (4, 4) in ``Ts`` (N, 4, 4) is [R p; 0 0 0 1] with R^T R = I and det R = +1."""
    R = Ts[:, :3, :3]
    orthonormal = np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max(initial=0.0) < tol
    last_row = np.array_equal(Ts[:, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (Ts.shape[0], 4)))
    return bool(orthonormal and last_row and np.all(np.linalg.det(R) > 0))
