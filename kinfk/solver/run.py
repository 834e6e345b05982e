"""Running a program: every link's ``T_root_link`` for a batch, on the robot's threads, fork-safe.

:func:`run`, :func:`run_select` and :func:`run_jacobian` hand a :class:`~kinfk.solver.program.Program`'s
kernel the batch, the free joints' motions, a preallocated result and the threads it may use,
and turn the rows it reports bad into a :class:`~kinfk.ConfigurationError`. The number of
threads is the caller's (a robot's setting, :mod:`kinfk.solver.choice`), never a global; so is
the :class:`~kinfk.solver.recycle.Recycler` a fresh result comes from (a robot's own; None: ``np.empty``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from .. import transforms
from ..errors import ConfigurationError
from .program import Program, identity_motions

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..typing import Array
    from .recycle import Recycler


THREADED_FROM = 4096  # configurations; below this one thread is faster than starting more


class _OpenMPPool:
    """The process whose threads the kernel has started (``pid`` None: none yet).

    GNU OpenMP keeps its worker threads in a pool, parked between batches; fork() copies only the
    calling thread, but the child inherits the pool's bookkeeping, so its next threaded batch hands
    rows to threads that do not exist and waits for them forever (a default multiprocessing.Pool
    on Linux forks). A process whose PID differs from this one was forked after a threaded batch:
    there the kernel runs its plain loop (no OpenMP call, identical values). os.getpid() rather
    than os.register_at_fork: it also sees forks made outside Python's os.fork, and costs a system
    call only for batches that would thread. This records a fact about the process (OpenMP's pool
    is the process's), not a setting: how many threads a batch uses is the caller's.
    """

    pid: int | None = None


def threads_for(n: int, threads: int, threaded_from: int = THREADED_FROM) -> int:
    """How many threads the kernel may use for a batch of ``n`` configurations in this process,
    given a robot's ``threads``: 1 below ``threaded_from`` (:data:`THREADED_FROM`; IK's far
    heavier targets pass their own) and in a process forked after a threaded batch, else ``threads``."""
    if n < threaded_from or threads == 1:
        return 1
    pid = os.getpid()
    if _OpenMPPool.pid is None:
        _OpenMPPool.pid = pid
    return threads if _OpenMPPool.pid == pid else 1


def run(
    program: Program,
    q: Array,
    threads: int,
    free: Mapping[str, Array] | None = None,
    out: Array | None = None,
    results: Recycler | None = None,
) -> Array:
    """Every link's ``T_root_link`` for a batch ``q`` (C-contiguous float64, shape (N, dof)) on
    at most ``threads`` threads; returns (N, L, 4, 4).

    ``free`` maps floating joints to (N, 4, 4) transforms and planar joints to (N, 3)
    coordinates ``(u, v, angle_rad)``; a free joint not in it sits at identity. ``out`` may be a
    preallocated C-contiguous (N, L, 4, 4) float array; without it the result comes from
    ``results`` (None: ``np.empty``).
    """
    n = q.shape[0]
    if out is None:
        out = _empty((n, len(program.link_names), 4, 4), results)
    _refuse_bad(q, program.kernel.solve(q, _motions(program, n, free), out, threads_for(n, threads)))
    return out


def run_select(
    program: Program,
    q: Array,
    positions: NDArray[np.intp],
    threads: int,
    free: Mapping[str, Array] | None = None,
    results: Recycler | None = None,
) -> Array:
    """Only the links at ``positions`` (intp indices into ``program.link_names``): (N, K, 4, 4).
    The other frames of the paths stay in the kernel's scratch; otherwise as :func:`run`."""
    n = q.shape[0]
    out = _empty((n, len(positions), 4, 4), results)
    _refuse_bad(q, program.kernel.solve_select(q, _motions(program, n, free), positions, out, threads_for(n, threads)))
    return out


def run_jacobian(
    program: Program,
    q: Array,
    point: Array,
    local: bool,
    threads: int,
    free: Mapping[str, Array] | None = None,
    J: Array | None = None,
    pose: bool = True,
    results: Recycler | None = None,
) -> tuple[Array, Array | None]:
    """The Jacobian of ``point`` (3,), given in the frame of ``program``'s last link, and that
    link's pose, from one pass: ``(J, T)``, J (N, 6, dof) with rows (v; omega) in root axes (or the
    link's axes when ``local``), columns in q's order, T (N, 4, 4) ``T_root_link``.

    ``program`` must be compiled for the one link (:func:`~kinfk.solver.program.compile_program`
    with ``targets=[link]``: its last link is that link and every other is on its path); ``J``
    may be a preallocated C-contiguous (N, 6, dof) float array; ``pose`` False: T may be None (the
    compiled kernel then keeps no pose, and allocates nothing the batch's size); otherwise as :func:`run`.
    """
    n = q.shape[0]
    if J is None:
        J = _empty((n, 6, q.shape[1]), results)
    motions, threads = _motions(program, n, free), threads_for(n, threads)
    if not pose and getattr(program.kernel, "POSE_OPTIONAL", False):  # the compiled kernel's out=None: no pose kept
        _refuse_bad(q, program.kernel.jacobian(q, motions, point, local, J, None, threads))  # type: ignore[arg-type]
        return J, None
    out = _empty((n, 1, 4, 4), results)
    _refuse_bad(q, program.kernel.jacobian(q, motions, point, local, J, out, threads))
    return J, out[:, 0]


def _empty(shape: tuple[int, ...], results: Recycler | None) -> Array:
    """A fresh float64 result of ``shape``: from ``results``, or ``np.empty`` without it."""
    return np.empty(shape) if results is None else results.empty(shape)


def _motions(program: Program, n: int, free: Mapping[str, Array] | None) -> Array:
    """The kernel's free-joint motions (N, F, 4, 4): a free joint not in ``free`` at identity."""
    if not program.free_joints:
        return identity_motions(0)
    motions = np.repeat(identity_motions(len(program.free_joints)), n, axis=0)  # a writable copy
    for f, joint in enumerate(program.free_joints):
        if free and joint.name in free:
            motions[:, f] = transforms.free_motion(joint.type, joint.axis, free[joint.name])
    return motions


def _refuse_bad(q: Array, bad: int) -> None:
    """A ConfigurationError naming the first configuration of ``q`` that is not finite, if ``bad``."""
    if bad:
        row = int(np.argmax(~np.isfinite(q).all(axis=1)))
        raise ConfigurationError(f"q holds NaN or infinite values (configuration {row})")
