"""IK in the compiled kernel: kinfk/ik/levenberg.py's loop for one link, a target at a time, in C.

Only the compiled kernel has it (an optional capability, not part of
:class:`~kinfk.solver.protocol.Kernel`: the NumPy kernel's IK is levenberg.py itself), so
:func:`ik_kernel` says whether a program can. :func:`run_ik` hands the kernel a batch of targets,
their seeds, the fixed free-joint motions, the box and the settings, on the robot's threads with
:mod:`.run`'s fork guard. The iteration's constants come in from the caller (levenberg.py's,
written once there).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from .run import _motions, threads_for

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..typing import Array
    from ._kernel import Kernel as IKKernel  # the compiled kernel's types (_kernel.pyi), its ik among them
    from .program import Program

# Targets from which a batch is split over threads: each target runs tens to thousands of kernel
# passes (about 1-2 µs each on UR5 and Panda), so 64 targets are already far more work than
# starting the threads costs, where plain poses need THREADED_FROM configurations.
IK_THREADED_FROM = 64


def ik_kernel(program: Program) -> IKKernel | None:
    """``program``'s kernel when it has IK compiled in, else None (the NumPy kernel, or a
    compiled kernel built before it had)."""
    kernel = program.kernel
    return kernel if callable(getattr(kernel, "ik", None)) else None  # type: ignore[return-value]


def run_ik(
    program: Program,
    targets: Array,
    q_start: Array,
    free: Mapping[str, Array],
    box: Array,
    weights: tuple[float, float],
    tolerances: tuple[float, float],
    max_iterations: int,
    restarts: int,
    posture_gain: float,
    constants: tuple[float, ...],
    seed: int,
    threads: int,
) -> tuple[Array, NDArray[np.bool_], Array, Array, NDArray[np.int64]]:
    """IK of ``program``'s last link (its origin, root axes) for targets (N, 4, 4) from seeds
    ``q_start`` (N, dof), also the posture, the free joints fixed at ``free`` (name -> (N, 4, 4)
    or (N, 3)); ``box`` (5, dof) the lower and upper bounds, the restart range's low and high, and
    1 where a restart draws the joint anew (0: it restarts at the seed);
    ``weights`` (position, orientation: 0 for position only). Returns per target the best ``q``
    met (N, dof), success, position and rotation errors (m, rad) and iterations.
    """
    kernel = ik_kernel(program)
    assert kernel is not None, "run_ik needs a compiled kernel with IK"
    n, dof = q_start.shape
    q = np.empty((n, dof))
    success = np.empty(n, dtype=np.uint8)
    errors = np.empty((n, 2))
    iterations = np.empty(n, dtype=np.int64)
    outside = kernel.ik(
        np.ascontiguousarray(targets, dtype=float), np.ascontiguousarray(q_start, dtype=float), _motions(program, n, free),
        np.ascontiguousarray(box, dtype=float), *weights, *tolerances, max_iterations, restarts, posture_gain, constants,
        seed, q, success, errors, iterations, threads_for(n, threads, IK_THREADED_FROM),
    )  # fmt: skip
    assert not outside, "the seeds were checked within the box (kinfk.ik.solve)"
    return q, success.astype(bool), errors[:, 0], errors[:, 1], iterations
