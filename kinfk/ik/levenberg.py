"""Damped least squares (Levenberg-Marquardt) on the stacked task errors, batched, within a box.

Each iteration, for every target still unsolved: the error ``e`` (per link ``p_target - p`` and
the rotation vector of ``R_target R^T``, both in root axes, rows scaled by the square roots of
their weights) and the Jacobian ``J`` (root axes, the same rows) at the current ``q`` give the step

    dq = (J^T J + lambda I)^-1 J^T e   (computed as J^T (J J^T + lambda I)^-1 e when rows < columns)

with the joints that sit at a bound and would move past it removed from ``J`` (their step is 0:
the step of the others is solved without them, so a joint at its limit does not stall the rest),
then ``q + dq`` clipped to ``[lower, upper]``. A step that lowers the error is taken and lambda
shrinks (towards Gauss-Newton's quadratic convergence); one that does not is dropped and lambda
grows (towards a short gradient step). On a redundant robot, ``posture_gain (q_posture - q)``
projected into the null space of ``J`` is added, which pulls the solution toward the posture
without moving the links to first order; after a step with it fails, a target's attempt goes on
without it (the pull must not keep the error from falling). A target whose lambda grows past :data:`LAMBDA_STALLED`
(a local minimum or a limit that blocks), or whose attempt ran ``max_iterations`` steps without its
cost falling below :data:`PROGRESS` of what it was at the attempt's start (or last extension),
starts again from a configuration drawn uniformly within the limits (seeded: the same call gives
the same result), at most ``restarts`` times; an attempt still converging (near a singular pose
convergence is slow but steady) goes on, up to :data:`EXTENDED_LIMIT` times ``max_iterations``
steps. The best configuration met is returned when none reaches the tolerances.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import transforms

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..typing import Array
    from .target import Task

    Rows = NDArray[np.intp]  # indices of targets

State = dict[str, "Array"]  # "q" (N, dof) and, with a free base, each free joint's value (N, 4, 4) or (N, 3)
Evaluate = Callable[[State], Sequence[tuple["Array", "Array"]]]  # rows' state -> per task (T (n, 4, 4), J (n, 6, columns))
Retract = Callable[[State, "Array"], State]  # rows' state, step (n, columns) -> the stepped state (q clipped)

LAMBDA_START = 0.1
LAMBDA_LEAST = 1e-12
LAMBDA_STALLED = 1e4
SHRINK, GROW = 0.3, 3.0
PROGRESS = 0.85  # an attempt whose cost fell below this share over its last max_iterations steps goes on
EXTENDED_LIMIT = 25  # ... for at most this many times max_iterations steps in all
AT_BOUND = 1e-12  # a joint this close to a bound counts as sitting on it


@dataclass(frozen=True)
class Settings:
    """How hard to try: the tolerances that make a success, per-attempt iterations, restarts, the
    posture pull (see :meth:`kinfk.Robot.ik`)."""

    position_tolerance: float
    rotation_tolerance: float
    max_iterations: int
    restarts: int
    posture_gain: float


@dataclass(frozen=True)
class Outcome:
    """Per target: the state reached (best met when not solved), success, the worst position
    (m) and rotation (rad) errors over the links, and the iterations spent."""

    state: State
    success: Array
    position_error: Array
    rotation_error: Array
    iterations: NDArray[np.int64]


def solve(
    tasks: Sequence[Task],
    start: State,
    evaluate: Evaluate,
    retract: Retract,
    lower: Array,
    upper: Array,
    posture: Array,
    settings: Settings,
    draw: Callable[[Rows, NDArray[np.int64]], Array],
) -> Outcome:
    """Run the iteration from ``start`` (q (N, dof) within the box) for every target;
    ``draw(rows, attempts)`` gives the restart configurations (n, dof) within the box of those
    targets at those attempts (:mod:`.draws`)."""
    n = start["q"].shape[0]
    dof = start["q"].shape[1]
    state = {key: value.copy() for key, value in start.items()}
    best = {key: value.copy() for key, value in start.items()}
    best_cost = np.full(n, np.inf)
    best_errors = (np.full(n, np.inf), np.full(n, np.inf))
    success = np.zeros(n, dtype=bool)
    iterations = np.zeros(n, dtype=np.int64)
    attempt_iterations = np.zeros(n, dtype=np.int64)
    checkpoint = np.full(n, np.inf)  # the cost when the attempt began or was last extended
    attempt_steps = np.zeros(n, dtype=np.int64)  # steps since the attempt began, extensions included
    attempts = np.zeros(n, dtype=np.int64)
    lam = np.full(n, LAMBDA_START)
    pull = np.full(n, settings.posture_gain > 0)  # the posture term is on until a step with it fails
    cache: dict[str, Array] = {}
    fresh = np.arange(n)  # rows whose state has no evaluation yet
    active = np.arange(n)
    while active.size:
        if fresh.size:
            _store(cache, fresh, *_residual(tasks, fresh, evaluate(_rows(state, fresh))), n)
            checkpoint[fresh] = cache["cost"][fresh]
            attempt_steps[fresh] = 0
        # what is reached: keep the best, finish the solved
        cost, (p_err, r_err) = cache["cost"][active], (cache["p_err"][active], cache["r_err"][active])
        improved = cost < best_cost[active]
        if improved.any():
            rows = active[improved]
            for key in state:
                best[key][rows] = state[key][rows]
            best_cost[rows] = cost[improved]
            best_errors[0][rows], best_errors[1][rows] = p_err[improved], r_err[improved]
        solved = (p_err <= settings.position_tolerance) & (r_err <= settings.rotation_tolerance)
        if solved.any():  # a solved state is the answer, even where an unsolved one had a lower weighted cost
            rows = active[solved]
            for key in state:
                best[key][rows] = state[key][rows]
            best_errors[0][rows], best_errors[1][rows] = p_err[solved], r_err[solved]
            success[rows] = True
            active = active[~solved]
        # start again where stalled (the last step's state checked above), while restarts remain
        ran = attempt_iterations[active] >= settings.max_iterations
        falling = (cache["cost"][active] < PROGRESS * checkpoint[active]) & (
            attempt_steps[active] < EXTENDED_LIMIT * settings.max_iterations
        )
        extended = active[ran & falling]  # still converging: the attempt goes on
        attempt_iterations[extended] = 0
        checkpoint[extended] = cache["cost"][extended]
        stalled = (lam[active] > LAMBDA_STALLED) | (ran & ~falling)
        fresh = active[stalled & (attempts[active] < settings.restarts)]
        active = active[~stalled | (attempts[active] < settings.restarts)]  # the others give up
        if fresh.size:
            attempts[fresh] += 1
            attempt_iterations[fresh] = 0
            lam[fresh] = LAMBDA_START
            pull[fresh] = settings.posture_gain > 0
            for key in state:
                state[key][fresh] = start[key][fresh]
            state["q"][fresh] = draw(fresh, attempts[fresh])
        stepping = np.setdiff1d(active, fresh, assume_unique=True)
        if not stepping.size:
            continue
        # one damped step for each unsolved target
        e, A = cache["e"][stepping], cache["A"][stepping]
        q = state["q"][stepping]
        gain = np.where(pull[stepping], settings.posture_gain, 0.0)
        dx = _step(A, e, lam[stepping], q, lower, upper, posture[stepping], gain, dof)
        candidate = retract(_rows(state, stepping), dx)
        e_new, A_new, cost_new, p_new, r_new = _residual(tasks, stepping, evaluate(candidate))
        iterations[stepping] += 1
        attempt_iterations[stepping] += 1
        attempt_steps[stepping] += 1
        better = cost_new < cache["cost"][stepping]
        taken = stepping[better]
        for key in state:
            state[key][taken] = candidate[key][better]
        _store(cache, taken, e_new[better], A_new[better], cost_new[better], p_new[better], r_new[better], n)
        lam[taken] = np.maximum(lam[taken] * SHRINK, LAMBDA_LEAST)
        lam[stepping[~better]] *= GROW
        pull[stepping[~better]] = False
    return Outcome(best, success, best_errors[0], best_errors[1], iterations)


def _rows(state: State, rows: Rows) -> State:
    return {key: value[rows] for key, value in state.items()}


def _store(cache: dict[str, Array], rows: Rows, e: Array, A: Array, cost: Array, p_err: Array, r_err: Array, n: int) -> None:
    """Write the rows' evaluation into ``cache`` (made full size on first use)."""
    if not cache:
        cache.update(e=np.zeros((n, e.shape[1])), A=np.zeros((n, *A.shape[1:])), cost=np.full(n, np.inf))
        cache.update(p_err=np.full(n, np.inf), r_err=np.full(n, np.inf))
    cache["e"][rows], cache["A"][rows], cache["cost"][rows] = e, A, cost
    cache["p_err"][rows], cache["r_err"][rows] = p_err, r_err


