"""The page's drag handle, Python's side: a dragged link's target pose answered by ``robot.ik``.

The page (``drag.js``) sends ``{"id", "generation", "link", "target", "q"}``: the link, its target
``T_root_link`` (16 numbers, row-major) and the sliders' configuration (``joint_names`` order),
for the robot it was handed as chain ``generation``. :func:`answer` solves it with ``robot.ik``,
seeded from that configuration (clipped into the box IK keeps ``q`` in: the limits, narrowed by
mimic followers' own), with the free joints where the viewer holds them. It tries from the seed
alone first, then with robot.ik's restarts, whose answer it takes only when it reaches the pose
or comes a millimetre (or milliradian) closer: out of reach, the closest configuration from the
seed stays near it (a restart's can be anywhere within the limits, and the sliders would jump
there for a residual a hair smaller). A reached pose is then the answer ``kinfk ik`` gives for the
same seed (its first attempt is the seed alone). It answers
``{"id", "generation", "q", "seed", "lower", "upper", "success", "position_error",
"rotation_error", "iterations"}`` (the seed used and the box, for the page's ``kinfk ik`` line),
or ``{"id", "generation", "error"}`` with a one-line reason. Nothing else is computed here: the
page poses the chain at ``q`` itself.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import ConfigurationError, KinfkError, printable
from ..ik import IKResult
from ..robot import Robot

CLOSER_M, CLOSER_RAD = 1e-3, 1e-3  # how much nearer a restart's answer must come to be worth a jump
MAX_NAME = 4096  # characters of a link name in a request (a longer one names no link)


def answer(
    robot: Robot,
    generation: int,
    request: Any,
    floating: Mapping[str, Any] | None = None,
    planar: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The answer to the page's ``request`` (a decoded JSON value, from any page that reached the
    server: checked here) for ``robot``, drawn as chain ``generation``."""
    if not isinstance(request, dict):
        return {"id": None, "generation": generation, "error": "the request is not an object"}
    reply: dict[str, Any] = {"id": request.get("id") if _is_number(request.get("id")) else None, "generation": generation}
    if request.get("generation") != generation:
        return {**reply, "error": "the page shows a robot drawn before this one; it is being redrawn"}
    try:
        link, target, q = _read(robot, request)
        lower, upper = robot.ik_limits
        seed = np.clip(q, lower, upper)
        result = robot.ik(link, target, q0=seed, floating=floating, planar=planar, restarts=0)
        if not result.success:  # restarts from random configurations: taken if one reaches the pose or comes clearly closer
            restarted = robot.ik(link, target, q0=seed, floating=floating, planar=planar)
            result = restarted if _better(restarted, result) else result
    except KinfkError as err:
        return {**reply, "error": printable(str(err).splitlines()[0] if str(err) else type(err).__name__)}
    return {
        **reply,
        "q": [float(v) for v in np.asarray(result.q, dtype=float)],
        "seed": [float(v) for v in seed],
        "lower": [float(v) if math.isfinite(v) else None for v in lower],
        "upper": [float(v) if math.isfinite(v) else None for v in upper],
        "success": bool(result.success),
        "position_error": float(result.position_error),
        "rotation_error": float(result.rotation_error),
        "iterations": int(result.iterations),
    }


def _better(restarted: IKResult, from_seed: IKResult) -> bool:
    """Whether the sliders should jump to ``restarted``: it reaches the pose, or it is
    :data:`CLOSER_M` nearer (rotation no more than :data:`CLOSER_RAD` worse) or CLOSER_RAD less turned."""
    p, r = float(restarted.position_error), float(restarted.rotation_error)
    p0, r0 = float(from_seed.position_error), float(from_seed.rotation_error)
    return bool(restarted.success) or (p < p0 - CLOSER_M and r <= r0 + CLOSER_RAD) or (r < r0 - CLOSER_RAD and p <= p0 + CLOSER_M)


def _read(robot: Robot, request: dict[str, Any]) -> tuple[str, np.ndarray, np.ndarray]:
    """The request's link, target (4, 4) and configuration (dof,); ConfigurationError, a message the
    page shows, for anything else."""
    link = request.get("link")
    if not isinstance(link, str) or len(link) > MAX_NAME or link not in robot.link_names:
        raise ConfigurationError(f"no link {printable(str(link)[:80])!r} in {printable(robot.name)}")
    target = _numbers(request.get("target"), 16, "target")
    q = _numbers(request.get("q"), robot.dof, "q")
    return link, target.reshape(4, 4), q


def _numbers(values: Any, count: int, what: str) -> np.ndarray:
    if not isinstance(values, list) or len(values) != count or not all(_is_number(v) for v in values):
        raise ConfigurationError(f"{what}: expected {count} numbers")
    array = np.array(values, dtype=float)
    if not np.isfinite(array).all():
        raise ConfigurationError(f"{what}: expected finite numbers")
    return array


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)
