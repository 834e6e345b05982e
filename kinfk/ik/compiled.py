"""The same iteration as :mod:`.levenberg`, run in the compiled kernel, for the calls it covers.

One task (one link, its origin, root axes), the floating and planar joints fixed: the kernel's
``ik`` (kinfk/solver/_kernel.h, kinfk_ik_solve) runs :func:`.levenberg.solve`'s steps for each
target in C, with levenberg.py's constants handed in and the restarts drawn as :mod:`.draws`
does, so both loops take the same steps up to the rounding of their sums. Several links and
``free_base`` stay on the NumPy loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from ..solver.run_ik import ik_kernel, run_ik
from . import levenberg

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import Robot
    from ..typing import Array
    from .target import Task

CONSTANTS = (
    levenberg.LAMBDA_START,
    levenberg.LAMBDA_LEAST,
    levenberg.LAMBDA_STALLED,
    levenberg.SHRINK,
    levenberg.GROW,
    levenberg.AT_BOUND,
    levenberg.PROGRESS,
    levenberg.EXTENDED_LIMIT,
)  # in the order the kernel's ik takes them


def covers(robot: Robot, tasks: Sequence[Task], free_base: bool) -> bool:
    """Whether the compiled loop runs this call: the compiled kernel with IK built in, one task,
    no free base, at least one joint."""
    if robot.kernel != "compiled" or len(tasks) != 1 or free_base or robot.dof == 0:
        return False
    return ik_kernel(robot._selection((tasks[0].link,))[0]) is not None


def solve(
    robot: Robot,
    task: Task,
    start: levenberg.State,
    box: Sequence[ArrayLike],
    settings: levenberg.Settings,
    seed: int,
) -> levenberg.Outcome:
    """:func:`.levenberg.solve` for one task in the kernel: from ``start`` (q (N, dof) within the
    box, the free joints' fixed values), ``box`` (lower, upper, the restart range's low and high,
    and whether a restart draws each joint anew), the seeds also the posture."""
    program = robot._selection((task.link,))[0]
    q_start = start["q"]
    free = {key: value for key, value in start.items() if key != "q"}
    q, success, p_err, r_err, iterations = run_ik(
        program, task.Ts, q_start, free, np.stack([np.asarray(b, dtype=float) for b in box]),
        (task.position_weight, task.orientation_weight), (settings.position_tolerance, settings.rotation_tolerance),
        settings.max_iterations, settings.restarts, settings.posture_gain, CONSTANTS, seed, robot.threads,
    )  # fmt: skip
    state = {"q": q, **{key: value.copy() for key, value in free.items()}}
    return levenberg.Outcome(state, cast("Array", success), p_err, r_err, iterations)  # success bool, as levenberg's