def _residual(
    tasks: Sequence[Task], rows: Rows, evaluated: Sequence[tuple[Array, Array]]
) -> tuple[Array, Array, Array, Array, Array]:
    """For the rows: the weighted error (n, m), the weighted Jacobian (n, m, columns), the cost
    |e|^2 (n,), and the worst position and rotation errors over the tasks (n,)."""
    errors, jacobians = [], []
    p_worst = np.zeros(rows.size)
    r_worst = np.zeros(rows.size)
    for task, (T, J) in zip(tasks, evaluated, strict=True):
        target = task.Ts[rows]
        e_p = target[:, :3, 3] - T[:, :3, 3]
        p_worst = np.maximum(p_worst, np.linalg.norm(e_p, axis=1))
        wp = np.sqrt(task.position_weight)
        errors.append(wp * e_p)
        jacobians.append(wp * J[:, :3])
        if task.orientation_weight > 0:
            e_r = transforms.rotation_vector(target[:, :3, :3] @ np.swapaxes(T[:, :3, :3], 1, 2))
            r_worst = np.maximum(r_worst, np.linalg.norm(e_r, axis=1))
            wr = np.sqrt(task.orientation_weight)
            errors.append(wr * e_r)
            jacobians.append(wr * J[:, 3:])
    e = np.concatenate(errors, axis=1)
    return e, np.concatenate(jacobians, axis=1), np.einsum("ij,ij->i", e, e), p_worst, r_worst


