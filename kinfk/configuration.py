"""Joint values in: ``q`` (a vector, a batch or a mapping), the free joints' values and ``out=``,
checked and shaped for the solver. Every refusal is a :class:`~kinfk.ConfigurationError` (or an
:class:`~kinfk.UnknownNameError`) naming the input at fault; nothing is guessed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from .errors import ArgumentError, ConfigurationError, UnknownNameError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .model import Joint
    from .solver.program import Program
    from .typing import Array, Configuration


def checked(
    program: Program,
    q_batch: Array,
    single: bool,
    joint_of: Callable[[str], Joint],
    floating: Mapping[str, ArrayLike] | None,
    planar: Mapping[str, ArrayLike] | None,
    out: Array | None = None,
    out_tail: tuple[int, ...] | None = None,
    point: Array | None = None,
) -> tuple[Array, dict[str, Array], bool]:
    """The inputs of :func:`kinfk.solver.run.run` for ``program``, every one checked.

    Args:
        program: the compiled program the values are for.
        q_batch: ``q`` from :func:`batch`, (N, dof); ``single`` whether it was one configuration.
        joint_of: joint name -> :class:`~kinfk.Joint` (``Robot.joint``: raises UnknownNameError).
        floating, planar, out: as for :meth:`kinfk.Robot.fk`.
        out_tail: ``out``'s shape after N: the poses' (L, 4, 4) when None, or a Jacobian's (6, columns).
        point: a Jacobian's point, which ``out`` must not share memory with either.

    Returns:
        ``q`` as a C-contiguous (N, dof) array, the free joints' values (name -> (N, 4, 4) or
        (N, 3)), and whether the call was for a single configuration.

    Raises:
        ConfigurationError: naming the input at fault; ``out`` is checked against the shape
            (N, *out_tail) and the inputs' memory (:func:`checked_out`).
    """
    q_given = q_batch  # a view of the caller's q when it was a float64 array already
    free: dict[str, Array] = {}
    for kind, values, tail in (("floating", floating, (4, 4)), ("planar", planar, (3,))):
        for name, value in (values or {}).items():
            joint = joint_of(name)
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
    if out is not None:
        inputs = {"q": q_given} | {f"{joint_of(name).type} joint '{name}'": a for name, a in free.items()}
        if point is not None:
            inputs["point"] = point
        checked_out(out, (n, *(out_tail or (len(program.link_names), 4, 4))), inputs)
    return q_batch, free, single


def checked_out(out: object, shape: tuple[int, ...], inputs: Mapping[str, Array]) -> None:
    """Raise a ConfigurationError unless ``out`` is a writeable C-contiguous float64 array of
    ``shape`` sharing no memory with any of ``inputs`` (name -> array the kernel reads): the
    ``out=`` of :meth:`kinfk.Robot.fk` (N, L, 4, 4) and of :meth:`kinfk.Robot.jacobian` (N, 6, columns)."""
    if (
        not isinstance(out, np.ndarray) or out.shape != shape or out.dtype != np.float64
        or not out.flags.c_contiguous or not out.flags.writeable
    ):  # fmt: skip
        raise ConfigurationError(f"out must be a writeable C-contiguous float64 array of shape {shape}")
    _apart(out, inputs)


def batch(q: Configuration, joint_names: tuple[str, ...], known: frozenset[str], robot: str) -> tuple[Array, bool]:
    """q as an (N, dof) float array, and whether it was a single configuration.

    ``joint_names`` is the order of q, ``known`` the same names as a set (10^5 joints stay linear),
    ``robot`` the robot's name for messages.
    """
    if isinstance(q, Mapping):
        unknown = [name for name in q if name not in known]
        if unknown:
            raise UnknownNameError("joint", str(unknown[0]), joint_names, robot)
        missing = [name for name in joint_names if name not in q]
        if missing:
            shown = ", ".join(repr(m) for m in missing[:10]) + (f" and {len(missing) - 10} more" if len(missing) > 10 else "")
            raise ConfigurationError(
                f"q has no value for joint{'s' if len(missing) > 1 else ''} {shown}; a mapping must name every joint in "
                "joint_names (robot.configuration(mapping) fills the rest with 0)"
            )
        columns = [_numbers(q[name], f"q['{name}']") for name in joint_names]
        if any(c.ndim > 1 for c in columns):
            raise ConfigurationError("q mapping values must be numbers or 1-D arrays")
        try:
            array = np.stack(np.broadcast_arrays(*columns), axis=-1) if columns else np.zeros(0)
        except ValueError:
            raise ConfigurationError("q mapping values have different lengths") from None
    else:
        array = _numbers(q, "q")
    single, dof = array.ndim <= 1, len(joint_names)
    if array.ndim == 0 or array.ndim > 2 or array.shape[-1] != dof:
        raise ConfigurationError(f"q has shape {array.shape}; expected ({dof},) or (N, {dof}) in joint_names order {joint_names}")
    return np.atleast_2d(array), single


def partial(
    values: Mapping[str, ArrayLike] | None, default: float, joint_names: tuple[str, ...], known: frozenset[str], robot: str
) -> Array:
    """``q`` in ``joint_names`` order from ``values``, ``default`` for the joints it leaves out
    (:meth:`kinfk.Robot.configuration`; ``known``, ``robot`` as for :func:`batch`): (dof,), or
    (N, dof) when a value is an (N,) array."""
    if not isinstance(values, Mapping | None):
        raise ConfigurationError(
            f"values is {type(values).__name__}; expected a mapping joint name -> value (a vector in joint_names order is q already)"
        )
    given = dict(values or {})
    unknown = [name for name in given if name not in known]
    if unknown:
        raise UnknownNameError("joint", str(unknown[0]), joint_names, robot)
    fill = _numbers(default, "default")
    if fill.ndim != 0 or not np.isfinite(fill):
        raise ConfigurationError(f"default={default!r}: expected a finite number")
    q, single = batch({name: given.get(name, fill) for name in joint_names}, joint_names, known, robot)
    if not np.isfinite(q).all():  # refused here, as fk would refuse it, naming the joint
        name = joint_names[int(np.nonzero(~np.isfinite(q).all(axis=0))[0][0])]
        raise ConfigurationError(f"q['{name}'] holds NaN or infinite values; expected finite numbers")
    return q[0] if single else q


def reordered(q: ArrayLike, order: Iterable[str], joint_names: tuple[str, ...], joints: Mapping[str, Joint], robot: str) -> Array:
    """``q`` whose last axis is in ``order`` (another tool's joint order), as a new array in
    ``joint_names`` order (:meth:`kinfk.Robot.configuration_from`; ``joints``: every joint by
    name, ``robot`` the robot's name for messages). Each name of ``joint_names`` must be in
    ``order`` exactly once, and nothing else."""
    if isinstance(order, (str, bytes)) or not isinstance(order, Iterable):
        raise ConfigurationError(f"joint_names={order!r:.60}: expected a sequence of joint names, the order of q's columns")
    names = [str(name) for name in order]
    in_q = frozenset(joint_names)
    at: dict[str, int] = {}
    for i, name in enumerate(names):
        if name in at:
            raise ConfigurationError(f"joint_names names joint '{name}' twice (at {at[name]} and {i}); expected each joint once")
        at[name] = i
        joint = joints.get(name)
        if joint is None:
            raise UnknownNameError("joint", name, joint_names, robot)
        if name not in in_q:  # a mimic follower, a fixed, floating or planar joint
            kind = f"a mimic joint (it follows '{joint.mimic.joint}')" if joint.mimic else f"a {joint.type} joint"
            raise ConfigurationError(f"joint_names[{i}] '{name}' is {kind}, not in robot.joint_names; leave its column out of q")
    missing = [name for name in joint_names if name not in at]
    if missing:
        shown = ", ".join(repr(m) for m in missing[:10]) + (f" and {len(missing) - 10} more" if len(missing) > 10 else "")
        raise ConfigurationError(
            f"joint_names has no joint{'s' if len(missing) > 1 else ''} {shown}; expected every joint in robot.joint_names once"
        )
    array = _numbers(q, "q")
    if array.ndim not in (1, 2) or array.shape[-1] != len(names):
        raise ConfigurationError(
            f"q has shape {array.shape}; expected ({len(names)},) or (N, {len(names)}), one column per name of joint_names"
        )
    return array[..., [at[name] for name in joint_names]]  # advanced indexing: a new array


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


def jacobian_point(frame: object, point: ArrayLike | None, link: str) -> Array:
    """:meth:`kinfk.Robot.jacobian`'s ``point`` as a C-contiguous (3,) float array (the link's
    origin when None), after checking ``frame``; an ArgumentError naming the one at fault."""
    if frame not in ("world", "local"):
        raise ArgumentError(f"frame={frame!r}: expected 'world' (root axes) or 'local' (the link's axes)")
    try:
        offset = np.zeros(3) if point is None else np.ascontiguousarray(np.asarray(point, dtype=float).reshape(-1))
    except (TypeError, ValueError):
        offset = np.zeros(0)  # not numbers: refused below
    if offset.shape != (3,) or not np.isfinite(offset).all():
        raise ArgumentError(f"point={point!r}: expected 3 finite numbers, an offset in the frame of '{link}' (metres)")
    return offset
