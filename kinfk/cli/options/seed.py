"""-q as ``kinfk ik`` reads it: the seed of the solve, a q as pose takes it (NAME=VALUE items or
every joint's value), the joints it leaves out starting mid-limit."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from ...robot import Robot
from ..messages import note
from .joint_values import LimitCheck, parse_joint_values


def seed(robot: Robot, args: argparse.Namespace) -> tuple[np.ndarray | None, list[str]]:
    """The q (dof,) that -q/--seed gives (None without -q) and the joints it leaves out: NAME=VALUE
    items put those mid-limit (0 when a bound is infinite). A value outside its limits is a warning
    and the seed starts at the limit (--strict-limits: an error), as pose warns of it."""
    if not args.q:
        return None, []
    given = parse_joint_values(robot, args.q, args.deg)
    lower, upper = robot.limits
    middle = np.where(np.isfinite(lower) & np.isfinite(upper), (lower + upper) / 2.0, 0.0)
    q0 = np.array([given.get(name, float(middle[k])) for k, name in enumerate(robot.joint_names)])
    limits = LimitCheck(robot, args.strict_limits)
    limits.check(q0[None])
    if limits.rows_outside:
        limits.first += "; the seed starts at the limit"
        limits.report()
    return np.clip(q0, lower, upper), [name for name in robot.joint_names if name not in given]


def note_seed(unset: Sequence[str]) -> None:
    """Say once on stderr which joints the seed left mid-limit."""
    if unset:
        more = f" and {len(unset) - 20} more" if len(unset) > 20 else ""
        note(f"joints not in the seed start mid-limit: {', '.join(unset[:20])}{more}")
