"""One IK call: check what is asked, build the state and its evaluation, iterate, shape the result.

The robot hands in ``link_pass(link, q, free, free_joints)``: the Jacobian (n, 6, columns) in root
axes and the pose (n, 4, 4) of ``link`` for n configurations, from one pass of its kernel (and
the free joints' columns after the dof ones when ``free_joints``). Everything else is here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgumentError, ConfigurationError
from ..solver import free_columns
from . import bounds, compiled, draws, lean, levenberg
from .free_base import retract as retract_free
from .result import IKResult
from .target import IKTarget, tasks

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

    from ..model import Joint
    from ..robot import Robot
    from ..typing import Array, Configuration

LinkPass = Callable[[str, "Array", Mapping[str, "Array"], bool], tuple["Array", "Array"]]
SPAN = {"prismatic": 2.0, "revolute": 2 * np.pi, "continuous": 2 * np.pi}  # restart range of an unbounded joint


def ik(
    robot: Robot,
    link_pass: LinkPass,
    link: str | Mapping[str, ArrayLike | IKTarget],
    target: ArrayLike | None,
    q0: Configuration | None,
    *,
    position_only: bool,
    floating: Mapping[str, ArrayLike] | None,
    planar: Mapping[str, ArrayLike] | None,
    free_base: bool,
    settings: levenberg.Settings,
    seed: int,
) -> IKResult:
    """:meth:`kinfk.Robot.ik` (see there)."""
    _check(settings, seed)
    options = (position_only, floating, planar, free_base)
    if (plain := lean.solve(robot, link, target, q0, options, settings, seed, _lean_box)) is not None:
        return plain  # one plain target on the compiled loop, its checks and setup kept lean
    found, n_targets, single = tasks(link, target, position_only, robot.link)
    lower, upper = robot.ik_limits
    seeds, single_seed = _seeds(robot, q0, lower, upper)
    n = max(n_targets, len(seeds))
    if n_targets not in (1, n) or len(seeds) not in (1, n):
        raise ConfigurationError(f"ik: {n_targets} targets but {len(seeds)} seeds; expected one seed, or one per target")
    found = tuple(type(t)(t.link, np.broadcast_to(t.Ts, (n, 4, 4)), t.position_weight, t.orientation_weight) for t in found)
    single = single and single_seed
    q_start = np.ascontiguousarray(np.broadcast_to(seeds, (n, robot.dof)), dtype=float)
    joints = free_columns.free_joints(robot._tree)
    if free_base and not joints:
        raise ArgumentError(f"ik(free_base=True): robot '{robot.name}' has no floating or planar joint to move")
    robot.fk(q_start, links=(robot.root,), floating=floating, planar=planar)  # refuses bad free values as fk does
    free = _free_values(joints, floating, planar, n)
    start: levenberg.State = {"q": q_start, **free}
    moving = joints if free_base else ()

    def evaluate(state: levenberg.State) -> list[tuple[Array, Array]]:
        values = {joint.name: state[joint.name] for joint in joints}
        out = []
        for task in found:
            J, T = link_pass(task.link, state["q"], values, free_base)
            out.append((T, J))
        return out

    def retract(state: levenberg.State, step: Array) -> levenberg.State:
        moved = dict(state)
        moved["q"] = np.clip(state["q"] + step[:, : robot.dof], lower, upper)
        if moving:
            moved.update(retract_free({j.name: state[j.name] for j in moving}, moving, step[:, robot.dof :]))
        return moved

    draw_low, draw_high = _restart_range(robot, lower, upper)

    moves = _moving(robot, [t.link for t in found])

    def draw(rows: NDArray[np.intp], attempts: NDArray[np.int64]) -> Array:
        drawn: Array = draw_low + draws.uniform(seed, rows, attempts, robot.dof) * (draw_high - draw_low)
        drawn = np.clip(drawn, lower, upper)  # a draw rounding past a bound stays in the box
        return np.where(moves, drawn, q_start[rows])  # joints off the links' paths keep their seed

    if compiled.covers(robot, found, free_base):  # the same loop in C
        outcome = compiled.solve(robot, found[0], start, (lower, upper, draw_low, draw_high, moves), settings, seed)
    else:
        outcome = levenberg.solve(found, start, evaluate, retract, lower, upper, q_start, settings, draw)
    return _result(outcome, tuple(t.link for t in found), joints, single)


def _check(settings: levenberg.Settings, seed: int) -> None:
    s = settings
    if (  # the plain case in plain Python (the checks below cost several microseconds a call)
        type(s.position_tolerance) is float and type(s.rotation_tolerance) is float and type(s.posture_gain) is float
        and type(s.max_iterations) is int and type(s.restarts) is int and type(seed) is int
        and 0 < s.position_tolerance < math.inf and 0 < s.rotation_tolerance < math.inf and 0 <= s.posture_gain <= 1
        and 1 <= s.max_iterations <= 1 << 31 and 0 <= s.restarts < draws.MAX_ATTEMPTS and 0 <= seed < 1 << 64
    ):  # fmt: skip
        return
    for name in ("position_tolerance", "rotation_tolerance"):
        value = getattr(settings, name)
        if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
            raise ArgumentError(f"ik: {name}={value!r}; expected a finite number > 0")
    for name, least, most in (("max_iterations", 1, 1 << 31), ("restarts", 0, draws.MAX_ATTEMPTS - 1)):
        value = getattr(settings, name)
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or not least <= value <= most:
            raise ArgumentError(f"ik: {name}={value!r}; expected a whole number from {least} to {most}")
    gain = settings.posture_gain
    if not (isinstance(gain, (int, float)) and np.isfinite(gain) and 0 <= gain <= 1):
        raise ArgumentError(f"ik: posture_gain={gain!r}; expected a number from 0 to 1")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or not 0 <= seed < 1 << 64:
        raise ArgumentError(f"ik: seed={seed!r}; expected a whole number from 0 to 2**64 - 1")


def _seeds(robot: Robot, q0: Configuration | None, lower: Array, upper: Array) -> tuple[Array, bool]:
    """The seeds (1 or N, dof) and whether one was given; each checked within the box."""
    if q0 is None:
        return bounds.mid(lower, upper)[None], True
    q = robot.configuration_from(q0, robot.joint_names) if not isinstance(q0, Mapping) else robot.configuration(q0)
    if isinstance(q0, Mapping) and set(q0) != set(robot.joint_names):
        missing = [name for name in robot.joint_names if name not in q0]
        raise ConfigurationError(
            f"ik: q0 leaves out joint '{missing[0]}'; a mapping q0 names every joint (robot.configuration fills in the rest)"
        )
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q = q.reshape(-1, robot.dof)
    where = bounds.outside(q, lower, upper)
    if where is not None:
        row, i = where
        name = robot.joint_names[i]
        narrowed = (lower[i], upper[i]) != tuple(float(b[i]) for b in robot.limits)
        by = " (narrowed by its mimic followers' limits)" if narrowed else ""
        at = "" if single else f" (seed {row})"
        raise ConfigurationError(
            f"ik: q0{at} puts joint '{name}' at {q[row, i]:.9g}, outside [{lower[i]:.9g}, {upper[i]:.9g}]{by}; "
            "a seed lies within robot.ik_limits (np.clip(q0, *robot.ik_limits))"
        )
    return q, single


def _free_values(
    joints: tuple[Joint, ...],
    floating: Mapping[str, ArrayLike] | None,
    planar: Mapping[str, ArrayLike] | None,
    n: int,
) -> dict[str, Array]:
    """Each free joint's value, (n, 4, 4) floating or (n, 3) planar: as given, identity if not."""
    values: dict[str, Array] = {}
    for joint in joints:
        name, kind = joint.name, joint.type
        given = (floating if kind == "floating" else planar) or {}
        default = np.eye(4) if kind == "floating" else np.zeros(3)
        value = np.asarray(given.get(name, default), dtype=float)
        values[name] = np.array(np.broadcast_to(value, (n, *default.shape)))
    return values


