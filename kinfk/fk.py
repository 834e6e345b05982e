"""The tree solver: ``T_root_child = T_root_parent @ C_i @ M_i(phi_i)`` in topological order.

:func:`compile_program` turns a :class:`~kinfk.model.RobotModel` into flat, read-only constant
arrays once (structure of arrays: parent index, motion kind, C_i, axis, q column, and the affine
map ``phi_i = scale_i * q[index_i] + shift_i`` that folds in mimic multipliers/offsets and the sign
of a negative principal axis). :func:`run` hands them to a kernel, which fills a preallocated
(N, L, 4, 4) array: the compiled one (:mod:`kinfk._kernel`, Cython, threading over configurations
for large batches) where it was built, else the same recursion in NumPy
(:mod:`kinfk._kernel_numpy`, vectorised over configurations). :data:`KERNEL` names the one in use;
the environment variable ``KINFK_KERNEL=numpy`` (or ``compiled``) chooses it when kinfk is imported.
"""

from __future__ import annotations

import functools
import importlib
import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import _kernel_numpy, transforms
from ._kernel_api import Kernel, Kind
from .errors import ConfigurationError
from .model import Joint, Mimic, Motion, RobotModel

if TYPE_CHECKING:
    from numpy.typing import NDArray

    Array = NDArray[np.float64]


def _kernels() -> tuple[dict[str, Callable[..., Kernel]], str]:
    """The kernels this installation has, by name, and how the compiled one runs batches (''
    without it): ``OpenMP, 4 lanes AVX2``, say."""
    kernels: dict[str, Callable[..., Kernel]] = {"numpy": _kernel_numpy.Kernel}
    try:
        _kernel = importlib.import_module(f"{__package__}._kernel")  # `from . import` would raise ImportError
    except ModuleNotFoundError as err:
        if err.name != f"{__package__}._kernel":
            raise  # the module is there but needs something missing: not a build without a compiler
        return kernels, ""  # installed without a C compiler (setup.py builds the extension where it can)
    how = f"{'OpenMP, ' if _kernel.OPENMP else ''}{_kernel.LANES} lanes {_kernel.LANES_ISA}"
    return {"compiled": _kernel.Kernel, **kernels}, how


KERNELS, _COMPILED_HOW = _kernels()


def _chosen(asked: str) -> tuple[str, str]:
    """The kernel KINFK_KERNEL (``asked``) selects, and why it cannot be used ('' when it can):
    empty means the compiled one where it was built. A bad value is reported when a robot is
    first compiled (a one-line ConfigurationError, exit 2 on the command line), not at import."""
    default = next(iter(KERNELS))
    if asked == "":
        return default, ""
    if asked not in ("compiled", "numpy"):
        return default, f"KINFK_KERNEL={asked!r}: expected 'compiled' or 'numpy', or unset for the compiled kernel where built"
    if asked not in KERNELS:
        return default, (
            "KINFK_KERNEL=compiled, but this kinfk was installed without its compiled kernel (no C compiler at install "
            "time); unset KINFK_KERNEL to run the NumPy kernel"
        )
    return asked, ""


KERNEL, _KERNEL_PROBLEM = _chosen(os.environ.get("KINFK_KERNEL", ""))  # the kernel compile_program builds


def kernel_description() -> str:
    """``compiled, OpenMP, 4 lanes AVX2`` (no OpenMP: one thread), or ``numpy``."""
    return f"compiled, {_COMPILED_HOW}" if KERNEL == "compiled" else KERNEL


