"""One target on the compiled loop, the common call kept lean: ``robot.ik("tool0", T)``.

A single target's solve in C takes tens of microseconds; the general path around it (checking a
batch of targets and seeds, the box, the restart range, the free joints, shaping the result) takes
several times that in NumPy calls. :func:`solve` covers the plain case: a link name, a (4, 4)
float64 target, no seed or one (dof,) float64 array, no free joints (the robot has none), the
compiled kernel. What follows from the robot and link alone (the program, the box, the restart
range, which joints a restart redraws) is made once per robot and link and kept. Anything else,
and every input it does not accept as plainly valid, gets None: the general path then solves it,
or explains what is wrong (the same checks: a target this path takes, that path takes too).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..solver import free_columns
from ..solver.program import identity_motions
from ..solver.run_ik import ik_kernel
from . import bounds, compiled
from .result import IKResult
from .target import RIGID_TOLERANCE

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..robot import Robot
    from ..solver._kernel import Kernel as IKKernel
    from ..typing import Array
    from . import levenberg

Box = Callable[["Robot", str], tuple["Array", "Array", "Array", "Array", "NDArray[np.bool_]"]]  # solve.py's box for a link


@dataclass(frozen=True)
class _Plan:
    """What a robot and link give every call: the kernel, the box (5, dof) as the kernel takes it
    (lower, upper, restart low and high, redraw), the mid-limit seed (1, dof), no free motions."""

    kernel: IKKernel
    box: Array
    mid: Array
    motions: Array  # the kernel's free-joint motions: none (identity)


def solve(
    robot: Robot,
    link: object,
    target: object,
    q0: object,
    options: tuple[bool, object, object, bool],
    settings: levenberg.Settings,
    seed: int,
    box: Box,
) -> IKResult | None:
    """:meth:`kinfk.Robot.ik` for one plain target (see the module), or None; ``options``
    (position_only, floating, planar, free_base) as given, ``settings`` and ``seed`` already
    checked, ``box(robot, link)`` solve.py's box for a link (called once a robot and link)."""
    position_only, floating, planar, free_base = options
    if floating is not None or planar is not None or free_base is not False:
        return None
    if type(link) is not str or type(target) is not np.ndarray or target.shape != (4, 4) or target.dtype != np.float64:
        return None
    if not _rigid(target):
        return None
    plan = _plan(robot, link, box)
    if plan is None:
        return None
    if q0 is None:
        seed_q = plan.mid
    elif type(q0) is np.ndarray and q0.dtype == np.float64 and q0.shape == (robot.dof,):
        seed_q = q0.reshape(1, -1)  # the kernel refuses one outside the box (NaN too): below
    else:
        return None
    q = np.empty((1, robot.dof))
    success = np.empty(1, dtype=np.uint8)
    errors = np.empty((1, 2))
    iterations = np.empty(1, dtype=np.int64)
    wr = 0.0 if position_only else 1.0
    outside = plan.kernel.ik(
        np.ascontiguousarray(target.reshape(1, 4, 4)), np.ascontiguousarray(seed_q), plan.motions, plan.box, 1.0, wr,
        settings.position_tolerance, settings.rotation_tolerance, settings.max_iterations, settings.restarts,
        settings.posture_gain, compiled.CONSTANTS, seed, q, success, errors, iterations, 1,
    )  # fmt: skip
    if outside:
        return None  # the general path says what is wrong with the seed
    p_err, r_err = errors[0].tolist()
    return IKResult._made(q[0], bool(success[0]), p_err, r_err, int(iterations[0]), (link,))


def _plan(robot: Robot, link: str, box: Box) -> _Plan | None:
    plans: dict[str, _Plan | None] = robot.__dict__.setdefault("_ik_plans", {})  # the robot's own cache, as its programs
    if link not in plans:
        plans[link] = None
        if robot.kernel == "compiled" and robot.dof and link in robot.link_names and not free_columns.free_joints(robot._tree):
            program = robot._selection((link,))[0]
            kernel = ik_kernel(program)
            if kernel is not None and not program.free_joints:
                lower, upper, low, high, redraw = box(robot, link)  # may raise: the general path then raises too
                stacked = np.stack([lower, upper, low, high, np.asarray(redraw, dtype=float)])
                plans[link] = _Plan(kernel, stacked, bounds.mid(lower, upper).reshape(1, -1), identity_motions(0))
    return plans[link]


def _rigid(T: Array) -> bool:
    """Whether T is plainly a rigid transform: finite, last row 0 0 0 1, R^T R = I within half
    target.py's tolerance (so that every T taken here passes its check), det R > 0. Written out
    on Python floats: a loop over the entries costs several times as much."""
    rows = T.tolist()
    if rows[3] != [0.0, 0.0, 0.0, 1.0]:
        return False
    (a, b, c, x), (d, e, f, y), (g, h, i, z) = rows[:3]
    if not math.isfinite(a + b + c + d + e + f + g + h + i + x + y + z):  # finite: every entry is
        return False
    tol = RIGID_TOLERANCE / 2
    if abs(a * a + d * d + g * g - 1.0) > tol or abs(b * b + e * e + h * h - 1.0) > tol or abs(c * c + f * f + i * i - 1.0) > tol:
        return False
    if abs(a * b + d * e + g * h) > tol or abs(a * c + d * f + g * i) > tol or abs(b * c + e * f + h * i) > tol:
        return False
    return bool(a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0)