def _step(A: Array, e: Array, lam: Array, q: Array, lower: Array, upper: Array, posture: Array, gain: Array, dof: int) -> Array:
    """The damped step (n, columns), joints blocked at their bounds held, posture in the null space."""
    step = _damped(A, e, lam)
    blocked = ((q <= lower + AT_BOUND) & (step[:, :dof] < 0)) | ((q >= upper - AT_BOUND) & (step[:, :dof] > 0))
    free = np.ones(A.shape[::2], dtype=bool)  # (n, columns)
    if blocked.any():
        free[:, :dof] = ~blocked
        A = A * free[:, None, :]
        step = _damped(A, e, lam)
    m, columns = A.shape[1], A.shape[2]
    if gain.any() and columns > m:
        z = np.zeros_like(step)
        z[:, :dof] = gain[:, None] * (posture - q)
        z *= free
        y = np.linalg.solve(_gram(A, lam), np.einsum("nij,nj->ni", A, z)[..., None])[..., 0]
        step += z - np.einsum("nji,nj->ni", A, y)
    return step


def _damped(A: Array, e: Array, lam: Array) -> Array:
    m, columns = A.shape[1], A.shape[2]
    if m <= columns:
        y = np.linalg.solve(_gram(A, lam), e[..., None])[..., 0]
        through: Array = np.einsum("nji,nj->ni", A, y)
        return through
    normal = np.swapaxes(A, 1, 2) @ A + lam[:, None, None] * np.eye(columns)
    step: Array = np.linalg.solve(normal, np.einsum("nji,nj->ni", A, e)[..., None])[..., 0]
    return step


def _gram(A: Array, lam: Array) -> Array:
    return A @ np.swapaxes(A, 1, 2) + lam[:, None, None] * np.eye(A.shape[1])