# The kernel's kind for each M_i; R_x, R_y, R_z rotate two columns of T_parent @ C_i, every
# translation moves along its axis, and floating and planar motions come from the caller (see _kernel_api.py).
KIND: dict[Motion, Kind] = {
    Motion.FIXED: Kind.FIXED, Motion.R_X: Kind.R_X, Motion.R_Y: Kind.R_Y, Motion.R_Z: Kind.R_Z, Motion.R_AXIS: Kind.R_AXIS,
    Motion.T_X: Kind.TRANSLATE, Motion.T_Y: Kind.TRANSLATE, Motion.T_Z: Kind.TRANSLATE, Motion.T_AXIS: Kind.TRANSLATE,
    Motion.PLANAR: Kind.FREE, Motion.FLOATING: Kind.FREE,
}  # fmt: skip
assert KIND.keys() == set(Motion), "every Motion needs a kernel kind"
_PRINCIPAL_ROTATIONS = (Kind.R_X, Kind.R_Y, Kind.R_Z)  # a negative principal axis flips the sign of phi
THREADED_FROM = 4096  # configurations; below this one thread is faster than starting more
THREADS = min(os.cpu_count() or 1, 8)
_NO_FREE = np.zeros((1, 1, 4, 4))
# The process whose threads the kernel has started (None: none yet). GNU OpenMP keeps its worker
# threads in a pool, parked between batches; fork() copies only the calling thread, but the child
# inherits the pool's bookkeeping, so its next threaded batch hands rows to threads that do not
# exist and waits for them forever (a default multiprocessing.Pool on Linux forks). A process whose
# PID differs from this one was forked after a threaded batch: there the kernel runs its plain loop
# (no OpenMP call, identical values). os.getpid() rather than os.register_at_fork: it also sees
# forks made outside Python's os.fork, and costs a system call only for batches that would thread.
_threads_pid: int | None = None


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Program:
    """Flat description of the solve for a set of links.

    Entry 0 of ``link_names`` is the root (identity); entry k > 0 is the child of the k-th joint in
    topological order: ``Ts[k] = Ts[parent[k]] @ C[k] @ M_k(scale[k] * q[index[k]] + shift[k])``,
    over the constant arrays of :func:`compile_program`, which only ``kernel`` holds.
    ``free_joints`` are the floating and planar joints, in the order of their ``slot``.
    """

    link_names: tuple[str, ...]
    free_joints: tuple[Joint, ...]
    kernel: Kernel  # the KERNEL in use when the program was compiled
    reads_every_joint: bool  # whether every column of q reaches some link of this program


def compile_program(model: RobotModel, targets: Iterable[str] | None = None) -> Program:
    """Program for every link of ``model``, or only the links on the paths root -> ``targets``."""
    joints = list(model.joints)
    if targets is not None:
        by_child = {j.child: j for j in model.joints}
        keep: set[str] = set()
        for link in targets:
            while link in by_child and link not in keep:
                keep.add(link)
                link = by_child[link].parent
        joints = [j for j in joints if j.child in keep]
    position = {model.root: 0}
    q_index = {name: i for i, name in enumerate(model.joint_names)}
    parent, kind, index, scale, shift, slot = [-1], [Kind.FIXED], [-1], [0.0], [0.0], [-1]
    C, axis = [np.eye(4)], [np.zeros(3)]
    free: list[Joint] = []
    for k, joint in enumerate(joints, start=1):
        position[joint.child] = k
        parent.append(position[joint.parent])
        C.append(joint.origin)
        axis.append(joint.axis)
        kind.append(KIND[joint.motion])
        mimic = model.mimic_of.get(joint.name, Mimic(joint.name))
        principal = joint.principal_axis
        sign = principal[1] if principal and kind[-1] in _PRINCIPAL_ROTATIONS else 1.0
        index.append(q_index.get(mimic.joint, -1))
        scale.append(sign * mimic.multiplier)
        shift.append(sign * mimic.offset)
        slot.append(len(free) if kind[-1] == Kind.FREE else -1)
        if kind[-1] == Kind.FREE:
            free.append(joint)
    names = (model.root, *(j.child for j in joints))
    arrays = (
        _readonly(np.array(parent, dtype=np.intp)), _readonly(np.array(kind, dtype=np.intc)), _readonly(np.array(C, dtype=float)),
        _readonly(np.array(axis, dtype=float)), _readonly(np.array(index, dtype=np.intp)), _readonly(np.array(scale)),
        _readonly(np.array(shift)), _readonly(np.array(slot, dtype=np.intp)),
    )  # fmt: skip
    reads_all = set(index) >= set(range(len(model.joint_names)))
    if _KERNEL_PROBLEM:
        raise ConfigurationError(_KERNEL_PROBLEM)
    kernel = KERNELS[KERNEL](*arrays, _identity_motions(len(free))[0])
    return Program(names, tuple(free), kernel, reads_all)


@functools.cache
def _identity_motions(count: int) -> Array:
    motions = np.zeros((1, max(count, 1), 4, 4))
    motions[:] = np.eye(4)
    motions.setflags(write=False)
    return motions


