"""The box ``q`` stays in during IK: each joint's limits, narrowed by its mimic followers' own.

A mimic follower moves as ``multiplier * leader + offset``; with bounds of its own, a leader value
that drives it outside them is no valid configuration either, so the follower's bounds map back
onto its leader: ``(lower_f - offset) / multiplier`` to ``(upper_f - offset) / multiplier``
(swapped for a negative multiplier). A follower with multiplier 0 does not depend on its leader.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigurationError

if TYPE_CHECKING:
    from ..robot_base import RobotBase
    from ..typing import Array


def box(robot: RobotBase) -> tuple[Array, Array]:
    """``(lower, upper)``, (dof,) each, in ``joint_names`` order: ``robot.limits`` narrowed by
    every bounded mimic follower (``-inf``/``inf`` where a joint is unbounded).

    Raises:
        ConfigurationError: a leader's limits and its followers' leave no value at all.
    """
    lower, upper = (np.array(bound) for bound in robot.limits)  # writable copies
    position = {name: i for i, name in enumerate(robot.joint_names)}
    for follower, mimic in robot._tree.mimic_of.items():
        joint = robot.joint(follower)
        if joint.limit is None or joint.type == "continuous" or mimic.multiplier == 0 or mimic.joint not in position:
            continue
        lo = -np.inf if joint.limit.lower is None else joint.limit.lower
        hi = np.inf if joint.limit.upper is None else joint.limit.upper
        if lo > hi:
            continue  # an inverted <limit> bounds nothing (robot.limits reads it so; a finding says why)
        ends = sorted(((lo - mimic.offset) / mimic.multiplier, (hi - mimic.offset) / mimic.multiplier))
        i = position[mimic.joint]
        lower[i], upper[i] = max(lower[i], ends[0]), min(upper[i], ends[1])
        if lower[i] > upper[i]:
            raise ConfigurationError(
                f"ik: joint '{mimic.joint}' has no value its limits and its mimic follower '{follower}''s limits both allow"
            )
    return lower, upper


def mid(lower: Array, upper: Array) -> Array:
    """The mid-limit configuration: the middle of each bounded joint's range, 0 for an unbounded
    joint (or its one bound's side of 0 when only one end is finite)."""
    both = np.isfinite(lower) & np.isfinite(upper)
    middle: Array = np.where(both, (np.where(both, lower, 0.0) + np.where(both, upper, 0.0)) / 2, np.clip(0.0, lower, upper))
    return middle


def outside(q: Array, lower: Array, upper: Array) -> tuple[int, int] | None:
    """The first (row, joint) of ``q`` (N, dof) outside ``[lower, upper]``, or None."""
    bad = (q < lower) | (q > upper)
    if not bad.any():
        return None
    row, joint = np.argwhere(bad)[0]
    return int(row), int(joint)