def _moving(robot: Robot, links: list[str]) -> NDArray[np.bool_]:
    """(dof,) whether joint i moves one of ``links``: on a path root -> link, itself or through a
    mimic follower there. Restarts redraw only these; the steps leave the others alone anyway
    (their Jacobian columns are zero)."""
    on_paths = frozenset().union(*(free_columns.above(robot._tree, link) for link in links))
    mimic_of = robot._tree.mimic_of
    leaders = {mimic_of[name].joint if name in mimic_of else name for name in on_paths}
    return np.array([name in leaders for name in robot.joint_names], dtype=bool)


def _lean_box(robot: Robot, link: str) -> tuple[Array, Array, Array, Array, NDArray[np.bool_]]:
    """What :func:`ik` hands the compiled loop for one link: the box, the restart range, and
    which joints a restart redraws (:mod:`.lean` keeps it per robot and link)."""
    lower, upper = robot.ik_limits
    return (lower, upper, *_restart_range(robot, lower, upper), _moving(robot, [link]))


def _restart_range(robot: Robot, lower: Array, upper: Array) -> tuple[Array, Array]:
    """Where restarts are drawn: each joint's limits; an unbounded end one turn (2 m for a prismatic
    joint) from the other end, or centred on 0."""
    span = np.array([SPAN.get(robot.joint(name).type, 2 * np.pi) for name in robot.joint_names])
    low = np.where(np.isfinite(lower), lower, np.where(np.isfinite(upper), upper - span, -span / 2))
    high = np.where(np.isfinite(upper), upper, low + span)
    return low, high


def _result(outcome: levenberg.Outcome, links: tuple[str, ...], joints: tuple[Joint, ...], single: bool) -> IKResult:
    state = outcome.state
    free = {j.name: state[j.name] for j in joints}
    floating = {name: v[0] if single else v for name, v in free.items() if v.ndim == 3}
    planar = {name: v[0] if single else v for name, v in free.items() if v.ndim == 2}
    if single:
        return IKResult(
            state["q"][0], bool(outcome.success[0]), float(outcome.position_error[0]), float(outcome.rotation_error[0]),
            int(outcome.iterations[0]), links, floating, planar,
        )  # fmt: skip
    return IKResult(
        state["q"], outcome.success, outcome.position_error, outcome.rotation_error, outcome.iterations, links, floating, planar
    )