def run(program: Program, q: Array, free: Mapping[str, Array] | None = None, out: Array | None = None) -> Array:
    """Every link's ``T_root_link`` for a batch ``q`` (C-contiguous float64, shape (N, dof));
    returns (N, L, 4, 4).

    ``free`` maps floating joints to (N, 4, 4) transforms and planar joints to (N, 3)
    coordinates ``(u, v, angle_rad)``; a free joint not in it sits at identity. ``out`` may be a
    preallocated C-contiguous (N, L, 4, 4) float array.
    """
    n = q.shape[0]
    if out is None:
        out = np.empty((n, len(program.link_names), 4, 4))
    _refuse_bad(q, program.kernel.solve(q, _motions(program, n, free), out, _threads(n)))
    return out


def run_select(program: Program, q: Array, positions: NDArray[np.intp], free: Mapping[str, Array] | None = None) -> Array:
    """Only the links at ``positions`` (intp indices into ``program.link_names``): (N, K, 4, 4).
    The other frames of the paths stay in the kernel's scratch; otherwise as :func:`run`."""
    n = q.shape[0]
    out = np.empty((n, len(positions), 4, 4))
    _refuse_bad(q, program.kernel.solve_select(q, _motions(program, n, free), positions, out, _threads(n)))
    return out


def run_jacobian(
    program: Program, q: Array, point: Array, local: bool, free: Mapping[str, Array] | None = None
) -> tuple[Array, Array]:
    """The Jacobian of ``point`` (3,), given in the frame of ``program``'s last link, and that
    link's pose, from one pass: ``(J, T)``, J (N, 6, dof) with rows (v; omega) in root axes (or the
    link's axes when ``local``), columns in q's order, T (N, 4, 4) ``T_root_link``.

    ``program`` must be compiled for the one link (:func:`compile_program` with ``targets=[link]``:
    its last link is that link and every other is on its path); otherwise as :func:`run`.
    """
    n = q.shape[0]
    J, out = np.empty((n, 6, q.shape[1])), np.empty((n, 1, 4, 4))
    _refuse_bad(q, program.kernel.jacobian(q, _motions(program, n, free), point, local, J, out, _threads(n)))
    return J, out[:, 0]


def _motions(program: Program, n: int, free: Mapping[str, Array] | None) -> Array:
    """The kernel's free-joint motions (N, F, 4, 4): a free joint not in ``free`` at identity."""
    if not program.free_joints:
        return _NO_FREE
    motions = np.zeros((n, len(program.free_joints), 4, 4))
    motions[:] = np.eye(4)
    for f, joint in enumerate(program.free_joints):
        if free and joint.name in free:
            motions[:, f] = free_motion(joint, free[joint.name])
    return motions


def _refuse_bad(q: Array, bad: int) -> None:
    """A ConfigurationError naming the first configuration of ``q`` that is not finite, if ``bad``."""
    if bad:
        row = int(np.argmax(~np.isfinite(q).all(axis=1)))
        raise ConfigurationError(f"q holds NaN or infinite values (configuration {row})")


def _threads(n: int) -> int:
    """How many threads the kernel may use for a batch of ``n`` configurations in this process."""
    global _threads_pid
    if n < THREADED_FROM or THREADS == 1:
        return 1
    pid = os.getpid()
    if _threads_pid is None:
        _threads_pid = pid
    return THREADS if _threads_pid == pid else 1


def free_motion(joint: Joint, value: Array) -> Array:
    """M(value) of a floating (value (N, 4, 4)) or planar (value (N, 3) = u, v, angle) joint."""
    if joint.type == "floating":
        return value
    e1, e2 = plane_basis(joint.axis)
    M = np.zeros((value.shape[0], 4, 4))
    M[:, :3, :3] = transforms.rot_axis(joint.axis, value[:, 2])
    M[:, :3, 3] = value[:, :1] * e1 + value[:, 1:2] * e2
    M[:, 3, 3] = 1.0
    return M


def plane_basis(normal: Array) -> tuple[Array, Array]:
    """Right-handed orthonormal (e1, e2) spanning the plane normal to the unit ``normal``.

    For a normal along +z this is (x, y); otherwise e1 is the component of the principal axis least
    aligned with the normal, orthogonalised, and e2 = normal x e1.
    """
    if np.array_equal(normal, [0.0, 0.0, 1.0]):
        return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    seed = np.eye(3)[int(np.argmin(np.abs(normal)))]
    e1 = seed - normal * (seed @ normal)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(normal, e1)
